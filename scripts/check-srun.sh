#!/usr/bin/env bash
# `screen` under Slurm's srun, on a one-node Slurm that this script brings up on this
# machine and tears down again (docs/scaling.md, "Running under Slurm"):
#   - `srun --mpi=pmix -n 2 screen generate ... -o OUT/` writes the dataset one process
#     writes (the same rows as CSV, the manifest's row count), and
#     `srun --mpi=pmix -n 2 screen RULES OUT/` and `compare` print one process's JSON;
#   - `srun -n 2 screen ...` without an MPI plugin stops with srun-without-mpi (exit 2)
#     and writes nothing;
#   - each task's threads keep to the core srun binds it to (tests/mpi/check-cpuset.mjs).
# Usage: scripts/check-srun.sh [BUILD_DIR]   (default build/release; run as root or with
# sudo: it installs slurmd, slurmctld, slurm-client and munge with apt-get when missing)
#
# Everything of the cluster lives in a temporary directory: its own munge key and
# socket, slurm.conf with this node's CPUs and memory (`slurmd -C`), the state and the
# logs, and two free ports on 127.0.0.1, so that a Slurm already on the machine (or
# another run of this script) is left alone. About 20 s on 2 cores once the packages
# are installed.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
build=${1:-build/release}
case $build in /*) ;; *) build=$root/$build ;; esac
screen=$build/bin/screen
[ -x "$screen" ] || { echo "check-srun: no $screen; build first (scripts/build.sh)" >&2; exit 2; }
[ -x "$screen-mpi" ] || { echo "check-srun: no $screen-mpi: build with Open MPI (scripts/install-deps.sh)" >&2; exit 2; }

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
missing=()
for p in slurmd slurmctld slurm-client munge; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "check-srun: installing ${missing[*]} with apt-get" >&2
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

dir=$(mktemp -d /tmp/check-srun.XXXXXX)
chmod 755 "$dir"
started=()
stop() {
  local status=$?
  for f in "${started[@]}"; do
    if [ -s "$f" ]; then $SUDO kill "$(cat "$f")" 2>/dev/null || true; fi
  done
  sleep 1
  if [ "$status" -ne 0 ]; then
    for log in "$dir"/*.log; do echo "--- $log" >&2; tail -n 20 "$log" >&2 || true; done
  fi
  $SUDO rm -rf "$dir"
  exit "$status"
}
trap stop EXIT

# munge: a key and a daemon of this cluster's own.
mkdir -p "$dir/munge"
chmod 700 "$dir/munge"
$SUDO mungekey --create --keyfile="$dir/munge/munge.key"
$SUDO /usr/sbin/munged --force --socket="$dir/munge/socket" --key-file="$dir/munge/munge.key" \
  --pid-file="$dir/munge/munged.pid" --seed-file="$dir/munge/seed" --log-file="$dir/munged.log"
started+=("$dir/munge/munged.pid")

# Two free TCP ports for slurmctld and slurmd, from a range Linux does not hand out
# on its own (ip_local_port_range starts at 32768).
listening=$(ss -Htln 2>/dev/null | awk '{print $4}' | sed 's/.*://' || true)
port=$((20000 + RANDOM % 5000 * 2))
while grep -qx -e "$port" -e "$((port + 1))" <<<"$listening"; do port=$((port + 2)); done

node=$(hostname -s)
# NodeName=HOST CPUs=... Boards=... SocketsPerBoard=... CoresPerSocket=... ThreadsPerCore=... RealMemory=...
hardware=$(slurmd -C | head -n 1 | sed "s/^NodeName=[^ ]*//")
mkdir -p "$dir/state" "$dir/spool"
cat >"$dir/slurm.conf" <<EOF
ClusterName=check-srun
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$dir/munge/socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/affinity
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
NodeName=$node NodeAddr=127.0.0.1 $hardware State=UNKNOWN
PartitionName=check Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$dir/slurm.conf
$SUDO env SLURM_CONF="$SLURM_CONF" slurmctld -i
started+=("$dir/slurmctld.pid")
$SUDO env SLURM_CONF="$SLURM_CONF" slurmd
started+=("$dir/slurmd.pid")
for _ in $(seq 60); do
  sinfo -h -o %t 2>/dev/null | grep -qx idle && break
  sleep 0.5
done
sinfo -h -o %t | grep -qx idle || { echo "check-srun: the node did not come up" >&2; exit 1; }
echo "check-srun: one-node Slurm up ($node:$hardware)"

# A Slurm that stops answering must not hang the check.
srun_program=$(command -v srun)
srun() { timeout 120 "$srun_program" "$@"; }
export OMPI_MCA_mtl=${OMPI_MCA_mtl-^psm,psm2,ofi}  # no Omni-Path/OFI fabric here (docs/scaling.md)
passed=0 failed=0
result() {  # NAME STATUS
  if [ "$2" -eq 0 ]; then passed=$((passed + 1)); echo "ok   $1"; else failed=$((failed + 1)); echo "FAIL $1"; fi
}
work=$dir/work
mkdir -p "$work"
cd "$work"
nominal=$root/datasets/nominal.toml
gen=(generate "$nominal" -n 3000 --seed 7 --row-group-size 500 -q)

# One process writes the reference; srun's two tasks the partitioned dataset.
"$screen" "${gen[@]}" -o one.parquet
ok=0
srun --mpi=pmix -n 2 "$screen" "${gen[@]}" -o parts/ || ok=1
if [ "$ok" -eq 0 ]; then
  "$screen" convert one.parquet one.csv
  "$screen" convert parts/ parts.csv
  cmp -s one.csv parts.csv || { echo "  the rows differ" >&2; ok=1; }
  grep -q '"part-00001.parquet"' parts/manifest.json || { echo "  no second part in the manifest" >&2; ok=1; }
fi
result "srun --mpi=pmix -n 2 screen generate: the one-process rows" "$ok"

ok=0
for cmd in "$root/rules/benchmark.req @ --format json" \
  "compare $root/rules/benchmark.req $root/rules/new.req @ --format json --limit-from $root/rules/benchmark.req"; do
  alone=${cmd//@/one.parquet} ranked=${cmd//@/parts\/}
  # shellcheck disable=SC2086  # the command is split into its words on purpose
  "$screen" $alone | sed "s|one.parquet|DATA|g" >alone.json || ok=1
  # shellcheck disable=SC2086
  srun --mpi=pmix -n 2 "$screen" $ranked | sed "s|parts/|DATA|g" >ranked.json || ok=1
  [ -s alone.json ] || ok=1
  cmp -s alone.json ranked.json || { echo "  $cmd: the JSON differs" >&2; diff alone.json ranked.json | head -n 5 >&2; ok=1; }
done
result "srun --mpi=pmix -n 2 screen RULES OUT/, compare: the one-process JSON" "$ok"

ok=0
status=0
srun -n 2 "$screen" "${gen[@]}" -o plain/ 2>plain.err || status=$?
[ "$status" -ne 0 ] || ok=1
grep -q 'error\[srun-without-mpi\]' plain.err || ok=1
[ ! -e plain ] || ok=1
result "srun -n 2 without an MPI plugin: srun-without-mpi, nothing written (status $status)" "$ok"

ok=0
timeout 300 node "$root/tests/mpi/check-cpuset.mjs" "$screen" "$srun_program" "$work" "$root" srun || ok=1
result "srun --cpu-bind=cores: each task's threads on its own core" "$ok"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
