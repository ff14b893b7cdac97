#!/usr/bin/env python3
"""Checks a uavloc-dashboard JSON report against the public schema (dashboard_cli json.hpp).

Usage: check_report.py REPORT.json [--complete]
Strict JSON (NaN / Infinity are rejected: the writer emits null for them), every documented key
present with its type. Additional keys are allowed (the schema only grows). --complete also
requires "complete": true. Exit status 0 when the report is valid, 1 with a message otherwise.
"""
import json
import sys

NUM = (int, float, type(None))  # null: unknown / not finite


def reject_constant(name):
    raise ValueError(f"non-standard JSON constant {name}")


def need(obj, key, types, where):
    if not isinstance(obj, dict) or key not in obj:
        raise ValueError(f"{where}: missing key {key!r}")
    v = obj[key]
    if types is int and isinstance(v, bool) or not isinstance(v, types):
        raise ValueError(f"{where}.{key}: {v!r} is not {types}")
    return v


def check(report, require_complete):
    m = need(report, "mission", dict, "$")
    need(m, "mission_id", str, "mission")
    if need(m, "phase", str, "mission") not in ("planned", "flying", "done", "unknown"):
        raise ValueError(f"mission.phase: {m['phase']!r}")
    for k in ("altitude_m", "gd_height_m", "speed_mps", "eps_s_m", "gamma_d_m", "gamma_h_m"):
        need(m, k, NUM, "mission")
    need(m, "gd_count", int, "mission")
    need(m, "stamp_ns", int, "mission")
    for i, gd in enumerate(need(report, "gds", list, "$")):
        where = f"gds[{i}]"
        need(gd, "gd_id", str, where)
        t = need(gd, "truth", dict, where)
        need(t, "x_m", NUM, where + ".truth")
        need(t, "y_m", NUM, where + ".truth")
        for alg, e in need(gd, "estimates", dict, where).items():
            w = f"{where}.estimates.{alg}"
            for k in ("x_m", "y_m", "error_m", "bound_m"):
                need(e, k, NUM, w)
            need(e, "n", int, w)
            if need(e, "status", str, w) not in ("insufficient", "provisional", "final", "failed"):
                raise ValueError(f"{w}.status: {e['status']!r}")
    for alg, s in need(report, "summary", dict, "$").items():
        need(s, "localized", int, f"summary.{alg}")
        for k in ("mean_error_m", "median_error_m", "p95_error_m", "max_error_m"):
            need(s, k, NUM, f"summary.{alg}")
    for i, d in enumerate(need(report, "drones", list, "$")):
        where = f"drones[{i}]"
        need(d, "drone_id", str, where)
        for k in ("x_m", "y_m", "z_m"):
            need(d, k, NUM, where)
        if need(d, "link", str, where) not in ("ok", "lost", "unknown"):
            raise ValueError(f"{where}.link: {d['link']!r}")
        need(d, "stamp_ns", int, where)
    for i, sv in enumerate(need(report, "services", list, "$")):
        where = f"services[{i}]"
        need(sv, "service", str, where)
        need(sv, "alive", bool, where)
        for name, count in need(sv, "counters", dict, where).items():
            if isinstance(count, bool) or not isinstance(count, int):
                raise ValueError(f"{where}.counters.{name}: {count!r} is not an integer")
    if require_complete and report.get("complete") is not True:
        raise ValueError('"complete" is not true')


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(argv) >= 2 else 1
    try:
        with open(argv[1], encoding="utf-8") as f:
            report = json.load(f, parse_constant=reject_constant)
        check(report, "--complete" in argv[2:])
    except (OSError, ValueError) as e:  # json.JSONDecodeError is a ValueError
        print(f"{argv[1]}: {e}", file=sys.stderr)
        return 1
    print(f"{argv[1]}: valid report ({len(report['gds'])} GDs)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
