#!/usr/bin/env python3
"""A mantis remote leaf in Python: `Countdown`, a wait with progress, served over Zenoh.

The protocol is docs/remote-leaves.md; this file uses eclipse-zenoh and cbor2 only, no mantis
code. The process announces the node model on `mantis/<robot>/nodes/Countdown` (a queryable
that answers with it, and a liveliness token that lives as long as the process) and serves
ticks and halts on `mantis/<robot>/nodes/Countdown/tick`.

Countdown waits `seconds` (wall time) and succeeds; while it runs every reply carries the
progress in `remaining_s`; at the end `message` says how long it waited. A halt cancels the
run and prints `cancelled run RUN of LABEL with S s left` on stdout.
"""

import argparse
import json
import math
import os
import sys
import threading
import time

import cbor2
import zenoh

PROTOCOL_VERSION = 1


def model(args):
    """The node model, as every process announces it (fields of docs/remote-leaves.md)."""
    return {
        "v": PROTOCOL_VERSION,
        "id": args.id,
        "kind": "action",
        "description": "waits `seconds` and reports the time left in `remaining_s`",
        "process": f"python_skill/skill.py pid {os.getpid()}",
        "timeout_s": args.timeout_s,
        "poll_ms": args.poll_ms,
        "ports": [
            {"name": "seconds", "direction": "input", "type": "double", "default": "1.0",
             "description": "how long to wait, seconds (0 or more)"},
            {"name": "label", "direction": "input", "type": "string", "default": "countdown",
             "description": "named in the message and when cancelled"},
            {"name": "remaining_s", "direction": "output", "type": "double",
             "description": "seconds left, on every reply"},
            {"name": "message", "direction": "output", "type": "string",
             "description": "what happened, at the end"},
        ],
    }


def say(text):
    print(text, flush=True)


class Countdown:
    """The runs in progress, by run id."""

    def __init__(self):
        self.lock = threading.Lock()
        self.runs = {}
        # Runs whose tick 0 is not answered yet (with --slow-first-reply).
        self.unanswered = set()

    def tick(self, request):
        run = request["run"]
        with self.lock:
            state = self.runs.get(run)
            if state is None:
                if request.get("tick", 0) != 0:
                    return failure(run, f"run {run} is unknown here (was this process restarted?)")
                inputs = request.get("inputs", {})
                seconds = inputs.get("seconds", 1.0)
                label = inputs.get("label", "countdown")
                if not isinstance(seconds, (int, float)) or not math.isfinite(seconds) \
                        or seconds < 0:
                    return failure(run, f"seconds is {seconds!r}; give a number, 0 or more")
                state = {"start": time.monotonic(), "seconds": float(seconds), "label": label}
                self.runs[run] = state
                say(f"started run {run} of {label}: {seconds} s")
            elapsed = time.monotonic() - state["start"]
            left = max(0.0, state["seconds"] - elapsed)
            if left > 0.0:
                return reply(run, "running", {"remaining_s": left})
            del self.runs[run]
        say(f"finished run {run} of {state['label']}")
        message = f"{state['label']}: waited {elapsed:.2f} s"
        return reply(run, "success", {"remaining_s": 0.0, "message": message})

    def halt(self, request):
        run = request["run"]
        # The executive sends a halt only after the reply to the tick in flight: a run not
        # known here was halted before its first tick, and is acknowledged all the same.
        with self.lock:
            if run in self.unanswered:
                say(f"halt of run {run} came before the reply to its tick 0")
            state = self.runs.pop(run, None)
        if state is not None:
            left = max(0.0, state["seconds"] - (time.monotonic() - state["start"]))
            say(f"cancelled run {run} of {state['label']} with {left:.2f} s left")
        return reply(run, "halted", {})


def reply(run, status, outputs, reason=None):
    return {"v": PROTOCOL_VERSION, "run": run, "status": status, "outputs": outputs,
            "reason": reason}


def failure(run, reason):
    return reply(run, "failure", {}, reason)


def serve(session, args):
    key = f"mantis/{args.robot}/nodes/{args.id}"
    announced = cbor2.dumps(model(args))
    countdown = Countdown()

    def on_model(query):
        query.reply(key, announced)

    def on_tick(query):
        raw = query.payload.to_bytes() if query.payload is not None else b""
        try:
            request = cbor2.loads(raw)
            if not isinstance(request, dict) or request.get("v") != PROTOCOL_VERSION:
                raise ValueError(f"expected a CBOR map with v = {PROTOCOL_VERSION}")
            op = request.get("op")
            if op == "tick":
                answer = countdown.tick(request)
            elif op == "halt":
                answer = countdown.halt(request)
            else:
                raise ValueError(f"op {op!r} (valid: tick, halt)")
        except Exception as e:  # a bad request gets an error reply, the process keeps serving
            query.reply_err(cbor2.dumps({"bad_request": True, "message": f"{key}/tick: {e}"}))
            return
        if args.malformed_replies:
            query.reply(f"{key}/tick", b"\xa1\x61v")  # BROKEN on purpose: a truncated map
            return
        if args.slow_first_reply > 0 and op == "tick" and request.get("tick") == 0:
            # The run has started; its reply comes later, as over a slow link.
            run = request["run"]
            with countdown.lock:
                countdown.unanswered.add(run)

            def answer_late():
                with countdown.lock:
                    countdown.unanswered.discard(run)
                query.reply(f"{key}/tick", cbor2.dumps(answer))

            threading.Timer(args.slow_first_reply, answer_late).start()
            return
        query.reply(f"{key}/tick", cbor2.dumps(answer))

    keep = [
        session.declare_queryable(key, on_model),
        session.declare_queryable(f"{key}/tick", on_tick),
        session.liveliness().declare_token(key),
    ]
    session.put(key, announced)
    return keep


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--listen", action="append", default=[], metavar="ENDPOINT")
    p.add_argument("--connect", action="append", default=[], metavar="ENDPOINT")
    p.add_argument("--robot", default="cosero", help="key expressions under mantis/<robot>/")
    p.add_argument("--id", default="Countdown", help="the node ID to serve (default Countdown)")
    p.add_argument("--timeout-s", type=float, default=2.0,
                   help="announced reply timeout, seconds (default 2)")
    p.add_argument("--poll-ms", type=float, default=20.0,
                   help="announced pause between ticks while running (default 20 ms)")
    p.add_argument("--print-model", action="store_true",
                   help="print the model as JSON (for `mantis check --remote-models`) and exit")
    p.add_argument("--malformed-replies", action="store_true",
                   help="BROKEN on purpose: answer every tick with a truncated CBOR map")
    p.add_argument("--slow-first-reply", type=float, default=0.0, metavar="S",
                   help="answer each run's tick 0 only after S seconds (the run starts at once), "
                        "as over a slow link; a halt arriving before that answer is reported")
    args = p.parse_args(argv)
    if not args.timeout_s > 0 or not args.poll_ms > 0:
        p.error("--timeout-s and --poll-ms must be > 0")
    if not args.slow_first_reply >= 0:
        p.error("--slow-first-reply must be 0 or more")
    return args


def main(argv):
    args = parse_args(argv)
    if args.print_model:
        print(json.dumps(model(args), indent=2))
        return 0
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("listen/endpoints", json.dumps(args.listen))
    conf.insert_json5("connect/endpoints", json.dumps(args.connect))
    with zenoh.open(conf) as session:
        _served = serve(session, args)
        say(f"python skill: serving mantis/{args.robot}/nodes/{args.id}")
        try:
            while True:
                time.sleep(1.0)
        except KeyboardInterrupt:
            return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
