"""Checks MCAP files with readers nobody here wrote: the official `mcap`
reader and the `jsonschema` validator (draft 2020-12). Every message is
validated against its channel's schema. Prints one JSON object: per topic,
its schema name, the number of fields its schema lists, messages and
invalid messages (with the first errors); and each file's metadata names.

    python3 validate_mcap.py LOG.mcap...
"""

import json
import sys

import jsonschema
from mcap.reader import make_reader

topics = {}
metadata = {}
for path in sys.argv[1:]:
    with open(path, "rb") as f:
        reader = make_reader(f)
        metadata[path] = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        validators = {}
        for schema, channel, message in reader.iter_messages():
            t = topics.setdefault(channel.topic, {
                "schemaName": schema.name, "encoding": schema.encoding,
                "fields": 0, "messages": 0, "invalid": 0, "errors": [],
            })
            if channel.id not in validators:
                s = json.loads(schema.data)
                t["fields"] = len(s.get("properties", {}))
                validators[channel.id] = jsonschema.Draft202012Validator(s)
            t["messages"] += 1
            errors = [e.message for e in validators[channel.id].iter_errors(json.loads(message.data))]
            if errors:
                t["invalid"] += 1
                t["errors"] = (t["errors"] + errors)[:3]
print(json.dumps({"topics": topics, "metadata": metadata}))
