#!/usr/bin/env python3
"""Success counts of the least-squares refinements (`sqp`, `ga+sqp`, `de+sqp`) of two runs.csv of
one manifest, cell by cell, over the runs both hold: a run succeeds when its F is within 0.1 % of
the best F either file has in its cell (configuration and sweep point; every status counts, as
issue 10 defines it).

    python3 scripts/success_changes.py <(git show REV:results/paper/runs.csv) results/paper/runs.csv

Prints the totals and every cell whose count fell or rose. Standard library only.
"""
import collections
import csv
import sys

SOLVERS = ("sqp", "ga+sqp", "de+sqp")


def main(old_path, new_path):
    old = list(csv.DictReader(open(old_path)))
    new = list(csv.DictReader(open(new_path)))
    if not old or not new:
        print("no runs to compare")
        return
    swept = [k for k in old[0] if "." in k]

    def cell(r):
        return (r["t1"], r["t2"], r["t3"]) + tuple(r[k] for k in swept)

    # Only the runs both files hold (an older folder may have fewer replicates or cells).
    def run_key(r):
        return cell(r) + (r["solver"], r["replicate"])

    common = {run_key(r) for r in old} & {run_key(r) for r in new}
    old = [r for r in old if run_key(r) in common]
    new = [r for r in new if run_key(r) in common]

    best = {}
    for r in old + new:
        best[cell(r)] = min(best.get(cell(r), float("inf")), float(r["objective"]))

    def successes(rows):
        counts = collections.Counter()
        for r in rows:
            if r["solver"] in SOLVERS and float(r["objective"]) <= best[cell(r)] * 1.001:
                counts[(cell(r), r["solver"])] += 1
        return counts

    before, after = successes(old), successes(new)
    print(f"total {sum(before.values())} -> {sum(after.values())}")
    for label, keep in (("fewer", lambda a, b: b < a), ("more", lambda a, b: b > a)):
        changed = sorted(k for k in set(before) | set(after) if keep(before[k], after[k]))
        text = "; ".join(f"{k[0]} {k[1]} {before[k]} -> {after[k]}" for k in changed)
        print(f"{label}: {text or 'none'}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: success_changes.py OLD_RUNS_CSV NEW_RUNS_CSV")
    main(sys.argv[1], sys.argv[2])
