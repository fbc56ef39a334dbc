#!/usr/bin/env bash
# Installs the Debian packages wearmap's default build, tests and demo need. Idempotent: packages
# already installed are skipped and apt-get is not called at all when nothing is missing.
set -euo pipefail
PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev libtbb-dev libnanoflann-dev libcli11-dev libyaml-cpp-dev nlohmann-json3-dev
  libspdlog-dev libgtest-dev libgmock-dev libbenchmark-dev libpng-dev zlib1g-dev libdeflate-dev libpcap-dev libproj-dev
  librosbag-storage-dev libsensor-msgs-dev python3-rosbag python3-sensor-msgs python3-numpy
  chromium
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "install-deps: missing Debian packages: ${missing[*]}" >&2
    echo "install-deps: run as root (or: sudo $0)" >&2
    exit 1
  fi
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# The independent LAS reader for the tests (npm @loaders.gl/las), pinned in tests/js/package.json.
root="$(cd "$(dirname "$0")/.." && pwd)"
if command -v npm >/dev/null 2>&1 && [ -f "$root/tests/js/package.json" ] && [ ! -d "$root/tests/js/node_modules" ]; then
  (cd "$root/tests/js" && npm install --no-audit --no-fund --loglevel=error) ||
    echo "install-deps: npm install failed; the LAS cross-check test will be skipped" >&2
fi
echo "install-deps: ok"
