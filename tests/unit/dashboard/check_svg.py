#!/usr/bin/env python3
"""Checks a uavloc-dashboard map picture (--svg FILE, dashboard_cli svg.hpp).

Usage: check_svg.py MAP.svg [--gds N] [--algorithms N] [--ellipses N]
The file must be well-formed XML (xml.etree) with an <svg> root in the SVG namespace, a viewBox,
the groups area, truth, drones, legend and scale, N truth markers in "truth", N estimate groups
("estimates-<algorithm>") and N ellipses among the estimates; every coordinate attribute must be a
finite number. Exit status 0 when valid, 1 with a message otherwise.
"""
import math
import sys
import xml.etree.ElementTree as ET

NS = "{http://www.w3.org/2000/svg}"
COORDS = ("x", "y", "x1", "y1", "x2", "y2", "cx", "cy", "r", "rx", "ry", "width", "height")


def check(path, want):
    root = ET.parse(path).getroot()
    if root.tag != NS + "svg":
        raise ValueError(f"root is {root.tag}, not an SVG <svg>")
    if len(root.get("viewBox", "").split()) != 4:
        raise ValueError("no viewBox")
    groups = {g.get("id"): g for g in root.iter(NS + "g") if g.get("id")}
    for gid in ("area", "truth", "drones", "legend", "scale"):
        if gid not in groups:
            raise ValueError(f"group {gid!r} missing")
    for el in root.iter():
        for a in COORDS:
            if a in el.attrib and not math.isfinite(float(el.attrib[a])):
                raise ValueError(f"{el.tag} {a}={el.attrib[a]!r} is not finite")
    truths = len(groups["truth"].findall(NS + "circle"))
    estimates = [g for gid, g in groups.items() if gid.startswith("estimates-")]
    ellipses = sum(len(g.findall(NS + "ellipse")) for g in estimates)
    if not groups["scale"].findall(NS + "text")[0].text.endswith(" m"):
        raise ValueError("scale bar has no length in metres")
    for name, got in (("gds", truths), ("algorithms", len(estimates)), ("ellipses", ellipses)):
        if name in want and got != want[name]:
            raise ValueError(f"{want[name]} {name} expected, found {got}")


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(argv) >= 2 else 1
    want = {}
    args = argv[2:]
    for i in range(0, len(args), 2):
        want[args[i].lstrip("-")] = int(args[i + 1])
    try:
        check(argv[1], want)
    except (ET.ParseError, ValueError, IndexError, OSError) as e:
        print(f"check_svg: {argv[1]}: {e}", file=sys.stderr)
        return 1
    print(f"check_svg: {argv[1]}: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
