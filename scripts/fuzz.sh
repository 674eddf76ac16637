#!/usr/bin/env bash
# Builds the libFuzzer targets (clang-14, ASan + UBSan) for the untrusted inputs --
# the Parquet reader and the rule-file parser -- and runs each for a bounded time,
# both at once when there are two CPUs or more.
#   scripts/fuzz.sh [seconds per target]     (default 60)
# A crashing input is written to the target's crashes/ folder (commit it: a unit test
# replays every file there) and the script exits non-zero.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz --target parquet_reader_fuzz rule_parser_fuzz

# run TARGET SEED_DIR CRASH_DIR EXTRA_ARGS...
run() {
  local target=$1 seeds=$2 crashes=$3
  shift 3
  local corpus=build/fuzz/corpus/$target
  mkdir -p "$corpus" "$crashes"
  cp -n "$seeds"/* "$corpus"/ 2>/dev/null || true
  echo "fuzz: running $target for ${seconds}s" >&2
  set +e
  "build/fuzz/bin/$target" "$corpus" -max_total_time="$seconds" -rss_limit_mb=3000 -timeout=20 \
    -print_final_stats=1 -artifact_prefix="$crashes/" "$@" 2>"build/fuzz/$target.log"
  local rc=$?
  set -e
  tail -n 12 "build/fuzz/$target.log" >&2
  if [ "$rc" -ne 0 ]; then
    echo "fuzz: $target found a crash (exit $rc); inputs are in $crashes/" >&2
    return 1
  fi
  echo "fuzz: $target: no crash in ${seconds}s" >&2
}

mkdir -p build/fuzz/parquet-seeds
cp -n tests/data/parquet/*.parquet build/fuzz/parquet-seeds/ 2>/dev/null || true
# Side by side when there are CPUs for both: each still fuzzes for the full time on
# a CPU of its own.
parquet() { run parquet_reader_fuzz build/fuzz/parquet-seeds tests/data/parquet/crashes -max_len=300000; }
rules() { run rule_parser_fuzz tests/fuzz/corpus/rules tests/grammar/crashes -max_len=4096 -dict=tests/fuzz/rules.dict; }
status=0
if [ "$(nproc)" -ge 2 ]; then
  parquet & parquet_pid=$!
  rules || status=1
  wait "$parquet_pid" || status=1
else
  parquet || status=1
  rules || status=1
fi
exit "$status"
