"""Reads a Prometheus text exposition on stdin and prints its samples as
one JSON list of [name, labels, value], parsed by the official
prometheus_client parser (so a malformed exposition fails here)."""

import json
import sys

from prometheus_client.parser import text_string_to_metric_families

samples = []
for family in text_string_to_metric_families(sys.stdin.read()):
    for s in family.samples:
        samples.append([s.name, s.labels, s.value])
json.dump(samples, sys.stdout)
