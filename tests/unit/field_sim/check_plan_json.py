#!/usr/bin/env python3
"""Runs uavloc-plan and checks that its .plan loads as JSON with the fields QGroundControl requires
and that its .waypoints file is QGC WPL 110 with the same items.
usage: check_plan_json.py UAVLOC_PLAN_EXE WORKDIR"""
import json, os, subprocess, sys

exe, work = sys.argv[1], sys.argv[2]
os.makedirs(work, exist_ok=True)
prefix = os.path.join(work, "mission")
for args, files in (([], [prefix]), (["--drones", "2"], [prefix + "-0", prefix + "-1"])):
    subprocess.run([exe, "--out", prefix, "--altitude", "30", "--log-level", "warn"] + args, check=True)
    for f in files:
        with open(f + ".plan") as fh:
            plan = json.load(fh)
        assert plan["fileType"] == "Plan", plan["fileType"]
        for k in ("version", "groundStation", "mission", "geoFence", "rallyPoints"):
            assert k in plan, k
        m = plan["mission"]
        for k in ("version", "firmwareType", "vehicleType", "cruiseSpeed", "hoverSpeed", "plannedHomePosition", "items"):
            assert k in m, k
        assert len(m["plannedHomePosition"]) == 3
        items = m["items"]
        assert len(items) >= 3, len(items)
        for i, it in enumerate(items):
            assert it["type"] == "SimpleItem"
            for k in ("command", "frame", "params", "autoContinue", "doJumpId"):
                assert k in it, k
            assert len(it["params"]) == 7
            assert it["doJumpId"] == i + 1
        assert items[0]["command"] == 22 and items[-1]["command"] == 20
        assert all(it["params"][6] == 31 for it in items[:-1]), "waypoints at h + h0 = 31 m"
        with open(f + ".waypoints") as fh:
            lines = fh.read().splitlines()
        assert lines[0] == "QGC WPL 110"
        assert len(lines) == len(items) + 2, (len(lines), len(items))
        for i, line in enumerate(lines[1:]):
            fields = line.split("\t")
            assert len(fields) == 12 and int(fields[0]) == i, line
            if i > 0:
                assert int(fields[3]) == items[i - 1]["command"]
    if len(files) == 2:
        a = json.load(open(files[0] + ".plan"))["mission"]["items"]
        b = json.load(open(files[1] + ".plan"))["mission"]["items"]
        assert {tuple(x["params"][4:6]) for x in a[1:-1]}.isdisjoint({tuple(x["params"][4:6]) for x in b[1:-1]})
print("plan files OK")
