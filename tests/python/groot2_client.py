"""A Groot2 client: speaks BehaviorTree.CPP's Groot2 protocol (groot2_protocol.h,
Groot2Publisher) to a running `mantis exec --groot2 PORT` as Groot2 does, and checks every
reply's bytes against the header's layouts. Prints what it saw as one JSON object.

pyzmq for ZeroMQ, msgpack for the blackboard; no mantis code.

Layouts (groot2_protocol.h):
- RequestHeader { uint32_t unique_id; uint8_t protocol; RequestType type; }, serialized by
  SerializeHeader as protocol (1 byte), type (1 byte), unique_id (4 bytes): 6 bytes,
  RequestHeader::size().
- ReplyHeader { RequestHeader request; TreeUniqueUUID tree_id; }: the 6 request bytes then
  the 16-byte tree_id, ReplyHeader::size() == 22; the reply repeats type and unique_id, and
  protocol is kProtocolID (2).
- RequestType: FULLTREE 'T', STATUS 'S', BLACKBOARD 'B', HOOK_INSERT 'I', HOOKS_DUMP 'D',
  TOGGLE_RECORDING 'r', GET_TRANSITIONS 't'.
- Groot2Publisher's status buffer: per node, uid (uint16_t) then status (uint8_t); IDLE is
  sent as 10 + the status it left. GET_TRANSITIONS: per transition 6 bytes of timestamp_usec,
  uint16_t node_uid, uint8_t status (9 bytes).
"""

import argparse
import json
import random
import struct
import sys
import time
import xml.etree.ElementTree as ET

import msgpack
import zmq

K_PROTOCOL_ID = 2
REQUEST_HEADER_SIZE = 6
REPLY_HEADER_SIZE = REQUEST_HEADER_SIZE + 16
NODE_STATUS = {0: "IDLE", 1: "RUNNING", 2: "SUCCESS", 3: "FAILURE", 4: "SKIPPED"}


def fail(message):
    print(json.dumps({"ok": False, "error": message}))
    sys.exit(1)


class Client:
    def __init__(self, port, timeout_ms):
        self.context = zmq.Context()
        self.endpoint = f"tcp://127.0.0.1:{port}"
        self.timeout_ms = timeout_ms
        self.socket = None
        self.tree_id = None
        self.connect()

    def connect(self):
        if self.socket is not None:
            self.socket.close(linger=0)
        self.socket = self.context.socket(zmq.REQ)
        self.socket.setsockopt(zmq.LINGER, 0)
        self.socket.setsockopt(zmq.RCVTIMEO, self.timeout_ms)
        self.socket.setsockopt(zmq.SNDTIMEO, self.timeout_ms)
        self.socket.connect(self.endpoint)

    def request(self, type_char, *parts):
        """Sends a request; the reply's frames after the header, the header checked."""
        unique_id = random.getrandbits(32)
        # SerializeHeader(RequestHeader): protocol, type, unique_id (little-endian uint32)
        header = struct.pack("<BBI", K_PROTOCOL_ID, ord(type_char), unique_id)
        assert len(header) == REQUEST_HEADER_SIZE
        try:
            self.socket.send_multipart([header, *parts])
            frames = self.socket.recv_multipart()
        except zmq.Again:
            self.connect()  # a REQ socket that timed out must be made anew
            return None
        if frames[0] == b"error":
            return ("error", [f.decode() for f in frames[1:]])
        reply = frames[0]
        if len(reply) != REPLY_HEADER_SIZE:
            fail(f"reply header of {len(reply)} bytes, expected ReplyHeader::size() {REPLY_HEADER_SIZE}")
        protocol, rtype, rid = struct.unpack("<BBI", reply[:REQUEST_HEADER_SIZE])
        tree_id = reply[REQUEST_HEADER_SIZE:]
        if protocol != K_PROTOCOL_ID or rtype != ord(type_char) or rid != unique_id:
            fail(f"reply header {reply[:6].hex()} does not repeat the request {header.hex()}")
        # CreateRandomUUID: version 0100xxxx in byte 6, variant 10xxxxxx in byte 8
        if tree_id[6] & 0xF0 != 0x40 or tree_id[8] & 0xC0 != 0x80:
            fail(f"tree_id {tree_id.hex()} is not a version-4 UUID")
        if self.tree_id is None:
            self.tree_id = tree_id
        elif self.tree_id != tree_id:
            fail("tree_id changed during one run")
        return ("ok", frames[1:])


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--port", type=int, required=True)
    parser.add_argument("--connect-limit-s", type=float, default=20.0)
    args = parser.parse_args()

    client = Client(args.port, timeout_ms=1000)
    subscriber = client.context.socket(zmq.SUB)  # Groot2 listens for breakpoints here
    subscriber.setsockopt(zmq.LINGER, 0)
    subscriber.setsockopt(zmq.SUBSCRIBE, b"")
    subscriber.connect(f"tcp://127.0.0.1:{args.port + 1}")

    deadline = time.monotonic() + args.connect_limit_s
    tree = None
    while time.monotonic() < deadline:
        tree = client.request("T")
        if tree is not None:
            break
        time.sleep(0.05)
    if tree is None:
        fail(f"no FULLTREE reply within {args.connect_limit_s} s")
    kind, frames = tree
    if kind != "ok" or len(frames) != 1:
        fail(f"FULLTREE: {tree}")
    root = ET.fromstring(frames[0].decode())
    nodes = {}
    for block in root.findall("BehaviorTree"):
        for elem in block.iter():
            if elem is block:
                continue
            uid = int(elem.attrib["_uid"])
            nodes[uid] = elem.attrib.get("name") or elem.attrib.get("ID")
    blackboards = [b.attrib["ID"] if b.attrib.get("_fullpath", "") == "" else b.attrib["_fullpath"]
                   for b in root.findall("BehaviorTree")]
    models = [m.attrib["ID"] for m in root.find("TreeNodesModel")]
    wait_uid = next(uid for uid, name in nodes.items() if name == "wait")

    kind, frames = client.request("r", b"start")
    if kind != "ok" or len(frames) != 1:
        fail(f"TOGGLE_RECORDING start: {frames}")
    recording_start_us = int(frames[0].decode())
    if abs(recording_start_us / 1e6 - time.time()) > 60:
        fail(f"TOGGLE_RECORDING start replied {recording_start_us} µs, not the wall clock")

    dumped = client.request("D")
    hook = client.request("I", json.dumps({"uid": wait_uid, "position": 0}).encode())
    bad = None
    try:
        client.socket.send_multipart([b"\x02S"])  # a 2-byte header
        bad = [f.decode() for f in client.socket.recv_multipart()]
    except zmq.Again:
        client.connect()
    other_protocol = None
    try:
        # A whole header with another protocol than kProtocolID.
        client.socket.send_multipart([struct.pack("<BBI", K_PROTOCOL_ID + 1, ord("S"), 7)])
        other_protocol = [f.decode() for f in client.socket.recv_multipart()]
    except zmq.Again:
        client.connect()

    seen_wait = set()
    counts = []
    transitions = []
    status_len_ok = True
    end = time.monotonic() + 10
    while time.monotonic() < end:
        reply = client.request("S")
        if reply is None:
            break  # the run ended and its server closed
        kind, frames = reply
        buffer = frames[0]
        if len(buffer) != 3 * len(nodes):
            status_len_ok = False
        statuses = {}
        for off in range(0, len(buffer), 3):
            uid, status = struct.unpack_from("<HB", buffer, off)
            statuses[uid] = status
        if set(statuses) != set(nodes):
            fail(f"STATUS uids {sorted(statuses)} differ from the XML's {sorted(nodes)}")
        seen_wait.add(statuses[wait_uid])

        reply = client.request("B", ";".join(blackboards).encode())
        if reply is None:
            break
        dump = msgpack.unpackb(reply[1][0], raw=False)
        main_board = dump.get(blackboards[0], {})
        if "count" in main_board:
            counts.append(main_board["count"])
        step_board = dump.get("Step", {})

        reply = client.request("t")
        if reply is None:
            break
        data = reply[1][0]
        if len(data) % 9:
            fail(f"GET_TRANSITIONS sent {len(data)} bytes, not a multiple of 9")
        for off in range(0, len(data), 9):
            stamp = int.from_bytes(data[off:off + 6], "little")
            uid, status = struct.unpack_from("<HB", data, off + 6)
            transitions.append((stamp, uid, status))
        time.sleep(0.03)

    print(json.dumps({
        "ok": True,
        "nodes": len(nodes),
        "node_names": sorted(n for n in nodes.values() if n),
        "blackboards": blackboards,
        "models": models,
        "wait_statuses": sorted(NODE_STATUS.get(s, str(s)) for s in seen_wait if s < 10)
                         + sorted(f"IDLE_FROM_{NODE_STATUS[s - 10]}" for s in seen_wait if s >= 10),
        "status_len_ok": status_len_ok,
        "counts": counts,
        "step_board_keys": sorted(step_board) if counts else [],
        "transitions": len(transitions),
        "wait_transitions": sorted({NODE_STATUS.get(s, f"IDLE_FROM_{NODE_STATUS.get(s - 10)}")
                                    for _, uid, s in transitions if uid == wait_uid}),
        "transition_uids_known": all(uid in nodes for _, uid, _ in transitions),
        "transition_stamps_increase": all(a[0] <= b[0] for a, b in zip(transitions, transitions[1:])),
        "hooks_dump": dumped[1][0].decode() if dumped and dumped[0] == "ok" else None,
        "hook_insert": list(hook) if hook else None,
        "wrong_header": bad,
        "wrong_protocol": other_protocol,
    }))


if __name__ == "__main__":
    main()
