#!/usr/bin/env bash
# The GNU parallel path on the local host: scripts/parallel-shards.sh runs the smoke manifest as
# three shards (GNU parallel's ':' login, the local machine) and merges them; the result must equal
# an unsharded run but for wall_ms. Installs GNU parallel with apt-get when missing (as root).
#
#   scripts/parallel-local-test.sh
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
shards=3

if ! command -v parallel >/dev/null; then
  if [[ $(id -u) -ne 0 ]] || ! command -v apt-get >/dev/null; then
    echo "parallel-local-test: skipped (no GNU parallel, and no root apt-get to install it)"
    exit 0
  fi
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq parallel >/dev/null
fi

cargo build --release --quiet
bin=${CARGO_TARGET_DIR:-$repo/target}/release/steerbench
tmp=$(mktemp -d /tmp/steerbench-parallel.XXXXXX)
trap 'rm -rf "$tmp"' EXIT

# The script writes results/smoke-shard-K-of-3/ and results/smoke/ under the folder it runs in.
cd "$tmp"
STEERBENCH=$bin "$repo/scripts/parallel-shards.sh" "$repo/experiments/smoke.toml" $shards : \
  >"$tmp/parallel.out" </dev/null
"$bin" run "$repo/experiments/smoke.toml" --out whole --threads 1 >/dev/null
"$repo/scripts/same-results.sh" whole results/smoke
echo "parallel-local-test: $(tail -n 1 "$tmp/parallel.out"); equals the unsharded run (but for wall_ms)"
