#!/usr/bin/env bash
# Installs every Debian package rapport needs to build, test and package.
# Idempotent: skips apt when all packages are already present.
set -euo pipefail
PKGS=(
  build-essential cmake ninja-build pkg-config git
  libopencv-dev libopencv-contrib-dev opencv-data libpng-dev
  libeigen3-dev libsvm-dev libdc1394-dev libaravis-dev aravis-tools libusb-1.0-0-dev
  libsystemd-dev libtomlplusplus-dev nlohmann-json3-dev libcli11-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev libboost-dev
  libfuzzylite-dev fuzzylite
  clang-14 libclang-rt-14-dev clang-format-14 clang-tidy-14
  debhelper lintian dpkg-dev systemd man-db python3 adduser passwd
  nodejs npm
)
missing=()
for p in "${PKGS[@]}"; do
  # NodeSource's nodejs ships npm itself and conflicts with Debian's npm:
  # a working command is enough for these two.
  case "$p" in nodejs | npm) command -v "${p/nodejs/node}" >/dev/null 2>&1 && continue ;; esac
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then exit 0; fi
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "install-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
