#!/usr/bin/env bash
# The cluster path on a real SLURM: start a single-node SLURM (munged, slurmctld, slurmd from
# Debian's packages, installed with apt-get when missing) with a minimal configuration in a
# temporary folder, submit the smoke manifest as a 4-task job array through scripts/slurm-array.sh,
# wait, merge the four shards, and compare with an unsharded run: runs.csv must be identical but
# for the wall_ms column, trace.csv identical. Stops the daemons it started, by their pid.
#
#   scripts/slurm-local-test.sh            # as root (apt-get and SlurmdUser=root need it)
#
# Exits 0 on success, 1 on a difference or a failed job; prints "skipped" and exits 0 when it
# cannot run here (not root, no apt-get).
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
manifest=$repo/experiments/smoke.toml
tasks=4

if [[ $(id -u) -ne 0 ]]; then
  echo "slurm-local-test: skipped (needs root to run slurmd and munged)"
  exit 0
fi
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null ||
  ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
  if ! command -v apt-get >/dev/null; then
    echo "slurm-local-test: skipped (no SLURM and no apt-get to install it)"
    exit 0
  fi
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurmctld slurmd slurm-client munge \
    >/dev/null
fi

cargo build --release --quiet
bin=${CARGO_TARGET_DIR:-$repo/target}/release/steerbench

tmp=$(mktemp -d /tmp/steerbench-slurm.XXXXXX)
pids=()
cleanup() {
  # Only the daemons this script started, by pid, newest first.
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    kill "${pids[i]}" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "${pids[i]}" 2>/dev/null || break; sleep 0.1; done
  done
  rm -rf "$tmp"
}
trap cleanup EXIT

host=$(hostname -s)
cpus=$(nproc)
# Ports away from the defaults (6817/6818) so an existing SLURM is left alone.
port=$((20000 + RANDOM % 20000))
mkdir -p "$tmp"/{state,spool,work}
chmod 755 "$tmp" # munged wants its socket's folder searchable by all

mungekey --create --keyfile="$tmp/munge.key" --force >/dev/null 2>&1 ||
  dd if=/dev/urandom of="$tmp/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge.key"
munged --foreground --force --socket="$tmp/munge.socket" --key-file="$tmp/munge.key" \
  --pid-file="$tmp/munged.pid" --log-file="$tmp/munged.log" --seed-file="$tmp/munged.seed" \
  >"$tmp/munged.out" 2>&1 &
pids+=($!)

cat >"$tmp/slurm.conf" <<EOF
ClusterName=steerbench-test
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$tmp/munge.socket
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$tmp/slurm.conf

for _ in $(seq 50); do [[ -S $tmp/munge.socket ]] && break; sleep 0.1; done
slurmctld -D -f "$tmp/slurm.conf" >"$tmp/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$tmp/slurm.conf" >"$tmp/slurmd.out" 2>&1 &
pids+=($!)

idle=false
for _ in $(seq 120); do
  if sinfo -h -N -o '%t' 2>/dev/null | grep -q '^idle'; then idle=true; break; fi
  sleep 0.5
done
if ! $idle; then
  echo "slurm-local-test: the node never became idle" >&2
  tail -n 20 "$tmp"/*.log "$tmp"/*.out >&2 || true
  exit 1
fi
echo "slurm-local-test: single-node SLURM up ($(sinfo -V), node $host, $cpus CPUs)"

# The array, exactly as a user submits it (one CPU per task so four tasks share a small node);
# the tasks write results/smoke-shard-K-of-4/ under the work folder.
cd "$tmp/work"
STEERBENCH=$bin sbatch --wait --array=1-$tasks --cpus-per-task=1 --output="$tmp/task-%a.log" \
  "$repo/scripts/slurm-array.sh" "$manifest" >"$tmp/sbatch.out" ||
  { echo "slurm-local-test: the array failed" >&2; cat "$tmp"/task-*.log >&2; exit 1; }
for k in $(seq 1 $tasks); do
  grep -q '^results: ' "$tmp/task-$k.log" ||
    { echo "slurm-local-test: task $k did not report results" >&2; cat "$tmp/task-$k.log" >&2; exit 1; }
done
echo "slurm-local-test: $(cat "$tmp/sbatch.out"), $tasks array tasks finished"

shards=()
for k in $(seq 1 $tasks); do shards+=("results/smoke-shard-$k-of-$tasks"); done
"$bin" merge --out merged "${shards[@]}"
"$bin" run "$manifest" --out whole --threads 1 >/dev/null
"$repo/scripts/same-results.sh" whole merged
echo "slurm-local-test: merged array equals the unsharded run (but for wall_ms)"
