#!/bin/sh
# Fuzz the status socket's request parser (fuzz_requests.cpp) with libFuzzer
# for SECONDS (default 60).
#   tests/status/fuzz/run_fuzz.sh [SECONDS] [WORKDIR]
# Compiles the parser directly with clang++-14 (-fsanitize=fuzzer,address,
# undefined), seeds WORKDIR/corpus with the requests of daemon/PROTOCOL.md
# and keeps what it learns there (not in the source tree). A crash, a broken
# invariant, leak, UB or timeout leaves WORKDIR/crash-* etc. and a non-zero exit.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
secs=${1:-60}
work=${2:-${TMPDIR:-/tmp}/rapport-fuzz-status}
mkdir -p "$work/corpus"
clang++-14 -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  "$here/fuzz_requests.cpp" "$root/daemon/src/status_request.cpp" -o "$work/fuzz_requests"
# Seeds: the first byte picks the read size, the rest is what a client sends.
i=0
for req in '?VERSION;' '?STATUS;?PEOPLE;' '?WATCH={"enable":true,"max_hz":5};' \
           '?ACTIVITY={"start":"greeting; \"hi\""};' '?EXPLAIN={"id":3}
' '  ?DETECTIONS  ;;?ACTIVITY={"stop":true};' '?WATCH={"enable":false' 'garbage;?FOO=1;'; do
  i=$((i + 1))
  printf '\007%s' "$req" > "$work/corpus/seed-$i"
done
exec "$work/fuzz_requests" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len=12000 \
  -artifact_prefix="$work/" -print_final_stats=1 "$work/corpus"
