"""Attacks a secured hri fleet with the official Zenoh Python client
(eclipse-zenoh 1.10.2), as tests/tests/acl.rs runs it:

    python3 acl_attack.py ENDPOINT STORE_B_USER STORE_B_PASSWORD SECURE_DIR

over mutual TLS (ENDPOINT tls/HOST:PORT; SECURE_DIR holds the fleet CA's
certificate and store-b's certificate and key). An anonymous client (no
password, no certificate: the router refuses its TLS handshake) and
store-b's identity query the learner's admin,
send records under store-a's keys and ask for a model; both publish a
rollout announcement. Prints one JSON object per query: who, what, and
how many answers came back (a Zenoh timeout is not an answer). store-b's
query under its own record key is the control: the learner answers it
(rejecting the garbage), so the client is connected and authenticated.
"""

import json
import os
import sys

import zenoh


def config(endpoint, secure_dir, user=None, password=None):
    tls = {"root_ca_certificate": os.path.join(secure_dir, "ca.cert.pem")}
    c = {
        "mode": "peer",
        "scouting": {"multicast": {"enabled": False}, "gossip": {"enabled": False}},
        "listen": {"endpoints": []},
        "connect": {"endpoints": [endpoint], "timeout_ms": -1, "exit_on_failure": False},
        "transport": {"link": {"tls": tls}},
    }
    if user is not None:
        c["transport"]["auth"] = {"usrpwd": {"user": user, "password": password}}
        tls["enable_mtls"] = True
        tls["connect_certificate"] = os.path.join(secure_dir, user + ".cert.pem")
        tls["connect_private_key"] = os.path.join(secure_dir, user + ".key.pem")
    return zenoh.Config.from_json5(json.dumps(c))


def answers(session, key, payload=None, timeout=3.0):
    n = 0
    for reply in session.get(key, payload=payload, timeout=timeout):
        if reply.ok is not None:
            n += 1
        elif "Timeout" not in reply.err.payload.to_string():
            n += 1
    return n


def main():
    endpoint, user, password, secure_dir = sys.argv[1:5]
    garbage = b"not a record"
    store_a = "hri/store-a/robot-1/record/store-a/20261213/0099"
    own = "hri/store-b/robot-1/record/store-b/20261213/0099"
    anonymous = zenoh.open(config(endpoint, secure_dir))
    b = zenoh.open(config(endpoint, secure_dir, user, password))
    # The control first: retried while the links come up.
    control = 0
    for _ in range(15):
        control = answers(b, own, garbage, timeout=2.0)
        if control:
            break
    for who, s in (("anonymous", anonymous), ("store-b", b)):
        s.put("hri/fleet/rollout", b"forged")
        tries = [
            ("admin", "hri/fleet/admin/status", None),
            ("store-a record", store_a, garbage),
        ]
        if who == "anonymous":
            tries += [("own record", own, garbage), ("model", "hri/fleet/model/v1", None)]
        for what, key, payload in tries:
            n = answers(s, key, payload)
            print(json.dumps({"who": who, "what": what, "ok": n}), flush=True)
    print(json.dumps({"who": "store-b", "what": "own record", "ok": control}), flush=True)
    anonymous.close()
    b.close()


if __name__ == "__main__":
    main()
