"""A people tracker and speech recognizer for one visit, as a shop's
sensor bridge publishes them to an hri edge agent: JSON bodies on
`<prefix>/<store>/sensors/{session,tracks,speech}` (docs/sensor-log.md,
docs/wire.md). The visit is scripted: a customer walks in, stops at two
displays and asks about them, then leaves.

    python3 tracker_publisher.py --connect tcp/127.0.0.1:7447 --store store-a
"""

import argparse
import json
import math
import sys
import time

import hri_zenoh

HZ = 20.0

# (seconds from the start, what happens) for store-a's floor (configs/stores/store-a.toml).
WALKS = [  # (start, end, from (x, y), to (x, y))
    (0.0, 4.0, (4.0, 0.3), (1.4, 3.0)),     # door -> sony display
    (22.0, 25.0, (1.4, 3.0), (1.9, 4.7)),   # sony -> nikon display
    (34.0, 38.0, (1.9, 4.7), (4.0, 0.3)),   # nikon -> door
]
UTTERANCES = [  # (start, end, text)
    (6.0, 7.6, "how much does the sony cost"),
    (14.0, 15.4, "and how heavy is it"),
    (26.0, 27.8, "what about this one how many pixels does it have"),
]
LENGTH = 40.0


def position(t):
    """The customer's pose at visit time `t`: walking or standing still."""
    x, y = WALKS[0][2]
    theta = 0.0
    for start, end, a, b in WALKS:
        if t >= end:
            x, y = b
            theta = math.atan2(b[1] - a[1], b[0] - a[0])
        elif t >= start:
            f = (t - start) / (end - start)
            x, y = a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])
            theta = math.atan2(b[1] - a[1], b[0] - a[0])
            break
    return x, y, theta


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    hri_zenoh.add_arguments(p)
    p.add_argument("--session", default="py-visit-1", help="the visit's session id")
    p.add_argument("--speed", type=float, default=1.0,
                   help="1 = real time, 10 = ten times faster (sensor times stay real)")
    p.add_argument("--start", type=float, default=time.time(),
                   help="sensor clock of the visit's first message, seconds")
    args = p.parse_args()
    session = hri_zenoh.open_session(args)
    base = f"{args.prefix}/{args.store}/sensors"
    pubs = {k: session.declare_publisher(f"{base}/{k}") for k in ("session", "tracks", "speech")}
    # Let the connection settle so the agent's subscription is known here
    # before the first message (a put nobody is known to want goes nowhere).
    time.sleep(1.0)

    def put(stream, body):
        pubs[stream].put(json.dumps(body))

    t0 = args.start
    wall0 = time.monotonic()
    put("session", {"t": t0, "event": "begin", "session": args.session, "store": args.store})
    said = 0
    frames = int(LENGTH * HZ)
    for i in range(frames + 1):
        t = i / HZ
        # Pace on the wall clock so streams interleave as a live shop's do.
        due = wall0 + t / args.speed
        wait = due - time.monotonic()
        if wait > 0:
            time.sleep(wait)
        x, y, theta = position(t)
        put("tracks", {"t": t0 + t, "people": [
            {"id": "c1", "role": "customer", "x": round(x, 3), "y": round(y, 3),
             "theta": round(theta, 3)}]})
        while said < len(UTTERANCES) and UTTERANCES[said][1] <= t:
            start, end, text = UTTERANCES[said]
            put("speech", {"t_start": t0 + start, "t_end": t0 + end, "speaker": "c1",
                           "role": "customer", "text": text})
            said += 1
    put("session", {"t": t0 + LENGTH, "event": "end", "session": args.session,
                    "store": args.store})
    print(f"published visit {args.session}: {frames + 1} frames, {said} utterances "
          f"on {base}/*", file=sys.stderr)
    time.sleep(0.5)
    session.close()


if __name__ == "__main__":
    main()
