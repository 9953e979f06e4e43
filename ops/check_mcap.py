#!/usr/bin/env python3
"""Reads MCAP files with the official `mcap` reader (the one Foxglove's
tools share) and validates every message against its channel's JSON schema:
an outside check that our sensor and visit logs are what they claim.

    pip install mcap jsonschema
    python ops/check_mcap.py var/edge/store-a/robot-1/logs/*.mcap
"""
import collections
import json
import sys

import jsonschema
from mcap.reader import make_reader


def check(path):
    counts, bad = collections.Counter(), 0
    with open(path, "rb") as fh:
        reader = make_reader(fh)
        for schema, channel, message in reader.iter_messages():
            counts[channel.topic] += 1
            try:
                jsonschema.validate(json.loads(message.data), json.loads(schema.data))
            except (jsonschema.ValidationError, json.JSONDecodeError) as e:
                bad += 1
                if bad <= 3:
                    print(f"{path}: {channel.topic}: {str(e)[:200]}")
    return counts, bad


def main(paths):
    total, failed = collections.Counter(), 0
    for p in paths:
        counts, bad = check(p)
        total.update(counts)
        failed += bad
    for topic, n in sorted(total.items()):
        print(f"{topic:20} {n:8}")
    print(f"{sum(total.values())} messages in {len(paths)} file(s), {failed} invalid")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
