"""A robot bridge's first step: the `hri.cmd/1` commands an hri edge agent
gives one robot (docs/commands.md), received on
`<prefix>/<store>/<robot>/cmd/*` and printed one JSON line each.

    python3 command_consumer.py --connect tcp/127.0.0.1:7447 --store store-a --robot robot-1
"""

import argparse
import json
import signal
import sys
import time

import hri_zenoh

VERBS = {"say": ["text"], "go_to": ["x", "y", "theta", "replan"],
         "point": ["pointing", "descriptive", "x", "y", "utterance"]}


def check(key, cmd):
    """What is wrong with a command, or None: the fields of docs/commands.md."""
    if cmd.get("format") != "hri.cmd/1":
        return f"format {cmd.get('format')!r}, expected 'hri.cmd/1'"
    verb = key.rsplit("/", 1)[-1]
    if cmd.get("verb") != verb:
        return f"verb {cmd.get('verb')!r} on key {key}"
    missing = [f for f in ["seq", "t", "session"] + VERBS.get(verb, []) if f not in cmd]
    if verb not in VERBS or missing:
        return f"verb {verb}: missing {missing}"
    return None


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    hri_zenoh.add_arguments(p)
    p.add_argument("--robot", default="robot-1")
    p.add_argument("--count", type=int, default=0, help="stop after this many commands (0: never)")
    p.add_argument("--idle", type=float, default=0.0,
                   help="stop after this many seconds without a command (0: never)")
    args = p.parse_args()
    # Ctrl-C (SIGINT) stops it with its summary line, also when it was
    # started in the background of a script: such a process inherits
    # SIGINT ignored, and Python then leaves it ignored.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    session = hri_zenoh.open_session(args)
    key = f"{args.prefix}/{args.store}/{args.robot}/cmd/*"
    sub = session.declare_subscriber(key)
    print(f"listening on {key}", file=sys.stderr, flush=True)
    got, bad, last = 0, 0, time.monotonic()
    try:
        while args.count == 0 or got < args.count:
            sample = sub.try_recv()
            if sample is None:
                if args.idle and time.monotonic() - last > args.idle:
                    break
                time.sleep(0.02)
                continue
            last = time.monotonic()
            k = str(sample.key_expr)
            try:
                cmd = json.loads(sample.payload.to_string())
                problem = check(k, cmd)
            except ValueError as e:
                cmd, problem = None, f"not JSON: {e}"
            if problem:
                bad += 1
                print(f"{k}: {problem}", file=sys.stderr, flush=True)
                continue
            got += 1
            print(json.dumps(cmd), flush=True)
    except KeyboardInterrupt:
        pass
    print(f"{got} command(s), {bad} malformed", file=sys.stderr, flush=True)
    session.close()
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
