#!/usr/bin/env bash
# Bounded memory: the peak resident set of `screen RULES DATA` (the full report, no
# --report/--explain, so no per-row state) on MC-like files of 1,000,000 and
# 20,000,000 rows (bench/make-mc-like.mjs, the `narrow` 4-column shape, row groups of
# 122880 rows), from GNU time's "Maximum resident set size". A scan holds at most
# max(2, threads) row groups of the projected columns, the metric bins and the rows of
# the bins near the thresholds: the two peaks should be about equal. The 20,000,000-row
# file is made for the run and deleted after it (KEEP=1 keeps it).
#   bench/screen_memory.sh [SMALL_ROWS] [BIG_ROWS]
set -euo pipefail
cd "$(dirname "$0")/.."
small="${1:-1000000}"
big="${2:-20000000}"
[ -x /usr/bin/time ] || { echo "GNU time is needed (apt-get install time)" >&2; exit 1; }
bash scripts/install-npm.sh >/dev/null
cmake --preset release >/dev/null
cmake --build --preset release --target screen >/dev/null
mkdir -p build/bench-data
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)  ($(nproc) cores)"
for rows in "$small" "$big"; do
  file="build/bench-data/memory_${rows}_narrow.parquet"
  [ -f "$file" ] || node bench/make-mc-like.mjs "$file" "$rows" - narrow >&2
  rss=$(/usr/bin/time -v build/release/bin/screen bench/rules/line_bench.req "$file" 2>&1 >/dev/null |
        awk -F: '/Maximum resident set size/ {gsub(/ /, "", $2); print $2}')
  printf '%10s rows  %6.1f MB file  peak RSS %7.1f MB\n' "$rows" "$(du -m "$file" | cut -f1)" "$(echo "$rss" | awk '{print $1 / 1024}')"
  if [ "$rows" = "$big" ] && [ -z "${KEEP:-}" ]; then rm -f "$file"; fi
done
