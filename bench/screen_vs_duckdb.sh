#!/usr/bin/env bash
# Screening speed beside DuckDB, in the same run, on the same 1,000,000-row x
# 219-column zstd file as parquet_vs_duckdb.sh (bench/make-mc-like.mjs, kept in
# build/bench-data/): `screen bench/rules/line_bench.req FILE` (the full report)
# against DuckDB counting the same condition with the same threads. Best of REPEAT
# (default 5) each; prints rows/s of both and the ratio ours/DuckDB (> 1: we are
# faster). Ours is timed twice: the whole process, and in process (bench/screen_server:
# the same screen as a call in a process started once, as DuckDB's instance is). Then
# the evaluator alone (evaluator_bench, in-memory columns).
#   bench/screen_vs_duckdb.sh [ROWS] [narrow]     (default 1000000; the file has 219
#   columns at any ROWS: 20000000 makes a 32.8 GB file, about 5 minutes; `narrow`: the
#   file holds only the rule's 3 columns and id, 473 MB at 20,000,000 rows)
set -euo pipefail
cd "$(dirname "$0")/.."
rows="${1:-1000000}"
shape="${2:-}"
threads="$(nproc)"
repeat="${REPEAT:-5}"
bash scripts/install-npm.sh
cmake --preset release >/dev/null
cmake --build --preset release --target screen screen_server evaluator_bench >/dev/null
mkdir -p build/bench-data
file="build/bench-data/mc_${rows}${shape:+_$shape}.parquet"
if [ ! -f "$file" ]; then
  echo "making $file ..." >&2
  node bench/make-mc-like.mjs "$file" "$rows" - $shape >&2
fi
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
out=build/bench-data/screen_vs_duckdb.json
node bench/screen_vs_duckdb.mjs build/release/bin/screen bench/rules/line_bench.req "$file" "$threads" "$repeat" build/release/bin/screen_server > "$out"
node -e '
const r = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
const best = (v) => Math.min(...v);
const median = (v) => { const s = [...v].sort((a, b) => a - b); return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2; };
const o = best(r.ours_ms), d = best(r.duck_ms);
const rate = (ms) => (r.rows / (ms / 1000) / 1e6).toFixed(2);
console.log(`${r.rows} rows x ${r.columns ?? "?"} columns, zstd; rule: EA_CG_z <= 1250*Gamma[5][1][5] + 95.7; DuckDB threads=${r.threads}; best of ${r.ours_ms.length}`);
console.log(`screen (full report)   ${rate(o).padStart(7)} M rows/s (${o.toFixed(1)} ms, whole process)`);
console.log(`DuckDB count(*) FILTER ${rate(d).padStart(7)} M rows/s (${d.toFixed(1)} ms)`);
console.log(`ratio ours/DuckDB ${(d / o).toFixed(2)}   (included ${r.n_included} in both; limit ${r.limit}, switch-over ${r.switch_over})`);
const om = median(r.ours_ms), dm = median(r.duck_ms);
console.log(`medians: screen ${om.toFixed(1)} ms, DuckDB ${dm.toFixed(1)} ms; ratio of medians ${(dm / om).toFixed(2)}`);
const d3 = best(r.duck_three_ms), dl = best(r.duck_limit_ms);
console.log(`for scale: DuckDB count + sum(VDV) (the 3 columns screen decodes) ${d3.toFixed(1)} ms, ratio ${(d3 / o).toFixed(2)}; count + quantile_cont (the limit) ${dl.toFixed(1)} ms, ratio ${(dl / o).toFixed(2)}`);
const floor = best(r.spawn_true_ms);
console.log(`net of the launcher spawn floor (/bin/true: ${floor.toFixed(1)} ms): screen ${(o - floor).toFixed(1)} ms, ratio ${(d / (o - floor)).toFixed(2)}`);
const ip = best(r.inproc_ms), ipm = median(r.inproc_ms);
console.log(`in process (bench/screen_server: the same screen as a call, timed as the DuckDB queries are): ${ip.toFixed(1)} ms best, ${ipm.toFixed(1)} ms median; ratio ${(d / ip).toFixed(2)} (best), ${(dm / ipm).toFixed(2)} (medians); CPU ${best(r.inproc_cpu_ms).toFixed(0)} ms`);
const oc = best(r.ours_cpu_ms), dc = best(r.duck_cpu_ms);
console.log(`CPU time (user + sys, best): screen ${oc.toFixed(0)} ms, DuckDB ${dc.toFixed(0)} ms; ratio by CPU ${(dc / oc).toFixed(2)}`);
console.log(`all runs (ms): ours ${r.ours_ms.map((x) => x.toFixed(0)).join(" ")}; DuckDB ${r.duck_ms.map((x) => x.toFixed(0)).join(" ")}; load average after ${r.loadavg.map((x) => x.toFixed(2)).join(" ")}`);
' "$out"
echo "evaluator alone (in-memory columns, one thread):"
build/release/bin/evaluator_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=false 2>/dev/null \
  | grep -E '^BM_' | grep -v -E '_(mean|median|stddev|cv)'
