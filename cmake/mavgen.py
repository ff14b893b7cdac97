#!/usr/bin/env python3
"""Generates the MAVLink C library with pymavlink's mavgen (the reference generator).

usage: mavgen.py OUTPUT_DIR DIALECT   (DIALECT: a name such as "common", resolved in the XML
definitions pymavlink ships, so nothing is vendored and the version is pymavlink's pinned one)
"""
import os
import sys

from pymavlink.generator import mavgen, mavparse
import pymavlink

out, dialect = sys.argv[1], sys.argv[2]
xml = os.path.join(os.path.dirname(pymavlink.__file__), "dialects", "v20", dialect + ".xml")
if not os.path.exists(xml):
    sys.exit(f"mavgen.py: no MAVLink definition {xml} (is pymavlink installed?)")
opts = mavgen.Opts(out, wire_protocol=mavparse.PROTOCOL_2_0, language="C", validate=True)
if not mavgen.mavgen(opts, [xml]):
    sys.exit("mavgen.py: generation failed")
