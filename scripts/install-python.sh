#!/usr/bin/env bash
# Makes `import mountscreen` work for the current user without PyPI: builds the
# Python module of the release preset (build/release/python/mountscreen) and writes a
# .pth file naming that directory into the user's site-packages, so every python3 of
# this user finds the package there (docs/python.md). A rebuild needs no new run: the
# .pth names the build directory. Remove the file it prints to undo.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
if [ ! -f build/release/CMakeCache.txt ]; then
  cmake --preset release >/dev/null
fi
cmake --build --preset release --target mountscreen_python screen
if [ ! -d build/release/python/mountscreen ]; then
  echo "install-python: build/release/python/mountscreen was not built (pybind11 missing?" \
       "scripts/install-deps.sh installs pybind11-dev and python3-pybind11)" >&2
  exit 1
fi
# The interpreter the module was built for (Debian's python3 unless configured otherwise).
python=$(sed -n 's/^PYTHON_EXECUTABLE:[A-Z]*=//p' build/release/CMakeCache.txt)
python=${python:-python3}
site=$("$python" -m site --user-site)
mkdir -p "$site"
echo "$root/build/release/python" > "$site/mountscreen.pth"
"$python" -c "import mountscreen; print('install-python: mountscreen', mountscreen.__version__, 'from', mountscreen.__file__)"
echo "install-python: wrote $site/mountscreen.pth" >&2
