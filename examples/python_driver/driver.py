"""A kinematic robot driver for mantis, in Python with eclipse-zenoh and cbor2 only.

Serves the robot interface of docs/robot-interface.md under mantis/<robot>/robot/: the state
(published and queried), the commands (each reply after its motion's duration in wall time),
preemption by cmd/stop or a newer command, the watchdog on the executive's heartbeat and
liveliness token, and a liveliness token on every key it serves. The robot is Cosero-like and
purely kinematic: an omnidirectional base, a torso lift and yaw, a pan-tilt head and two arms
whose grippers move on straight lines; the floor (z = 0) is the only thing its IR sensors see.
It has no camera.

Usage: python driver.py [--listen ENDPOINT | --connect ENDPOINT] [--robot NAME] [options]
(python driver.py --help lists them).
"""

import argparse
import json
import math
import sys
import threading
import time

import cbor2
import zenoh

# Limits, as the refusals name them (units in the field names).
BASE_SPEED_MPS = 0.6
BASE_TURN_RADPS = 1.0
BASE_MOVE_M = 30.0
LIFT_M = (0.0, 0.9)
LIFT_SPEED_MPS = 0.15
TORSO_YAW_RAD = (-math.pi / 2, math.pi / 2)
TORSO_TURN_RADPS = 0.8
PAN_RAD = (-math.pi / 2, math.pi / 2)
TILT_RAD = (-0.5, 1.3)
HEAD_RADPS = 1.5
ARM_SPEED_MPS = 0.5
WRIST_RADPS = 1.5
ARM_REACH_M = (0.15, 0.63)
ARM_MIN_HEIGHT_M = 0.02
GRIPPER_WIDTH_M = (0.0, 0.12)
GRIPPER_SPEED_MPS = 0.1
IR_RANGE_M = 0.3

# Geometry: shoulders at y = ±0.20 m, 0.45 m above the torso lift; the grasp frame's finger
# tips 0.03 m ahead and 0.025 m below its origin, the palm 0.04 m behind it.
SHOULDER_Y_M = 0.20
SHOULDER_OVER_LIFT_M = 0.45
TIP_DOWN_ORIGIN = (0.03, 0.0, -0.025)
TIP_FORWARD_ORIGIN = (0.04, 0.0, 0.0)
PALM_ORIGIN = (-0.04, 0.0, 0.0)

COMMANDS = ("base", "torso", "head", "arm", "gripper", "compliance", "stop", "pour")


class BadRequest(Exception):
    """A request that is not a valid message of its key."""


# --- quaternions [x, y, z, w] ---------------------------------------------------------------


def q_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return [
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ]


def q_normalised(q):
    n = math.sqrt(sum(c * c for c in q))
    return [c / n for c in q] if n > 1e-12 else [0.0, 0.0, 0.0, 1.0]


def q_rotate(q, v):
    x, y, z, w = q
    vx, vy, vz = v
    # v + 2w(u × v) + 2u × (u × v), u = (x, y, z)
    cx, cy, cz = y * vz - z * vy, z * vx - x * vz, x * vy - y * vx
    ccx, ccy, ccz = y * cz - z * cy, z * cx - x * cz, x * cy - y * cx
    return [vx + 2 * (w * cx + ccx), vy + 2 * (w * cy + ccy), vz + 2 * (w * cz + ccz)]


def q_yaw(yaw):
    return [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]


def q_slerp(a, b, s):
    dot = sum(x * y for x, y in zip(a, b))
    if dot < 0:
        b, dot = [-c for c in b], -dot
    if dot > 0.9995:
        return q_normalised([x + s * (y - x) for x, y in zip(a, b)])
    theta = math.acos(min(1.0, dot))
    wa, wb = math.sin((1 - s) * theta) / math.sin(theta), math.sin(s * theta) / math.sin(theta)
    return [wa * x + wb * y for x, y in zip(a, b)]


def q_angle(a, b):
    dot = abs(sum(x * y for x, y in zip(q_normalised(a), q_normalised(b))))
    return 2 * math.acos(min(1.0, dot))


def wrap(angle):
    return math.atan2(math.sin(angle), math.cos(angle))


# --- the robot ------------------------------------------------------------------------------


def home_arm(side, lift_m):
    return {
        "ee_pose": {
            "position": [0.2, side * 0.26, lift_m + SHOULDER_OVER_LIFT_M - 0.30],
            "orientation": [0.0, 0.0, 0.0, 1.0],
        },
        "shoulder_base_m": [0.0, side * SHOULDER_Y_M, lift_m + SHOULDER_OVER_LIFT_M],
        "gripper_width_m": 0.08,
        "holding": False,
        "ir": {"tip_down_m": IR_RANGE_M, "tip_forward_m": IR_RANGE_M, "palm_m": IR_RANGE_M},
        "compliant": [False, False, False],
        "compliance_displacement_m": [0.0, 0.0, 0.0],
    }


def initial_state():
    lift = 0.4
    return {
        "stamp_s": 0.0,
        "t_map_base": {"x_m": 0.0, "y_m": 0.0, "yaw_rad": 0.0},
        "torso_lift_m": lift,
        "torso_yaw_rad": 0.0,
        "head_pan_rad": 0.0,
        "head_tilt_rad": 0.0,
        "right": home_arm(-1.0, lift),
        "left": home_arm(1.0, lift),
    }


def copy_state(state):
    return json.loads(json.dumps(state))


def shoulder(state, arm):
    side = -1.0 if arm == "right" else 1.0
    yaw = state["torso_yaw_rad"]
    y = side * SHOULDER_Y_M
    return [-math.sin(yaw) * y, math.cos(yaw) * y, state["torso_lift_m"] + SHOULDER_OVER_LIFT_M]


def ray_to_floor(pose, origin, direction):
    """Distance along a ray of the grasp frame to the floor (z = 0), clipped to the IR range."""
    q = pose["orientation"]
    o = [p + d for p, d in zip(pose["position"], q_rotate(q, origin))]
    d = q_rotate(q, direction)
    if d[2] >= -1e-6:
        return IR_RANGE_M
    return max(0.0, min(IR_RANGE_M, o[2] / -d[2]))


def ir_readings(pose):
    return {
        "tip_down_m": ray_to_floor(pose, TIP_DOWN_ORIGIN, (0.0, 0.0, -1.0)),
        "tip_forward_m": ray_to_floor(pose, TIP_FORWARD_ORIGIN, (1.0, 0.0, 0.0)),
        "palm_m": ray_to_floor(pose, PALM_ORIGIN, (1.0, 0.0, 0.0)),
    }


def within(name, value, lo, hi, unit):
    if not isinstance(value, (int, float)) or not math.isfinite(value) or not lo <= value <= hi:
        return f"{name} {value} {unit} is outside the limit [{lo:.3f}, {hi:.3f}] {unit}"
    return None


def number(message, field):
    value = message.get(field) if isinstance(message, dict) else None
    if value is None:
        raise BadRequest(f"missing field `{field}`")
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        raise BadRequest(f"field `{field}` must be a number, got {value!r}")
    return float(value)


def arm_name(message):
    arm = message.get("arm") if isinstance(message, dict) else None
    if arm not in ("right", "left"):
        raise BadRequest(f"field `arm` must be \"right\" or \"left\", got {arm!r}")
    return arm


class Motion:
    """One running command: `at(s)` gives the state at the fraction s of its duration."""

    def __init__(self, query, duration_s, at, guards=(), arm=None):
        self.query = query
        self.duration_s = max(duration_s, 0.0)
        self.at = at
        self.guards = guards
        # The latest readings of each guard: it fires on the mean of its last `samples`.
        self.windows = [[] for _ in guards]
        self.arm = arm
        self.started = time.monotonic()


class Robot:
    """The kinematic robot, its single running command and its watchdog."""

    def __init__(self, args):
        self.args = args
        self.lock = threading.Lock()
        self.state = initial_state()
        self.motion = None
        self.started = time.monotonic()
        self.armed = False
        self.last_heartbeat = 0.0
        self.key = None  # set by serve()

    # Each plan_* checks a command and returns a Motion, or (outcome, duration_s) at once.

    def plan_base(self, query, cmd, state):
        target = cmd.get("target") if isinstance(cmd, dict) else None
        if not isinstance(target, dict) or len(target) != 1:
            raise BadRequest("field `target` must be {\"absolute\": Pose2} or {\"relative\": Pose2}")
        (kind, pose), = target.items()
        if kind not in ("absolute", "relative"):
            raise BadRequest(f"unknown base target `{kind}`; expected absolute or relative")
        goal = [number(pose, "x_m"), number(pose, "y_m"), number(pose, "yaw_rad")]
        speed = BASE_SPEED_MPS if cmd.get("max_speed_mps") is None else number(cmd, "max_speed_mps")
        refusal = within("base max_speed_mps", speed, 1e-6, BASE_SPEED_MPS, "m/s")
        start = state["t_map_base"]
        x0, y0, yaw0 = start["x_m"], start["y_m"], start["yaw_rad"]
        if kind == "relative":
            c, s = math.cos(yaw0), math.sin(yaw0)
            goal = [x0 + c * goal[0] - s * goal[1], y0 + s * goal[0] + c * goal[1], yaw0 + goal[2]]
        dist = math.hypot(goal[0] - x0, goal[1] - y0)
        refusal = refusal or within("base move distance", dist, 0.0, BASE_MOVE_M, "m")
        if refusal:
            return {"refused": {"limit": refusal}}, 0.0
        dyaw = wrap(goal[2] - yaw0)

        def at(s, robot):
            robot["t_map_base"] = {
                "x_m": x0 + s * (goal[0] - x0),
                "y_m": y0 + s * (goal[1] - y0),
                "yaw_rad": wrap(yaw0 + s * dyaw),
            }

        return Motion(query, max(dist / speed, abs(dyaw) / BASE_TURN_RADPS), at)

    def plan_torso(self, query, cmd, state):
        lift0, yaw0 = state["torso_lift_m"], state["torso_yaw_rad"]
        lift = lift0 if cmd.get("lift_m") is None else number(cmd, "lift_m")
        yaw = yaw0 if cmd.get("yaw_rad") is None else number(cmd, "yaw_rad")
        refusal = within("torso lift_m", lift, *LIFT_M, "m") or within(
            "torso yaw_rad", yaw, *TORSO_YAW_RAD, "rad"
        )
        if refusal:
            return {"refused": {"limit": refusal}}, 0.0
        arms0 = {a: copy_state(state[a]) for a in ("right", "left")}

        def at(s, robot):
            dlift, dyaw = s * (lift - lift0), s * (yaw - yaw0)
            robot["torso_lift_m"], robot["torso_yaw_rad"] = lift0 + dlift, yaw0 + dyaw
            turn = q_yaw(dyaw)
            for a in ("right", "left"):
                p = q_rotate(turn, arms0[a]["ee_pose"]["position"])
                robot[a]["ee_pose"] = {
                    "position": [p[0], p[1], p[2] + dlift],
                    "orientation": q_mul(turn, arms0[a]["ee_pose"]["orientation"]),
                }
                robot[a]["shoulder_base_m"] = shoulder(robot, a)

        duration = max(abs(lift - lift0) / LIFT_SPEED_MPS, abs(yaw - yaw0) / TORSO_TURN_RADPS)
        return Motion(query, duration, at)

    def plan_head(self, query, cmd, state):
        pan, tilt = number(cmd, "pan_rad"), number(cmd, "tilt_rad")
        refusal = within("head pan_rad", pan, *PAN_RAD, "rad") or within(
            "head tilt_rad", tilt, *TILT_RAD, "rad"
        )
        if refusal:
            return {"refused": {"limit": refusal}}, 0.0
        pan0, tilt0 = state["head_pan_rad"], state["head_tilt_rad"]

        def at(s, robot):
            robot["head_pan_rad"] = pan0 + s * (pan - pan0)
            robot["head_tilt_rad"] = tilt0 + s * (tilt - tilt0)

        return Motion(query, max(abs(pan - pan0), abs(tilt - tilt0)) / HEAD_RADPS, at)

    def plan_arm(self, query, cmd, state):
        arm = arm_name(cmd)
        target = cmd.get("target")
        if not isinstance(target, dict):
            raise BadRequest("field `target` must be a Pose {position, orientation}")
        p1 = [float(v) for v in target.get("position", [])]
        q1 = [float(v) for v in target.get("orientation", [])]
        if len(p1) != 3 or len(q1) != 4:
            raise BadRequest("target `position` needs 3 numbers and `orientation` 4 (x, y, z, w)")
        speed = number(cmd, "speed_mps")
        guards = []
        for g in cmd.get("guards") or []:
            sensor = g.get("sensor") if isinstance(g, dict) else None
            if sensor not in ("tip_down", "tip_forward", "palm"):
                raise BadRequest(f"guard sensor must be tip_down, tip_forward or palm: {g!r}")
            samples = g.get("samples", 1)
            if not isinstance(samples, int) or isinstance(samples, bool):
                raise BadRequest(f"guard `samples` must be an integer: {g!r}")
            guards.append((sensor, number(g, "below_m"), samples))
        refusal = within("arm speed_mps", speed, 1e-6, ARM_SPEED_MPS, "m/s")
        for sensor, below, samples in guards:
            refusal = refusal or within(f"guard {sensor} below_m", below, 0.0, IR_RANGE_M, "m")
            refusal = refusal or within(f"guard {sensor} samples", samples, 1, 32, "")
        if not all(math.isfinite(v) for v in p1 + q1):
            refusal = refusal or "arm target pose must be finite"
        reach = math.dist(p1, shoulder(state, arm)) if not refusal else 0.0
        refusal = refusal or within(
            f"{arm} arm reach (target distance from the shoulder)", reach, *ARM_REACH_M, "m"
        )
        if not refusal and p1[2] < ARM_MIN_HEIGHT_M:
            refusal = f"arm target height {p1[2]:.3f} m is below the limit 0.02 m above the floor"
        if refusal:
            return {"refused": {"limit": refusal}}, 0.0
        q1 = q_normalised(q1)
        p0 = list(state[arm]["ee_pose"]["position"])
        q0 = list(state[arm]["ee_pose"]["orientation"])
        duration = max(math.dist(p0, p1) / speed, q_angle(q0, q1) / WRIST_RADPS)

        def at(s, robot):
            robot[arm]["ee_pose"] = {
                "position": [a + s * (b - a) for a, b in zip(p0, p1)],
                "orientation": q_slerp(q0, q1, s),
            }

        return Motion(query, duration, at, guards, arm)

    def plan_gripper(self, query, cmd, state):
        arm = arm_name(cmd)
        action = cmd.get("action")
        if action == "close":
            width = 0.0
        elif isinstance(action, dict) and "open" in action:
            width = number(action["open"], "width_m")
            refusal = within("gripper width_m", width, *GRIPPER_WIDTH_M, "m")
            if refusal:
                return {"refused": {"limit": refusal}}, 0.0
        else:
            raise BadRequest(f"field `action` must be \"close\" or {{\"open\": {{\"width_m\"}}}}: {action!r}")
        w0 = state[arm]["gripper_width_m"]

        def at(s, robot):
            robot[arm]["gripper_width_m"] = w0 + s * (width - w0)
            robot[arm]["holding"] = False  # nothing to hold: the fingers close on air

        return Motion(query, abs(width - w0) / GRIPPER_SPEED_MPS, at)

    def plan_compliance(self, query, cmd, state):
        arm = arm_name(cmd)
        axes = cmd.get("axes")
        if not (isinstance(axes, list) and len(axes) == 3 and all(isinstance(a, bool) for a in axes)):
            raise BadRequest(f"field `axes` must be three booleans (x, y, z): {axes!r}")

        def at(s, robot):
            robot[arm]["compliant"] = list(axes)

        return Motion(query, 0.0, at)

    def plan_pour(self, query, cmd, state):
        arm = arm_name(cmd)
        number(cmd, "tilt_rad")
        return {"refused": {"limit": f"pour needs a container in the {arm} gripper"}}, 0.0

    # --- running commands --------------------------------------------------------------------

    def now_s(self):
        return time.monotonic() - self.started

    def snapshot(self):
        """The state now (with the IR readings and the stamp), under the lock."""
        self.state["stamp_s"] = self.now_s()
        for a in ("right", "left"):
            self.state[a]["ir"] = ir_readings(self.state[a]["ee_pose"])
        return copy_state(self.state)

    def end_motion(self, outcome):
        """Ends the running command with `outcome` and replies to it; under the lock."""
        motion, self.motion = self.motion, None
        if motion is None:
            return
        moved_s = min(time.monotonic() - motion.started, motion.duration_s)
        reply(motion.query, {"outcome": outcome, "duration_s": moved_s, "state": self.snapshot()})

    def command(self, name, query, cmd):
        """Handles one command request (from a Zenoh callback)."""
        with self.lock:
            if name == "stop":
                if not self.args.ignore_stop:
                    self.end_motion({"stopped": {"by": "stop_command"}})
                reply(query, {"outcome": "reached", "duration_s": 0.0, "state": self.snapshot()})
                return
            self.end_motion({"stopped": {"by": "newer_command"}})
            planned = getattr(self, f"plan_{name}")(query, cmd, self.snapshot())
            if isinstance(planned, Motion):
                self.motion = planned
                self.step()
            else:
                outcome, duration_s = planned
                reply(query, {"outcome": outcome, "duration_s": duration_s, "state": self.snapshot()})

    def step(self):
        """Advances the running command to now; under the lock."""
        motion = self.motion
        if motion is None:
            return
        elapsed = time.monotonic() - motion.started
        s = 1.0 if motion.duration_s <= 0 else min(1.0, elapsed / motion.duration_s)
        motion.at(s, self.state)
        if motion.guards:
            ir = ir_readings(self.state[motion.arm]["ee_pose"])
            for (sensor, below, samples), window in zip(motion.guards, motion.windows):
                window.append(ir[f"{sensor}_m"])
                del window[:-samples]
                reading = sum(window) / len(window)
                if len(window) == samples and reading < below:
                    self.end_motion({"guarded": {"sensor": sensor, "reading_m": reading}})
                    return
        if s >= 1.0:
            self.end_motion("reached")

    def watchdog(self):
        """Stops the running command when the armed watchdog's heartbeat is late; under the lock."""
        if self.armed and time.monotonic() - self.last_heartbeat > self.args.watchdog_ms / 1e3:
            self.armed = False
            if not self.args.ignore_watchdog:
                self.end_motion({"stopped": {"by": "heartbeat_lost"}})

    def heartbeat(self, _sample):
        with self.lock:
            self.armed = True
            self.last_heartbeat = time.monotonic()

    def executive_token(self, sample):
        if sample.kind != zenoh.SampleKind.DELETE:
            return
        with self.lock:
            if self.armed:
                self.armed = False
                if not self.args.ignore_watchdog:
                    self.end_motion({"stopped": {"by": "executive_gone"}})


def reply(query, result):
    query.reply(query.key_expr, cbor2.dumps(result))
    query.drop()


def reply_fault(query, message):
    """An error reply as mantis's services send it: {bad_request, message}."""
    query.reply_err(cbor2.dumps({"bad_request": True, "message": message}))
    query.drop()


def decode(query):
    """The request of a query; an empty payload is a request without arguments ({})."""
    payload = query.payload
    raw = payload.to_bytes() if payload is not None else b""
    if not raw:
        return {}
    try:
        return cbor2.loads(raw)
    except Exception as e:  # cbor2 raises several types for malformed input
        raise BadRequest(f"cannot decode {len(raw)} bytes as CBOR: {e}") from e


def serve(session, robot, args):
    prefix = f"mantis/{args.robot}"
    keep = []

    def on_command(name):
        def handle(query):
            try:
                cmd = decode(query)
                if not isinstance(cmd, dict):
                    raise BadRequest(f"a {name} command is a CBOR map, got {type(cmd).__name__}")
                robot.command(name, query, cmd)
            except BadRequest as e:
                reply_fault(query, f"{prefix}/robot/cmd/{name}: {e}")

        return handle

    def on_state(query):
        with robot.lock:
            reply(query, robot.snapshot())

    served = [(f"{prefix}/robot/cmd/{n}", on_command(n)) for n in COMMANDS]
    served.append((f"{prefix}/robot/state/query", on_state))
    for key, handler in served:
        keep.append(session.declare_queryable(key, handler))
        keep.append(session.liveliness().declare_token(key))
    keep.append(session.declare_subscriber(f"{prefix}/executive/heartbeat", robot.heartbeat))
    keep.append(
        session.liveliness().declare_subscriber(f"{prefix}/executive/alive", robot.executive_token)
    )
    return keep


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--listen", action="append", default=[], metavar="ENDPOINT")
    p.add_argument("--connect", action="append", default=[], metavar="ENDPOINT")
    p.add_argument("--robot", default="cosero", help="key expressions under mantis/<robot>/")
    p.add_argument("--state-hz", type=float, default=60.0, help="state rate (default 60 Hz)")
    p.add_argument("--watchdog-ms", type=float, default=100.0, help="watchdog timeout")
    p.add_argument("--ignore-stop", action="store_true",
                   help="BROKEN on purpose: reply to cmd/stop without stopping anything")
    p.add_argument("--ignore-watchdog", action="store_true",
                   help="BROKEN on purpose: keep moving when the executive is gone")
    args = p.parse_args(argv)
    if not args.state_hz > 0 or not args.watchdog_ms > 0:
        p.error("--state-hz and --watchdog-ms must be > 0")
    return args


def main(argv):
    args = parse_args(argv)
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("listen/endpoints", json.dumps(args.listen))
    conf.insert_json5("connect/endpoints", json.dumps(args.connect))
    robot = Robot(args)
    with zenoh.open(conf) as session:
        publisher = session.declare_publisher(f"mantis/{args.robot}/robot/state")
        _served = serve(session, robot, args)
        print(f"python driver: serving mantis/{args.robot}/robot/", file=sys.stderr, flush=True)
        period = 1.0 / args.state_hz
        tick = 0.005
        next_publish = time.monotonic()
        try:
            while True:
                with robot.lock:
                    robot.step()
                    robot.watchdog()
                    due = time.monotonic() >= next_publish
                    state = robot.snapshot() if due else None
                if state is not None:
                    publisher.put(cbor2.dumps(state))
                    next_publish += period
                    if next_publish < time.monotonic():
                        next_publish = time.monotonic() + period
                time.sleep(tick)
        except KeyboardInterrupt:
            return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
