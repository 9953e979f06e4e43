"""Tries to reach a mutual-TLS hri fleet with the official Zenoh Python
client (eclipse-zenoh 1.10.2), as tests/tests/tls.rs runs it:

    python3 tls_attack.py ENDPOINT USER PASSWORD CA_CERT OWN_CERT OTHER_CERT

ENDPOINT is tls/HOST:PORT; CA_CERT the fleet CA's certificate; OWN_CERT
and OTHER_CERT are paths without the .cert.pem / .key.pem suffix: USER's
certificate from the fleet's CA, and one for USER from another CA. Three
clients, each with USER's password: no client certificate, the other CA's
certificate, and the right one (the control). Each sends garbage as a
record under USER's own key, which the learner answers (rejecting it) once
the client has a link. Prints one JSON object per client: who, how many
routers it has a link to, and how many answers came back.
"""

import json
import sys
import time

import zenoh


def config(endpoint, user, password, ca, cert=None):
    tls = {"root_ca_certificate": ca}
    if cert is not None:
        tls["enable_mtls"] = True
        tls["connect_certificate"] = cert + ".cert.pem"
        tls["connect_private_key"] = cert + ".key.pem"
    c = {
        "mode": "peer",
        "scouting": {"multicast": {"enabled": False}, "gossip": {"enabled": False}},
        "listen": {"endpoints": []},
        "connect": {"endpoints": [endpoint], "timeout_ms": -1, "exit_on_failure": False},
        "transport": {
            "auth": {"usrpwd": {"user": user, "password": password}},
            "link": {"tls": tls},
        },
    }
    return zenoh.Config.from_json5(json.dumps(c))


def answers(session, key, payload, timeout):
    n = 0
    for reply in session.get(key, payload=payload, timeout=timeout):
        if reply.ok is not None:
            n += 1
        elif "Timeout" not in reply.err.payload.to_string():
            n += 1
    return n


def attempt(who, cfg, key, patience):
    s = zenoh.open(cfg)
    deadline = time.monotonic() + patience
    routers, n = 0, 0
    while time.monotonic() < deadline:
        routers = len(list(s.info.routers_zid()))
        if routers:
            n = answers(s, key, b"not a record", 2.0)
            if n:
                break
        time.sleep(0.2)
    if not routers:
        n = answers(s, key, b"not a record", 1.0)
    print(json.dumps({"who": who, "routers": routers, "answers": n}), flush=True)
    s.close()


def main():
    endpoint, user, password, ca, own, other = sys.argv[1:7]
    key = "hri/%s/robot-1/record/%s/20261218/0099" % (user, user)
    attempt("no certificate", config(endpoint, user, password, ca), key, 3.0)
    attempt("another CA", config(endpoint, user, password, ca, other), key, 3.0)
    attempt(user, config(endpoint, user, password, ca, own), key, 30.0)


if __name__ == "__main__":
    main()
