#!/usr/bin/env bash
# README command 2: installs what is missing, builds, and runs the whole test
# suite (CTest + GoogleTest). Usage: scripts/test.sh [release|asan|tsan] [ctest args...]
set -euo pipefail
cd "$(dirname "$0")/.."
variant=${1:-release}
shift || true
bash scripts/build.sh "$variant"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/tests/tsan.supp}
ctest --test-dir "build/$variant" --output-on-failure -j "$(nproc)" "$@"
