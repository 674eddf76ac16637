#!/usr/bin/env bash
# Bounded memory: the peak resident set of `screen RULES DATA` (the full report, no
# --report/--explain, so no per-row state) on MC-like files of 1,000,000 and
# 20,000,000 rows (bench/make-mc-like.mjs, the `narrow` 4-column shape, row groups of
# 122880 rows), from GNU time's "Maximum resident set size": the lowest and highest of
# RUNS runs (default 3) per file. A scan holds at most max(2, threads) row groups of the projected
# columns, the metric bins and the rows of the bins near the thresholds, re-chosen
# each time the rows read double (docs/scaling.md, "Memory of one screen"). A file that
# is absent is made for the run and deleted after it (KEEP=1 keeps it).
#   bench/screen_memory.sh [SMALL_ROWS] [BIG_ROWS]
set -euo pipefail
cd "$(dirname "$0")/.."
small="${1:-1000000}"
big="${2:-20000000}"
runs="${RUNS:-3}"
[ -x /usr/bin/time ] || { echo "GNU time is needed (apt-get install time)" >&2; exit 1; }
bash scripts/install-npm.sh >/dev/null
cmake --preset release >/dev/null
cmake --build --preset release --target screen >/dev/null
mkdir -p build/bench-data
made=()
cleanup() { if [ -z "${KEEP:-}" ] && [ ${#made[@]} -gt 0 ]; then rm -f "${made[@]}"; fi; }
trap cleanup EXIT
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)  ($(nproc) cores)"
for rows in "$small" "$big"; do
  file="build/bench-data/memory_${rows}_narrow.parquet"
  if [ ! -e "$file" ]; then
    node bench/make-mc-like.mjs "$file" "$rows" - narrow >/dev/null
    made+=("$file")
  fi
  peaks=()
  for _ in $(seq "$runs"); do
    peaks+=("$(/usr/bin/time -v build/release/bin/screen bench/rules/line_bench.req "$file" 2>&1 >/dev/null |
               awk -F: '/Maximum resident set size/ {gsub(/ /, "", $2); print $2}')")
  done
  printf '%10s rows  %6s MB file  peak RSS %s MB\n' "$rows" "$(du -mL "$file" | cut -f1)" \
    "$(printf '%s\n' "${peaks[@]}" | sort -n | awk 'NR == 1 {lo = $1} {hi = $1} END {printf "%.1f-%.1f", lo / 1024, hi / 1024}')"
done
