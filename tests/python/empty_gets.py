"""Sends a plain Zenoh `get` with no payload to each key, as `z_get` or any client does.

Usage: empty_gets.py ENDPOINTS KEY...

ENDPOINTS is a comma-separated list (e.g. tcp/127.0.0.1:7447,tcp/127.0.0.1:7448). For each
KEY, retries for a while until something answers, and prints one JSON object on stdout:
{KEY: {"ok": [the decoded reply's top-level field names]} or {"err": "what came back"}}.
"""

import json
import sys
import time

import cbor2
import zenoh

# How long to keep asking a key nothing answers yet (discovery after connecting), seconds.
PATIENCE_S = 20.0


def ask(session, key):
    deadline = time.monotonic() + PATIENCE_S
    while time.monotonic() < deadline:
        for reply in session.get(key, timeout=3.0):
            if reply.ok is not None:
                value = cbor2.loads(reply.ok.payload.to_bytes())
                fields = sorted(value) if isinstance(value, dict) else [type(value).__name__]
                return {"ok": fields}
            raw = reply.err.payload.to_bytes()
            try:
                return {"err": cbor2.loads(raw)}
            except Exception:  # a plain-text error reply
                return {"err": raw.decode("utf-8", "replace")}
        time.sleep(0.1)
    return {"err": f"nothing answered within {PATIENCE_S} s"}


def main() -> int:
    endpoints, keys = sys.argv[1].split(","), sys.argv[2:]
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("scouting/multicast/enabled", "false")
    # Connect only: no listener (a peer listens on every interface by default) and no
    # gossip, so the test stays on the loopback endpoint it was given.
    conf.insert_json5("listen/endpoints", "[]")
    conf.insert_json5("scouting/gossip/enabled", "false")
    conf.insert_json5("connect/endpoints", json.dumps(endpoints))
    with zenoh.open(conf) as session:
        out = {key: ask(session, key) for key in keys}
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
