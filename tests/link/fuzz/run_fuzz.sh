#!/bin/sh
# Fuzz the robot link's receive side (fuzz_link.cpp) with libFuzzer for
# SECONDS (default 60).
#   tests/link/fuzz/run_fuzz.sh [SECONDS] [WORKDIR]
# Compiles the decoder directly with clang++-14 (-fsanitize=fuzzer,address,
# undefined), seeds WORKDIR/corpus with one well-formed frame of every
# message and keeps what it learns there (not in the source tree). A crash,
# a broken invariant, leak, UB or timeout leaves WORKDIR/crash-* etc. and a
# non-zero exit.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
secs=${1:-60}
work=${2:-${TMPDIR:-/tmp}/rapport-fuzz-link}
mkdir -p "$work/corpus"
clang++-14 -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I"$root/drivers/link/protocol/include" -I"$root/drivers/link/can/include" -I"$root/hal/include" \
  "$here/fuzz_link.cpp" "$root/drivers/link/protocol/src/arcos.cpp" -o "$work/fuzz_link"
# Seeds, framed as drivers/link/PROTOCOL.md says (ARCOS' published SYNC0
# and ENABLE 1 among them): PING, ACTIVITY_START by name and by number,
# ACTIVITY_STOP, MOTION moving and stopped, a SCORES with one person, an ACK,
# a summary, and frames back to back behind garbage.
python3 - "$work/corpus" <<'PY'
import sys
def frame(cmd, payload):
    body = bytes([cmd]) + bytes(payload)
    s, i = 0, 0
    while i + 1 < len(body):
        s = (s + (body[i] << 8 | body[i + 1])) & 0xFFFF
        i += 2
    if i < len(body):
        s ^= body[i]
    return bytes([0xFA, 0xFB, len(body) + 2]) + body + bytes([s >> 8, s & 0xFF])
seeds = {
    "sync0": frame(0x00, []), "enable": frame(0x04, [0x3B, 0x01, 0x00]),
    "ping": frame(0x30, [1, 42]), "start-name": frame(0x31, [1, 7, 0xFF, 0xFF, 2, ord("h"), ord("i")]),
    "start-number": frame(0x31, [1, 8, 21, 0, 0]), "stop": frame(0x32, [1, 9]),
    "motion-start": frame(0x33, [1, 10, 1]), "motion-stop": frame(0x33, [1, 11, 0]),
    "scores": frame(0x21, [1, 7, 0, 0x40, 0xE2, 1, 0, 1, 9, 200, 100, 0, 0x32, 0xDC, 0x05, 0xEC]),
    "ack": frame(0x23, [1, 0x30, 42, 0]),
    "summary": frame(0x22, [1, 21, 0, 35, 0, 1, 1, 9, 50, 0, 0xFF, 0x7F, 25, 200, 50]),
}
seeds["mixed"] = b"\x00\xfa\x11" + seeds["ping"] + b"\xfa\xfb" + seeds["stop"] + seeds["motion-start"]
for name, data in seeds.items():
    open(f"{sys.argv[1]}/seed-{name}", "wb").write(data)
PY
exec "$work/fuzz_link" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len=4096 \
  -artifact_prefix="$work/" -print_final_stats=1 "$work/corpus"
