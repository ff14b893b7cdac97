#!/usr/bin/env python3
"""Container tests: the simulated field of deploy/compose/sim.yml, and faults against it.

Each scenario brings the compose project up (images from `deploy/uavloc images`), optionally
injects a fault mid-mission, waits for the dashboard's final report, compares it with what an
uninterrupted mission must give (every GD localized; with the same seed the localizer's
measurement count per GD equals the uninterrupted run's, i.e. no RangeSample lost) and finally
stops every container with SIGTERM, checking each stops cleanly (exit status 0, not killed) within
5 s. The clean scenario also checks the recorder's file (uavloc-replay --info --json, run in the
image): it exists, is complete, and holds one RangeSample record per range the tag emitted.

usage: test_compose.py --compose FILE --scenario NAME [--speed X]
scenarios: clean, kill-localizer, radio-outage, pause-gateway, late-dashboard
"""
import argparse
import glob
import json
import re
import os
import subprocess
import sys
import tempfile
import time

RADIO_IPS = {"gateway-uwb": "172.30.77.12", "gateway-mavlink": "172.30.77.11"}


class Compose:
    def __init__(self, file, project, env):
        self.base = ["docker-compose", "-f", file, "-p", project]
        self.env = env
        self.project = project

    def run(self, *args, check=True, capture=False):
        r = subprocess.run(self.base + list(args), env=self.env, text=True,
                           stdout=subprocess.PIPE if capture else None,
                           stderr=subprocess.STDOUT if capture else None)
        if check and r.returncode != 0:
            raise RuntimeError(f"docker-compose {' '.join(args)} failed: {r.stdout or ''}")
        return r

    def container(self, service):
        r = self.run("ps", "-q", service, capture=True)
        return r.stdout.strip()


def docker(*args, check=True):
    r = subprocess.run(["docker"] + list(args), text=True, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    if check and r.returncode != 0:
        raise RuntimeError(f"docker {' '.join(args)} failed: {r.stdout}")
    return r.stdout.strip()


def wait_for_measurements(compose, at_least, timeout_s=180):
    """Waits until the localizer has associated at least `at_least` measurements (mid-mission)."""
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        # In the recorder's container: it holds the dashboard's identity too (sim.yml).
        r = compose.run("exec", "-T", "recorder", "uavloc-dashboard", "--once", "--settle", "1", "--json",
                        "/tmp/snap.json", check=False, capture=True)
        r = compose.run("exec", "-T", "recorder", "cat", "/tmp/snap.json", check=False, capture=True)
        try:
            snap = json.loads(r.stdout)
            for s in snap.get("services", []):
                if s.get("kind") == "localizer" and s["counters"].get("measurements", 0) >= at_least / 2:
                    return snap  # one shard has about half of the GDs
        except ValueError:
            pass
        time.sleep(1)
    raise RuntimeError(f"localizer never reached {at_least} measurements")


def emitted_ranges(compose):
    """The simulated tag's range count from field-sim's "mission complete" line, or None."""
    log = compose.run("logs", "--no-color", "field-sim", capture=True, check=False).stdout
    m = re.findall(r"mission complete: .*? (\d+) ranges", log)
    return int(m[-1]) if m else None


def check_recording(out, sent, failures):
    """The recorder's file, after the SIGTERM stop: complete, one RangeSample per emitted range."""
    files = sorted(glob.glob(os.path.join(out, "uavloc-*.uavlog")))
    if len(files) != 1:
        failures.append(f"expected one recording in {out}, found {files}")
        return
    name = os.path.basename(files[0])
    r = subprocess.run(["docker", "run", "--rm", "--network", "none", "-v", f"{out}:/out:ro", "uavloc:latest",
                        "uavloc-replay", "--info", "--json", f"/out/{name}"], text=True, capture_output=True)
    if r.returncode != 0:
        failures.append(f"uavloc-replay --info failed: {r.stdout} {r.stderr}")
        return
    info = json.loads(r.stdout)
    topics = info["topics"]
    print(f"recording {name}: {info['bytes']} bytes, {info['records']} records over {info['duration_s']:.1f} s, "
          f"{topics}", flush=True)
    if info["truncated"]:
        failures.append(f"recording cut short: {info['warning']}")
    if sent is None or topics.get("RangeSample") != sent:
        failures.append(f"recording has {topics.get('RangeSample')} RangeSample records, the tag emitted {sent}")
    if info["mission"]["phases"][-1:] != ["done"]:
        failures.append(f"recording's mission phases {info['mission']['phases']}, expected to end with done")
    if len(info["gds"]) != 10:
        failures.append(f"recording names {len(info['gds'])} GDs, expected 10")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--compose", required=True)
    ap.add_argument("--scenario", default="clean")
    ap.add_argument("--speed", default="4")
    ap.add_argument("--seed", default="5")
    args = ap.parse_args()

    if subprocess.run(["docker", "image", "inspect", "uavloc:latest"], stdout=subprocess.DEVNULL,
                      stderr=subprocess.DEVNULL).returncode != 0:
        print("SKIP: no Docker engine or no uavloc:latest image (build it with: deploy/uavloc images)")
        return 77

    out = tempfile.mkdtemp(prefix="uavloc-ct-")
    os.chmod(out, 0o777)
    # sim.yml runs secured: the station's keys, made for this run (kept out of $out, which the
    # recorder writes).
    keys = tempfile.mkdtemp(prefix="uavloc-ct-keys-")
    certs = os.path.join(os.path.dirname(os.path.abspath(args.compose)), "..", "security", "uavloc-certs")
    subprocess.run([certs, keys], check=True, stdout=subprocess.DEVNULL)
    env = dict(os.environ, UAVLOC_OUT=out, UAVLOC_SPEED=args.speed, UAVLOC_SEED=args.seed, UAVLOC_KEYS=keys)
    project = f"uavlocct{os.getpid()}"
    compose = Compose(args.compose, project, env)
    failures = []
    try:
        services = ["field-sim", "gateway-mavlink", "gateway-uwb", "survey", "localizer-a", "localizer-b",
                    "recorder", "dashboard"]
        if args.scenario == "late-dashboard":
            services.remove("dashboard")
        compose.run("up", "-d", *services)

        if args.scenario == "kill-localizer":
            wait_for_measurements(compose, 1500)
            cid = compose.container("localizer-a")
            # SIGKILL from the host, as a crash (the OOM killer, a segfault): `docker kill` would
            # count as a manual stop, which restart policies ignore.
            pid = int(docker("inspect", "-f", "{{.State.Pid}}", cid))
            print(f"SIGKILL localizer {cid[:12]} (pid {pid})", flush=True)
            os.kill(pid, 9)
            # restart: on-failure brings it back; it rebuilds from the gateways' history.
            deadline = time.time() + 60
            while time.time() < deadline and docker("inspect", "-f", "{{.RestartCount}}", cid) == "0":
                time.sleep(0.5)
            print("localizer restarted:", docker("inspect", "-f", "{{.RestartCount}}", cid), "time(s)", flush=True)
        elif args.scenario == "radio-outage":
            wait_for_measurements(compose, 1500)
            net = f"{project}_radio"
            for svc, ip in RADIO_IPS.items():
                docker("network", "disconnect", net, compose.container(svc))
            print("radio link down for 10 s", flush=True)
            time.sleep(10)
            for svc, ip in RADIO_IPS.items():
                docker("network", "connect", "--ip", ip, net, compose.container(svc))
            print("radio link up", flush=True)
        elif args.scenario == "pause-gateway":
            wait_for_measurements(compose, 1500)
            cid = compose.container("gateway-uwb")
            docker("pause", cid)
            print("gateway-uwb paused for 5 s", flush=True)
            time.sleep(5)
            docker("unpause", cid)
        elif args.scenario == "late-dashboard":
            sim = compose.container("field-sim")
            docker("wait", sim)
            print("mission over; starting the dashboard now", flush=True)
            compose.run("up", "-d", "dashboard")

        dash = compose.container("dashboard")
        status = int(docker("wait", dash))
        print("dashboard exit status", status, flush=True)
        if status != 0:
            failures.append(f"dashboard exit status {status} (0 = every GD localized)")
        try:
            report = json.load(open(os.path.join(out, "report.json")))
        except (OSError, ValueError) as e:
            report = None
            failures.append(f"no report: {e}")
        if report:
            primary = report.get("primary", "lsq")
            n_total = 0
            for gd in report["gds"]:
                est = gd["estimates"].get(primary, {})
                n_total += est.get("n", 0)
                print(f"{gd['gd_id']:>5} {est.get('status')} error {est.get('error_m')} n {est.get('n')}")
                if est.get("status") != "final":
                    failures.append(f"{gd['gd_id']} not localized ({est.get('status')})")
            counters = {s.get("kind"): s.get("counters", {}) for s in report["services"]}
            pub = counters.get("gateway-uwb", {}).get("published")
            # Every shard receives every range (each estimates the drone's drift from all GDs and
            # publishes its own GDs): each must have them all. `got` is the smaller count.
            shards = [s for s in report["services"] if s.get("kind") == "localizer"]
            per_shard = [s["counters"].get("ranges", 0) for s in shards]
            got = min(per_shard) if len(shards) == 2 else None
            if len(shards) != 2:
                failures.append(f"{len(shards)} localizer shards in the report, expected 2")
            print(f"ranges published {pub}, received by the localizer shards {per_shard}; measurements used {n_total}")
            if pub is not None and got is not None and any(c != pub for c in per_shard):
                failures.append(f"RangeSamples lost: published {pub}, localizer shards received {per_shard}")
            docker("wait", compose.container("field-sim"))  # it prints its totals after landing
            sim_log = compose.run("logs", "--no-color", "field-sim", capture=True, check=False).stdout
            emitted = [l for l in sim_log.splitlines() if "mission complete" in l]
            print("field-sim:", emitted[-1].split("]")[-1].strip() if emitted else "(no summary)")
            # The uninterrupted reference: every range the simulated tag emitted reaches the localizer.
            if not emitted:
                failures.append("field-sim did not complete its mission")
            elif pub is None or got is None:
                failures.append("no ServiceHealth counters from gateway-uwb or localizer in the report")
            else:
                sent = int(re.search(r"(\d+) ranges", emitted[-1]).group(1))
                if args.scenario == "pause-gateway":
                    # A paused gateway reads nothing: the tag's output backs up and overflows, as a
                    # UART does on a stalled host. Those ranges never enter DDS; everything the
                    # gateway did publish must still arrive.
                    print(f"lost at the device while paused: {sent - pub} of {sent} ranges")
                    if not 0 < pub <= sent:
                        failures.append(f"gateway published {pub} of {sent} ranges")
                elif got != sent:
                    failures.append(f"the tag emitted {sent} ranges, the localizer received {got}")

        # Clean stop: SIGTERM, each container exits 0 within 5 s.
        running = [c for c in compose.run("ps", "-q", capture=True).stdout.split() if c]
        t0 = time.time()
        compose.run("stop", "-t", "5")
        dt = time.time() - t0
        print(f"stopped {len(running)} containers in {dt:.1f} s")
        for c in running:
            name = docker("inspect", "-f", "{{.Name}}", c)
            code = docker("inspect", "-f", "{{.State.ExitCode}}", c)
            if code not in ("0",):
                failures.append(f"{name} exited {code} on SIGTERM (137 = killed after the 5 s grace)")
        if args.scenario == "clean":
            check_recording(out, emitted_ranges(compose), failures)
    except Exception as e:  # noqa: BLE001 - report any failure of the scenario
        failures.append(str(e))
    finally:
        if failures:
            logs = compose.run("logs", "--no-color", "--tail", "15", capture=True, check=False).stdout
            print(logs)
        compose.run("down", "-v", "-t", "5", check=False, capture=True)
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
