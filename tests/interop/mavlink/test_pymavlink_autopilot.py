#!/usr/bin/env python3
"""Interop: pymavlink (the reference MAVLink implementation) plays the autopilot against the real
uavloc-gateway-mavlink; the DronePose samples the gateway publishes over DDS are the verdict.

The autopilot (this script) sends HEARTBEAT, HOME_POSITION and SYSTEM_TIME at 1 Hz and, only once
the gateway has asked for them with SET_MESSAGE_INTERVAL (answered with COMMAND_ACK), GPS_RAW_INT
and GLOBAL_POSITION_INT at 10 Hz along a known track (a climbing circle, ENU about its HOME). With
--timesync it also answers the gateway's TIMESYNC requests as ArduPilot does. Then it goes silent.

Checks, on the samples printed by uavloc-test-pose-dump:
- ENU (about the autopilot's HOME: the gateway runs with --home-from-autopilot) within 1 cm of the
  track point that was sent (MAVLink's 1e-7 deg / 1 mm quantisation is < 0.7 cm);
- stamp = the autopilot's measurement time (time_boot_ms on the autopilot's clock, whose boot is a
  known UTC) mapped to UTC: within 1 ms with SYSTEM_TIME, within the TIMESYNC round-trip bound
  with --timesync; every stamp before its arrival at the dump;
- fix type / accuracy from GPS_RAW_INT, usable, armed, link OK; >= 90 % of positions delivered;
- after the autopilot goes silent: a LOST, unusable sample.

--signing (UDP only): MAVLink 2 signing, keys made here (32 random bytes; the gateway's as 64 hex
digits, the autopilot's raw through pymavlink's setup_signing):
- signed: both sides the same key; the autopilot signs (link id 7) and, like a signing autopilot,
  drops what the gateway sends unless it is signed with the key, so the streams are requested only
  if the gateway signs right; all checks above. Then the last GLOBAL_POSITION_INT is sent again
  byte for byte 3 times (a replay): the gateway must count 3 replayed frames.
- accept-unsigned: the gateway has a key, the autopilot does not sign: all checks above, and the
  gateway counts its frames as unsigned_accepted.
- wrong-key: the autopilot signs with another key and streams unasked (it rejects the gateway's
  requests): no DronePose at all, every frame counted as bad_signature, logged once.
- require-unsigned: the gateway has a key and --require-signing, the autopilot does not sign and
  streams unasked: no DronePose at all, every frame counted as unsigned_rejected, logged once.
The gateway's counts are read from the signing summary it logs at exit (the ServiceHealth counters'
values).

--garbage: 20 bytes of garbage holding a MAVLink 1 start byte and a length of 240 before every 5th
position (its own datagram over UDP, inside the byte stream over the pty): every position must
still arrive (the decoder starts afresh per datagram and re-scans after a false start).

--link udp: mavutil.mavlink_connection('udpout:127.0.0.1:PORT'), MAVLink 2.
--link serial: a pty pair from socat; the gateway opens one end as serial://PTY:115200, pymavlink's
MAVLink codec runs on the other, mixing v1 (HEARTBEAT, GLOBAL_POSITION_INT) and v2 frames.
"""
import argparse
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import threading
import time

os.environ["MAVLINK20"] = "1"  # before pymavlink is imported
from pymavlink import mavutil  # noqa: E402
from pymavlink.dialects.v20 import common as mavlink2  # noqa: E402

HOME = (43.1107, 12.3892, 300.0)  # lat, lon (deg), alt AMSL (m)
A_WGS84 = 6378137.0
F_WGS84 = 1 / 298.257223563
E2 = F_WGS84 * (2 - F_WGS84)
N_POSITIONS = 60  # 6 s at 10 Hz
HEARTBEAT_TIMEOUT_S = 1.5


def ecef(lat, lon, h):
    la, lo = math.radians(lat), math.radians(lon)
    n = A_WGS84 / math.sqrt(1 - E2 * math.sin(la) ** 2)
    return ((n + h) * math.cos(la) * math.cos(lo), (n + h) * math.cos(la) * math.sin(lo),
            (n * (1 - E2) + h) * math.sin(la))


def to_enu(lat, lon, h, home=HOME):
    """Geodetic -> ENU about home, closed form (independent of GeographicLib)."""
    x, y, z = ecef(lat, lon, h)
    x0, y0, z0 = ecef(*home)
    dx, dy, dz = x - x0, y - y0, z - z0
    la, lo = math.radians(home[0]), math.radians(home[1])
    e = -math.sin(lo) * dx + math.cos(lo) * dy
    n = -math.sin(la) * math.cos(lo) * dx - math.sin(la) * math.sin(lo) * dy + math.cos(la) * dz
    u = math.cos(la) * math.cos(lo) * dx + math.cos(la) * math.sin(lo) * dy + math.sin(la) * dz
    return (e, n, u)


def to_geodetic(enu):
    """Inverse of to_enu by Newton iteration on the closed-form forward map."""
    g = [HOME[0] + enu[1] / 111_000.0, HOME[1] + enu[0] / (111_000.0 * math.cos(math.radians(HOME[0]))),
         HOME[2] + enu[2]]
    for _ in range(8):
        f = to_enu(*g)
        r = [enu[i] - f[i] for i in range(3)]
        steps = (1e-6, 1e-6, 1.0)
        jac = []
        for j in range(3):
            gp = list(g)
            gp[j] += steps[j]
            fp = to_enu(*gp)
            jac.append([(fp[i] - f[i]) / steps[j] for i in range(3)])
        # Solve J d = r (J column j = jac[j]) by Cramer's rule.
        m = [[jac[j][i] for j in range(3)] for i in range(3)]

        def det(a):
            return (a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                    + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]))
        d0 = det(m)
        for j in range(3):
            mj = [row[:] for row in m]
            for i in range(3):
                mj[i][j] = r[i]
            g[j] += det(mj) / d0
    return g


def track(t_s):
    """The flown track, ENU about HOME (m): a circle of 8 m radius climbing 0.5 m/s."""
    w = 2 * math.pi / 20
    return (12 + 8 * math.cos(w * t_s), -4 + 8 * math.sin(w * t_s), 15 + 0.5 * t_s)


def track_velocity(t_s):
    w = 2 * math.pi / 20
    return (-8 * w * math.sin(w * t_s), 8 * w * math.cos(w * t_s), 0.5)


class ByteSink:
    def __init__(self, fd):
        self.fd = fd

    def write(self, b):
        os.write(self.fd, b)


class Autopilot:
    """The MAVLink side: pymavlink's codec over UDP (mavutil) or over a pty."""

    def __init__(self, link, target, use_timesync, key=None):
        self.use_timesync = use_timesync
        if link == "udp":
            self.conn = mavutil.mavlink_connection(f"udpout:{target}", source_system=1, source_component=1,
                                                   dialect="common")
            self.mav = self.conn.mav
            self.fd = None
        else:
            self.conn = None
            self.fd = os.open(target, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
            import tty
            tty.setraw(self.fd)
            self.mav = mavlink2.MAVLink(ByteSink(self.fd), srcSystem=1, srcComponent=1)
            self.mav.robust_parsing = True
        if key is not None:
            # Sign everything, accept only frames signed with the key (no allow_unsigned_callback).
            self.mav.signing.secret_key = key
            self.mav.signing.sign_outgoing = True
            self.mav.signing.allow_unsigned_callback = None
            self.mav.signing.link_id = 7
            self.mav.signing.timestamp = int((time.time() - 1420070400) * 100_000)  # 10 us since 2015
        self.v1_for = set() if link == "udp" else {"heartbeat", "global_position_int"}
        self.gcs_signed = 0  # gateway frames that arrived signed (and, with a key, verified)
        self.bad_data = 0
        # The autopilot booted 123.456 s ago (a whole microsecond, so SYSTEM_TIME carries it exactly).
        self.boot_utc_ns = (time.time_ns() - 123_456_000_000) // 1000 * 1000
        self.gcs_heartbeats = 0
        self.intervals = {}
        self.timesync_requests = 0
        self.timesync_answers = 0

    def boot_ms(self):
        return (time.time_ns() - self.boot_utc_ns) // 1_000_000

    def send(self, name, *args):
        """Sends a message; returns its bytes as they went out (signature included)."""
        m = getattr(self.mav, name + "_encode")(*args)
        self.mav.send(m, force_mavlink1=name in self.v1_for)
        return m.get_msgbuf()

    def send_raw(self, buf):
        if self.conn is not None:
            self.conn.write(buf)
        else:
            os.write(self.fd, buf)

    def receive(self):
        msgs = []
        if self.conn is not None:
            while True:
                m = self.conn.recv_match(blocking=False)
                if m is None:
                    break
                msgs.append(m)
        else:
            try:
                data = os.read(self.fd, 4096)
            except BlockingIOError:
                data = b""
            for b in data:
                m = self.mav.parse_char(bytes([b]))
                if m is not None:
                    msgs.append(m)
        for m in msgs:
            t = m.get_type()
            if t == "BAD_DATA":
                self.bad_data += 1
                continue
            if m.get_srcSystem() == 255 and m.get_signed():
                self.gcs_signed += 1
            if t == "HEARTBEAT" and m.type == mavutil.mavlink.MAV_TYPE_GCS:
                self.gcs_heartbeats += 1
            elif t == "COMMAND_LONG" and m.command == mavutil.mavlink.MAV_CMD_SET_MESSAGE_INTERVAL:
                self.intervals[int(m.param1)] = m.param2
                self.send("command_ack", m.command, mavutil.mavlink.MAV_RESULT_ACCEPTED)
            elif t == "TIMESYNC" and m.tc1 == 0:
                self.timesync_requests += 1
                if self.use_timesync:  # ArduPilot: tc1 = its boot time (ns), ts1 echoed
                    self.send("timesync", time.time_ns() - self.boot_utc_ns, m.ts1)
                    self.timesync_answers += 1

    def heartbeat(self, armed):
        base = mavutil.mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (
            mavutil.mavlink.MAV_MODE_FLAG_SAFETY_ARMED if armed else 0)
        self.send("heartbeat", mavutil.mavlink.MAV_TYPE_QUADROTOR, mavutil.mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA,
                  base, 3, mavutil.mavlink.MAV_STATE_ACTIVE)

    def home(self):
        self.send("home_position", round(HOME[0] * 1e7), round(HOME[1] * 1e7), round(HOME[2] * 1e3),
                  0, 0, 0, [1, 0, 0, 0], 0, 0, 0)

    def system_time(self):
        boot_ms = self.boot_ms()
        self.send("system_time", (self.boot_utc_ns + boot_ms * 1_000_000) // 1000, boot_ms)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", required=True, help="directory with uavloc-gateway-mavlink and uavloc-test-pose-dump")
    ap.add_argument("--link", choices=["udp", "serial"], default="udp")
    ap.add_argument("--domain", type=int, default=51, help="DDS domain (MAVLink tests: 50-59)")
    ap.add_argument("--port", type=int, default=14751, help="UDP port (MAVLink tests: 14700-14799)")
    ap.add_argument("--timesync", action="store_true", help="answer TIMESYNC requests")
    ap.add_argument("--signing", choices=["none", "signed", "accept-unsigned", "wrong-key", "require-unsigned"],
                    default="none", help="MAVLink 2 signing case (UDP only; see above)")
    ap.add_argument("--garbage", action="store_true",
                    help="a false start (garbage with a start byte) before every 5th position; every position "
                         "must still arrive")
    ap.add_argument("--drone-from-config", action="store_true",
                    help="no link flags: the gateway takes URL, HOME source and heartbeat timeout from the "
                         "entry of --drone pymav2, the second drone of a config with two")
    args = ap.parse_args()
    if args.drone_from_config and (args.link != "udp" or args.signing != "none"):
        ap.error("--drone-from-config needs --link udp and no --signing")
    drone_id = "pymav2" if args.drone_from_config else "pymav1"
    if args.signing != "none" and args.link != "udp":
        ap.error("--signing needs --link udp")
    expect_poses = args.signing in ("none", "signed", "accept-unsigned")
    if "CYCLONEDDS_URI" not in os.environ:
        here = os.path.dirname(os.path.abspath(__file__))
        os.environ["CYCLONEDDS_URI"] = "file://" + os.path.normpath(os.path.join(here, "../../../deploy/dds/loopback.xml"))

    failures = []
    procs = []
    work = tempfile.mkdtemp(prefix="uavloc-mav-interop-")
    try:
        dump = subprocess.Popen([f"{args.bin}/uavloc-test-pose-dump", "--domain", str(args.domain)],
                                stdout=subprocess.PIPE, text=True)
        procs.append(dump)
        samples = []  # (arrival UTC ns, sample)
        ready = threading.Event()

        def read_dump():
            for line in dump.stdout:
                if not line.startswith("{"):
                    print("pose-dump:", line.rstrip())  # a log line, not a sample
                    continue
                obj = json.loads(line)
                if obj.get("event") == "ready":
                    ready.set()
                else:
                    samples.append((time.time_ns(), obj))
        threading.Thread(target=read_dump, daemon=True).start()
        if not ready.wait(20):
            print("FAIL: pose dump did not start")
            return 1

        if args.link == "udp":
            gw_url, ap_target = f"udpin://127.0.0.1:{args.port}", f"127.0.0.1:{args.port}"
        else:
            a, b = f"{work}/ttyGW", f"{work}/ttyAP"
            socat = subprocess.Popen(["socat", "-d", "-d", f"pty,raw,echo=0,link={a}", f"pty,raw,echo=0,link={b}"],
                                     stderr=subprocess.DEVNULL)
            procs.append(socat)
            deadline = time.monotonic() + 10
            while not (os.path.exists(a) and os.path.exists(b)) and time.monotonic() < deadline:
                time.sleep(0.05)
            if not os.path.exists(b):
                print("FAIL: socat made no pty pair")
                return 1
            gw_url, ap_target = f"serial://{a}:115200", b
        gw_args = []
        ap_key = None
        if args.signing != "none":
            gw_key = os.urandom(32)
            with open(f"{work}/gateway.key", "w") as f:
                f.write(gw_key.hex() + "\n")
            gw_args = ["--signing-key", f"{work}/gateway.key"]
            if args.signing == "require-unsigned":
                gw_args.append("--require-signing")
            ap_key = {"signed": gw_key, "wrong-key": os.urandom(32)}.get(args.signing)
        gw_log = open(f"{work}/gateway.log", "w")
        if args.drone_from_config:
            # The first drone's entry would listen elsewhere, take HOME from the config and time out
            # after 3 s: only the second's settings make this flight work.
            with open(f"{work}/station.pbtxt", "w") as f:
                f.write('home { lat_deg: %.9f lon_deg: %.9f alt_m: %.3f }\n' % HOME +
                        'gd { id: "GD1" uwb_address: 0x1A01 x_m: 0 y_m: 0 }\n'
                        f'drone {{ id: "other" mavlink_url: "udpin://127.0.0.1:{args.port + 40}" }}\n'
                        f'drone {{ id: "pymav2" mavlink_url: "{gw_url}" home_from_autopilot: true '
                        f'heartbeat_timeout_s: {HEARTBEAT_TIMEOUT_S} }}\n')
            link_args = ["--config", f"{work}/station.pbtxt"]
        else:
            link_args = ["--url", gw_url, "--home-from-autopilot", "--heartbeat-timeout", str(HEARTBEAT_TIMEOUT_S)]
        gw = subprocess.Popen([f"{args.bin}/uavloc-gateway-mavlink", "--domain", str(args.domain), *link_args,
                               "--drone", drone_id, *gw_args], stdout=gw_log, stderr=subprocess.STDOUT)
        procs.append(gw)

        autopilot = Autopilot(args.link, ap_target, args.timesync, ap_key)
        sent = []  # (stamp UTC ns, enu)
        garbage_sent = 0
        deadline = time.monotonic() + 60
        next_1hz = 0.0
        next_pos = 0.0
        t_start_ms = None
        while len(sent) < N_POSITIONS and time.monotonic() < deadline:
            now = time.monotonic()
            autopilot.receive()
            if now >= next_1hz:
                autopilot.heartbeat(armed=True)
                autopilot.home()
                autopilot.system_time()
                next_1hz = now + 1.0
            # A rejected gateway cannot ask: then the autopilot streams unasked (as with SRx_ rates set).
            streaming = not expect_poses or (autopilot.intervals.get(33, 0) > 0 and
                                             autopilot.intervals.get(24, 0) > 0)
            if streaming and now >= next_pos:
                boot_ms = autopilot.boot_ms()
                if t_start_ms is None:
                    t_start_ms = boot_ms
                t_s = (boot_ms - t_start_ms) / 1000.0
                enu = track(t_s)
                lat, lon, alt = to_geodetic(enu)
                ve, vn, vu = track_velocity(t_s)
                autopilot.send("gps_raw_int", boot_ms * 1000, 3, round(lat * 1e7), round(lon * 1e7), round(alt * 1e3),
                               80, 120, 65535, 65535, 14, *((round(alt * 1e3), 800, 1500, 0, 0, 0)
                                                            if args.link == "udp" else ()))
                if args.garbage and len(sent) % 5 == 0:
                    # The false start of issue 15: a MAVLink 1 start byte whose length (0xF0) claims
                    # the next 240 bytes; over UDP its own datagram, over the pty inside the stream.
                    autopilot.send_raw(bytes([0x01, 0x02, 0xFE, 0xF0]) + bytes(range(0x30, 0x40)))
                    garbage_sent += 1
                last_position = autopilot.send("global_position_int", boot_ms, round(lat * 1e7), round(lon * 1e7), round(alt * 1e3),
                               round(enu[2] * 1e3), round(vn * 100), round(ve * 100), round(-vu * 100), 65535)
                sent.append((autopilot.boot_utc_ns + boot_ms * 1_000_000, enu))
                next_pos = now + 0.1
            time.sleep(0.005)
        replays = 0
        if args.signing == "signed" and sent:
            for _ in range(3):  # the same bytes again: same link id, same timestamp
                autopilot.send_raw(last_position)
                replays += 1
                time.sleep(0.02)
        silent_from = time.time_ns()
        print(f"autopilot: sent {len(sent)} positions; gateway heartbeats {autopilot.gcs_heartbeats}, "
              f"interval requests {autopilot.intervals}, TIMESYNC requests {autopilot.timesync_requests} "
              f"(answered {autopilot.timesync_answers}); now silent", flush=True)
        if len(sent) < N_POSITIONS:
            failures.append(f"the gateway never requested the position streams (intervals {autopilot.intervals})")

        # Silence: wait for the LOST sample (none comes where no link came up: wait a while for strays).
        deadline = time.monotonic() + (20 if expect_poses else 2 * HEARTBEAT_TIMEOUT_S)
        while time.monotonic() < deadline and not any(s["link"] == "LOST" for _, s in samples):
            autopilot.receive()
            time.sleep(0.05)
        for p in procs:
            p.terminate()
        for p in procs:
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                p.kill()

        # --- checks
        log = open(f"{work}/gateway.log").read()
        counts = {}
        summary = re.search(r"MAVLink signing: (\d+) signed frames accepted, (\d+) unsigned accepted, (\d+) unsigned "
                            r"rejected, (\d+) bad signature, (\d+) replayed", log)
        if summary:
            counts = dict(zip(["signed", "unsigned_accepted", "unsigned_rejected", "bad_signature", "replayed"],
                              map(int, summary.groups())))
            print(f"gateway signing counts: {counts}; autopilot got {autopilot.gcs_signed} signed gateway frames, "
                  f"{autopilot.bad_data} rejected", flush=True)
        elif args.signing != "none":
            failures.append("the gateway logged no signing summary")
        if args.signing != "none" and counts:
            frames = 3 * len(sent)  # GPS_RAW_INT, GLOBAL_POSITION_INT and at least 1 Hz of the rest
            want = {"signed": ("signed", frames), "accept-unsigned": ("unsigned_accepted", frames),
                    "wrong-key": ("bad_signature", frames), "require-unsigned": ("unsigned_rejected", frames)}
            name, at_least = want[args.signing]
            if counts[name] < at_least * 2 // 3:
                failures.append(f"gateway counted {counts[name]} {name} frames, expected >= {at_least * 2 // 3}")
            for other in ("unsigned_rejected", "bad_signature"):
                if other != name and counts[other] != 0:
                    failures.append(f"gateway counted {counts[other]} {other} frames, expected 0")
            if counts["replayed"] != replays:
                failures.append(f"gateway counted {counts['replayed']} replayed frames, {replays} were replayed")
            if args.signing == "signed" and autopilot.gcs_signed < 1:
                failures.append("no signed frame from the gateway verified by the autopilot")
            kind = {"wrong-key": "bad signature", "require-unsigned": "unsigned"}.get(args.signing)
            if kind:
                n_logged = len(re.findall(rf"MAVLink frame rejected: {kind} ", log))
                if n_logged != 1:
                    failures.append(f"'{kind}' rejections logged {n_logged} times, expected once")
        if not expect_poses:
            if samples:
                failures.append(f"{len(samples)} DronePose samples published from rejected frames")
            print(f"poses: {len(samples)} samples (none expected) from {len(sent)} positions sent", flush=True)
            if failures:
                print("--- gateway.log")
                print(log[-3000:])
            return finish(failures)
        if autopilot.gcs_heartbeats < 1:
            failures.append("no GCS heartbeat from the gateway")
        for msgid, name, max_us in ((33, "GLOBAL_POSITION_INT", 100000), (24, "GPS_RAW_INT", 100000),
                                    (242, "HOME_POSITION", 1e6 + 1), (2, "SYSTEM_TIME", 1e6 + 1)):
            if not 0 < autopilot.intervals.get(msgid, 0) <= max_us:
                failures.append(f"{name} not requested at <= {max_us} us (got {autopilot.intervals.get(msgid)})")
        if args.timesync and autopilot.timesync_answers < 1:
            failures.append("no TIMESYNC exchange")

        ok = [(arr, s) for arr, s in samples if s["link"] == "OK" and s["usable"]]
        stamp_tol_ns = 50_000_000 if args.timesync else 1_000_000
        worst_enu = 0.0
        worst_dt = 0
        matched = 0
        for arr, s in ok:
            stamp, enu = min(sent, key=lambda x: abs(x[0] - s["stamp_ns"]))
            dt = s["stamp_ns"] - stamp
            err = math.dist((s["x_m"], s["y_m"], s["z_m"]), enu)
            worst_enu = max(worst_enu, err)
            worst_dt = max(worst_dt, abs(dt))
            if abs(dt) > stamp_tol_ns:
                failures.append(f"pose seq {s['seq']}: stamp {dt / 1e6:+.3f} ms from the measurement time")
                continue
            matched += 1
            if err > 0.01:
                failures.append(f"pose seq {s['seq']}: ENU {err * 100:.2f} cm from the track point")
            if s["stamp_ns"] > arr:
                failures.append(f"pose seq {s['seq']}: stamp after its arrival")
            if s["fix_type"] != 3 or not s["armed"] or s["drone_id"] != drone_id:
                failures.append(f"pose seq {s['seq']}: fix {s['fix_type']} armed {s['armed']} id {s['drone_id']}")
            if args.link == "udp" and (s["h_acc_m"] is None or abs(s["h_acc_m"] - 0.8) > 1e-6):
                failures.append(f"pose seq {s['seq']}: h_acc {s['h_acc_m']}, sent 0.8 m")
            if abs(s["alt_rel_m"] - enu[2]) > 0.001:
                failures.append(f"pose seq {s['seq']}: alt_rel {s['alt_rel_m']} m, sent {enu[2]:.3f} m")
        print(f"poses: {len(samples)} samples, {len(ok)} usable, {matched} matched of {len(sent)} sent; "
              f"worst ENU error {worst_enu * 1000:.2f} mm, worst stamp error {worst_dt / 1e6:.3f} ms", flush=True)
        if matched < 0.9 * len(sent):
            failures.append(f"only {matched} of {len(sent)} positions arrived as usable poses")
        if args.garbage:
            print(f"garbage: {garbage_sent} false starts sent between the positions", flush=True)
            if matched < len(sent) - 1:
                failures.append(f"with garbage between frames {matched} of {len(sent)} positions arrived: the "
                                "decoder lost good frames behind a false start")
        lost = [s for arr, s in samples if s["link"] == "LOST"]
        if not lost:
            failures.append("no LOST sample after the autopilot went silent")
        else:
            if lost[0]["usable"]:
                failures.append("the LOST sample is flagged usable")
            if lost[0]["stamp_ns"] < silent_from:
                failures.append("the LOST sample is stamped before the autopilot went silent")
            print(f"link LOST published {(lost[0]['stamp_ns'] - silent_from) / 1e9:.2f} s after silence "
                  f"(timeout {HEARTBEAT_TIMEOUT_S} s)")
        # Which clock the stamps came from, as the gateway logged it.
        want_source = "timesync" if args.timesync else "system_time"
        if f"autopilot time from {want_source}" not in log:
            failures.append(f"the gateway never used {want_source} for its time mapping")
        if failures:
            print("--- gateway.log")
            print(log[-3000:])
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
    return finish(failures)


def finish(failures):
    for f in failures[:20]:
        print("FAIL:", f)
    print("PASS" if not failures else f"{len(failures)} failure(s)")
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
