#!/usr/bin/env bash
# Configures and builds one variant: release (default), asan (ASan+UBSan) or tsan.
# Usage: scripts/build.sh [release|asan|tsan] [extra cmake args...]
set -euo pipefail
cd "$(dirname "$0")/.."
variant=${1:-release}
shift || true
case "$variant" in
  release) san="" bench=ON opt=-O2 ;;
  asan) san=asan bench=OFF opt=-O1 ;;  # per-pixel code gets -O2 back (RapportSanitizers.cmake)
  tsan) san=tsan bench=OFF opt=-O2 ;;
  *) echo "build.sh: unknown variant '$variant' (release, asan or tsan)" >&2; exit 2 ;;
esac
bash scripts/install-deps.sh
dir="build/$variant"
mkdir -p build
werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
# -g1: line tables, enough for backtraces and sanitizer reports, and much
# cheaper to compile than full debug info.
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$opt -g1 -DNDEBUG" \
  -DRAPPORT_SANITIZE="$san" -DRAPPORT_BUILD_BENCHMARKS="$bench" -DRAPPORT_WERROR="$werror" "$@" \
  >"$dir.configure.log" 2>&1 || { cat "$dir.configure.log"; exit 1; }
# RAPPORT_BUILD_TARGETS (space-separated) builds only those targets.
# shellcheck disable=SC2086
cmake --build "$dir" -j "$(nproc)" ${RAPPORT_BUILD_TARGETS:+--target $RAPPORT_BUILD_TARGETS}
