#!/usr/bin/env python3
"""The dashboard's full-screen live view, driven in tmux against the real pipeline.

Runs deploy/pipeline.sh in a detached tmux pane (100x30, so stdout is a terminal and the pipeline
starts the dashboard with --live) and reads the screen with capture-pane, polling with deadlines:
  1. every GD of the config shows as a row during the mission;
  2. the drone's progress bar advances (its percentage grows);
  3. a service that dies mid-mission (a second dashboard process, SIGKILLed) shows as DEAD within
     its liveliness lease (the time is printed, not asserted);
  4. q ends the live view: the pipeline exits with the dashboard's status (0 or 1, not a crash or
     a signal) and the normal screen shows the final table.
Usage: test_dashboard_live.py --pipeline deploy/pipeline.sh --bin BUILD/bin --config CFG
                              --domain N --port P [--seed S] [--speed X]
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pipeline", required=True)
    ap.add_argument("--bin", required=True)
    ap.add_argument("--config", required=True, help="station config: the GD ids to expect")
    ap.add_argument("--domain", type=int, required=True)
    ap.add_argument("--port", type=int, required=True)
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--speed", type=float, default=2)
    a = ap.parse_args()

    if shutil.which("tmux") is None:
        print("test_dashboard_live: tmux is not installed", file=sys.stderr)
        return 1
    with open(a.config, encoding="utf-8") as f:
        gds = re.findall(r'^\s*gd\s*\{\s*id:\s*"([^"]+)"', f.read(), re.M)
    if not gds:
        print(f"test_dashboard_live: no GD ids in {a.config}", file=sys.stderr)
        return 1

    work = tempfile.mkdtemp(prefix="uavloc-dash-live.")
    sock = f"uavloc-dash-live-{os.getpid()}"
    rc_file = os.path.join(work, "rc")
    env = dict(os.environ)
    env.setdefault("CYCLONEDDS_URI", "file://" + os.path.abspath(
        os.path.join(os.path.dirname(a.pipeline), "dds", "loopback.xml")))
    env.pop("NO_COLOR", None)
    tmux = ["tmux", "-L", sock, "-f", "/dev/null"]
    inner = (f"{a.pipeline} --bin {a.bin} --config {a.config} --domain {a.domain} --port {a.port} "
             f"--seed {a.seed} --speed {a.speed} --workdir {work}/run --timeout 300; "
             f"echo $? > {rc_file}; sleep 120")
    subprocess.run(tmux + ["new-session", "-d", "-x", "100", "-y", "30", "-s", "live",
                           "bash", "-c", inner], check=True, env=env)
    victim = None
    failures = []

    def screen(history=False):
        r = subprocess.run(tmux + ["capture-pane", "-p", "-t", "live"] +
                           (["-S", "-200"] if history else []), capture_output=True,
                           text=True, env=env)
        return r.stdout

    def wait_for(what, pred, timeout_s):
        deadline = time.monotonic() + timeout_s
        text = ""
        while time.monotonic() < deadline:
            text = screen()
            got = pred(text)
            if got:
                return got
            if os.path.exists(rc_file):
                break
            time.sleep(0.3)
        failures.append(f"{what}: not seen within {timeout_s} s; screen:\n{text}")
        return None

    def progress(text):
        m = re.search(r"^drone1 .*\]\s+(\d+)%", text, re.M)
        return int(m.group(1)) if m else None

    try:
        # 1. Every GD row, while flying.
        def all_gds(text):
            rows = {line.split()[0] for line in text.splitlines() if line.strip()}
            lines = text.splitlines()
            return bool(lines) and "flying" in lines[0] and all(g in rows for g in gds)
        if wait_for("every GD row during the flight", all_gds, 120):
            print(f"live view shows all {len(gds)} GDs while flying")
        # 2. The progress bar advances.
        p1 = wait_for("a progress percentage", lambda t: (progress(t) or 0) >= 1 and progress(t), 60)
        if p1:
            p2 = wait_for("progress beyond the first reading",
                          lambda t: progress(t) is not None and progress(t) > p1 and progress(t), 60)
            if p2:
                print(f"progress advanced from {p1}% to {p2}%")
        # 3. A service dying mid-mission shows as DEAD.
        victim = subprocess.Popen(
            [os.path.join(a.bin, "uavloc-dashboard"), "--domain", str(a.domain), "--service-id",
             "victim-svc", "--once", "--settle", "600", "--log-level", "warn"],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
        if wait_for("the extra service alive",
                    lambda t: re.search(r"^alive\s+victim-svc", t, re.M), 60):
            victim.kill()
            victim.wait()
            killed = time.monotonic()
            if wait_for("the killed service DEAD", lambda t: re.search(r"^DEAD\s+victim-svc", t, re.M), 30):
                print(f"killed service shown DEAD {time.monotonic() - killed:.1f} s after SIGKILL "
                      "(liveliness lease 3 s, redraw 0.5 s)")
        # 4. q quits cleanly.
        subprocess.run(tmux + ["send-keys", "-t", "live", "q"], check=True, env=env)
        deadline = time.monotonic() + 30
        while not os.path.exists(rc_file) and time.monotonic() < deadline:
            time.sleep(0.2)
        if not os.path.exists(rc_file):
            failures.append(f"pipeline still running 30 s after q; screen:\n{screen()}")
        else:
            time.sleep(0.2)  # the rc line is written in one go; let the pane settle
            with open(rc_file) as f:
                rc = int(f.read().strip() or "-1")
            text = screen(history=True)  # the final table scrolls past the pane's 30 rows
            print(f"after q: pipeline exit status {rc}")
            if rc not in (0, 1):
                failures.append(f"exit status {rc} after q (expected 0 or 1); screen:\n{text}")
            if not re.search(r"^uavloc dashboard ", text, re.M) or "summary" not in text:
                failures.append(f"no final table on the normal screen after q:\n{text}")
    finally:
        if not os.path.exists(rc_file):  # stop the pipeline the way a user would: Ctrl-C
            subprocess.run(tmux + ["send-keys", "-t", "live", "C-c"], capture_output=True, env=env)
            deadline = time.monotonic() + 15
            while not os.path.exists(rc_file) and time.monotonic() < deadline:
                time.sleep(0.2)
        if victim is not None and victim.poll() is None:
            victim.kill()
            victim.wait()
        subprocess.run(tmux + ["kill-server"], capture_output=True, env=env)
    if failures:
        for f in failures:
            print("FAIL: " + f, file=sys.stderr)
        print(f"logs in {work}/run", file=sys.stderr)
        return 1
    shutil.rmtree(work, ignore_errors=True)
    print("test_dashboard_live: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
