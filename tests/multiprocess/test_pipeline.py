#!/usr/bin/env python3
"""Multi-process test: one simulated mission of the paper's testbed through every process.

Runs deploy/pipeline.sh (field-sim -> both gateways -> localizer -> dashboard, survey beside them,
each a separate process, talking only over DDS on loopback) with a fixed seed, then checks the
dashboard's JSON report:
- all 10 GDs localized (status final) by the least-squares localizer;
- mean ground error below gamma_d, the rolling (GPS) accuracy at the flown altitude, and every
  error below the paper's trilateration bound eps_L = eps_d / sin(beta_min / 2) for ideal geometry
  (beta_min = 60 deg) with eps_d = gamma_d + (h / d_min) gamma_h + eps_s sqrt(1 + h^2 / d_min^2),
  d_min = 20 m. Why these bounds: the noise model draws UWB errors within eps_s and GPS / baro
  drifts within gamma_d / gamma_h (95 %); least squares over hundreds of ranges averages the UWB
  error away and leaves the GPS drift averaged over the time the GD is heard (about two 30 s
  correlation times), so the mean error must stay below one measurement's rolling accuracy, and no
  GD may do worse than the paper's worst case for a single well-shaped trilateration.
- every service reported itself alive in ServiceHealth and the counters agree (ranges published
  by the UWB gateway were all received by the localizer).
"""
import argparse
import json
import math
import subprocess
import sys
import tempfile


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pipeline", required=True)
    ap.add_argument("--bin", required=True)
    ap.add_argument("--domain", default="7")
    ap.add_argument("--port", default="14617")
    ap.add_argument("--seed", default="7")
    ap.add_argument("--speed", default="4")
    args = ap.parse_args()

    with tempfile.TemporaryDirectory(prefix="uavloc-mp-") as work:
        report_path = f"{work}/report.json"
        cmd = [args.pipeline, "--bin", args.bin, "--seed", args.seed, "--speed", args.speed,
               "--domain", args.domain, "--port", args.port, "--report", report_path,
               "--workdir", work, "--timeout", "300"]
        print("running:", " ".join(cmd), flush=True)
        rc = subprocess.run(cmd).returncode
        failures = []
        try:
            with open(report_path) as f:
                report = json.load(f)
        except (OSError, ValueError) as e:
            print(f"FAIL: no readable report ({e}); pipeline exit status {rc}")
            for name in ("field-sim", "gateway-mavlink", "gateway-uwb", "localizer", "survey"):
                try:
                    print(f"--- {name}.log (tail)")
                    print("".join(open(f"{work}/{name}.log").readlines()[-20:]))
                except OSError:
                    pass
            return 1
        if rc != 0:
            failures.append(f"pipeline exit status {rc}, expected 0 (every GD localized)")

        mission = report["mission"]
        h = mission.get("altitude_m", 20.0)
        eps_s, gamma_d, gamma_h = mission["eps_s_m"], mission["gamma_d_m"], mission["gamma_h_m"]
        d_min = 20.0
        eps_d = gamma_d + h / d_min * gamma_h + eps_s * math.sqrt(1 + h * h / (d_min * d_min))
        eps_l = eps_d / math.sin(math.radians(60) / 2)

        gds = report["gds"]
        if len(gds) != 10:
            failures.append(f"{len(gds)} GDs in the report, expected 10")
        errors = []
        for gd in gds:
            est = gd["estimates"].get("lsq")
            if not est or est["status"] != "final":
                failures.append(f"{gd['gd_id']} not localized: {est}")
                continue
            errors.append(est["error_m"])
            print(f"{gd['gd_id']:>5}: error {est['error_m']:.3f} m from {est['n']} measurements")
            if est["error_m"] > eps_l:
                failures.append(f"{gd['gd_id']} error {est['error_m']:.2f} m > eps_L {eps_l:.2f} m")
        if errors:
            mean = sum(errors) / len(errors)
            print(f"mean error {mean:.3f} m (bound gamma_d = {gamma_d:.2f} m), max {max(errors):.3f} m "
                  f"(bound eps_L = {eps_l:.2f} m)")
            if mean >= gamma_d:
                failures.append(f"mean error {mean:.3f} m >= gamma_d {gamma_d} m")
        summary = report["summary"].get("lsq", {})
        if summary.get("localized") != 10:
            failures.append(f"summary says {summary.get('localized')} localized")

        kinds = {}
        for s in report["services"]:
            kinds.setdefault(s.get("kind", s["service"].split("@")[0]), s)
        for kind in ("gateway-mavlink", "gateway-uwb", "localizer", "survey"):
            if kind not in kinds:
                failures.append(f"no ServiceHealth from {kind}")
        uwb = kinds.get("gateway-uwb", {}).get("counters", {})
        loc = kinds.get("localizer", {}).get("counters", {})
        if uwb and loc:
            print(f"ranges: gateway-uwb published {uwb.get('published')}, localizer received {loc.get('ranges')}")
            if uwb.get("published") != loc.get("ranges"):
                failures.append(f"ranges published {uwb.get('published')} != received {loc.get('ranges')}")

        for f in failures:
            print("FAIL:", f)
        if failures:
            for name in ("field-sim", "localizer"):
                try:
                    print(f"--- {name}.log (tail)")
                    print("".join(open(f"{work}/{name}.log").readlines()[-15:]))
                except OSError:
                    pass
        return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
