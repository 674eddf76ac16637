#!/usr/bin/env bash
# Times `screen rank` and `screen suggest` (wall clock, CPU, peak RSS) on a dataset of N
# generated setups, and a NumPy brute-force scan of the same pairs on the same search
# part (bench/peer/discover_numpy.py, one core), and prints their ratio.
#
#   bench/discover_vs_numpy.sh [N] [DATA.parquet]     (N = 1000000; DATA generated when missing)
#   BUILD_DIR=build/release  PEER_PAIRS=4  PEER_STEP=1  (environment overrides)
#
# The NumPy scan of all 780 pairs takes hours at this size: it scans PEER_PAIRS pairs
# and extrapolates (it says so). Needs /usr/bin/python3 with numpy.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/.." && pwd)"
n="${1:-1000000}"
build="${BUILD_DIR:-$root/build/release}"
screen="$build/bin/screen"
dump="$build/bin/discover_dump"
pairs="${PEER_PAIRS:-4}"
step="${PEER_STEP:-1}"
py=/usr/bin/python3
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
data="${2:-$tmp/data.parquet}"
ref="$root/rules/benchmark.req"

echo "== machine: $(nproc) cores, load average $(cut -d" " -f1-3 /proc/loadavg) (timings need a quiet machine)"
if [[ ! -f "$data" ]]; then
  echo "== generating $n setups ($root/datasets/nominal.toml, seed 7)"
  "$screen" generate "$root/datasets/nominal.toml" -n "$n" --seed 7 -q -o "$data"
fi
timed() {  # label, command...: prints wall, CPU and peak RSS
  local label="$1"; shift
  /usr/bin/time -f "%e %U %S %M" -o "$tmp/time" "$@" > "$tmp/$label.out"
  read -r wall user sys rss < "$tmp/time"
  echo "   $label: wall ${wall} s, CPU $(echo "$user + $sys" | bc) s, peak RSS $((rss / 1024)) MB"
  echo "$wall" > "$tmp/$label.wall"
}
rows="$("$screen" inspect "$data" | sed -n 's/^rows: *//p')"
echo "== screen rank (every column, $rows rows)"
timed rank "$screen" rank "$data" --match-included "$ref" --format json --top 1000
echo "   rows/s: $(echo "$rows / $(cat "$tmp/rank.wall")" | bc)"
echo "== screen suggest (pairs of the top 40 columns)"
timed suggest "$screen" suggest "$data" --match-included "$ref" --bootstrap 0 --format json -o "$tmp/s.req"
echo "   rows/s: $(echo "$rows / $(cat "$tmp/suggest.wall")" | bc)"
read -r search_n rpi cols < <("$py" -c "
import json,sys
j=json.load(open('$tmp/suggest.out'))
print(j['search_n_included'], j['winner']['search']['switch_over']['RPI'], ' '.join(j['columns']))")
echo "   winner's switch-over RPI on the search part: $rpi"
echo "== NumPy brute-force peer: $pairs of the pairs at ${step} degree steps, one core"
"$dump" "$data" "$tmp/dump.bin" VDV $cols
OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 "$py" "$here/peer/discover_numpy.py" "$tmp/dump.bin" "$search_n" \
  --pairs "$pairs" --step "$step" | tee "$tmp/peer.out"
peer_all="$(sed -n 's/^seconds_all_pairs=//p' "$tmp/peer.out")"
echo "== ratio: NumPy all pairs (extrapolated) / screen suggest (whole command) = $(echo "scale=1; $peer_all / $(cat "$tmp/suggest.wall")" | bc)x"
