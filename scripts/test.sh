#!/usr/bin/env bash
# The whole test suite: installs dependencies, builds the release preset with
# warnings as errors and runs every CTest test, then builds the fuzz preset (clang-14,
# AddressSanitizer + UndefinedBehaviorSanitizer: one build for the libFuzzer targets
# and the tests), runs both fuzz targets for a bounded time (MOUNTSCREEN_FUZZ_SECONDS,
# default 60 each, side by side; 0 skips) and the unit and command-line tests again
# under the sanitizers (MOUNTSCREEN_ASAN=0 skips that, and builds only the fuzz
# targets). CTest runs as many tests at once as there are CPUs (nproc).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
fuzz_seconds=${MOUNTSCREEN_FUZZ_SECONDS:-60}
sanitize=${MOUNTSCREEN_ASAN:-1}
bash scripts/build.sh
ctest --preset release -j "$jobs"
if [ "$sanitize" != 0 ]; then
  cmake --preset fuzz >/dev/null
  cmake --build --preset fuzz
fi
if [ "$fuzz_seconds" != 0 ]; then
  bash scripts/fuzz.sh "$fuzz_seconds"
fi
if [ "$sanitize" != 0 ]; then
  ctest --preset fuzz -L 'unit|cli' -j "$jobs"
fi
