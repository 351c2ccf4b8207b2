//! The clauses every driver shows whatever its timing (D1–D13): the state, the commands'
//! replies, refusals, malformed requests and guarded moves.

use std::time::{Duration, Instant};

use interfaces::{
    Arm, ArmCommand, BaseCommand, BaseTarget, CommandOutcome, CommandResult, ComplianceCommand,
    GripperAction, GripperCommand, Guard, HeadCommand, IrSensor, OrientationChange, Pose, Pose2,
    RobotState, TorsoCommand, service, topics,
};

use super::clauses::Checked;
use super::probe::{Probe, QUERY_TIMEOUT, call_failure};

/// How long driver-check listens to the published state at rest.
const LISTEN: Duration = Duration::from_secs(2);
/// The lowest state rate at rest, Hz.
const MIN_RATE_AT_REST_HZ: f64 = 10.0;
/// How close a joint must come to its target, radians or metres.
const JOINT_TOLERANCE: f64 = 0.01;
/// How close the gripper must come to its target, metres.
const POSITION_TOLERANCE_M: f64 = 0.005;
/// The guarded move: threshold of the `tip_down` guard, metres, and the target's height.
const GUARD_BELOW_M: f64 = 0.10;
const GUARD_TARGET_Z_M: f64 = 0.05;

/// D1 and D2: the state published at rest, its rate and its stamps.
pub async fn published_state(probe: &Probe) -> (Checked, Checked) {
    let log = match probe.states().await {
        Ok(log) => log,
        Err(e) => return (Err(e.clone()), Err(e)),
    };
    tokio::time::sleep(LISTEN).await;
    let samples = log.samples();
    let key = probe.keys.robot_state();
    if let Some((_, Err(e))) = samples.iter().find(|(_, s)| s.is_err()) {
        let failure = format!("a state on `{key}` does not decode as RobotState: {e}");
        return (Err(failure.clone()), Err(failure));
    }
    let states: Vec<(Instant, RobotState)> = samples
        .into_iter()
        .filter_map(|(at, s)| s.ok().map(|s| (at, s)))
        .collect();
    if states.len() < 2 {
        let failure = format!(
            "{} state(s) on `{key}` in {:.1} s",
            states.len(),
            LISTEN.as_secs_f64()
        );
        return (Err(failure.clone()), Err(failure));
    }
    let rate = rate_hz(&states);
    let rate_verdict = match states.iter().find_map(|(_, s)| malformed(s)) {
        Some(problem) => Err(problem),
        None if rate >= MIN_RATE_AT_REST_HZ => Ok(format!(
            "{rate:.1} Hz over {:.1} s, every number finite, quaternions of unit length",
            LISTEN.as_secs_f64()
        )),
        None => Err(format!(
            "{rate:.1} Hz at rest, below {MIN_RATE_AT_REST_HZ} Hz"
        )),
    };
    let backwards = states.windows(2).find(|w| w[1].1.stamp_s < w[0].1.stamp_s);
    let stamp_verdict = match backwards {
        Some(w) => Err(format!(
            "stamp_s went back from {:.6} s to {:.6} s",
            w[0].1.stamp_s, w[1].1.stamp_s
        )),
        None => Ok(format!(
            "{} states, stamp_s {:.3} s to {:.3} s",
            states.len(),
            states[0].1.stamp_s,
            states[states.len() - 1].1.stamp_s
        )),
    };
    (rate_verdict, stamp_verdict)
}

/// States per second between the first and the last arrival.
pub fn rate_hz(states: &[(Instant, RobotState)]) -> f64 {
    match (states.first(), states.last()) {
        (Some((first, _)), Some((last, _))) if states.len() > 1 => {
            let span = last.duration_since(*first).as_secs_f64();
            if span > 0.0 {
                (states.len() - 1) as f64 / span
            } else {
                f64::INFINITY
            }
        }
        _ => 0.0,
    }
}

/// What is wrong with a state's numbers, if anything.
fn malformed(s: &RobotState) -> Option<String> {
    let scalars = [
        ("stamp_s", s.stamp_s),
        ("t_map_base.x_m", s.t_map_base.x_m),
        ("t_map_base.y_m", s.t_map_base.y_m),
        ("t_map_base.yaw_rad", s.t_map_base.yaw_rad),
        ("torso_lift_m", s.torso_lift_m),
        ("torso_yaw_rad", s.torso_yaw_rad),
        ("head_pan_rad", s.head_pan_rad),
        ("head_tilt_rad", s.head_tilt_rad),
    ];
    if let Some((name, v)) = scalars.iter().find(|(_, v)| !v.is_finite()) {
        return Some(format!("{name} is {v}"));
    }
    for arm in [Arm::Right, Arm::Left] {
        let a = s.arm(arm);
        if !a.ee_pose.is_finite() {
            return Some(format!("{arm}.ee_pose is not finite: {:?}", a.ee_pose));
        }
        let norm = a
            .ee_pose
            .orientation
            .iter()
            .map(|q| q * q)
            .sum::<f64>()
            .sqrt();
        if (norm - 1.0).abs() > 1e-3 {
            return Some(format!(
                "{arm}.ee_pose.orientation has length {norm:.4}, not 1"
            ));
        }
        let ir = [a.ir.tip_down_m, a.ir.tip_forward_m, a.ir.palm_m];
        if ir.iter().any(|v| !v.is_finite() || *v < 0.0) || !a.gripper_width_m.is_finite() {
            return Some(format!(
                "{arm}: IR readings {ir:?} or gripper_width_m {} not finite and ≥ 0",
                a.gripper_width_m
            ));
        }
    }
    None
}

/// D3: the state query answers a typed request and an empty get.
pub async fn state_query(probe: &Probe) -> Checked {
    let typed = probe.state().await?;
    let key = probe.keys.robot_state_query();
    let raw = service::call_raw(&probe.session, &key, Vec::new(), QUERY_TIMEOUT)
        .await
        .map_err(|e| format!("an empty get: {}", call_failure(&e)))?;
    let empty: RobotState =
        interfaces::codec::decode(&raw).map_err(|e| format!("the reply to an empty get: {e}"))?;
    Ok(format!(
        "answers `()` (stamp_s {:.3}) and an empty get (stamp_s {:.3})",
        typed.stamp_s, empty.stamp_s
    ))
}

/// D4: a liveliness token on the state query and every command key.
pub async fn liveliness(probe: &Probe) -> Checked {
    let mut keys = vec![probe.keys.robot_state_query()];
    keys.extend(
        topics::COMMANDS
            .iter()
            .map(|(suffix, _)| topics::key(&probe.keys, suffix)),
    );
    let mut missing = Vec::new();
    for key in &keys {
        if !service::is_alive(&probe.session, key, Duration::from_secs(1)).await {
            missing.push(format!("`{key}`"));
        }
    }
    if missing.is_empty() {
        Ok(format!("{} keys have a token", keys.len()))
    } else {
        Err(format!("no liveliness token on {}", missing.join(", ")))
    }
}

/// The reply must be `reached`.
fn reached(what: &str, result: &CommandResult) -> Result<(), String> {
    if !result.outcome.is_reached() {
        return Err(format!("{what}: {} instead of reached", result.outcome));
    }
    if !(result.duration_s.is_finite() && result.duration_s >= 0.0) {
        return Err(format!(
            "{what}: duration_s {} is not a finite number ≥ 0",
            result.duration_s
        ));
    }
    Ok(())
}

/// `value` is within `tolerance` of `target`.
fn near(what: &str, value: f64, target: f64, tolerance: f64) -> Result<(), String> {
    if (value - target).abs() <= tolerance {
        Ok(())
    } else {
        Err(format!(
            "{what} is {value:.4}, not {target:.4} (± {tolerance})"
        ))
    }
}

/// D5: a head command within the limits.
pub async fn head(probe: &Probe) -> Checked {
    let before = probe.state().await?;
    let pan = if (before.head_pan_rad - 0.2).abs() > 0.05 {
        0.2
    } else {
        0.0
    };
    let cmd = HeadCommand {
        pan_rad: pan,
        tilt_rad: before.head_tilt_rad,
    };
    let r = probe.command(topics::HEAD_COMMAND, &cmd).await?;
    reached("cmd/head", &r)?;
    near("head_pan_rad", r.state.head_pan_rad, pan, JOINT_TOLERANCE)?;
    near(
        "head_tilt_rad",
        r.state.head_tilt_rad,
        cmd.tilt_rad,
        JOINT_TOLERANCE,
    )?;
    Ok(format!(
        "pan {:.3} → {pan:.3} rad in {:.3} s",
        before.head_pan_rad, r.duration_s
    ))
}

/// D6: a torso lift; the grippers (in the base frame) rise and fall with it.
pub async fn torso(probe: &Probe) -> Checked {
    let before = probe.state().await?;
    let step = if before.torso_lift_m < 0.3 {
        0.05
    } else {
        -0.05
    };
    let lift = before.torso_lift_m + step;
    let r = probe
        .command(
            topics::TORSO_COMMAND,
            &TorsoCommand {
                lift_m: Some(lift),
                yaw_rad: None,
            },
        )
        .await?;
    reached("cmd/torso", &r)?;
    near("torso_lift_m", r.state.torso_lift_m, lift, JOINT_TOLERANCE)?;
    near(
        "torso_yaw_rad (absent: kept)",
        r.state.torso_yaw_rad,
        before.torso_yaw_rad,
        JOINT_TOLERANCE,
    )?;
    let z0 = before.right.ee_pose.position[2];
    near(
        "right gripper height (carried by the torso)",
        r.state.right.ee_pose.position[2],
        z0 + step,
        POSITION_TOLERANCE_M,
    )?;
    Ok(format!(
        "lift {:.3} → {lift:.3} m in {:.3} s, the grippers with it",
        before.torso_lift_m, r.duration_s
    ))
}

/// An arm command along a line at `speed_mps`, keeping the orientation.
pub fn arm_to(arm: Arm, target: Pose, speed_mps: f64, guards: Vec<Guard>) -> ArmCommand {
    ArmCommand {
        arm,
        target,
        speed_mps,
        yaw: OrientationChange::AlongLine,
        pitch: OrientationChange::AtStart,
        guards,
    }
}

/// `pose` moved by `dz_m` along z.
pub fn raised(pose: Pose, dz_m: f64) -> Pose {
    let [x, y, z] = pose.position;
    Pose {
        position: [x, y, z + dz_m],
        ..pose
    }
}

/// D7: the right gripper 5 cm up and back.
pub async fn arm(probe: &Probe) -> Checked {
    let before = probe.state().await?;
    let start = before.right.ee_pose;
    let mut detail = Vec::new();
    for (what, target) in [("up", raised(start, 0.05)), ("back down", start)] {
        let r = probe
            .command(
                topics::ARM_COMMAND,
                &arm_to(Arm::Right, target, 0.1, vec![]),
            )
            .await?;
        reached(&format!("cmd/arm {what}"), &r)?;
        let reached_at = r.state.right.ee_pose.position;
        let off = distance(reached_at, target.position);
        if off > POSITION_TOLERANCE_M {
            return Err(format!(
                "cmd/arm {what}: the gripper stands {off:.4} m from its target (± {POSITION_TOLERANCE_M})"
            ));
        }
        detail.push(format!("{what} in {:.3} s", r.duration_s));
    }
    Ok(format!("right gripper 0.05 m {}", detail.join(", ")))
}

/// Euclidean distance, metres.
pub fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// D8: the right gripper opens to 0.05 m, then to 0.08 m.
pub async fn gripper(probe: &Probe) -> Checked {
    let mut detail = Vec::new();
    for width_m in [0.05, 0.08] {
        let r = probe
            .command(
                topics::GRIPPER_COMMAND,
                &GripperCommand {
                    arm: Arm::Right,
                    action: GripperAction::Open { width_m },
                },
            )
            .await?;
        reached("cmd/gripper open", &r)?;
        near(
            "right gripper_width_m",
            r.state.right.gripper_width_m,
            width_m,
            0.002,
        )?;
        detail.push(format!("{width_m} m in {:.3} s", r.duration_s));
    }
    Ok(format!("opened to {}", detail.join(", then ")))
}

/// D9: the right arm compliant along z, then stiff again.
pub async fn compliance(probe: &Probe) -> Checked {
    for axes in [[false, false, true], [false; 3]] {
        let r = probe
            .command(
                topics::COMPLIANCE_COMMAND,
                &ComplianceCommand {
                    arm: Arm::Right,
                    axes,
                },
            )
            .await?;
        reached("cmd/compliance", &r)?;
        if r.state.right.compliant != axes {
            return Err(format!(
                "asked for compliant axes {axes:?}, the state says {:?}",
                r.state.right.compliant
            ));
        }
    }
    Ok("z set, then cleared".to_owned())
}

/// D10: the base 5 cm forward and back by relative moves (odometry).
pub async fn base(probe: &Probe) -> Checked {
    let before = probe.state().await?.t_map_base;
    let mut detail = Vec::new();
    for (what, dx) in [("forward", 0.05), ("back", -0.05)] {
        let start = probe.state().await?.t_map_base;
        let r = probe
            .command(
                topics::BASE_COMMAND,
                &BaseCommand {
                    target: BaseTarget::Relative(Pose2::new(dx, 0.0, 0.0)),
                    max_speed_mps: Some(0.1),
                },
            )
            .await?;
        reached(&format!("cmd/base {what}"), &r)?;
        let expected = start.compose(&Pose2::new(dx, 0.0, 0.0));
        let at = r.state.t_map_base;
        let off = (at.x_m - expected.x_m).hypot(at.y_m - expected.y_m);
        if off > 0.01 {
            return Err(format!(
                "cmd/base {what}: the base stands {off:.4} m from start ∘ ({dx}, 0, 0) (± 0.01)"
            ));
        }
        detail.push(format!("{what} in {:.3} s", r.duration_s));
    }
    let after = probe.state().await?.t_map_base;
    Ok(format!(
        "0.05 m {}; {:.4} m from where it started",
        detail.join(", "),
        (after.x_m - before.x_m).hypot(after.y_m - before.y_m)
    ))
}

/// D11: one command per kind outside an obvious limit; each refused with the field named,
/// taking no time, and nothing moved.
pub async fn refusals(probe: &Probe) -> Checked {
    let before = probe.state().await?;
    let cases: Vec<(&str, &str, Result<CommandResult, String>)> = vec![
        (
            "head",
            "pan_rad",
            probe
                .command(
                    topics::HEAD_COMMAND,
                    &HeadCommand {
                        pan_rad: 100.0,
                        tilt_rad: before.head_tilt_rad,
                    },
                )
                .await,
        ),
        (
            "torso",
            "lift_m",
            probe
                .command(
                    topics::TORSO_COMMAND,
                    &TorsoCommand {
                        lift_m: Some(100.0),
                        yaw_rad: None,
                    },
                )
                .await,
        ),
        (
            "arm",
            "speed_mps",
            probe
                .command(
                    topics::ARM_COMMAND,
                    &arm_to(
                        Arm::Right,
                        raised(before.right.ee_pose, 0.01),
                        100.0,
                        vec![],
                    ),
                )
                .await,
        ),
        (
            "gripper",
            "width_m",
            probe
                .command(
                    topics::GRIPPER_COMMAND,
                    &GripperCommand {
                        arm: Arm::Right,
                        action: GripperAction::Open { width_m: 10.0 },
                    },
                )
                .await,
        ),
        (
            "base",
            "max_speed_mps",
            probe
                .command(
                    topics::BASE_COMMAND,
                    &BaseCommand {
                        target: BaseTarget::Relative(Pose2::new(0.01, 0.0, 0.0)),
                        max_speed_mps: Some(100.0),
                    },
                )
                .await,
        ),
    ];
    let mut named = Vec::new();
    for (command, field, result) in cases {
        let r = result?;
        let CommandOutcome::Refused { limit } = &r.outcome else {
            return Err(format!(
                "cmd/{command} with {field} far outside any limit: {} instead of refused",
                r.outcome
            ));
        };
        if !limit.contains(field) {
            return Err(format!(
                "cmd/{command}: the refusal `{limit}` does not name the field `{field}`"
            ));
        }
        if r.duration_s != 0.0 {
            return Err(format!(
                "cmd/{command}: a refusal took duration_s {} (nothing moves: 0)",
                r.duration_s
            ));
        }
        let moved = moved_by(&before, &r.state);
        if moved > 1e-4 {
            return Err(format!(
                "cmd/{command} was refused, yet the robot moved by {moved:.4}"
            ));
        }
        named.push(format!("{command} ({field})"));
    }
    Ok(format!("refused, naming the field: {}", named.join(", ")))
}

/// The largest change of a joint or gripper position between two states, metres or radians.
pub fn moved_by(a: &RobotState, b: &RobotState) -> f64 {
    let joints = [
        (a.t_map_base.x_m, b.t_map_base.x_m),
        (a.t_map_base.y_m, b.t_map_base.y_m),
        (a.t_map_base.yaw_rad, b.t_map_base.yaw_rad),
        (a.torso_lift_m, b.torso_lift_m),
        (a.torso_yaw_rad, b.torso_yaw_rad),
        (a.head_pan_rad, b.head_pan_rad),
        (a.head_tilt_rad, b.head_tilt_rad),
        (a.right.gripper_width_m, b.right.gripper_width_m),
        (a.left.gripper_width_m, b.left.gripper_width_m),
    ];
    let hands = [
        distance(a.right.ee_pose.position, b.right.ee_pose.position),
        distance(a.left.ee_pose.position, b.left.ee_pose.position),
    ];
    joints
        .iter()
        .map(|(x, y)| (x - y).abs())
        .chain(hands)
        .fold(0.0, f64::max)
}

/// D12: requests that are not the command's message get an error reply, and the driver
/// keeps serving.
pub async fn malformed_requests(probe: &Probe) -> Checked {
    let cases: [(String, Vec<u8>, &str); 3] = [
        (
            topics::HEAD_COMMAND.key(&probe.keys),
            vec![0xff, 0x00, 0x13],
            "bytes that are not CBOR",
        ),
        (
            topics::ARM_COMMAND.key(&probe.keys),
            vec![0xa0],
            "an empty map (no fields)",
        ),
        (
            topics::GRIPPER_COMMAND.key(&probe.keys),
            interfaces::codec::encode(&"open wide").map_err(|e| e.to_string())?,
            "a string",
        ),
    ];
    for (key, payload, what) in cases {
        match service::call_raw(&probe.session, &key, payload, QUERY_TIMEOUT).await {
            Err(
                interfaces::CallError::BadRequest { .. } | interfaces::CallError::Service { .. },
            ) => {}
            Ok(_) => return Err(format!("`{key}` answered {what} as if it were a command")),
            Err(e) => {
                return Err(format!(
                    "`{key}` sent {what}: no error reply ({})",
                    call_failure(&e)
                ));
            }
        }
    }
    probe
        .state()
        .await
        .map_err(|e| format!("after the malformed requests: {e}"))?;
    Ok("error replies to non-CBOR, a map without fields and a string; still serving".to_owned())
}

/// D13: the torso down, the right gripper level and lowered towards the floor with a
/// `tip_down` guard: the move must stop `guarded` before its target. The arm and torso are
/// put back afterwards.
pub async fn guarded_move(probe: &Probe) -> Checked {
    let before = probe.state().await?;
    let result = guarded_move_from(probe).await;
    let restore = async {
        let torso = TorsoCommand {
            lift_m: Some(before.torso_lift_m),
            yaw_rad: None,
        };
        let r = probe.command(topics::TORSO_COMMAND, &torso).await?;
        reached("cmd/torso back", &r)?;
        let r = probe
            .command(
                topics::ARM_COMMAND,
                &arm_to(Arm::Right, before.right.ee_pose, 0.2, vec![]),
            )
            .await?;
        reached("cmd/arm back", &r)
    };
    let restored: Result<(), String> = restore.await;
    let detail = result?;
    restored.map_err(|e| format!("{detail}; then putting the arm back: {e}"))?;
    Ok(detail)
}

async fn guarded_move_from(probe: &Probe) -> Checked {
    let down = probe
        .command(
            topics::TORSO_COMMAND,
            &TorsoCommand {
                lift_m: Some(0.0),
                yaw_rad: None,
            },
        )
        .await?;
    reached("cmd/torso to lift 0 (before the guarded move)", &down)?;
    let hand = down.state.right.ee_pose;
    let (_, _, yaw) = hand.rpy();
    let [x, y, _] = hand.position;
    let level = Pose::from_xyz_rpy([x, y, hand.position[2]], 0.0, 0.0, yaw);
    let r = probe
        .command(topics::ARM_COMMAND, &arm_to(Arm::Right, level, 0.2, vec![]))
        .await?;
    reached(
        "cmd/arm levelling the gripper (before the guarded move)",
        &r,
    )?;
    let target = Pose::from_xyz_rpy([x, y, GUARD_TARGET_Z_M], 0.0, 0.0, yaw);
    let guard = Guard {
        sensor: IrSensor::TipDown,
        below_m: GUARD_BELOW_M,
        samples: 1,
    };
    let r = probe
        .command(
            topics::ARM_COMMAND,
            &arm_to(Arm::Right, target, 0.1, vec![guard]),
        )
        .await?;
    match r.outcome {
        CommandOutcome::Guarded { sensor, reading_m }
            if sensor == IrSensor::TipDown && reading_m < GUARD_BELOW_M =>
        {
            let z = r.state.right.ee_pose.position[2];
            if z <= GUARD_TARGET_Z_M + 1e-3 {
                return Err(format!(
                    "guarded, yet the gripper reached its target height {GUARD_TARGET_Z_M} m"
                ));
            }
            Ok(format!(
                "lowered towards z = {GUARD_TARGET_Z_M} m with tip_down below {GUARD_BELOW_M} m: \
                 guarded at {reading_m:.3} m, gripper at z = {z:.3} m"
            ))
        }
        CommandOutcome::Guarded { sensor, reading_m } => Err(format!(
            "guarded by {sensor} at {reading_m:.3} m; expected tip_down below {GUARD_BELOW_M} m"
        )),
        other => Err(format!(
            "lowered towards z = {GUARD_TARGET_Z_M} m (the floor) with a tip_down guard below \
             {GUARD_BELOW_M} m: {other} instead of guarded"
        )),
    }
}
