#!/usr/bin/env python3
"""Plays systemd's side of the sd_notify protocol against an installed rapportd.

  notify_harness.py RAPPORTD CONFIG

A real NOTIFY_SOCKET (AF_UNIX datagram socket) receives what the daemon
sends; WATCHDOG_USEC/WATCHDOG_PID enable its watchdog the way systemd does
for WatchdogSec= (WATCHDOG_PID is the daemon's own pid: the daemon is
exec'ed by a shell that sets it to $$). Prints one PASS/FAIL line per check
and exits 1 if any failed. Run it as the user the service runs as.
"""
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time

WD_USEC = 400_000          # watchdog period: pings expected every 200 ms
WD_S = WD_USEC / 1e6
FRAME_S = 1 / 15           # the default scenario's frame interval

results = []


def check(name, ok, detail=""):
    results.append(ok)
    print(("PASS: " if ok else "FAIL: ") + name + ("" if ok or not detail else " -- " + detail), flush=True)
    return ok


class Notify:
    """The manager's end: a bound datagram socket, every message timestamped."""

    def __init__(self, path):
        self.path = path
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        self.sock.bind(path)
        self.seen = []  # (monotonic time, message)

    def next(self, timeout):
        self.sock.settimeout(max(timeout, 0.0001))
        try:
            msg = self.sock.recv(4096).decode(errors="replace")
        except socket.timeout:
            return None
        self.seen.append((time.monotonic(), msg))
        return msg

    def wait_for(self, needle, timeout):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            m = self.next(end - time.monotonic())
            if m is not None and needle in m.split("\n"):
                return True
        return False

    def drain(self):
        while self.next(0) is not None:
            pass

    def pings(self, since=0.0):
        return [t for t, m in self.seen if "WATCHDOG=1" in m.split("\n") and t >= since]

    def close(self):
        self.sock.close()
        os.unlink(self.path)


class Daemon:
    def __init__(self, args, env, log_path, watchdog_pid="self"):
        e = {k: v for k, v in os.environ.items() if not k.startswith(("NOTIFY_", "WATCHDOG_", "LISTEN_"))}
        e.update(env)
        self.log_path = log_path
        self.log = open(log_path, "wb")
        if watchdog_pid == "self":
            # exec keeps the shell's pid: WATCHDOG_PID is the daemon's pid.
            cmd = ["/bin/sh", "-c", 'WATCHDOG_PID=$$; export WATCHDOG_PID; exec "$0" "$@"'] + args
        else:
            e["WATCHDOG_PID"] = str(watchdog_pid)
            cmd = args
        self.proc = subprocess.Popen(cmd, env=e, stdout=self.log, stderr=subprocess.STDOUT)

    def wait(self, timeout):
        try:
            return self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            return None

    def alive(self):
        return self.proc.poll() is None

    def kill(self):
        if self.alive():
            self.proc.kill()
            self.proc.wait()
        self.log.close()

    def tail(self):
        with open(self.log_path, "rb") as f:
            return f.read()[-600:].decode(errors="replace").replace("\n", " | ")


def status_processed(path):
    """?STATUS over the status socket; frames.processed, or None."""
    try:
        with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as s:
            s.settimeout(1.0)
            s.connect(path)
            s.sendall(b"?STATUS;")
            buf = b""
            while True:
                chunk = s.recv(65536)
                if not chunk:
                    return None
                buf += chunk
                while b"\n" in buf:
                    line, buf = buf.split(b"\n", 1)
                    obj = json.loads(line)
                    if obj.get("class") == "STATUS":
                        return obj["frames"]["processed"]
    except (OSError, ValueError, KeyError):
        return None


def test_ready_pings_sigterm(rapportd, config, d):
    n = Notify(d + "/notify.sock")
    p = Daemon([rapportd, "--config", config, "--status-socket", d + "/a.sock"],
               {"NOTIFY_SOCKET": n.path, "WATCHDOG_USEC": str(WD_USEC)}, d + "/a.log")
    try:
        if not check("notify: READY=1 within 10 s", n.wait_for("READY=1", 10), p.tail()):
            return
        t0 = time.monotonic()
        while time.monotonic() < t0 + 1.5:
            n.next(0.5)
        k = len(n.pings(t0))
        check("notify: WATCHDOG=1 keeps coming (>= 5 in 1.5 s at WATCHDOG_USEC=400000)", k >= 5, "%d pings" % k)
        gaps = [b - a for a, b in zip(n.pings(t0), n.pings(t0)[1:])]
        check("notify: no gap between pings longer than the watchdog period",
              bool(gaps) and max(gaps) < WD_S, "max gap %.3f s" % (max(gaps) if gaps else -1))
        t = time.monotonic()
        p.proc.send_signal(signal.SIGTERM)
        stopping = n.wait_for("STOPPING=1", 1.0)
        rc = p.wait(max(0.0, t + 1.0 - time.monotonic()))
        check("notify: SIGTERM sends STOPPING=1", stopping)
        check("notify: SIGTERM exits 0 within 1 s", rc == 0 and time.monotonic() - t < 1.0,
              "rc=%s after %.3f s; %s" % (rc, time.monotonic() - t, p.tail()))
    finally:
        p.kill()
        n.close()


def test_stall(rapportd, config, d):
    n = Notify(d + "/notify.sock")
    sock = d + "/b.sock"
    stall_after = 20
    p = Daemon([rapportd, "--config", config, "--status-socket", sock,
                "--fault", "stall-pipeline-after=%d" % stall_after],
               {"NOTIFY_SOCKET": n.path, "WATCHDOG_USEC": str(WD_USEC)}, d + "/b.log")
    try:
        if not check("stall: READY=1 within 10 s", n.wait_for("READY=1", 10), p.tail()):
            return
        # Follow the pipeline through the status socket: the last time the
        # processed count grew is when it stalled (to within a frame).
        last, last_change = -1, time.monotonic()
        end = time.monotonic() + 6.0
        while time.monotonic() < end:
            v = status_processed(sock)
            if v is not None and v != last:
                last, last_change = v, time.monotonic()
            if last >= stall_after and time.monotonic() - last_change > 4 * WD_S:
                break
            n.next(0.05)
        n.drain()
        check("stall: the pipeline stalls at %d frames" % stall_after, 0 < last <= stall_after, "processed %d" % last)
        before = n.pings()
        check("stall: pings came while the pipeline progressed", len(before) >= 3, "%d pings" % len(before))
        stop_at = last_change + FRAME_S
        late = [t - stop_at for t in before if t > stop_at + WD_S + 0.1]
        check("stall: pings stop within one watchdog period (%.1f s)" % WD_S, not late,
              "pings %s s after the stall" % ["%.2f" % x for x in late])
        t = time.monotonic()
        while time.monotonic() < t + 3 * WD_S:
            n.next(0.1)
        check("stall: no ping over the next 3 periods", not n.pings(t), "%d pings" % len(n.pings(t)))
        check("stall: the stalled daemon stays alive for systemd to act", p.alive(), p.tail())
        t = time.monotonic()
        p.proc.send_signal(signal.SIGTERM)
        stopping = n.wait_for("STOPPING=1", 2.0)
        rc = p.wait(max(0.0, t + 2.0 - time.monotonic()))
        check("stall: SIGTERM still stops it (STOPPING=1, exit 0)", stopping and rc == 0, "rc=%s %s" % (rc, p.tail()))
    finally:
        p.kill()
        n.close()


def test_reload(rapportd, config, d):
    n = Notify(d + "/notify.sock")
    p = Daemon([rapportd, "--config", config, "--status-socket", d + "/c.sock"],
               {"NOTIFY_SOCKET": n.path}, d + "/c.log")
    try:
        if not check("reload: READY=1 within 10 s", n.wait_for("READY=1", 10), p.tail()):
            return
        p.proc.send_signal(signal.SIGHUP)  # what ExecReload= does
        reloading = n.wait_for("RELOADING=1", 2.0)
        ready = reloading and n.wait_for("READY=1", 2.0)
        check("reload: SIGHUP sends RELOADING=1 then READY=1", reloading and ready)
        mono = [m for _, m in n.seen if "RELOADING=1" in m.split("\n")]
        check("reload: RELOADING=1 carries MONOTONIC_USEC", bool(mono) and "MONOTONIC_USEC=" in mono[0])
        p.proc.send_signal(signal.SIGTERM)
        check("reload: exits 0 on SIGTERM after a reload", p.wait(2.0) == 0, p.tail())
    finally:
        p.kill()
        n.close()


def test_foreign_watchdog_pid(rapportd, config, d):
    # systemd sets WATCHDOG_PID to the main pid; a process it is not meant
    # for (e.g. a child) must not ping.
    n = Notify(d + "/notify.sock")
    p = Daemon([rapportd, "--config", config, "--status-socket", d + "/e.sock"],
               {"NOTIFY_SOCKET": n.path, "WATCHDOG_USEC": str(WD_USEC)}, d + "/e.log", watchdog_pid=1)
    try:
        if not check("foreign WATCHDOG_PID: READY=1 within 10 s", n.wait_for("READY=1", 10), p.tail()):
            return
        t = time.monotonic()
        while time.monotonic() < t + 1.0:
            n.next(0.2)
        check("foreign WATCHDOG_PID: no WATCHDOG=1", not n.pings(), "%d pings" % len(n.pings()))
        p.proc.send_signal(signal.SIGTERM)
        check("foreign WATCHDOG_PID: exits 0 on SIGTERM", p.wait(2.0) == 0, p.tail())
    finally:
        p.kill()
        n.close()


def main():
    if len(sys.argv) != 3:
        print("usage: notify_harness.py RAPPORTD CONFIG", file=sys.stderr)
        return 64
    rapportd, config = sys.argv[1], sys.argv[2]
    with tempfile.TemporaryDirectory(prefix="rapport-notify-") as d:
        for t in (test_ready_pings_sigterm, test_stall, test_reload, test_foreign_watchdog_pid):
            t(rapportd, config, d)
    return 0 if all(results) else 1


if __name__ == "__main__":
    sys.exit(main())
