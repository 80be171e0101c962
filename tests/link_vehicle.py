#!/usr/bin/env python3
"""A vehicle played by pymavlink (MAVLink 2), for wxplan's link tests and demos.

It listens on udpin:HOST:PORT (port 0: any; the port is printed on the first
line of stdout), heartbeats once a second as an ArduPilot fixed wing once it
has heard a ground station, optionally flies (GLOBAL_POSITION_INT, VFR_HUD,
SYS_STATUS at --rate Hz along a straight line), and answers mission uploads
with MISSION_REQUEST_INT until MISSION_ACK. The items of the first accepted
upload are written to --out as JSON, and the vehicle exits unless --stay.

    python tests/link_vehicle.py --out items.json [--drop 2] [--fly] [--stay]
"""

import argparse
import json
import math
import os
import sys
import time

os.environ["MAVLINK20"] = "1"
from pymavlink import mavutil  # noqa: E402
from pymavlink.dialects.v20 import common as mav  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--listen", default="127.0.0.1:0")
    ap.add_argument("--out", help="write the received items here (JSON)")
    ap.add_argument("--drop", type=int, default=None, help="ignore the first copy of this item")
    ap.add_argument("--fly", action="store_true", help="send a moving position")
    ap.add_argument("--rate", type=float, default=10.0, help="telemetry rate (Hz) with --fly")
    ap.add_argument("--start", default="25.0,102.5", help="LAT,LON to fly from")
    ap.add_argument("--track", type=float, default=40.0, help="compass course (deg)")
    ap.add_argument("--speed", type=float, default=33.0, help="ground speed (m/s)")
    ap.add_argument("--alt", type=float, default=6000.0, help="altitude AMSL (m)")
    ap.add_argument("--stay", action="store_true", help="keep running after an upload")
    ap.add_argument("--seconds", type=float, default=120.0, help="give up after this long")
    a = ap.parse_args()

    conn = mavutil.mavlink_connection(
        "udpin:" + a.listen, source_system=1, source_component=1, dialect="common"
    )
    print(conn.port.getsockname()[1], flush=True)

    lat0, lon0 = (float(x) for x in a.start.split(","))
    t0 = time.monotonic()
    end = t0 + a.seconds
    last_hb = 0.0
    last_tel = 0.0
    heard = False
    count = None
    items = {}
    dropped = False
    v2 = True
    while time.monotonic() < end:
        now = time.monotonic()
        if heard and now - last_hb >= 1.0:
            conn.mav.heartbeat_send(
                mav.MAV_TYPE_FIXED_WING,
                mav.MAV_AUTOPILOT_ARDUPILOTMEGA,
                mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | mav.MAV_MODE_FLAG_SAFETY_ARMED,
                10,  # ArduPlane AUTO
                mav.MAV_STATE_ACTIVE,
            )
            last_hb = now
        if heard and a.fly and now - last_tel >= 1.0 / a.rate:
            t = now - t0
            d = a.speed * t
            crs = math.radians(a.track)
            lat = lat0 + d * math.cos(crs) / 111195.0
            lon = lon0 + d * math.sin(crs) / (111195.0 * math.cos(math.radians(lat0)))
            vn, ve = a.speed * math.cos(crs), a.speed * math.sin(crs)
            conn.mav.global_position_int_send(
                int(t * 1000),
                int(lat * 1e7),
                int(lon * 1e7),
                int(a.alt * 1000),
                int((a.alt - 1900) * 1000),
                int(vn * 100),
                int(ve * 100),
                0,
                int(a.track * 100) % 36000,
            )
            conn.mav.vfr_hud_send(a.speed, a.speed, int(a.track), 60, a.alt, 0.0)
            conn.mav.sys_status_send(0, 0, 0, 500, 15800, 1200, 80, 0, 0, 0, 0, 0, 0)
            last_tel = now
        msg = conn.recv_match(blocking=True, timeout=0.05)
        if msg is None:
            continue
        heard = True
        if msg.get_msgbuf()[0] != 0xFD:
            v2 = False
        kind = msg.get_type()
        src = (msg.get_srcSystem(), msg.get_srcComponent())
        if kind == "MISSION_COUNT":
            count = msg.count
            items = {}
            conn.mav.mission_request_int_send(src[0], src[1], 0, mav.MAV_MISSION_TYPE_MISSION)
        elif kind == "MISSION_ITEM_INT" and count is not None:
            if a.drop is not None and msg.seq == a.drop and not dropped:
                dropped = True  # as if lost: the ground station must resend it
                continue
            if msg.seq != len(items):
                continue
            items[msg.seq] = {
                "seq": msg.seq,
                "frame": msg.frame,
                "command": msg.command,
                "lat": msg.x / 1e7,
                "lon": msg.y / 1e7,
                "alt": msg.z,
                "autocontinue": msg.autocontinue,
                "mission_type": msg.mission_type,
            }
            if len(items) < count:
                conn.mav.mission_request_int_send(src[0], src[1], len(items), mav.MAV_MISSION_TYPE_MISSION)
            else:
                conn.mav.mission_ack_send(src[0], src[1], mav.MAV_MISSION_ACCEPTED, mav.MAV_MISSION_TYPE_MISSION)
                if a.out:
                    with open(a.out, "w") as f:
                        json.dump(
                            {"items": [items[i] for i in range(count)], "mavlink2": v2, "dropped": dropped}, f
                        )
                count = None
                if not a.stay:
                    # Linger a moment so the ack's resends (if any) are answered.
                    linger = time.monotonic() + 1.0
                    while time.monotonic() < linger:
                        m = conn.recv_match(blocking=True, timeout=0.05)
                        if m is not None and m.get_type() == "MISSION_ITEM_INT":
                            conn.mav.mission_ack_send(
                                src[0], src[1], mav.MAV_MISSION_ACCEPTED, mav.MAV_MISSION_TYPE_MISSION
                            )
                    return 0
    print("the vehicle gave up waiting", file=sys.stderr)
    return 1


if __name__ == "__main__":
    sys.exit(main())
