"""Per-call overhead of steerbench.Problem: F of a batch of 10^4 designs (time per design) and of
one design per call, on the paper's problem (experiments/paper.toml, configuration (-1, -1, -1))
near its published design, where the linkage assembles (the objective's usual path).

    python python/benches/overhead.py [--repeat 7]

The Rust objective alone is `cargo bench --bench objective` (objective_n21, ~0.33 us on a quiet
core, at the published design: the first line times a batch of that design); the batch's time
per design is the objective plus the per-design checks, so one call's overhead is its time less
the batch's per design. Prints the best of --repeat timings of each, and the load average (the
machine may be shared).
"""

import argparse
import csv
import os
import re
import tempfile
import time
from pathlib import Path

import numpy as np

import steerbench

REPO = Path(__file__).resolve().parents[2]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--designs", type=int, default=10_000)
    args = parser.parse_args()
    n = args.designs
    problem = steerbench.load_manifest(REPO / "experiments" / "paper.toml")[0]
    assert problem.configuration == (-1, -1, -1)
    rng = np.random.default_rng(0)
    published = np.array([8.0, 46.2289, 11.99238, 12.65971, 13.0, 296.04301])
    span = problem.upper - problem.lower
    xs = published + 0.01 * span * rng.standard_normal((n, 6))
    xs = np.clip(xs, problem.lower, problem.upper)
    rows = list(xs)  # one 1-D array per call, made beforehand

    def fresh():
        """A problem with its whole budget (1e5) for each timing; loading it is not timed."""
        return steerbench.load_manifest(REPO / "experiments" / "paper.toml")[0]

    def batch():
        p = fresh()
        t = time.perf_counter()
        p(xs)
        return time.perf_counter() - t

    def single():
        p = fresh()
        t = time.perf_counter()
        for x in rows:
            p(x)
        return time.perf_counter() - t

    def published_batch():
        p = fresh()
        same = np.tile(published, (n, 1))
        t = time.perf_counter()
        p(same)
        return time.perf_counter() - t

    t_published = min(published_batch() for _ in range(args.repeat)) / n
    t_batch = min(batch() for _ in range(args.repeat)) / n
    t_single = min(single() for _ in range(args.repeat)) / n
    ok = sum(problem.metrics(x)["status"] == "ok" for x in rows[:100])
    load = ", ".join(f"{v:.2f}" for v in os.getloadavg())
    print(f"designs: {n} near the published design ({ok}/100 of them ok); load average {load}")
    print(
        f"batch of the published design {n} times: {t_published * 1e6:.3f} us per design "
        "(the design cargo bench --bench objective times)"
    )
    print(f"batch of {n}: {t_batch * 1e6:.3f} us per design (target 0.5)")
    print(f"one design per call: {t_single * 1e6:.3f} us per call")
    overhead = (t_single - t_batch) * 1e6
    print(f"one call's overhead beyond the batch's per-design time: {overhead:.3f} us (target 2)")

    # steerbench.run: a solver that spends a budget of 1e5 on ten batches of the designs above,
    # timed by the runner (its wall_ms) against the same batches on a problem of load_manifest.
    with tempfile.TemporaryDirectory() as tmp:
        text = (REPO / "experiments" / "paper.toml").read_text()
        text = re.sub(r"(?m)^replicates = .*$", "replicates = 1", text)
        text = re.sub(r"(?m)^configurations = .*$", "configurations = [[-1, -1, -1]]", text)
        manifest = Path(tmp) / "paper.toml"
        manifest.write_text(text)
        chunks = 100_000 // n

        def batches(problem, seed):
            for _ in range(chunks):
                problem(xs)

        def direct():
            p = fresh()
            t = time.perf_counter()
            batches(p, 0)
            return time.perf_counter() - t

        t_direct = min(direct() for _ in range(args.repeat))
        walls = []
        for k in range(args.repeat):
            out = Path(tmp) / f"out{k}"
            steerbench.run(manifest, {"batches": batches}, out=out, threads=1)
            with (out / "runs.csv").open() as f:
                walls.append(float(next(csv.DictReader(f))["wall_ms"]) / 1e3)
        added = (min(walls) - t_direct) / (chunks * n) * 1e6
        print(
            f"steerbench.run: {chunks * n} evaluations in {min(walls):.4f} s against "
            f"{t_direct:.4f} s on a load_manifest problem: {added:.3f} us added per evaluation "
            "(target 1)"
        )


if __name__ == "__main__":
    main()
