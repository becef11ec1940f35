#!/usr/bin/env bash
# Spread one manifest over a SLURM job array: task K of N runs shard K/N into its own folder
# (results/NAME-shard-K-of-N/);
# a final job merges them. Results depend only on the manifest, so the merged folder equals what
# one machine would have written (less wall times).
#
#   sbatch --array=1-16 scripts/slurm-array.sh experiments/paper.toml
#   # when all tasks are done:
#   steerbench merge --out results/paper results/paper-shard-*-of-16
#
#SBATCH --job-name=steerbench
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --output=steerbench-%A-%a.log
set -euo pipefail

manifest=${1:?usage: sbatch --array=1-N scripts/slurm-array.sh MANIFEST}
k=${SLURM_ARRAY_TASK_ID:?run this as a job array}
n=${SLURM_ARRAY_TASK_COUNT:?run this as a job array}
bin=${STEERBENCH:-target/release/steerbench}

# --resume makes a requeued task continue where it was preempted.
"$bin" run "$manifest" --shard "$k/$n" --threads "${SLURM_CPUS_PER_TASK:-1}" --resume
