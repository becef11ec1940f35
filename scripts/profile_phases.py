#!/usr/bin/env python3
"""Where the time goes: a `perf` profile of one run per solver of a manifest and of one tolerance
analysis, each folded into phases, as a Markdown table (results/README.md#speed-in-detail).

    python3 scripts/profile_phases.py BIN [--manifest experiments/paper.toml]
        [--configuration=-1,-1,-1] [--tolerance-design D] [--out FILE]

For every standalone solver of the manifest it writes a one-run manifest (the manifest's problem,
that solver and the stages it needs, the configuration given, one replicate, the manifest's
budget), runs `perf record` on `BIN run` of it with one thread, and folds the samples by symbol
into the phases below (the first pattern that matches a symbol names its phase; a symbol that
matches none is "other"). Then the same for `BIN evaluate --tolerance 0.05,0.1` of one design.
The shares are of the samples of the process, so they do not depend on how fast the machine was
that hour; the times beside them do (a run's is its solver's `wall_ms`, the analysis's the
process's under perf): read them as orders of magnitude, and speed claims as ratios
(scripts/bench-against.sh).
"""

import argparse
import csv
import os
import re
import subprocess
import sys
import tempfile
import time
import tomllib

# (phase, regex over the demangled symbol), first match wins.
PHASES = [
    ("tolerance bookkeeping", r"model::tolerance"),
    ("exact derivatives (tangent chain, Jacobian)", r"tangent|chain_tangent|linearize|Linearization|sweep_error"),
    ("chain C1 -> C2 (eqs. 3-8)", r"chain_lanes|chain_one|triangulate|Linkage::pose"),
    ("objective F (eqs. 2, 13-17)", r"Objective::breakdown|Objective::value|outer_sin_cos|transmission_cosines|Objective::linkage"),
    ("dense sweeps and metrics", r"model::metrics|RightTurn|pose_at|dense_sweep"),
    ("QP (clarabel)", r"clarabel"),
    ("linear algebra (nalgebra)", r"nalgebra|matrixmultiply|gemm|lapack"),
    ("argmin's executor and key-value state", r"argmin::core|HashMap|hash_one|BuildHasher|fmt::"),
    ("solver logic", r"steerbench::solve|argmin"),
    ("random numbers", r"rand|chacha|ChaCha"),
    ("libm (sin, cos, atan2, ...)", r"libm|__sin|__cos|sincos|atan|__ieee754|exp|log"),
    ("allocation and copies", r"malloc|free|realloc|memcpy|memmove|memset|alloc::"),
    ("runner, CSV and I/O", r"experiment::|csv|serde|std::io|write"),
]


def solver_manifest(manifest: dict, label: str, configuration: list) -> str:
    """A one-run manifest: the manifest's problem with the solver `label` and its stages."""
    solvers = manifest["solver"]

    def name(s):
        return s.get("name", s["kind"])

    by_name = {name(s): s for s in solvers}
    wanted = [label]
    for stage in by_name[label].get("stages", []):
        wanted.insert(0, stage)
    lines = []
    for key in ("name", "seed", "budget"):
        lines.append(f"{key} = {toml_value(manifest[key])}")
    lines.append("replicates = 1")
    lines.append(f"configurations = [{toml_value(configuration)}]")
    for table in ("vehicle", "objective", "bounds", "tolerance", "report"):
        if table in manifest:
            lines.append(f"\n[{table}]")
            for k, v in manifest[table].items():
                lines.append(f"{k} = {toml_value(v)}")
    for w in wanted:
        s = dict(by_name[w])
        s["standalone"] = w == label
        lines.append("\n[[solver]]")
        for k, v in s.items():
            lines.append(f"{k} = {toml_value(v)}")
    return "\n".join(lines) + "\n"


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(v)


def profile(command: list, workdir: str) -> tuple:
    """Runs `command` under perf record; returns (wall seconds, {phase: share})."""
    data = os.path.join(workdir, "perf.data")
    start = time.monotonic()
    subprocess.run(
        ["perf", "record", "-q", "-F", "20000", "-o", data, "--"] + command,
        cwd=workdir,
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    wall = time.monotonic() - start
    report = subprocess.run(
        ["perf", "report", "-i", data, "--no-children", "--sort", "symbol", "--stdio", "-q"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    shares = {}
    for line in report.splitlines():
        m = re.match(r"\s*([0-9.]+)%\s+\[(.)\]\s+(.*)", line)
        if not m:
            continue
        share, kernel, symbol = float(m.group(1)), m.group(2) == "k", m.group(3)
        phase = (
            "kernel (I/O, page faults)"
            if kernel
            else next((p for p, rx in PHASES if re.search(rx, symbol)), "other")
        )
        shares[phase] = shares.get(phase, 0.0) + share
    return wall, shares


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bin")
    parser.add_argument("--manifest", default="experiments/paper.toml")
    parser.add_argument("--configuration", default="-1,-1,-1")
    parser.add_argument(
        "--tolerance-design",
        default="8,46.2289,11.99238,12.65971,13,296.04301",
        help="the design whose tolerance analysis is profiled (six-bar, the public reference)",
    )
    parser.add_argument("--out")
    args = parser.parse_args()
    binary = os.path.abspath(args.bin)
    with open(args.manifest, "rb") as f:
        manifest = tomllib.load(f)
    configuration = [int(t) for t in args.configuration.split(",")]
    rows = []
    with tempfile.TemporaryDirectory() as work:
        for s in manifest["solver"]:
            if not s.get("standalone", True):
                continue
            label = s.get("name", s["kind"])
            path = os.path.join(work, "one.toml")
            with open(path, "w") as f:
                f.write(solver_manifest(manifest, label, configuration))
            out = os.path.join(work, "out")
            subprocess.run(["rm", "-rf", out], check=True)
            _, shares = profile([binary, "run", path, "--out", out, "--threads", "1"], work)
            # The solver's own time (runs.csv wall_ms), not the process's under perf.
            with open(os.path.join(out, "runs.csv")) as f:
                run = next(csv.DictReader(f))
            rows.append((f"`{label}` run", float(run["wall_ms"]) / 1000.0, shares))
        wall, shares = profile(
            [
                binary,
                "evaluate",
                "--design",
                args.tolerance_design,
                "--config",
                args.configuration,
                "--tolerance",
                "0.05,0.1",
            ],
            work,
        )
        rows.append(("tolerance analysis", wall, shares))
    phases = [p for p, _ in PHASES] + ["kernel (I/O, page faults)", "other"]
    used = [p for p in phases if any(r[2].get(p, 0.0) >= 0.5 for r in rows)]
    lines = [
        "| profiled | time (ms) | " + " | ".join(used) + " |",
        "| --- | --: | " + " | ".join("--:" for _ in used) + " |",
    ]
    for what, wall, shares in rows:
        cells = [f"{shares.get(p, 0.0):.0f} %" for p in used]
        lines.append(f"| {what} | {1000 * wall:.0f} | " + " | ".join(cells) + " |")
    text = "\n".join(lines) + "\n"
    if args.out:
        with open(args.out, "w") as f:
            f.write(text)
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
