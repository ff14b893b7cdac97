#!/usr/bin/env python3
"""Issue 14: the bus attacks of an intruder during a real mission fail, and are counted and logged.

Runs deploy/pipeline.sh twice with the same seed: a clean mission, then the same mission with
intruders (tests/security/intruder.cpp) on its DDS domain:
- a stale writer of an earlier run (kind gateway-mavlink, another run id), started before the
  mission with drone1 armed = true in its transient-local history;
- a participant of another run with the replay identity (which may write every topic) trying every
  attack below: only the run id stops it;
- a participant that forges a FINAL estimate for GD1 at (50, 50), a MissionState DONE 9 s into the
  flight, a drone "ghost" armed, drone1 poses stamped in 2100 and 100,000 ranges for GD1 in 3 s:
  unsecured, one with no uavloc identity (a third-party client) carrying the live run id; secured
  (--mode secured: every service with DDS Security from keys made by uavloc-certs), one with no
  credentials at all and one with a valid identity (dashboard) that has no permission to write.
Then checks: the attacked report is complete with every GD localized, only the config's GDs and
the clean run's algorithms in it, every GD's robust estimate within 0.15 m of the clean run's
(the attacked run's own timing differs a little) and its measurement count within 10 %; the
mission lasted as long as the clean one (DONE was not forged); the refusals were counted in
ServiceHealth (unsecured) or never reached a service (secured: the counters stay 0 and the
intruder could not create its writers); each refusal was logged once.
"""
import argparse
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time

STALE_RUN = "00000000deadbeef"


def counters(report, kind):
    for s in report["services"]:
        if s["kind"] == kind:
            return s["counters"]
    return {}


def run_mission(args, work, tag, extra_env=None, intruders=()):
    wd = os.path.join(work, tag)
    os.makedirs(wd, exist_ok=True)
    env = dict(os.environ, **(extra_env or {}))
    procs = []
    for name, argv, before in intruders:
        if before:
            log = open(os.path.join(wd, f"intruder-{name}.out"), "w")
            procs.append((name, subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, env=env), log))
    if procs:
        time.sleep(2)  # the stale writer is on the bus, its armed pose in its history, before the mission
    cmd = [args.pipeline, "--bin", args.bin, "--seed", args.seed, "--speed", args.speed, "--domain", args.domain,
           "--port", args.port, "--workdir", wd, "--report", os.path.join(wd, "report.json"), "--timeout", "240"]
    if args.mode == "secured":
        cmd += ["--secure", os.path.join(work, "keys")]
    print("running:", " ".join(cmd), flush=True)
    pipeline = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    for name, argv, before in intruders:
        if not before:
            log = open(os.path.join(wd, f"intruder-{name}.out"), "w")
            procs.append((name, subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, env=env), log))
    out, _ = pipeline.communicate(timeout=400)
    with open(os.path.join(wd, "pipeline.out"), "w") as f:
        f.write(out)
    for name, p, log in procs:
        p.send_signal(signal.SIGTERM)
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()
        log.close()
    try:
        with open(os.path.join(wd, "report.json")) as f:
            report = json.load(f)
    except (OSError, ValueError) as e:
        report = None
        print(f"{tag}: no report ({e}); pipeline output tail:\n" + "\n".join(out.splitlines()[-30:]))
    return pipeline.returncode, report, wd


def intruder_out(wd, name):
    try:
        return open(os.path.join(wd, f"intruder-{name}.out")).read()
    except OSError:
        return ""


def log_count(wd, service, pattern):
    try:
        return len(re.findall(pattern, open(os.path.join(wd, f"{service}.log")).read()))
    except OSError:
        return -1


def main():
    # DDS on loopback only, also when run by hand (ctest sets it).
    os.environ.setdefault("CYCLONEDDS_URI", "file://" + os.path.abspath(
        os.path.join(os.path.dirname(__file__), "..", "..", "deploy", "dds", "loopback.xml")))
    ap = argparse.ArgumentParser()
    ap.add_argument("--mode", choices=["unsecured", "secured"], required=True)
    ap.add_argument("--pipeline", required=True)
    ap.add_argument("--bin", required=True)
    ap.add_argument("--intruder", required=True)
    ap.add_argument("--certs", default="")
    ap.add_argument("--domain", default="70")
    ap.add_argument("--port", default="14670")
    ap.add_argument("--seed", default="5")
    ap.add_argument("--speed", default="4")
    args = ap.parse_args()

    failures = []
    with tempfile.TemporaryDirectory(prefix="uavloc-sec-") as work:
        keys = os.path.join(work, "keys")
        if args.mode == "secured":
            subprocess.run([args.certs, keys], check=True, stdout=subprocess.DEVNULL)
        base = [args.intruder, "--domain", args.domain, "--hold-s", "600"]
        all_attacks = "estimate,done,ghost,future,flood"
        stale = base + ["--as", "gateway-mavlink", "--run", STALE_RUN, "--attacks", "stale", "--wait-s", "0"]
        if args.mode == "secured":
            stale += ["--security", os.path.join(keys, "bus")]
            intruders = [("stale", stale, True),
                         ("other-run", base + ["--as", "replay", "--security", os.path.join(keys, "bus"), "--run",
                                               STALE_RUN, "--attacks", all_attacks], False),
                         ("outsider", base + ["--attacks", all_attacks, "--wait-s", "30"], False),
                         ("no-permission", base + ["--as", "dashboard", "--security", os.path.join(keys, "bus"),
                                                   "--attacks", all_attacks], False)]
        else:
            intruders = [("stale", stale, True),
                         ("other-run", base + ["--as", "replay", "--run", STALE_RUN, "--attacks", all_attacks], False),
                         ("outsider", base + ["--attacks", all_attacks, "--run", "copy"], False)]

        rc0, clean, _ = run_mission(args, work, "clean")
        if rc0 != 0 or not clean:
            print(f"FAIL: the clean mission did not localize every GD (exit {rc0})")
            return 1
        rc1, hit, wd = run_mission(args, work, "attacked", intruders=intruders)
        for name, _, _ in intruders:
            print(f"--- intruder {name}:\n{intruder_out(wd, name).strip()}")
        if not hit:
            print("FAIL: the attacked mission wrote no report")
            return 1
        if rc1 != 0 or not hit.get("complete") or not hit.get("all_localized"):
            failures.append(f"attacked mission: exit {rc1}, complete {hit.get('complete')}, "
                            f"all localized {hit.get('all_localized')}")
        clean_gds = {g["gd_id"]: g for g in clean["gds"]}
        hit_gds = {g["gd_id"]: g for g in hit["gds"]}
        if set(hit_gds) != set(clean_gds):
            failures.append(f"GD rows {sorted(hit_gds)} differ from the clean run's {sorted(clean_gds)}")
        if set(hit["summary"]) != set(clean["summary"]):
            failures.append(f"algorithms {sorted(hit['summary'])} differ from {sorted(clean['summary'])}")
        worst = 0.0
        for gid, g in clean_gds.items():
            a, b = g["estimates"].get("robust"), hit_gds.get(gid, {}).get("estimates", {}).get("robust")
            if not a or not b or b.get("x_m") is None:
                failures.append(f"{gid}: no robust estimate in the attacked run")
                continue
            d = ((a["x_m"] - b["x_m"]) ** 2 + (a["y_m"] - b["y_m"]) ** 2) ** 0.5
            worst = max(worst, d)
            if d > 0.15:
                failures.append(f"{gid}: robust ({b['x_m']:.2f}, {b['y_m']:.2f}) is {d:.2f} m from the clean "
                                f"run's ({a['x_m']:.2f}, {a['y_m']:.2f})")
            if abs(b["n"] - a["n"]) > 0.1 * a["n"]:
                failures.append(f"{gid}: robust used {b['n']} measurements, the clean run {a['n']} (DONE forged?)")
        print(f"robust estimates: at most {worst:.3f} m from the clean run's")
        for alg in ("robust", "lsq"):
            print(f"{alg}: mean error clean {clean['summary'][alg]['mean_error_m']:.3f} m, "
                  f"attacked {hit['summary'].get(alg, {}).get('mean_error_m', float('nan')):.3f} m")

        survey, loc = counters(hit, "survey"), counters(hit, "localizer")
        print("survey counters:", {k: v for k, v in survey.items() if "foreign" in k or "other" in k})
        print("localizer counters:", {k: v for k, v in loc.items() if "foreign" in k or "other" in k})
        # The stale writer and the other run's replay identity: refused by their run id in both modes
        # (the replay kind may write every topic, so only the run id stops them).
        for svc, name, least in (("survey", "other_run_DronePose", 22), ("localizer", "other_run_DronePose", 22),
                                 ("localizer", "other_run_RangeSample", 100000),
                                 ("localizer", "other_run_MissionState", 1)):
            got = counters(hit, svc).get(name, 0)
            if got < least:
                failures.append(f"{svc}: {name} = {got}, expected >= {least} (the other run's samples)")
        if "attack estimate: written 1" not in intruder_out(wd, "other-run"):
            failures.append("the other run's intruder did not write its estimate (test broken?)")
        if log_count(wd, "survey", r"ignoring samples of run " + STALE_RUN) != 1:
            failures.append("survey: the stale run was not logged exactly once")
        if args.mode == "unsecured":
            expect = {("localizer", "foreign_MissionState", 1), ("localizer", "foreign_RangeSample", 100000),
                      ("localizer", "foreign_DronePose", 21), ("survey", "foreign_DronePose", 21)}
            for svc, name, least in sorted(expect):
                got = counters(hit, svc).get(name, 0)
                if got < least:
                    failures.append(f"{svc}: {name} = {got}, expected >= {least}")
            for svc, topic in (("localizer", "MissionState"), ("localizer", "RangeSample"), ("survey", "DronePose")):
                n = log_count(wd, svc, rf"refusing {topic} from")
                if n != 1:
                    failures.append(f"{svc}: 'refusing {topic}' logged {n} times, expected once")
            if "attack estimate: written 1" not in intruder_out(wd, "outsider"):
                failures.append("the outsider did not manage to write its forged estimate (test broken?)")
        else:
            for svc in ("survey", "localizer"):
                for k, v in counters(hit, svc).items():
                    if k.startswith("foreign_") and v != 0:
                        failures.append(f"{svc}: {k} = {v}: a sample of an unauthenticated writer got through")
            out = intruder_out(wd, "no-permission")
            for attack in ("estimate", "pose", "flood", "done"):
                if f"attack {attack}: refused locally" not in out:
                    failures.append(f"no-permission intruder: '{attack}' was not refused by DDS Security")
            if "mission seen" in intruder_out(wd, "outsider"):
                failures.append("an unauthenticated participant read the mission's MissionState")

    if failures:
        print("FAIL:\n  " + "\n  ".join(failures))
        return 1
    print(f"PASS ({args.mode}): every attack failed; the attacked mission equals the clean one")
    return 0


if __name__ == "__main__":
    sys.exit(main())
