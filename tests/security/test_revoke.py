#!/usr/bin/env python3
"""Issue 14: a leaked key is revoked by re-issuing permissions without it (docs/security.md).

Makes the station's keys with uavloc-certs, keeps a copy of them as the thief would, revokes the
localizer (`--revoke localizer`: a new permissions CA, every other kind re-signed, the localizer's
identity deleted) and runs uavloc-survey with the new keys. Then, each an uavloc-intruder that
only waits to read the mission's MissionState:
- the dashboard with the new keys reads it (control: the secured bus works);
- the thief with the old localizer key and its old permissions does not (it cannot join);
- after `uavloc-certs` issues the localizer again (a new key), the new localizer reads it.
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile


def sees_mission(intruder, domain, kind, bus, wait_s):
    r = subprocess.run([intruder, "--domain", domain, "--as", kind, "--security", bus, "--attacks", "",
                        "--wait-s", str(wait_s), "--hold-s", "0"], capture_output=True, text=True, timeout=120)
    print(f"  {kind} with {bus}: {r.stdout.strip() or r.stderr.strip()}")
    return "mission seen" in r.stdout


def main():
    # DDS on loopback only, also when run by hand (ctest sets it).
    os.environ.setdefault("CYCLONEDDS_URI", "file://" + os.path.abspath(
        os.path.join(os.path.dirname(__file__), "..", "..", "deploy", "dds", "loopback.xml")))
    ap = argparse.ArgumentParser()
    ap.add_argument("--certs", required=True)
    ap.add_argument("--bin", required=True)
    ap.add_argument("--intruder", required=True)
    ap.add_argument("--domain", default="72")
    a = ap.parse_args()
    failures = []
    with tempfile.TemporaryDirectory(prefix="uavloc-revoke-") as work:
        keys, stolen = os.path.join(work, "keys"), os.path.join(work, "stolen")
        subprocess.run([a.certs, keys], check=True, stdout=subprocess.DEVNULL)
        shutil.copytree(os.path.join(keys, "bus"), stolen)
        out = subprocess.run([a.certs, keys, "--revoke", "localizer"], check=True, capture_output=True, text=True)
        print(out.stdout.strip())
        bus = os.path.join(keys, "bus")
        if os.path.exists(os.path.join(bus, "localizer")):
            failures.append("the revoked kind's identity is still in bus/")
        survey = subprocess.Popen([os.path.join(a.bin, "uavloc-survey"), "--domain", a.domain, "--security", bus],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        try:
            if not sees_mission(a.intruder, a.domain, "dashboard", bus, 20):
                failures.append("control: the dashboard with the new keys did not see the mission")
            if sees_mission(a.intruder, a.domain, "localizer", stolen, 10):
                failures.append("the revoked localizer key still joins the bus")
            subprocess.run([a.certs, keys], check=True, stdout=subprocess.DEVNULL)
            if not sees_mission(a.intruder, a.domain, "localizer", bus, 20):
                failures.append("the re-issued localizer did not see the mission")
        finally:
            survey.terminate()
            survey.wait(timeout=10)
    if failures:
        print("FAIL:\n  " + "\n  ".join(failures))
        return 1
    print("PASS: the revoked key cannot join; the others and the re-issued kind can")
    return 0


if __name__ == "__main__":
    sys.exit(main())
