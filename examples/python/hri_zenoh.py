"""What both examples share: a Zenoh session opened the way every hri
process opens one (scouting off, explicit endpoints), optionally from a
Zenoh JSON5 config file that carries credentials (user/password, TLS).
The flags are applied over the file, as `[zenoh] config` works in hri."""

import json
import os

import zenoh

# The files a config may name; hri reads them relative to the config file
# (Zenoh itself: relative to the working directory), and so does this.
PATH_KEYS = [
    "transport/link/tls/root_ca_certificate",
    "transport/link/tls/connect_certificate",
    "transport/link/tls/connect_private_key",
]


def add_arguments(parser):
    parser.add_argument("--connect", action="append", default=[],
                        help="endpoint to connect to, e.g. tcp/127.0.0.1:7447 (repeatable)")
    parser.add_argument("--config", help="a Zenoh JSON5 config to start from "
                        "(credentials, TLS); the other flags are applied over it")
    parser.add_argument("--prefix", default="hri", help="key-expression prefix (default hri)")
    parser.add_argument("--store", default="store-a", help="the store id")


def open_session(args):
    conf = zenoh.Config.from_file(args.config) if args.config else zenoh.Config()
    if args.config:
        folder = os.path.dirname(os.path.abspath(args.config))
        for key in PATH_KEYS:
            path = json.loads(conf.get_json(key))
            if path and not os.path.isabs(path):
                conf.insert_json5(key, json.dumps(os.path.join(folder, path)))
    conf.insert_json5("mode", json.dumps("peer"))
    if args.connect:
        conf.insert_json5("connect/endpoints", json.dumps(args.connect))
    # Talk only to the endpoints given, never to a neighbour found by scouting.
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("scouting/gossip/enabled", "false")
    return zenoh.open(conf)
