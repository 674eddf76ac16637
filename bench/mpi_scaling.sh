#!/usr/bin/env bash
# `screen` under mpirun on this machine (docs/scaling.md):
#   1. generation: setups/s of `mpirun -n P --bind-to core screen generate` for P = 1, 2
#      (one core per rank, so each rank's executor has one thread), and the parallel
#      efficiency rate(2) / (2 rate(1));
#   2. screening: rows/s of `mpirun -n P --bind-to core screen RULES DIR` for P = 1, 2
#      on a partitioned MC-like dataset (bench/make-mc-like.mjs, then `screen convert`
#      is not needed: DuckDB writes the parts), the efficiency likewise;
#   3. the bytes the collectives move (MOUNTSCREEN_MPI_TRAFFIC) for screen and compare
#      on P = 16 oversubscribed ranks, against the model of docs/scaling.md.
# Every time is the best of REPEAT (default 3) runs, wall clock, launch included; the
# launch alone (`mpirun -n P screen --version`: start, exec of screen-mpi, MPI_Init,
# MPI_Finalize) is timed too and subtracted for the "net" rates.
#   bench/mpi_scaling.sh [SETUPS] [ROWS]     (defaults 16000 setups, 4000000 rows)
set -euo pipefail
cd "$(dirname "$0")/.."
setups="${1:-16000}"
rows="${2:-4000000}"
repeat="${REPEAT:-3}"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
command -v mpirun >/dev/null || { echo "mpirun is not installed (scripts/install-deps.sh)" >&2; exit 1; }
bash scripts/install-npm.sh >/dev/null
cmake --preset release >/dev/null
cmake --build --preset release --target screen >/dev/null
screen=build/release/bin/screen
[ -x build/release/bin/screen-mpi ] || { echo "screen-mpi was not built (no MPI found)" >&2; exit 1; }
data=build/bench-data
mkdir -p "$data"

# Best wall time (s) of REPEAT runs of the command.
best() {
  local b=""
  for _ in $(seq "$repeat"); do
    local t0 t1
    t0=$(date +%s.%N)
    "$@" >/dev/null 2>&1
    t1=$(date +%s.%N)
    b=$(echo "$t0 $t1 ${b:-inf}" | awk '{d = $2 - $1; if ($3 == "inf" || d < $3) print d; else print $3}')
  done
  echo "$b"
}
mpi() { local p=$1; shift; mpirun --oversubscribe --bind-to core -n "$p" "$screen" "$@"; }
rate() { echo "$1 $2 $3" | awk '{printf "%.0f", $1 / ($2 - $3)}'; }

echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)  ($(nproc) cores)"
launch1=$(best mpi 1 --version)
launch2=$(best mpi 2 --version)
printf 'launch alone        P=1 %.3f s   P=2 %.3f s\n' "$launch1" "$launch2"

gen1=$(best mpi 1 generate datasets/nominal.toml -n "$setups" -q -o "$data/mpi_gen_1/")
gen2=$(best mpi 2 generate datasets/nominal.toml -n "$setups" -q -o "$data/mpi_gen_2/")
g1=$(rate "$setups" "$gen1" "$launch1"); g2=$(rate "$setups" "$gen2" "$launch2")
printf 'generate %s setups  P=1 %.3f s (%s setups/s net)   P=2 %.3f s (%s setups/s net)   efficiency %s\n' \
  "$setups" "$gen1" "$g1" "$gen2" "$g2" "$(echo "$g1 $g2" | awk '{printf "%.2f", $2 / (2 * $1)}')"

dir="$data/mpi_mc_${rows}"
if [ ! -f "$dir/manifest.json" ] && [ ! -f "$dir/part-00000.parquet" ]; then
  echo "making $dir ..." >&2
  mkdir -p "$dir"
  # Two parts of 65536-row groups: a whole number of row groups for each of two ranks.
  node bench/make-mc-like.mjs "$dir/part-00000.parquet" "$((rows / 2))" 65536 >&2
  cp "$dir/part-00000.parquet" "$dir/part-00001.parquet"
fi
scr1=$(best mpi 1 bench/rules/line_bench.req "$dir")
scr2=$(best mpi 2 bench/rules/line_bench.req "$dir")
s1=$(rate "$rows" "$scr1" "$launch1"); s2=$(rate "$rows" "$scr2" "$launch2")
printf 'screen %s rows     P=1 %.3f s (%s rows/s net)   P=2 %.3f s (%s rows/s net)   efficiency %s\n' \
  "$rows" "$scr1" "$s1" "$scr2" "$s2" "$(echo "$s1 $s2" | awk '{printf "%.2f", $2 / (2 * $1)}')"

# The collectives' bytes on 16 ranks (2 cores: correctness and byte counts, not speed).
small="$data/mpi_small_16"
mpirun --oversubscribe -n 16 "$screen" generate datasets/nominal.toml -n 64000 --row-group-size 1000 -q -o "$small/"
for cmd in "rules/benchmark.req $small" "compare rules/benchmark.req rules/new.req $small --limit-from rules/benchmark.req" \
    "tune rules/new.req $small --param q --match-switchover rules/benchmark.req" \
    "tune rules/new.req $small --param q --min-rpi --limit-from rules/benchmark.req" \
    "tune rules/new.req $small --param q --included 30000"; do
  # shellcheck disable=SC2086
  traffic=$(MOUNTSCREEN_MPI_TRAFFIC=1 mpirun --oversubscribe -n 16 "$screen" $cmd --format json 2>&1 >/dev/null | grep '"ranks"')
  echo "traffic, screen ${cmd%% *} on 16 ranks, 64000 rows: $traffic"
done
# tune's exact sweep on the big file: the opened bins of its breakpoints.
for P in 2 4; do
  for goal in "--included $((rows / 2))" "--min-rpi --limit 3"; do
    # shellcheck disable=SC2086
    traffic=$(MOUNTSCREEN_MPI_TRAFFIC=1 mpirun --oversubscribe -n "$P" "$screen" tune bench/rules/tune_line.req "$dir" --param q $goal --format json 2>&1 >/dev/null | grep '"ranks"')
    echo "traffic, tune $goal on $P ranks, $rows rows: $traffic"
  done
done
