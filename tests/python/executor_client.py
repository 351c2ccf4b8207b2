"""Drives mantis's execution server (`mantis exec --serve`) as any Python client would, with
eclipse-zenoh and cbor2 only, following docs/execution-server.md: a bad tree's load (its
problems with file:line:column, the server keeps serving), a good load, start, a refused
second start, halt mid-run (the final status says halted), swap to another tree that starts
and runs to SUCCESS, and bad requests (not CBOR, an unknown command, another version, an
unknown field, too many bytes) answered with error replies.

Usage: executor_client.py --connect ENDPOINT --robot ROBOT --long TREE --short TREE

Prints one line per step (`ok STEP: …`) and exits 0 when every expectation held; else prints
`FAILED STEP: …` with what came back and exits 1. Every wait is bounded.
"""

import argparse
import json
import sys
import time

import cbor2
import zenoh

V = 1
# Longest wait for one reply (a halt awaits the tree's cleanups), seconds.
REPLY_S = 30.0
# Longest wait for the server to be reachable, and for a run to reach a state, seconds.
PATIENCE_S = 30.0


class Failed(Exception):
    pass


def expect(step, condition, got):
    if not condition:
        raise Failed(f"{step}: {json.dumps(got, default=str)}")


class Client:
    def __init__(self, session, robot):
        self.session = session
        self.prefix = f"mantis/{robot}/executor"

    def ask(self, command, request):
        """(True, reply map) or (False, error payload decoded), or raises Failed on silence."""
        payload = request if isinstance(request, bytes) else cbor2.dumps(request)
        for reply in self.session.get(f"{self.prefix}/{command}", payload=payload,
                                      timeout=REPLY_S):
            if reply.ok is not None:
                return True, cbor2.loads(reply.ok.payload.to_bytes())
            raw = reply.err.payload.to_bytes()
            try:
                return False, cbor2.loads(raw)
            except Exception:
                return False, {"message": raw.decode("utf-8", "replace")}
        raise Failed(f"{command}: no reply within {REPLY_S} s")

    def command(self, command, **fields):
        answered, reply = self.ask(command, {"v": V, **fields})
        if not answered:
            raise Failed(f"{command}: an error reply: {reply}")
        expect(f"{command} version", reply.get("v") == V, reply)
        return reply

    def wait_until(self, step, pred):
        deadline = time.monotonic() + PATIENCE_S
        while time.monotonic() < deadline:
            server = self.command("status")["server"]
            if pred(server):
                return server
            time.sleep(0.05)
        raise Failed(f"{step}: not reached within {PATIENCE_S} s; last status {server}")


def say(step, text):
    print(f"ok {step}: {text}", flush=True)


def run(client, args):
    # The server is reachable once its status answers (routes appear after connecting).
    deadline = time.monotonic() + PATIENCE_S
    while True:
        try:
            status = client.command("status")
            break
        except Failed:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.1)
    say("status", status["server"]["state"])

    # A bad tree: every problem with file:line:column, and nothing else changes.
    bad = ('<root BTCPP_format="4">\n  <BehaviorTree ID="Bad">\n'
           '    <Slep msec="100"/>\n  </BehaviorTree>\n</root>\n')
    reply = client.command("load", xml=bad, name="inline_bad.xml")
    expect("bad load refused", reply["ok"] is False, reply)
    expect("bad load names file:line:column",
           any(d.startswith("inline_bad.xml:3:5: unknown node `Slep`") for d in reply["diagnostics"]),
           reply)
    say("bad load", reply["diagnostics"][0])

    # The good one, its label from the initial blackboard; the server kept serving.
    with open(args.long, encoding="utf-8") as f:
        long_xml = f.read()
    reply = client.command("load", xml=long_xml, name="long.xml",
                           blackboard={"label": "python wait"})
    expect("load", reply["ok"] and reply["server"]["state"] == "loaded"
           and reply["server"]["tree_id"] == "ServedWait", reply)
    say("load", f"{reply['server']['tree_id']} from {reply['server']['source']}")

    reply = client.command("start")
    expect("start", reply["ok"] and reply["server"]["state"] == "running", reply)
    run_id = reply["server"]["run_id"]
    say("start", f"run {run_id}")

    reply = client.command("start")
    expect("second start refused", reply["ok"] is False and "is going on" in reply["error"],
           reply)
    say("second start", reply["error"])

    client.wait_until("running with ticks",
                      lambda s: s["state"] == "running" and (s["ticks"] or 0) >= 2)
    reply = client.command("halt")
    server = reply["server"]
    expect("halt", reply["ok"] and server["state"] == "finished" and server["halted"]
           and server["status"] == "FAILURE" and server["run_id"] == run_id
           and "halted" in server["reason"], reply)
    say("halt", f"run {run_id}: {server['status']}: {server['reason']}, {server['ticks']} ticks")

    reply = client.command("halt")
    expect("halt when idle refused", reply["ok"] is False and "nothing is running" in reply["error"],
           reply)

    # Swap to the short tree, started at once; it runs to SUCCESS.
    with open(args.short, encoding="utf-8") as f:
        short_xml = f.read()
    reply = client.command("swap", xml=short_xml, name="short.xml", start=True)
    expect("swap", reply["ok"] and reply["server"]["tree_id"] == "ShortRun"
           and reply["server"]["run_id"] == run_id + 1, reply)
    server = client.wait_until("swapped run finished", lambda s: s["state"] == "finished")
    expect("swapped run succeeded", server["status"] == "SUCCESS" and not server["halted"],
           server)
    say("swap", f"run {server['run_id']} of {server['tree_id']}: {server['status']}")

    # Bad requests get error replies; the server goes on serving.
    for step, command, payload, words in [
        ("not CBOR", "start", b"\xa1\x61v", "expected a CBOR map {v: 1}"),
        ("unknown command", "launch", cbor2.dumps({"v": V}),
         "unknown command `launch` (valid: load, start, halt, status, swap)"),
        ("another version", "status", cbor2.dumps({"v": 7}), "protocol version 7"),
        ("unknown field", "load", cbor2.dumps({"v": V, "xml": short_xml, "blackbord": {}}),
         "blackbord"),
        ("too large", "load", b"\x00" * (4 * 1024 * 1024 + 1), "at most 4194304"),
    ]:
        answered, reply = client.ask(command, payload)
        expect(step, not answered and reply.get("bad_request") is True
               and words in reply.get("message", ""), reply)
        say(step, reply["message"])
    reply = client.command("status")
    expect("still serving", reply["ok"] and reply["server"]["state"] == "finished", reply)
    say("still serving", reply["server"]["state"])


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--connect", required=True)
    p.add_argument("--robot", required=True)
    p.add_argument("--long", required=True)
    p.add_argument("--short", required=True)
    args = p.parse_args(argv)
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("scouting/multicast/enabled", "false")
    # Connect only: no listener (a peer listens on every interface by default) and no
    # gossip, so the test stays on the loopback endpoint it was given.
    conf.insert_json5("listen/endpoints", "[]")
    conf.insert_json5("scouting/gossip/enabled", "false")
    conf.insert_json5("connect/endpoints", json.dumps([args.connect]))
    with zenoh.open(conf) as session:
        try:
            run(Client(session, args.robot), args)
        except Failed as e:
            print(f"FAILED {e}", flush=True)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
