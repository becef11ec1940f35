#!/usr/bin/env bash
# Regenerates committed experiments from a clean commit, so that every provenance.toml names code
# that exists: refuses a dirty work tree, builds HEAD in a fresh clone (its provenance records
# `git describe` of that clone: a commit hash without `-dirty`), runs each manifest there under
# /usr/bin/time -v, regenerates its report, and only then replaces results/<name>/ here.
# A run or report that fails leaves its folder as results/<name>.partial/ (resumable with
# `steerbench run M --out results/<name>.partial --resume`); results/<name>/ is replaced only
# after both succeeded. Wall time, CPU time and peak memory of each run go to results/speed.csv (one row per
# experiment, replaced on rerun); parallel efficiency is the runs' summed wall time (the solver's
# wall_ms plus the tolerance analysis's tol_ms) over
# threads x elapsed time.
#
#   scripts/rerun-experiments.sh                      # every experiments/*.toml but smoke
#   scripts/rerun-experiments.sh experiments/paper.toml experiments/symmetric.toml
set -euo pipefail
cd "$(dirname "$0")/.."

if [[ -n "$(git status --porcelain --untracked-files=no)" ]]; then
  echo "rerun-experiments: the work tree has uncommitted changes; commit them first" >&2
  exit 2
fi
threads=${THREADS:-2}
if [[ $# -gt 0 ]]; then
  manifests=("$@")
else
  manifests=()
  for m in experiments/*.toml; do
    [[ $(basename "$m") == smoke.toml ]] || manifests+=("$m")
  done
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
git clone --quiet . "$work/src"
commit=$(git -C "$work/src" describe --always --dirty --abbrev=12)
# Reuse this checkout's compiled dependencies; the crate itself is rebuilt from the clone.
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$PWD/target}
(cd "$work/src" && cargo build --release --quiet)
bin=$CARGO_TARGET_DIR/release/steerbench

speed=results/speed.csv
header="experiment,runs,threads,elapsed_s,user_s,system_s,peak_rss_mb,parallel_efficiency,commit"
[[ -f $speed ]] || echo "$header" > "$speed"

for manifest in "${manifests[@]}"; do
  name=$(sed -n 's/^name *= *"\(.*\)".*/\1/p' "$manifest" | head -n 1)
  out="$PWD/results/$name.partial"
  rm -rf "$out"
  echo "== $manifest -> results/$name (commit $commit, $threads threads)"
  /usr/bin/time -v -o "$work/$name.time" \
    "$bin" run "$work/src/$manifest" --out "$out" --threads "$threads"
  "$bin" report "$out" > /dev/null
  field() { sed -n "s/^\s*$1: //p" "$work/$name.time"; }
  elapsed=$(field 'Elapsed (wall clock) time (h:mm:ss or m:ss)' |
    awk -F: '{ s = 0; for (i = 1; i <= NF; i++) s = s * 60 + $i; printf "%.1f", s }')
  user=$(field 'User time (seconds)')
  system=$(field 'System time (seconds)')
  rss_mb=$(field 'Maximum resident set size (kbytes)' | awk '{ printf "%.1f", $1 / 1024 }')
  runs=$(($(wc -l < "$out/runs.csv") - 1))
  efficiency=$(python3 - "$out/runs.csv" "$threads" "$elapsed" <<'EOF'
import csv, sys
path, threads, elapsed = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
# A run's own time: the solver's wall_ms and, with [tolerance], the analysis's tol_ms.
total = sum(
    float(row["wall_ms"]) + float(row.get("tol_ms") or 0.0) for row in csv.DictReader(open(path))
) / 1000.0
print(f"{total / (threads * elapsed):.3f}")
EOF
)
  rm -rf "results/$name"
  mv "$out" "results/$name"
  grep -v "^$name," "$speed" > "$work/speed.csv" || true
  echo "$name,$runs,$threads,$elapsed,$user,$system,$rss_mb,$efficiency,$commit" >> "$work/speed.csv"
  { echo "$header"; tail -n +2 "$work/speed.csv" | grep -v "^experiment," | sort; } > "$speed"
  echo "   $runs runs in $elapsed s, peak $rss_mb MB, parallel efficiency $efficiency"
done
