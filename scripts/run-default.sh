#!/usr/bin/env bash
# The main job on the shipped default: installs the dependencies, builds, analyses
# the nominal setup, generates its Monte Carlo dataset when it is missing
# (datasets/nominal.parquet, 100 000 setups), and compares the paper's benchmark and
# new requirements and the requirement `screen suggest` found (rules/suggested.req)
# on it (the paper's Table 2).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh >/dev/null
screen=build/release/bin/screen
"$screen" analyze datasets/nominal.toml
echo
if [ ! -f datasets/nominal.parquet ]; then
  "$screen" generate datasets/nominal.toml -o datasets/nominal.parquet
  echo
fi
"$screen" compare rules/benchmark.req rules/new.req rules/suggested.req datasets/nominal.parquet --limit-from rules/benchmark.req
