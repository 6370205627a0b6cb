#!/bin/sh
# Fuzz the FCL reader with libFuzzer for SECONDS (default 60).
#   tests/fuzzy/run_fuzz.sh [SECONDS] [WORKDIR]
# Compiles the reader's sources directly with clang++-14 (-fsanitize=fuzzer,
# address,undefined), seeds from tests/fuzzy/corpus and config/fuzzy, and
# keeps what it learns in WORKDIR/corpus (not in the source tree). A crash,
# leak, UB or timeout leaves WORKDIR/crash-* etc. and a non-zero exit.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
secs=${1:-60}
work=${2:-${TMPDIR:-/tmp}/rapport-fuzz-fcl}
mkdir -p "$work/corpus"
src="$root/perception/fuzzy/src"
clang++-14 -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I"$root/perception/fuzzy/include" -I"$root/hal/include" \
  "$here/fuzz_fcl.cpp" "$src/fcl.cpp" "$src/fcl_rules.cpp" "$src/fcl_lexer.cpp" "$src/term.cpp" \
  "$src/engine.cpp" "$src/evaluate.cpp" "$src/defuzzify.cpp" \
  -o "$work/fuzz_fcl"
seeds="$here/corpus"
[ -d "$root/config/fuzzy" ] && seeds="$seeds $root/config/fuzzy"
# shellcheck disable=SC2086 # $seeds is a list of directories
exec "$work/fuzz_fcl" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
  -dict="$here/fcl.dict" -artifact_prefix="$work/" -print_final_stats=1 "$work/corpus" $seeds
