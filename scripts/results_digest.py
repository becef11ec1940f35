#!/usr/bin/env python3
"""Prints the numbers the README's Results section quotes, read from a committed results folder.

For each configuration (or the ones given): per solver, the ok runs, the median dense-sweep max
error over ok runs (the worse of the two turns when the objective covers both), the median F over
all runs, the runs within 0.1 % of the best F found in that configuration (by any solver), the
median minimum transmission angle of ok runs and the median wall time per run. Standard library
only, so that it checks the report's numbers independently of the Rust code.

    python3 scripts/results_digest.py results/paper [-1,-1,-1 ...]
"""
import csv
import statistics
import sys
import tomllib
from collections import defaultdict


def main() -> None:
    folder = sys.argv[1]
    wanted = [tuple(int(v) for v in c.split(",")) for c in sys.argv[2:]]
    with open(f"{folder}/manifest.toml", "rb") as f:
        manifest = tomllib.load(f)
    both = manifest.get("objective", {}).get("turns", "left") == "both"
    runs = list(csv.DictReader(open(f"{folder}/runs.csv")))
    groups = defaultdict(list)
    for r in runs:
        key = (int(r["t1"]), int(r["t2"]), int(r["t3"]))
        groups[key].append(r)
    order = []
    for r in runs:
        if r["solver"] not in order:
            order.append(r["solver"])
    for key in sorted(groups, reverse=True):
        if wanted and key not in wanted:
            continue
        rows = groups[key]
        best_f = min(float(r["objective"]) for r in rows)
        print(f"## {folder} t = {key}  (best F {best_f:.6g})")
        print("solver | kind | ok/runs | median err | median F | within 0.1% of best F"
              " | median min transmission | median wall ms")
        for solver in order:
            rs = [r for r in rows if r["solver"] == solver]
            if not rs:
                continue
            ok = [r for r in rs if r["status"] == "ok"]

            def err(r):
                e = float(r["max_err_deg"])
                return max(e, float(r["max_err_right_deg"])) if both else e

            def transmission(r):
                t = float(r["min_transmission_deg"])
                return min(t, float(r["min_transmission_right_deg"])) if both else t

            med_err = f"{statistics.median(err(r) for r in ok):.4g}" if ok else "-"
            med_tr = f"{statistics.median(transmission(r) for r in ok):.3g}" if ok else "-"
            med_f = statistics.median(float(r["objective"]) for r in rs)
            hits = sum(float(r["objective"]) <= best_f * 1.001 for r in rs)
            wall = statistics.median(float(r["wall_ms"]) for r in rs)
            kind = rs[0].get("objective_kind", "")
            print(f"{solver} | {kind} | {len(ok)}/{len(rs)} | {med_err} | {med_f:.4g} | "
                  f"{hits}/{len(rs)} | {med_tr} | {wall:.0f}")
        print()


if __name__ == "__main__":
    main()
