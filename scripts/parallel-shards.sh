#!/usr/bin/env bash
# Spread one manifest over machines with GNU parallel: each of N shards runs on one of the hosts
# (over ssh, in the same checkout path), then the shards are merged locally. Needs the repository
# built on every host (cargo build --release) and a shared or synced results/ folder. STEERBENCH
# names another binary (default target/release/steerbench).
#
#   scripts/parallel-shards.sh experiments/paper.toml 8 host1,host2,host3,host4
set -euo pipefail

manifest=${1:?usage: parallel-shards.sh MANIFEST N [HOST,HOST,...]}
n=${2:?number of shards}
hosts=${3:-:}   # ':' is GNU parallel's name for the local machine
name=$(sed -n 's/^name *= *"\(.*\)".*/\1/p' "$manifest" | head -n 1)
bin=${STEERBENCH:-target/release/steerbench}

seq 1 "$n" | parallel --jobs 1 --sshlogin "$hosts" --workdir "$PWD" \
  "$bin run $manifest --shard {}/$n --resume"
"$bin" merge --out "results/$name" $(seq -f "results/$name-shard-%g-of-$n" 1 "$n")
