#!/usr/bin/env bash
# Checks that two results folders hold the same results: trace.csv and manifest.toml identical,
# runs.csv identical but for its wall_ms column (the only column that records circumstances).
#
#   scripts/same-results.sh DIR_A DIR_B
set -euo pipefail
a=${1:?usage: same-results.sh DIR_A DIR_B}
b=${2:?usage: same-results.sh DIR_A DIR_B}

without_wall() {
  awk -F, -v OFS=, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "wall_ms") w = i }
    { if (w) { for (i = w; i < NF; i++) $i = $(i + 1); NF-- } print }' "$1"
}
cmp "$a/manifest.toml" "$b/manifest.toml"
cmp "$a/trace.csv" "$b/trace.csv"
diff <(without_wall "$a/runs.csv") <(without_wall "$b/runs.csv") >/dev/null ||
  { echo "same-results: $a/runs.csv and $b/runs.csv differ (beyond wall_ms)" >&2; exit 1; }
head -n 1 "$a/runs.csv" | grep -q ',wall_ms,' ||
  { echo "same-results: $a/runs.csv has no wall_ms column" >&2; exit 1; }
