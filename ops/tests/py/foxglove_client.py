"""A Foxglove WebSocket viewer written against the protocol, not our code:
the `websockets` client and `jsonschema` validator from PyPI. Connects to
an `hri edge --foxglove-ws` server, subscribes to every advertised
channel, prints `subscribed N` once it has, then reads messages until
every channel but the silent ones (--silent) has one, or --timeout runs
out. Each message is validated against its channel's advertised schema.
Prints one JSON summary: per topic its advertisement, message count and
the first validation errors.

    python3 foxglove_client.py ws://127.0.0.1:8765 --silent /hri/truth
"""

import argparse
import json
import struct
import sys
import time

import jsonschema
from websockets.sync.client import connect

# Server to client binary opcode of a message (Foxglove WebSocket protocol).
MESSAGE_DATA = 0x01


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("url")
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--silent", action="append", default=[])
    a = ap.parse_args()

    ws = connect(a.url, subprotocols=["foxglove.sdk.v1"], open_timeout=10)
    channels = {}
    server = None
    deadline = time.monotonic() + 10
    # The server sends serverInfo, then an advertise of every channel.
    while not channels and time.monotonic() < deadline:
        m = ws.recv(timeout=max(0.1, deadline - time.monotonic()))
        if isinstance(m, bytes):
            continue
        msg = json.loads(m)
        if msg.get("op") == "serverInfo":
            server = msg
        elif msg.get("op") == "advertise":
            for c in msg["channels"]:
                channels[c["id"]] = c
    if not channels:
        sys.exit("no advertise from the server")

    subs = {}
    for i, (cid, c) in enumerate(sorted(channels.items())):
        subs[i + 1] = c
        c["validator"] = jsonschema.Draft202012Validator(json.loads(c["schema"]))
        c["messages"] = 0
        c["invalid"] = []
    ws.send(json.dumps({
        "op": "subscribe",
        "subscriptions": [{"id": s, "channelId": c["id"]} for s, c in subs.items()],
    }))
    # The server takes the subscription asynchronously.
    time.sleep(0.5)
    print(f"subscribed {len(subs)}", flush=True)

    def waiting():
        return [c["topic"] for c in subs.values()
                if c["messages"] == 0 and c["topic"] not in a.silent]

    deadline = time.monotonic() + a.timeout
    while waiting() and time.monotonic() < deadline:
        try:
            m = ws.recv(timeout=max(0.1, deadline - time.monotonic()))
        except TimeoutError:
            break
        if not isinstance(m, bytes) or m[0] != MESSAGE_DATA:
            continue
        sub, _log_time = struct.unpack_from("<IQ", m, 1)
        c = subs[sub]
        c["messages"] += 1
        body = json.loads(m[13:])
        if len(c["invalid"]) < 3:
            c["invalid"] += [e.message for e in c["validator"].iter_errors(body)][:3]
    ws.close()

    summary = {
        "server": server and server.get("name"),
        "waiting": waiting(),
        "channels": {
            c["topic"]: {
                "encoding": c["encoding"],
                "schemaName": c["schemaName"],
                "schemaEncoding": c.get("schemaEncoding"),
                "fields": sorted(json.loads(c["schema"]).get("properties", {})),
                "messages": c["messages"],
                "invalid": c["invalid"],
            }
            for c in subs.values()
        },
    }
    print(json.dumps(summary), flush=True)


if __name__ == "__main__":
    main()
