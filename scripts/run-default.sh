#!/usr/bin/env bash
# The main job on the shipped default: installs the dependencies, builds the `screen`
# program, analyses the nominal setup, generates its Monte Carlo dataset when it is
# missing (datasets/nominal.parquet, 100 000 setups), and compares the paper's
# benchmark and new requirements and the requirement `screen suggest` found
# (rules/suggested.req) on it (the paper's Table 2). Each step is announced on stderr,
# and the build and the generation show their own progress.
set -euo pipefail
cd "$(dirname "$0")/.."
step() { printf '\n==> %s\n' "$*" >&2; }

step "installing the dependencies (Debian packages with apt-get, pinned npm packages; quick when present)"
bash scripts/install-deps.sh
step "configuring the release build (build/release)"
cmake --preset release >/dev/null
# Only the program: the tests and benchmarks are built by scripts/test.sh. Ninja
# prints [done/total] per compiled file (a few minutes from a fresh clone on 2 cores).
step "building build/release/bin/screen"
cmake --build --preset release --target screen
screen=build/release/bin/screen

step "analysing the nominal setup: screen analyze datasets/nominal.toml"
"$screen" analyze datasets/nominal.toml
if [ ! -f datasets/nominal.parquet ]; then
  step "generating datasets/nominal.parquet: 100 000 sampled setups (a few seconds on 2 cores; a progress bar on a terminal)"
  "$screen" generate datasets/nominal.toml -o datasets/nominal.parquet
else
  step "datasets/nominal.parquet exists: not generated again (delete it to regenerate)"
fi
step "comparing rules/benchmark.req, rules/new.req and rules/suggested.req on it (the paper's Table 2)"
"$screen" compare rules/benchmark.req rules/new.req rules/suggested.req datasets/nominal.parquet --limit-from rules/benchmark.req
