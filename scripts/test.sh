#!/usr/bin/env bash
# The whole test suite: installs dependencies, builds the release preset with
# warnings as errors, runs the fuzz targets for a bounded time
# (MOUNTSCREEN_FUZZ_SECONDS, default 60 each; 0 skips), runs every CTest test, then
# builds the asan preset (AddressSanitizer + UndefinedBehaviorSanitizer) and runs the
# unit and command-line tests again under it (MOUNTSCREEN_ASAN=0 skips that stage).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
if [ "${MOUNTSCREEN_FUZZ_SECONDS:-60}" != 0 ]; then
  bash scripts/fuzz.sh "${MOUNTSCREEN_FUZZ_SECONDS:-60}"
fi
ctest --preset release
if [ "${MOUNTSCREEN_ASAN:-1}" != 0 ]; then
  cmake --preset asan >/dev/null
  cmake --build --preset asan
  ctest --preset asan -L 'unit|cli'
fi
