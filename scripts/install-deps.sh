#!/usr/bin/env bash
# Installs every build, test and benchmark dependency of mountscreen from Debian 12
# packages (and pinned npm packages for the interop tests). Idempotent and
# non-interactive: packages already present are not reinstalled. chromium (headless)
# opens the HTML reports in their tests.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  clang-14 libclang-rt-14-dev
  libboost-dev libeigen3-dev libfmt-dev libgtest-dev libgmock-dev libbenchmark-dev
  libtomlplusplus-dev libcli11-dev nlohmann-json3-dev tao-pegtl-dev
  libzstd-dev libsnappy-dev liblz4-dev libbrotli-dev zlib1g-dev
  libopenmpi-dev openmpi-bin
  python3 python3-numpy python3-scipy python3-pandas
  pybind11-dev python3-pybind11 python3-pytest python3-dev
  chromium
)
# Node.js (with npm) runs the DuckDB/hyparquet interop peers. Some images ship a
# Node.js build that bundles npm and conflicts with Debian's npm package, so only
# ask apt for them when the commands are missing.
command -v node >/dev/null 2>&1 || packages+=(nodejs)
command -v npm >/dev/null 2>&1 || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if ((${#missing[@]})); then
  echo "install-deps: installing ${missing[*]} with apt-get (several minutes on a fresh system)" >&2
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  echo "install-deps: all Debian packages present" >&2
fi
bash "$(dirname "$0")/install-npm.sh"
bash "$(dirname "$0")/install-report-web.sh"
