#!/usr/bin/env python3
"""Multi-process test: record a simulated mission, replay it into a fresh localizer.

1. deploy/pipeline.sh --record FILE: the whole pipeline with uavloc-recorder beside it (stopped
   last, so it records every service's final ServiceHealth).
2. `uavloc-replay --info --json FILE`: the records per topic equal what the services published:
   RangeSample = gateway-uwb `published`, DronePose = gateway-mavlink `poses`, PositionEstimate =
   localizer `estimates_published`, GroundTruth = survey `gds` (their last ServiceHealth in the
   file), every drone's DronePose/RangeSample/DroneTruth seq numbers 0..n-1 without a gap,
   MissionState planned/flying/done.
   The text form of --info runs too.
3. Twice, each in a fresh DDS domain with only uavloc-localizer and uavloc-dashboard:
   `uavloc-replay --fast`, then `--speed 8` (the recorded pace x8), without PositionEstimate/ServiceHealth (the localizer must recompute them) and DroneTruth (no
   reader here). The replay's final estimates must equal the live run's for every GD and
   algorithm: same status and measurement count, x and y within 1e-9 m (the localizer sorts each
   GD's measurements canonically, so arrival order does not matter).
"""
import argparse
import glob
import json
import os
import signal
import subprocess
import sys
import tempfile
import time


def finals(report):
    out = {}
    for gd in report["gds"]:
        for alg, e in gd["estimates"].items():
            out[(gd["gd_id"], alg)] = e
    return out


def by_kind(summary):
    kinds = {}
    for sid, s in summary["services"].items():
        kinds.setdefault(s["kind"], s["counters"])
    return kinds


def replay_into(args, rec, domain, mode, work, live, replayed, failures):
    """Replays `rec` (mode: --fast or --speed X) into a fresh localizer + dashboard on `domain` and
    compares the finals with the live run's."""
    tag = mode[0].lstrip("-") + (mode[1] if len(mode) > 1 else "")
    replay_report = f"{work}/replay-{tag}.json"
    logs = {n: open(f"{work}/{n}-{tag}.log", "w") for n in ("localizer", "dashboard", "replay")}
    # The same localizer flags as the live run: pipeline.sh passes --time-scale SPEED (the
    # simulator's speed-up, a property of the recorded stamps, not of the replay's pace).
    loc_help = subprocess.run([f"{args.bin}/uavloc-localizer", "--help"], text=True, capture_output=True).stdout
    scale = ["--time-scale", args.speed] if "--time-scale" in loc_help else []
    loc = subprocess.Popen([f"{args.bin}/uavloc-localizer", "--domain", domain, *scale],
                           stdout=logs["localizer"], stderr=subprocess.STDOUT)
    dash = subprocess.Popen([f"{args.bin}/uavloc-dashboard", "--domain", domain, "--until-complete",
                             "--timeout", "120", "--json", replay_report],
                            stdout=logs["dashboard"], stderr=subprocess.STDOUT)
    try:
        t0 = time.time()
        r = subprocess.run([f"{args.bin}/uavloc-replay", rec, "--domain", domain, *mode,
                            "--exclude", "PositionEstimate,ServiceHealth,DroneTruth",
                            "--wait-readers", "1", "--wait-timeout", "30"],
                           stdout=logs["replay"], stderr=subprocess.STDOUT)
        replay_s = time.time() - t0
        if r.returncode != 0:
            failures.append(f"{tag}: uavloc-replay exit status {r.returncode}")
        dash_rc = dash.wait(timeout=150)
        if dash_rc != 0:
            failures.append(f"{tag}: replay dashboard exit status {dash_rc}")
    finally:
        for p in (dash, loc):
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        try:
            loc_rc = loc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            loc.kill()
            loc_rc = "killed"
        if loc_rc != 0:
            failures.append(f"{tag}: localizer exit status {loc_rc} on SIGTERM")
        for f in logs.values():
            f.close()
    line = [l for l in open(f"{work}/replay-{tag}.log") if "records/s" in l]
    print(f"replay {' '.join(mode)}: {replayed} records, {replay_s:.2f} s wall (process included); "
          f"{line[-1].split('] ')[-1].strip() if line else ''}", flush=True)

    try:
        again = finals(json.load(open(replay_report)))
    except (OSError, ValueError) as e:
        failures.append(f"{tag}: no replay report: {e}")
        return
    if not live or set(live) != set(again):
        failures.append(f"{tag}: (GD, algorithm) pairs differ: live {len(live)}, replay {len(again)}")
    worst = 0.0
    for key, e in sorted(live.items()):
        a = again.get(key)
        if a is None:
            continue
        if e["status"] != "final":
            failures.append(f"{key}: live status {e['status']}")
        if (a["status"], a["n"]) != (e["status"], e["n"]):
            failures.append(f"{tag} {key}: replay {a['status']} n={a['n']}, live {e['status']} n={e['n']}")
            continue
        for c in ("x_m", "y_m"):
            if (a[c] is None) != (e[c] is None):
                failures.append(f"{tag} {key} {c}: replay {a[c]}, live {e[c]}")
            elif a[c] is not None:
                worst = max(worst, abs(a[c] - e[c]))
                if abs(a[c] - e[c]) > 1e-9:
                    failures.append(f"{tag} {key} {c}: replay {a[c]!r}, live {e[c]!r}")
    print(f"replay {' '.join(mode)}: {len(live)} final estimates compared (GDs x algorithms); largest "
          f"difference {worst:.3g} m", flush=True)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pipeline", required=True)
    ap.add_argument("--bin", required=True)
    ap.add_argument("--domain", type=int, default=60, help="live run; the replays use domain + 1, + 2")
    ap.add_argument("--port", default="14660")
    ap.add_argument("--seed", default="11")
    ap.add_argument("--speed", default="4")
    args = ap.parse_args()
    failures = []

    with tempfile.TemporaryDirectory(prefix="uavloc-rr-") as work:
        rec = f"{work}/mission.uavlog"
        live_report = f"{work}/live.json"
        cmd = [args.pipeline, "--bin", args.bin, "--seed", args.seed, "--speed", args.speed,
               "--domain", str(args.domain), "--port", args.port, "--report", live_report,
               "--workdir", f"{work}/live", "--timeout", "300", "--record", rec]
        print("running:", " ".join(cmd), flush=True)
        t0 = time.time()
        rc = subprocess.run(cmd).returncode
        print(f"live mission: {time.time() - t0:.1f} s, pipeline exit status {rc}", flush=True)
        if rc != 0:
            failures.append(f"pipeline exit status {rc}")
        if not os.path.exists(rec):
            print("FAIL: no recording")
            return 1
        size = os.path.getsize(rec)

        # --- 2. what the file holds --------------------------------------------------------------
        info = subprocess.run([f"{args.bin}/uavloc-replay", "--info", "--json", rec], text=True,
                              capture_output=True)
        if info.returncode != 0:
            print("FAIL: replay --info:", info.stderr)
            return 1
        summary = json.loads(info.stdout)
        text = subprocess.run([f"{args.bin}/uavloc-replay", "--info", rec], text=True, capture_output=True)
        print(text.stdout, flush=True)
        if text.returncode != 0 or "RangeSample" not in text.stdout:
            failures.append(f"replay --info (text) failed: {text.stderr}")
        topics = summary["topics"]
        print(f"recording: {size} bytes, {summary['records']} records, {summary['duration_s']:.1f} s; "
              f"{topics}", flush=True)
        if summary["truncated"]:
            failures.append(f"recording cut short: {summary['warning']}")
        kinds = by_kind(summary)
        expect = {
            "RangeSample": kinds.get("gateway-uwb", {}).get("published"),
            "DronePose": kinds.get("gateway-mavlink", {}).get("poses"),
            "PositionEstimate": kinds.get("localizer", {}).get("estimates_published"),
            "GroundTruth": kinds.get("survey", {}).get("gds"),
        }
        for topic, want in expect.items():
            print(f"  {topic}: recorded {topics.get(topic)}, published {want}")
            if want is None or topics.get(topic) != want:
                failures.append(f"{topic}: recorded {topics.get(topic)}, the services published {want}")
        # DroneTruth: the simulator's last ServiceHealth can be up to a second behind its last
        # sample, so the check is the stream's own numbering: seq 0, 1, ... with no gap, and at
        # least what that last ServiceHealth counted.
        sim_poses = kinds.get("field-sim", {}).get("poses")
        for drone, d in summary["drones"].items():
            print(f"  {drone}: {d}")
            for stream in ("pose", "range", "truth"):
                if d.get(f"{stream}_gaps") != 0 or d.get(f"first_{stream}_seq") != 0:
                    failures.append(f"{drone} {stream} seq: first {d.get(f'first_{stream}_seq')}, "
                                    f"{d.get(f'{stream}_gaps')} missing")
            if sim_poses is None or d["truth"] < sim_poses or d["truth"] != d.get("last_truth_seq", -1) + 1:
                failures.append(f"{drone}: {d['truth']} DroneTruth records, field-sim counted {sim_poses}")
        if topics.get("MissionState") != 3 or summary["mission"]["phases"] != ["planned", "flying", "done"]:
            failures.append(f"MissionState: {topics.get('MissionState')} records, phases {summary['mission']}")
        if not topics.get("ServiceHealth"):
            failures.append("no ServiceHealth recorded")
        if len(summary["gds"]) != 10:
            failures.append(f"{len(summary['gds'])} GDs in the recording, expected 10")

        # --- 3. replay into a fresh localizer, as fast as possible and at the recorded pace x8 ----
        live = finals(json.load(open(live_report))) if os.path.exists(live_report) else {}
        replayed = topics["RangeSample"] + topics["DronePose"] + topics["GroundTruth"] + topics["MissionState"]
        for i, mode in enumerate((["--fast"], ["--speed", "8"])):
            replay_into(args, rec, str(args.domain + 1 + i), mode, work, live, replayed, failures)

        for f in failures:
            print("FAIL:", f)
        if failures:
            for name in ("replay", "localizer", "dashboard"):
                for log in sorted(glob.glob(f"{work}/{name}-*.log")):
                    print(f"--- {log} (tail)")
                    print("".join(open(log).readlines()[-15:]))
            for name in ("recorder", "localizer"):
                print(f"--- live/{name}.log (tail)")
                print("".join(open(f"{work}/live/{name}.log").readlines()[-10:]))
        return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
