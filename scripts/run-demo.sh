#!/usr/bin/env bash
# README command 1: installs what is missing, builds, runs rapportd on the
# built-in synthetic world and shows its live status (rapportctl watch) until
# Ctrl-C, then stops the daemon cleanly.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh release
bin=build/release
sock=${RAPPORT_STATUS_SOCKET:-${XDG_RUNTIME_DIR:-/tmp}/rapportd-demo/status.sock}
"$bin/bin/rapportd" --config config/rapportd.toml --status-socket "$sock" "$@" &
daemon=$!
trap 'kill -TERM $daemon 2>/dev/null; wait $daemon 2>/dev/null || true' EXIT
for _ in $(seq 50); do [ -S "$sock" ] && break; sleep 0.1; done
"$bin/bin/rapportctl" --socket "$sock" watch || true
