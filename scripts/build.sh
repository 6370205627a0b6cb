#!/usr/bin/env bash
# Configures and builds one variant: release (default), asan (ASan+UBSan) or tsan.
# Usage: scripts/build.sh [release|asan|tsan] [extra cmake args...]
set -euo pipefail
cd "$(dirname "$0")/.."
variant=${1:-release}
shift || true
case "$variant" in
  release) san="" ;;
  asan) san=asan ;;
  tsan) san=tsan ;;
  *) echo "build.sh: unknown variant '$variant' (release, asan or tsan)" >&2; exit 2 ;;
esac
bash scripts/install-deps.sh
dir="build/$variant"
mkdir -p build
werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRAPPORT_SANITIZE="$san" \
  -DRAPPORT_WERROR="$werror" "$@" >"$dir.configure.log" 2>&1 || { cat "$dir.configure.log"; exit 1; }
cmake --build "$dir" -j "$(nproc)"
