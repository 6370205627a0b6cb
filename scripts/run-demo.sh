#!/usr/bin/env bash
# README command 1: installs what is missing, builds, runs rapportd on the
# built-in synthetic world and shows its live status (rapportctl watch) until
# Ctrl-C, then stops the daemon cleanly.
#
# scripts/run-demo.sh --link shows the robot link instead: rapport-robot
# plays the robot controller on a pty that the daemon's serial link writes
# to, printing the SCORES as the controller receives them; type
# "activity start greeting" and "activity stop" to see an ACTIVITY_SUMMARY.
set -euo pipefail
cd "$(dirname "$0")/.."
link=false
if [ "${1:-}" = "--link" ]; then
  link=true
  shift
fi
bash scripts/build.sh release
bin=build/release
dir=${XDG_RUNTIME_DIR:-/tmp}/rapportd-demo
sock=${RAPPORT_STATUS_SOCKET:-$dir/status.sock}
mkdir -p "$dir"
config=config/rapportd.toml
if $link; then
  tty=$dir/robot-tty
  config=$dir/rapportd-link.toml
  # The built-in defaults (config/rapportd.toml's) but for the link.
  printf '[link]\nkind = "serial"\n[link.serial]\ndevice = "%s"\n' "$tty" >"$config"
fi
# With --link, rapport-robot makes the pty first and the daemon waits for it.
( if $link; then
    for _ in $(seq 50); do [ -e "$tty" ] && break; sleep 0.1; done
    echo "run-demo.sh: rapportd's log is $dir/rapportd.log; type 'activity start greeting', then 'activity stop'" >&2
    exec 2>"$dir/rapportd.log"
  fi
  exec "$bin/bin/rapportd" --config "$config" --status-socket "$sock" "$@" ) &
daemon=$!
trap 'kill -TERM $daemon 2>/dev/null; wait $daemon 2>/dev/null || true' EXIT
if $link; then
  "$bin/bin/rapport-robot" --pty "$tty" || true
else
  for _ in $(seq 50); do [ -S "$sock" ] && break; sleep 0.1; done
  "$bin/bin/rapportctl" --socket "$sock" watch || true
fi
