#!/usr/bin/env python3
"""A vehicle played by pymavlink (MAVLink 2), for wxplan's link tests and demos.

It listens on udpin:HOST:PORT (port 0: any; the port is printed on the first
line of stdout), heartbeats once a second as an ArduPilot fixed wing once it
has heard a ground station, optionally flies (GLOBAL_POSITION_INT, VFR_HUD,
SYS_STATUS at --rate Hz along a straight line), answers mission uploads
(mission and fence) with MISSION_REQUEST_INT until MISSION_ACK, and
answers downloads (MISSION_REQUEST_LIST, MISSION_REQUEST_INT) with what it
holds. The items held are written to --out as JSON after each accepted
upload; after --uploads of them (and their read-backs) the vehicle exits
unless --stay. --mode plays a faulty vehicle (see --help).

    python tests/link_vehicle.py --out items.json [--drop 2] [--mode M] [--fly] [--stay]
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


MODES = ("normal", "ack-early", "ack-half", "foreign-ack", "drop-third", "readback-changed")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--listen", default="127.0.0.1:0")
    ap.add_argument("--out", help="write the received items here (JSON)")
    ap.add_argument("--drop", type=int, default=None, help="ignore the first copy of this item")
    ap.add_argument(
        "--mode",
        choices=MODES,
        default="normal",
        help="ack-early: ACCEPTED at once, before any request; ack-half: ACCEPTED after half the items; "
        "foreign-ack: the ACK addressed to 255/190 (QGroundControl) instead of the sender; "
        "drop-third: every third item and read-back request is lost; "
        "readback-changed: the read-back returns the middle item moved 0.001 deg north",
    )
    ap.add_argument("--fly", action="store_true", help="send a moving position")
    ap.add_argument("--disarmed", action="store_true", help="heartbeat as disarmed (default: armed)")
    ap.add_argument("--rate", type=float, default=10.0, help="telemetry rate (Hz) with --fly")
    ap.add_argument("--start", default="25.0,102.5", help="LAT,LON to fly from")
    ap.add_argument("--track", type=float, default=40.0, help="compass course (deg)")
    ap.add_argument("--speed", type=float, default=33.0, help="ground speed (m/s)")
    ap.add_argument("--alt", type=float, default=6000.0, help="altitude AMSL (m)")
    ap.add_argument("--stay", action="store_true", help="keep running after an upload")
    ap.add_argument("--uploads", type=int, default=1, help="exit after this many uploads (mission, fence)")
    ap.add_argument("--seconds", type=float, default=120.0, help="give up after this long")
    ap.add_argument(
        "--signing",
        metavar="PASSPHRASE",
        help="MAVLink 2 signing with SHA-256(PASSPHRASE) as the key (as MAVProxy's `signing setup`): "
        "sign what it sends, drop frames not signed with it",
    )
    ap.add_argument(
        "--accept-unsigned",
        action="store_true",
        help="with --signing: still act on frames unsigned or signed with another key",
    )
    a = ap.parse_args()

    conn = mavutil.mavlink_connection(
        "udpin:" + a.listen, source_system=1, source_component=1, dialect="common"
    )
    if a.signing is not None:
        import hashlib

        conn.setup_signing(
            hashlib.sha256(a.signing.encode()).digest(),
            sign_outgoing=True,
            allow_unsigned_callback=(lambda _mav, _msgid: True) if a.accept_unsigned else None,
        )
    print(conn.port.getsockname()[1], flush=True)

    lat0, lon0 = (float(x) for x in a.start.split(","))
    t0 = time.monotonic()
    end = t0 + a.seconds
    last_hb = 0.0
    last_tel = 0.0
    heard = False
    # The upload in progress: its mission type, count and items so far.
    up_type = None
    count = None
    items = {}
    # What the vehicle holds, by mission type (lists of item dicts).
    stored = {}
    dropped = False
    arrivals = 0  # item and read-back request messages, for drop-third
    v2 = True
    uploads = 0
    done_at = None  # when the last expected upload was accepted
    senders = set()

    def lost():
        nonlocal arrivals
        arrivals += 1
        return a.mode == "drop-third" and arrivals % 3 == 0

    def plain(held):
        # JSON has no NaN (an unchanged yaw): written as null.
        return [dict(it, params=[None if math.isnan(p) else p for p in it["params"]]) for it in held]

    def save():
        if a.out:
            with open(a.out, "w") as f:
                json.dump(
                    {
                        "items": plain(stored.get(mav.MAV_MISSION_TYPE_MISSION, [])),
                        "fence": plain(stored.get(mav.MAV_MISSION_TYPE_FENCE, [])),
                        "mavlink2": v2,
                        "dropped": dropped,
                        "senders": sorted(senders),
                        "goodsig": conn.mav.signing.goodsig_count,
                        "badsig": conn.mav.signing.badsig_count,
                    },
                    f,
                )

    while time.monotonic() < end:
        now = time.monotonic()
        # After the last upload: until the ground station has read it back
        # (its closing MISSION_ACK), or 30 s.
        if done_at is not None and not a.stay and now > done_at:
            return 0
        if heard and now - last_hb >= 1.0:
            conn.mav.heartbeat_send(
                mav.MAV_TYPE_FIXED_WING,
                mav.MAV_AUTOPILOT_ARDUPILOTMEGA,
                mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (0 if a.disarmed else mav.MAV_MODE_FLAG_SAFETY_ARMED),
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
        if kind.startswith("MISSION"):
            senders.add("%d/%d" % src)
        if kind == "MISSION_COUNT":
            up_type = msg.mission_type
            count = msg.count
            items = {}
            if a.mode == "ack-early":
                conn.mav.mission_ack_send(src[0], src[1], mav.MAV_MISSION_ACCEPTED, up_type)
                continue
            conn.mav.mission_request_int_send(src[0], src[1], 0, up_type)
        elif kind == "MISSION_ITEM_INT" and count is not None and msg.mission_type == up_type:
            if a.drop is not None and msg.seq == a.drop and not dropped:
                dropped = True  # as if lost: the ground station must resend it
                continue
            if msg.seq != len(items):
                continue
            if lost():
                dropped = True
                continue
            items[msg.seq] = {
                "seq": msg.seq,
                "frame": msg.frame,
                "command": msg.command,
                "current": msg.current,
                "params": [msg.param1, msg.param2, msg.param3, msg.param4],
                "x": msg.x,
                "y": msg.y,
                "lat": msg.x / 1e7,
                "lon": msg.y / 1e7,
                "alt": msg.z,
                "autocontinue": msg.autocontinue,
                "mission_type": msg.mission_type,
            }
            if a.mode == "ack-half" and len(items) == max(1, count // 2) and len(items) < count:
                conn.mav.mission_ack_send(src[0], src[1], mav.MAV_MISSION_ACCEPTED, up_type)
                count = None
                continue
            if len(items) < count:
                conn.mav.mission_request_int_send(src[0], src[1], len(items), up_type)
                continue
            to = (255, 190) if a.mode == "foreign-ack" else src
            conn.mav.mission_ack_send(to[0], to[1], mav.MAV_MISSION_ACCEPTED, up_type)
            if a.mode == "foreign-ack":
                continue  # keeps the count: a resent last item gets the same foreign ack
            stored[up_type] = [items[i] for i in range(count)]
            save()
            count = None
            uploads += 1
            if uploads >= a.uploads:
                done_at = time.monotonic() + 30.0
        elif kind == "MISSION_REQUEST_LIST":
            held = stored.get(msg.mission_type, [])
            conn.mav.mission_count_send(src[0], src[1], len(held), msg.mission_type)
        elif kind == "MISSION_REQUEST_INT":
            held = stored.get(msg.mission_type, [])
            if msg.seq >= len(held) or lost():
                continue
            it = held[msg.seq]
            x = it["x"]
            if a.mode == "readback-changed" and msg.seq == len(held) // 2:
                x += 10000  # 0.001 deg north
            p = it["params"]
            conn.mav.mission_item_int_send(
                src[0], src[1], msg.seq, it["frame"], it["command"], it["current"], it["autocontinue"],
                p[0], p[1], p[2], p[3], x, it["y"], it["alt"], msg.mission_type,
            )
        elif kind == "MISSION_ACK" and done_at is not None and msg.mission_type == up_type:
            done_at = time.monotonic() + 0.5  # the last read-back ended: leave soon
    print("the vehicle gave up waiting", file=sys.stderr)
    return 1


if __name__ == "__main__":
    sys.exit(main())
