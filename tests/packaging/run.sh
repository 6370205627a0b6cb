#!/usr/bin/env bash
# Packaging tests (issue 6): builds the rapportd .deb from a clean export of
# the tree, installs it, runs the installed daemon as its user, plays
# systemd's notify/watchdog protocol against it, upgrades to a rebuilt N+1,
# purges, and checks what is left. Needs root and a machine without another
# rapportd package installed (a leftover one is purged first).
#
#   tests/packaging/run.sh            build from the work tree's files
#   RAPPORT_PKG_REF=HEAD tests/...    build from `git archive HEAD`
#   RAPPORT_PKG_KEEP=1                keep the work directory (logs, .debs)
#
# One PASS/FAIL line per check; the last line is "N passed, M failed".
set -euo pipefail
# Under pipefail, `producer | grep -q` fails when grep exits at its first match
# before the producer has written everything (SIGPIPE): checks grep a
# captured string (<<<) instead.

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
start=$(date +%s)
passed=0 failed=0
work=$(mktemp -d /tmp/rapport-pkgtest.XXXXXX)
chmod 0755 "$work"
log="$work/log"
mkdir -p "$log"
daemon_pid=""

pass() { echo "PASS: $1"; passed=$((passed + 1)); }
fail() { echo "FAIL: $1${2:+ -- $2}"; failed=$((failed + 1)); }
# check NAME CMD...: PASS if CMD succeeds; its output goes to the log.
check() {
  local name=$1; shift
  if "$@" >>"$log/checks.log" 2>&1; then pass "$name"; else fail "$name" "see $log/checks.log"; fi
}
summary() {
  echo "packaging tests took $(( $(date +%s) - start )) s (logs: $log)"
  echo "$passed passed, $failed failed"
}
installed() { [ "$(dpkg-query -W -f='${Status}' rapportd 2>/dev/null)" = "install ok installed" ]; }
cleanup() {
  local rc=$?
  [ -n "$daemon_pid" ] && kill -9 "$daemon_pid" 2>/dev/null || true
  # Never leave a half-tested package on the machine.
  if dpkg-query -W -f='${Status}' rapportd 2>/dev/null | grep -qv not-installed; then
    apt-get purge -y -q rapportd >>"$log/cleanup.log" 2>&1 || true
  fi
  [ "${RAPPORT_PKG_KEEP:-0}" = 1 ] || rm -rf "$work"
  exit $rc
}
trap cleanup EXIT
abort() { fail "$1" "$2"; summary; exit 1; }

[ "$(id -u)" = 0 ] || abort "running as root" "the install tests need root"
export DEBIAN_FRONTEND=noninteractive
arch=$(dpkg --print-architecture)
if dpkg-query -W -f='${Status}' rapportd 2>/dev/null | grep -qv not-installed; then
  echo "note: purging a rapportd package already on this machine"
  apt-get purge -y -q rapportd >"$log/pre-purge.log" 2>&1
fi

# ---------------------------------------------------------------- build N
v1=$(dpkg-parsechangelog -l "$repo/packaging/debian/changelog" -S Version)
v2="$v1+pkgtest1"
src_opt=()
[ -n "${RAPPORT_PKG_REF:-}" ] && src_opt=(--ref "$RAPPORT_PKG_REF")
t=$(date +%s)
if bash "$repo/packaging/build-deb.sh" "${src_opt[@]}" --workdir "$work/build" --out "$work/out" \
     --version "$v1" >"$log/build-$v1.log" 2>&1; then
  pass "build: source and binary packages $v1 ($(( $(date +%s) - t )) s)"
else
  tail -30 "$log/build-$v1.log"
  abort "build: source and binary packages $v1" "see $log/build-$v1.log"
fi
deb1="$work/out/rapportd_${v1}_${arch}.deb"

# ---------------------------------------------------------------- lintian
if command -v lintian >/dev/null; then
  t=$(date +%s)
  if lintian --fail-on error,warning --display-info "$work/out/rapport_${v1}_${arch}.changes" \
       >"$log/lintian.log" 2>&1; then
    pass "lintian: source and binary, no error or warning ($(( $(date +%s) - t )) s)"
  else
    fail "lintian: source and binary, no error or warning" "$(grep -E '^[EW]:' "$log/lintian.log" | head -5 | tr '\n' ';')"
  fi
else
  fail "lintian: installed" "apt-get install lintian"
fi

# ---------------------------------------------------------------- install N
if apt-get install -y -q "$deb1" >"$log/install-$v1.log" 2>&1 && installed; then
  pass "install: apt-get install ./rapportd_${v1}_${arch}.deb"
else
  tail -20 "$log/install-$v1.log"
  abort "install: apt-get install ./rapportd_${v1}_${arch}.deb" "see $log/install-$v1.log"
fi

dpkg -L rapportd >"$work/files"
expected=(/usr/sbin/rapportd /usr/bin/rapportctl
  /etc/rapportd/rapportd.toml /etc/rapportd/calibration.yml
  /usr/share/rapportd/defaults/rapportd.toml /usr/share/rapportd/defaults/calibration.yml
  /usr/share/rapportd/scenarios/default.toml /usr/share/rapportd/rapport.dbc
  /usr/share/rapportd/PROTOCOL.link.md /usr/share/rapportd/PROTOCOL.status.md
  /lib/systemd/system/rapportd.service /lib/systemd/system/rapportd.socket
  /usr/share/man/man8/rapportd.8.gz /usr/share/man/man5/rapportd.toml.5.gz
  /usr/share/man/man1/rapportctl.1.gz /usr/share/doc/rapportd/copyright)
# Every tool of the tree (tools/rapport-*) ships, with its manual page.
for d in "$repo"/tools/rapport*/; do
  t=$(basename "$d")
  [ -f "$d/CMakeLists.txt" ] || continue
  expected+=("/usr/bin/$t")
  [ -f "$repo/packaging/man/$t.1" ] && expected+=("/usr/share/man/man1/$t.1.gz")
done
fcls=()
for f in "$repo"/config/fuzzy/*.fcl; do
  fcls+=("/etc/rapportd/fuzzy/$(basename "$f")")
  expected+=("/etc/rapportd/fuzzy/$(basename "$f")" "/usr/share/rapportd/defaults/fuzzy/$(basename "$f")")
done
missing=()
for f in "${expected[@]}"; do grep -qx "$f" "$work/files" && [ -e "$f" ] || missing+=("$f"); done
[ ${#missing[@]} -eq 0 ] && pass "files: dpkg -L has all ${#expected[@]} expected files, all present" \
  || fail "files: dpkg -L has all expected files" "missing ${missing[*]}"
execs_ok=1
for f in $(grep -E '^/usr/s?bin/.' "$work/files"); do [ -x "$f" ] && [ -f "$f" ] || execs_ok=0; done
[ "$execs_ok" = 1 ] && pass "files: every /usr/bin, /usr/sbin entry is an executable" \
  || fail "files: every /usr/bin, /usr/sbin entry is an executable"
stray=$(grep -vE '^/(\.|usr|etc/rapportd|lib/systemd/system)(/|$)|^/lib$|^/lib/systemd$|^/etc$' "$work/files" || true)
[ -z "$stray" ] && pass "files: nothing outside /usr, /etc/rapportd, /lib/systemd/system" \
  || fail "files: nothing outside /usr, /etc/rapportd, /lib/systemd/system" "$stray"

# user and group
if getent passwd rapportd >/dev/null; then
  IFS=: read -r _ _ uid gid _ home shell < <(getent passwd rapportd)
  pass "user: rapportd exists (uid $uid, home $home, shell $shell)"
  [ "$uid" -lt 1000 ] && [ "$shell" = /usr/sbin/nologin ] && pass "user: a system user without a login shell" \
    || fail "user: a system user without a login shell" "uid $uid shell $shell"
  [ "$(getent group rapportd | cut -d: -f3)" = "$gid" ] && pass "user: primary group rapportd" \
    || fail "user: primary group rapportd" "gid $gid"
  groups=" $(id -nG rapportd) "
  for g in dialout video; do
    [[ "$groups" == *" $g "* ]] && pass "user: rapportd is in $g" || fail "user: rapportd is in $g" "$groups"
  done
else
  fail "user: rapportd exists"
fi
[ "$(stat -c %U:%G:%a /var/lib/rapportd 2>/dev/null)" = rapportd:rapportd:750 ] \
  && pass "state: /var/lib/rapportd rapportd:rapportd 0750" \
  || fail "state: /var/lib/rapportd rapportd:rapportd 0750" "$(stat -c %U:%G:%a /var/lib/rapportd 2>&1)"

# conffiles: exactly the files under /etc/rapportd
dpkg-query -W -f='${Conffiles}\n' rapportd | awk 'NF {print $1}' | sort >"$work/conffiles"
find /etc/rapportd -type f | sort >"$work/etcfiles"
printf '%s\n' /etc/rapportd/rapportd.toml /etc/rapportd/calibration.yml "${fcls[@]}" | sort >"$work/wanted-conffiles"
if diff -u "$work/wanted-conffiles" "$work/conffiles" >>"$log/checks.log" && cmp -s "$work/conffiles" "$work/etcfiles"; then
  pass "conffiles: rapportd.toml, calibration.yml and the $(echo "${#fcls[@]}") FCL files, nothing else"
else
  fail "conffiles: rapportd.toml, calibration.yml and the FCL files" "$(tr '\n' ' ' <"$work/conffiles")"
fi

# the units: enabled by convention (service), socket shipped disabled
[ -L /etc/systemd/system/multi-user.target.wants/rapportd.service ] \
  && pass "units: rapportd.service enabled (multi-user.target.wants)" \
  || fail "units: rapportd.service enabled (multi-user.target.wants)"
[ ! -e /etc/systemd/system/sockets.target.wants/rapportd.socket ] \
  && pass "units: rapportd.socket shipped, not enabled" || fail "units: rapportd.socket shipped, not enabled"
if command -v systemd-analyze >/dev/null; then
  out=$(systemd-analyze verify /lib/systemd/system/rapportd.service /lib/systemd/system/rapportd.socket 2>&1) \
    && [ -z "$out" ] && pass "units: systemd-analyze verify is clean" \
    || fail "units: systemd-analyze verify is clean" "$(echo "$out" | head -3 | tr '\n' ' ')"
  if out=$(systemd-analyze security --offline=true --threshold=30 /lib/systemd/system/rapportd.service 2>&1); then
    pass "units: systemd-analyze security: $(echo "$out" | grep -o 'Overall exposure level.*' | head -1)"
  else
    fail "units: systemd-analyze security exposure <= 3.0" "$(echo "$out" | grep -o 'Overall exposure level.*' | head -1)"
  fi
  echo "$out" >"$log/security.log"
else
  fail "units: systemd-analyze available" "apt-get install systemd"
fi

# the installed daemon and config
check "daemon: rapportd --version is $v1" sh -c "/usr/sbin/rapportd --version | grep -qx 'rapportd ${v1%%+*}'"
# It reads the packaged (editable) rule bases, not the compiled-in copies.
out=$(runuser -u rapportd -- /usr/sbin/rapportd --check-config 2>&1) \
  && [ "$(printf '%s\n' "$out" | head -n 1)" = "/etc/rapportd/rapportd.toml: configuration OK (source synthetic, link none)" ] \
  && grep -qx '  reads /etc/rapportd/fuzzy/FST1.fcl' <<<"$out" \
  && ! grep -q 'reads <built-in>/FST1.fcl' <<<"$out" \
  && pass "daemon: installed rapportd --check-config on /etc/rapportd/rapportd.toml (as rapportd), reading /etc/rapportd/fuzzy" \
  || fail "daemon: installed rapportd --check-config on /etc/rapportd/rapportd.toml" "$out"
# The FireWire driver is in the packaged daemon (libdc1394 linked, its table
# line compiled in): a Bumblebee2 configuration checks.
out=$(runuser -u rapportd -- /usr/sbin/rapportd --source dc1394 --check-config 2>&1) \
  && [ "$(printf '%s\n' "$out" | head -n 1)" = "/etc/rapportd/rapportd.toml: configuration OK (source dc1394, link none)" ] \
  && grep -q 'libdc1394\.so' <<<"$(ldd /usr/sbin/rapportd)" \
  && pass "daemon: installed rapportd has the dc1394 (FireWire) source" \
  || fail "daemon: installed rapportd has the dc1394 (FireWire) source" "$out"
# The installed calibration tool reads a source and refuses, saying why,
# when the board was never seen (the synthetic world has no board).
rc=0
out=$(/usr/bin/rapport-calibrate --config /dev/null --fast --frames 10 --square 0.035 --out "$work/calib.yml" 2>&1) || rc=$?
[ "$rc" -eq 1 ] && grep -q 'refused after 10 frames: the board was seen in 0 distinct views' <<<"$out" \
  && pass "tools: installed rapport-calibrate refuses without a board (exit 1)" \
  || fail "tools: installed rapport-calibrate refuses without a board (exit 1, got $rc)" "$out"
# The shipped calibration through the daemon's own reader (hal/src/calibration.cpp).
cat >"$work/calib.cpp" <<'EOF'
#include <cstdio>
#include "rapport/hal/calibration.hpp"
int main(int, char** argv) {
  auto c = rapport::hal::StereoCalibration::read_yaml(argv[1]);
  if (!c) { std::printf("%s\n", c.message().c_str()); return 1; }
  std::printf("%dx%d fx %g fy %g cx %g cy %g baseline %g\n", c->image_size.width, c->image_size.height,
              c->fx, c->fy, c->cx, c->cy, c->baseline_m);
  return c->validate() ? 0 : 1;
}
EOF
if g++ -std=c++20 -O0 -I"$repo/hal/include" "$work/calib.cpp" "$repo/hal/src/calibration.cpp" -o "$work/calib" \
     $(pkg-config --cflags --libs opencv4) >"$log/calib.log" 2>&1; then
  out=$("$work/calib" /etc/rapportd/calibration.yml 2>&1) \
    && [ "$out" = "320x240 fx 400 fy 400 cx 159.5 cy 119.5 baseline 0.12" ] \
    && pass "config: /etc/rapportd/calibration.yml reads with hal::StereoCalibration ($out)" \
    || fail "config: /etc/rapportd/calibration.yml reads with hal::StereoCalibration" "$out"
else
  fail "config: compile the calibration reader check" "see $log/calib.log"
fi
if command -v man >/dev/null; then
  bad=""
  for m in $(grep -E '^/usr/share/man/.*\.gz$' "$work/files"); do
    w=$(LC_ALL=C.UTF-8 MANWIDTH=80 man --warnings -l "$m" 2>&1 >/dev/null) || bad+=" $m"
    [ -z "$w" ] || bad+=" $m: $w"
  done
  [ -z "$bad" ] && pass "man: every manual page formats without warnings" || fail "man: pages format cleanly" "$bad"
fi

# ---------------------------------------------------------------- run
# As the service would, minus systemd: the user, /run/rapportd, the synthetic source.
install -d -o rapportd -g rapportd -m 0755 /run/rapportd
sock=/run/rapportd/status.sock
t=$(date +%s)
runuser -u rapportd -- /usr/sbin/rapportd --frames 100 --status-socket "$sock" >"$log/run.log" 2>&1 &
daemon_pid=$!
for _ in $(seq 100); do [ -S "$sock" ] && break; sleep 0.1; done
sleep 1
status_out=$(runuser -u rapportd -- /usr/bin/rapportctl --socket "$sock" status 2>&1) \
  && pass "run: installed rapportctl status answers while rapportd runs" \
  || fail "run: installed rapportctl status answers while rapportd runs" "$status_out"
echo "$status_out" >"$log/rapportctl-status.txt"
json=$(runuser -u rapportd -- /usr/bin/rapportctl --socket "$sock" status --json 2>&1) || true
if python3 -c 'import json,sys; j=json.loads(sys.argv[1]); assert j["class"]=="STATUS" and j["frames"]["processed"]>0 and j["source"]["kind"]=="synthetic", j' "$json" >>"$log/checks.log" 2>&1; then
  pass "run: STATUS shows frames processed from the synthetic source"
else
  fail "run: STATUS shows frames processed from the synthetic source" "${json:0:200}"
fi
[ "$(stat -c %U:%G:%a "$sock" 2>/dev/null)" = rapportd:rapportd:660 ] \
  && pass "run: status socket is rapportd:rapportd 0660" \
  || fail "run: status socket is rapportd:rapportd 0660" "$(stat -c %U:%G:%a "$sock" 2>&1)"
if runuser -u nobody -- /usr/bin/rapportctl --socket "$sock" version >>"$log/checks.log" 2>&1; then
  fail "run: a user outside group rapportd is refused"
else
  pass "run: a user outside group rapportd is refused"
fi
rc=0
for _ in $(seq 300); do kill -0 "$daemon_pid" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$daemon_pid" 2>/dev/null; then
  fail "run: 100 frames and exit 0" "still running after 30 s"
  kill -9 "$daemon_pid"
else
  wait "$daemon_pid" || rc=$?
  [ "$rc" = 0 ] && grep -q "processed 100 frames" "$log/run.log" \
    && pass "run: rapportd --frames 100 as user rapportd exits 0 ($(( $(date +%s) - t )) s)" \
    || fail "run: rapportd --frames 100 as user rapportd exits 0" "rc $rc; $(tail -3 "$log/run.log" | tr '\n' ' ')"
fi
daemon_pid=""
[ ! -e "$sock" ] && pass "run: the socket is removed on exit" || fail "run: the socket is removed on exit"

# Socket activation as rapportd.socket does it (ListenStream=, Accept=no):
# systemd-socket-activate listens on the unit's path and execs the daemon
# on the first connection, passing the socket (LISTEN_FDS).
if command -v systemd-socket-activate >/dev/null; then
  setpriv --reuid=rapportd --regid=rapportd --init-groups -- \
    systemd-socket-activate -l "$sock" /usr/sbin/rapportd --frames 60 >"$log/activate.log" 2>&1 &
  daemon_pid=$!
  for _ in $(seq 50); do [ -S "$sock" ] && break; sleep 0.1; done
  out=$(runuser -u rapportd -- /usr/bin/rapportctl --socket "$sock" version 2>&1) \
    && grep -q "Execing /usr/sbin/rapportd" "$log/activate.log" \
    && pass "socket activation: the first connection starts rapportd, which answers on the passed socket" \
    || fail "socket activation: the first connection starts rapportd" "$out $(tail -3 "$log/activate.log" | tr '\n' ' ')"
  rc=0
  for _ in $(seq 300); do kill -0 "$daemon_pid" 2>/dev/null || break; sleep 0.1; done
  kill -0 "$daemon_pid" 2>/dev/null && { kill -9 "$daemon_pid"; rc=124; } || wait "$daemon_pid" || rc=$?
  daemon_pid=""
  [ "$rc" = 0 ] && ! grep -q "cannot bind" "$log/activate.log" \
    && pass "socket activation: rapportd adopts the socket and exits 0 after --frames 60" \
    || fail "socket activation: rapportd adopts the socket and exits 0" "rc $rc"
  [ -S "$sock" ] && pass "socket activation: the socket stays (the socket unit owns it)" \
    || fail "socket activation: the socket stays (the socket unit owns it)"
  rm -f "$sock"
else
  fail "socket activation: systemd-socket-activate available" "apt-get install systemd"
fi

# ---------------------------------------------------------------- watchdog
# systemd's side of sd_notify through a real NOTIFY_SOCKET, as user rapportd.
install -m 0644 "$here/notify_harness.py" "$work/notify_harness.py"
runuser -u rapportd -- python3 "$work/notify_harness.py" /usr/sbin/rapportd /etc/rapportd/rapportd.toml \
  >"$log/notify.log" 2>&1 || true
grep -E '^(PASS|FAIL): ' "$log/notify.log" | sed 's/^\(PASS\|FAIL\): /\1: watchdog: /' || true
passed=$((passed + $(grep -c '^PASS: ' "$log/notify.log" || true)))
failed=$((failed + $(grep -c '^FAIL: ' "$log/notify.log" || true)))
grep -q '^PASS: ' "$log/notify.log" || fail "watchdog: harness ran" "$(tail -5 "$log/notify.log" | tr '\n' ' ')"

# ---------------------------------------------------------------- upgrade
# N+1 from the same export, two conffiles changed in it. On the machine the
# admin edits rapportd.toml but not the FCL file.
marker="rapport packaging test: version $v2"
echo "# $marker" >>"$work/build/rapport/config/rapportd.toml"
echo "(* $marker *)" >>"$work/build/rapport/config/fuzzy/FST1.fcl"
t=$(date +%s)
if bash "$repo/packaging/build-deb.sh" --rebuild --workdir "$work/build" --out "$work/out" --version "$v2" \
     >"$log/build-$v2.log" 2>&1; then
  pass "upgrade: rebuild $v2 from the same build tree ($(( $(date +%s) - t )) s)"
else
  tail -30 "$log/build-$v2.log"
  abort "upgrade: rebuild $v2" "see $log/build-$v2.log"
fi
deb2="$work/out/rapportd_${v2}_${arch}.deb"
sed -i 's/^level = "info"/level = "notice"  # changed by the admin/' /etc/rapportd/rapportd.toml
calib_before=$(md5sum </etc/rapportd/calibration.yml)
mkdir -p /var/lib/rapportd/recordings && echo kept >/var/lib/rapportd/recordings/marker
if apt-get install -y -q -o Dpkg::Options::=--force-confdef -o Dpkg::Options::=--force-confold "$deb2" \
     >"$log/install-$v2.log" 2>&1 && [ "$(dpkg-query -W -f='${Version}' rapportd)" = "$v2" ]; then
  pass "upgrade: apt-get install $v1 -> $v2 (non-interactive, confold)"
else
  tail -20 "$log/install-$v2.log"
  fail "upgrade: apt-get install $v1 -> $v2" "see $log/install-$v2.log"
fi
grep -qF "$marker" /etc/rapportd/fuzzy/FST1.fcl && ! ls /etc/rapportd/fuzzy/FST1.fcl.dpkg-* >/dev/null 2>&1 \
  && pass "upgrade: an unmodified conffile (fuzzy/FST1.fcl) is replaced by the new one" \
  || fail "upgrade: an unmodified conffile (fuzzy/FST1.fcl) is replaced by the new one"
grep -q 'changed by the admin' /etc/rapportd/rapportd.toml && ! grep -qF "$marker" /etc/rapportd/rapportd.toml \
  && pass "upgrade: the admin's rapportd.toml is kept" || fail "upgrade: the admin's rapportd.toml is kept"
grep -qF "$marker" /etc/rapportd/rapportd.toml.dpkg-dist 2>/dev/null \
  && pass "upgrade: the new rapportd.toml arrives as rapportd.toml.dpkg-dist" \
  || fail "upgrade: the new rapportd.toml arrives as rapportd.toml.dpkg-dist"
[ "$(md5sum </etc/rapportd/calibration.yml)" = "$calib_before" ] && [ ! -e /etc/rapportd/calibration.yml.dpkg-dist ] \
  && pass "upgrade: an unchanged conffile (calibration.yml) is left alone" \
  || fail "upgrade: an unchanged conffile (calibration.yml) is left alone"
[ "$(cat /var/lib/rapportd/recordings/marker 2>/dev/null)" = kept ] && id -nG rapportd | grep -qw dialout \
  && pass "upgrade: state in /var/lib/rapportd and the user's groups survive" \
  || fail "upgrade: state in /var/lib/rapportd and the user's groups survive"
out=$(runuser -u rapportd -- /usr/sbin/rapportd --check-config 2>&1) \
  && pass "upgrade: the kept configuration still validates" || fail "upgrade: the kept configuration still validates" "$out"

# ---------------------------------------------------------------- purge
if apt-get purge -y -q rapportd >"$log/purge.log" 2>&1; then
  pass "purge: apt-get purge -y rapportd"
else
  tail -20 "$log/purge.log"
  fail "purge: apt-get purge -y rapportd" "see $log/purge.log"
fi
dpkg-query -W -f='${Status}' rapportd 2>/dev/null | grep -qv 'not-installed' \
  && fail "purge: dpkg no longer knows rapportd" "$(dpkg-query -W -f='${Status}' rapportd)" \
  || pass "purge: dpkg no longer knows rapportd"
left=()
for p in /etc/rapportd /var/lib/rapportd /usr/share/rapportd /usr/share/doc/rapportd /usr/sbin/rapportd \
         /usr/bin/rapportctl /lib/systemd/system/rapportd.service /lib/systemd/system/rapportd.socket \
         /etc/systemd/system/multi-user.target.wants/rapportd.service \
         /var/lib/systemd/deb-systemd-helper-enabled/rapportd.service.dsh-also \
         /usr/share/man/man8/rapportd.8.gz; do
  [ -e "$p" ] || [ -L "$p" ] && left+=("$p")
done
[ ${#left[@]} -eq 0 ] && pass "purge: no files left (config, state, data, binaries, units, enablement)" \
  || fail "purge: no files left" "${left[*]}"
getent passwd rapportd >/dev/null && fail "purge: user rapportd removed" || pass "purge: user rapportd removed"
getent group rapportd >/dev/null && fail "purge: group rapportd removed" || pass "purge: group rapportd removed"
grep -qw rapportd /etc/group && fail "purge: rapportd in no group any more" "$(grep -w rapportd /etc/group)" \
  || pass "purge: rapportd in no group any more"

summary
[ "$failed" -eq 0 ]
