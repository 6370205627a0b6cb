#!/usr/bin/env python3
"""Golden regression test of rapportd, after gpsd's test/daemon/*.log + .chk.

For each scenario: render a recording with rapport-synth, replay it through
rapportd --fast, collect every FRAME of the status protocol and, after the
last frame, ?PEOPLE, ?DETECTIONS and ?STATUS; drop what depends on time or on
the machine; compare with scenarios/NAME.chk (or, with --regenerate, rewrite
it). See README.md for the tolerance and why.

  golden.py --rapportd BIN --synth BIN [--regenerate] [--config FILE] [--keep] [NAME...]
"""
import argparse
import json
import math
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SCENARIOS = os.path.join(HERE, "scenarios")
CONFIG = os.path.join(HERE, "rapportd.toml")

# Keys that measure time or the machine, not behaviour. FRAME.time is the
# replay's capture time, i.e. the wall clock of the run.
FRAME_DROP = {"time", "frame_ms", "latency_ms"}
DETECTIONS_DROP = {"timings_ms"}
# STATUS: only the counters of what perception did (the rest is timing,
# allocation counts, client counts, or the camera thread's race to see the
# end of the stream).
STATUS_KEEP = ["sequence", "frames", "tracker_budget_cuts", "people", "detection", "tracking"]

# Numbers: JSON integers (ids, rectangles, sequence numbers, counters) must be
# equal. Floats go out rounded (daemon/src/status_json.cpp: pixels and
# degrees to 0.1, metres, fractions and scores to 0.001), so a float that
# moved by one bit may print one unit off; one unit of that resolution is
# tolerated, anything more is a change.
COARSE_KEYS = {"head_px": 0.1, "angle_deg": 0.1}
FINE = 0.001
SLACK = 1e-9


class Failure(Exception):
    pass


def log(msg):
    print(msg, flush=True)


class Client:
    """One status-protocol connection: requests out, one JSON object a line in."""

    def __init__(self, path, deadline, daemon):
        self.buf = b""
        while True:
            if daemon.poll() is not None:
                raise Failure("rapportd exited with %s before its status socket answered" % daemon.returncode)
            if time.monotonic() > deadline:
                raise Failure("rapportd's status socket %s did not answer in time" % path)
            try:
                self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
                self.sock.connect(path)
                break
            except OSError:
                self.sock.close()
                time.sleep(0.02)

    def send(self, text):
        self.sock.sendall(text.encode())

    def next(self, deadline):
        while b"\n" not in self.buf:
            left = deadline - time.monotonic()
            if left <= 0:
                raise Failure("timed out waiting for the status socket")
            self.sock.settimeout(min(left, 0.2))
            try:
                chunk = self.sock.recv(65536)
            except socket.timeout:
                return None
            if not chunk:
                raise Failure("rapportd closed the status socket early")
            self.buf += chunk
        line, self.buf = self.buf.split(b"\n", 1)
        return json.loads(line)

    def close(self):
        self.sock.close()


def render(synth, scenario, out_dir, env):
    r = subprocess.run([synth, scenario, out_dir, "--no-depth", "--quiet"], env=env,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        raise Failure("rapport-synth %s failed (%d):\n%s" % (scenario, r.returncode, r.stdout))
    with open(os.path.join(out_dir, "frames.jsonl")) as f:
        return [json.loads(line)["sequence"] for line in f if line.strip()]


def run_daemon(rapportd, config, rec_dir, frames, work, timeout_s):
    """Replays rec_dir; returns the normalised objects of the run."""
    sock_path = os.path.join(work, "status.sock")
    log_path = os.path.join(work, "rapportd.log")
    # --wait-for-client: the first frame waits for our first ?STATUS (sent
    # after ?WATCH), and the daemon exits only once we have disconnected, so
    # no FRAME is missed and the final state can still be asked for.
    args = [rapportd, "--config", config, "--source", "replay:" + rec_dir, "--fast",
            "--frames", str(len(frames)), "--status-socket", sock_path, "--wait-for-client"]
    deadline = time.monotonic() + timeout_s
    with open(log_path, "w") as log_file:
        daemon = subprocess.Popen(args, stdout=log_file, stderr=subprocess.STDOUT)
    client = None
    try:
        client = Client(sock_path, deadline, daemon)
        client.send('?WATCH={"enable":true};?STATUS;')
        got, final = collect(client, len(frames), deadline)
        client.close()
        client = None
        try:
            rc = daemon.wait(max(deadline - time.monotonic(), 1.0))
        except subprocess.TimeoutExpired:
            raise Failure("rapportd did not exit after the client disconnected")
        if rc != 0:
            raise Failure("rapportd exited with %d" % rc)
    except Failure as e:
        with open(log_path) as f:
            raise Failure("%s\nrapportd %s\n--- rapportd log ---\n%s" % (e, " ".join(args), f.read()[-4000:]))
    finally:
        if client:
            client.close()
        if daemon.poll() is None:
            daemon.kill()
            daemon.wait()
    check_complete(got, final, frames)
    return normalise(got, final)


def collect(client, n, deadline):
    """FRAMEs until STATUS says all n frames are processed, then the final replies.

    The server drains the pipeline's reports before it serves requests, so
    a reply to a request sent after the STATUS that counted the last frame
    follows every FRAME."""
    frames, final = [], {}
    status_pending, done_seen, last_poll = True, False, time.monotonic()
    while True:
        obj = client.next(deadline)
        cls = obj.get("class") if obj else None
        if cls == "FRAME":
            frames.append(obj)
        elif cls == "ERROR":
            raise Failure("rapportd answered ERROR: %s" % obj.get("message"))
        elif cls == "STATUS" and not done_seen:
            status_pending = False
            if obj["frames"]["processed"] >= n:
                done_seen = True
                client.send("?PEOPLE;?DETECTIONS;?STATUS;")
        elif done_seen and cls in ("PEOPLE", "DETECTIONS", "STATUS"):
            final[cls] = obj
            if cls == "STATUS":
                return frames, final
        # Poll the progress, one request in flight at a time.
        if not status_pending and not done_seen and time.monotonic() - last_poll > 0.2:
            client.send("?STATUS;")
            status_pending, last_poll = True, time.monotonic()


def check_complete(got, final, sequences):
    """Every frame seen once, in order; nothing dropped or cut anywhere."""
    status = final["STATUS"]
    seqs = [f["sequence"] for f in got]
    clients = status["clients"]
    if seqs != sequences:
        missing = sorted(set(sequences) - set(seqs))
        raise Failure("FRAME stream incomplete: %d of %d frames, missing %s; reports_dropped %d, "
                      "dropped_updates %d (a slow status thread or client, not a behaviour change)" %
                      (len(seqs), len(sequences), missing[:10], clients["reports_dropped"],
                       clients["dropped_updates"]))
    frames = status["frames"]
    if frames["dropped"] or frames["skipped"] or frames["processed"] != len(sequences):
        raise Failure("the replay was not lossless: %s" % json.dumps(frames))
    if status["tracker_budget_cuts"]:
        raise Failure("%d tracker steps were cut short by their time budget: the result then depends on "
                      "the machine's speed (raise [pipeline] tracker_ms in the configuration)" %
                      status["tracker_budget_cuts"])
    if status["cues"]["skips"]:
        raise Failure("%d cue runs were skipped for lack of time in the Cues stage: the result then depends on "
                      "the machine's speed (raise [pipeline] cues_ms in the configuration)" % status["cues"]["skips"])


def normalise(got, final):
    out = [{k: v for k, v in f.items() if k not in FRAME_DROP} for f in got]
    out.append(final["PEOPLE"])
    out.append({k: v for k, v in final["DETECTIONS"].items() if k not in DETECTIONS_DROP})
    status = final["STATUS"]
    out.append({"class": "STATUS", **{k: status[k] for k in STATUS_KEEP}})
    return out


def label(obj):
    cls = obj.get("class", "?")
    return "%s %s" % (cls, obj["sequence"]) if "sequence" in obj else cls


def compare(exp, got, path, diffs):
    """Appends (path, expected, got) for every difference; structure exact."""
    if isinstance(exp, dict) and isinstance(got, dict):
        for k in exp:
            if k not in got:
                diffs.append((path + "." + k, exp[k], "(missing)"))
        for k in got:
            if k not in exp:
                diffs.append((path + "." + k, "(absent)", got[k]))
        for k in exp:
            if k in got:
                compare(exp[k], got[k], path + "." + k if path else k, diffs)
    elif isinstance(exp, list) and isinstance(got, list):
        if len(exp) != len(got):
            diffs.append((path + " (length)", "%d: %s" % (len(exp), json.dumps(exp)),
                          "%d: %s" % (len(got), json.dumps(got))))
            return
        for i, (e, g) in enumerate(zip(exp, got)):
            compare(e, g, "%s[%d]" % (path, i), diffs)
    elif isinstance(exp, float) and isinstance(got, float):
        key = path.split(".")[-1].split("[")[0]
        tol = COARSE_KEYS.get(key, FINE) + SLACK
        if not (abs(exp - got) <= tol or (math.isnan(exp) and math.isnan(got))):
            diffs.append((path, exp, got))
    elif type(exp) is not type(got) or exp != got:
        diffs.append((path, exp, got))


def read_chk(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip() and not line.startswith("#")]


def write_chk(path, name, objs):
    with open(path, "w") as f:
        f.write("# rapportd golden output for scenarios/%s.toml: FRAMEs without time, frame_ms and\n"
                "# latency_ms; then the final PEOPLE, DETECTIONS and STATUS subset. Written by\n"
                "# tests/golden/regenerate.sh; review its diff like code.\n" % name)
        for o in objs:
            f.write(json.dumps(o, separators=(",", ":")) + "\n")


def check(name, got, chk_path, max_shown=25):
    if not os.path.exists(chk_path):
        raise Failure("%s missing: run tests/golden/regenerate.sh" % chk_path)
    exp = read_chk(chk_path)
    diffs = []
    for i in range(max(len(exp), len(got))):
        e = exp[i] if i < len(exp) else None
        g = got[i] if i < len(got) else None
        if e is None or g is None or label(e) != label(g):
            diffs.append(("object %d" % i, label(e) if e else "(none)", label(g) if g else "(none)"))
            break  # the streams no longer line up
        d = []
        compare(e, g, "", d)
        diffs += [("%s: %s" % (label(e), p), x, y) for p, x, y in d]
    if diffs:
        lines = ["%s: %d difference(s) from %s:" % (name, len(diffs), os.path.relpath(chk_path))]
        lines += ["  %s: expected %s, got %s" % (p, json.dumps(x), json.dumps(y)) for p, x, y in diffs[:max_shown]]
        if len(diffs) > max_shown:
            lines.append("  ... and %d more" % (len(diffs) - max_shown))
        raise Failure("\n".join(lines))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rapportd", required=True)
    ap.add_argument("--synth", required=True)
    ap.add_argument("--regenerate", action="store_true", help="rewrite the .chk files")
    ap.add_argument("--config", default=CONFIG, help="rapportd configuration (default: %(default)s)")
    ap.add_argument("--keep", action="store_true", help="keep the work directory")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds per scenario run")
    ap.add_argument("names", nargs="*", help="scenarios (default: all of scenarios/*.toml)")
    a = ap.parse_args()
    names = a.names or sorted(n[:-5] for n in os.listdir(SCENARIOS) if n.endswith(".toml"))
    failed = 0
    for name in names:
        scenario = os.path.join(SCENARIOS, name + ".toml")
        chk = os.path.join(SCENARIOS, name + ".chk")
        work = tempfile.mkdtemp(prefix="rapport-golden-%s-" % name)
        t0 = time.monotonic()
        keep = a.keep
        try:
            sequences = render(a.synth, scenario, os.path.join(work, "rec"), os.environ)
            got = run_daemon(a.rapportd, a.config, os.path.join(work, "rec"), sequences, work, a.timeout)
            if a.regenerate:
                # A second run must give the same output to the bit, or the
                # .chk would pin noise.
                again = run_daemon(a.rapportd, a.config, os.path.join(work, "rec"), sequences, work, a.timeout)
                if again != got:
                    d = []
                    compare(got, again, "", d)
                    raise Failure("%s: two runs differ (not deterministic), e.g. %s" % (name, d[:5]))
                write_chk(chk, name, got)
                log("%s: wrote %s (%d frames) in %.1f s" % (name, os.path.relpath(chk), len(sequences),
                                                          time.monotonic() - t0))
            else:
                check(name, got, chk)
                log("%s: %d frames match %s (%.1f s)" % (name, len(sequences), os.path.relpath(chk),
                                                        time.monotonic() - t0))
        except Failure as e:
            failed += 1
            log("FAIL %s" % e)
            keep = True
        finally:
            if keep:
                log("%s: work directory kept: %s" % (name, work))
            else:
                shutil.rmtree(work, ignore_errors=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
