"""A Python client of mantis: queries a service and subscribes to a published message.

Usage: read_messages.py ENDPOINT ROBOT

Connects to ENDPOINT (e.g. tcp/127.0.0.1:7447), asks `mantis/ROBOT/robot/camera/trigger`
for a depth frame, waits for one `mantis/ROBOT/robot/state`, and prints what it decoded as
one JSON object on stdout. Payloads are CBOR; bulk arrays arrive as byte strings.
"""

import json
import struct
import sys

import cbor2
import zenoh


def main() -> int:
    endpoint, robot = sys.argv[1], sys.argv[2]
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("scouting/multicast/enabled", "false")
    # Connect only: no listener (a peer listens on every interface by default) and no
    # gossip, so the test stays on the loopback endpoint it was given.
    conf.insert_json5("listen/endpoints", "[]")
    conf.insert_json5("scouting/gossip/enabled", "false")
    conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
    out = {}
    with zenoh.open(conf) as session:
        state_sub = session.declare_subscriber(f"mantis/{robot}/robot/state")
        frame = None
        for _attempt in range(50):
            replies = session.get(
                f"mantis/{robot}/robot/camera/trigger",
                payload=cbor2.dumps({"resolution": [4, 3]}),
                timeout=2.0,
            )
            for reply in replies:
                if reply.ok is not None:
                    frame = cbor2.loads(reply.ok.payload.to_bytes())
                else:
                    out["error"] = cbor2.loads(reply.err.payload.to_bytes())
            if frame is not None:
                break
        if frame is None:
            print(json.dumps({"error": "no frame", **out}))
            return 1
        depth = frame["depth_mm_le"]
        n = frame["width"] * frame["height"]
        out["frame"] = {
            "width": frame["width"],
            "height": frame["height"],
            "depth_is_bytes": isinstance(depth, bytes),
            "depth_mm": list(struct.unpack(f"<{n}H", depth)),
            "fx": frame["intrinsics"]["fx"],
            "sequence": frame["sequence"],
        }
        sample = state_sub.recv()
        state = cbor2.loads(sample.payload.to_bytes())
        out["state"] = {
            "key": str(sample.key_expr),
            "stamp_s": state["stamp_s"],
            "torso_lift_m": state["torso_lift_m"],
            "right_palm_m": state["right"]["ir"]["palm_m"],
        }
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
