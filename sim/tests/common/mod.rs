//! Scenario text and helpers shared by the sim's integration tests.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use interfaces::{
    Arm, ArmCommand, CommandResult, GripperAction, GripperCommand, Guard, OrientationChange, Pose,
};
use sim::{Scenario, Simulation};

/// The `[scenario]` header with time frozen between commands and no localisation error.
pub const HEADER: &str = r#"
[scenario]
name = "test"
tree = "tree.xml"
time_limit_s = 60
[sim]
speed = 0.0
localisation_error_m = 0.0
localisation_error_deg = 0.0
"#;

/// A table whose near edge is 0.45 m in front of the robot, top at 0.75 m.
pub const TABLE: &str = r#"
[[furniture]]
name = "table"
kind = "table"
center_m = [0.8, 0.0]
size_m = [0.7, 1.2]
height_m = 0.75
"#;

/// Builds a simulation from the header plus `body`.
pub fn sim(body: &str) -> Simulation {
    let text = format!("{HEADER}{body}");
    let scenario = Scenario::parse(&text).unwrap_or_else(|e| panic!("{e}"));
    Simulation::new(&scenario, 1).unwrap_or_else(|e| panic!("{e}"))
}

/// A simulation of [`TABLE`] plus `objects`, the torso lowered for the table top.
pub fn with_table(objects: &str) -> Simulation {
    let mut sim = self::sim(&format!("{TABLE}{objects}"));
    torso_for(&mut sim, 0.805);
    sim
}

/// A horizontal gripper pose in the base frame with the given yaw.
pub fn level(x: f64, y: f64, z: f64, yaw_rad: f64) -> Pose {
    Pose::from_xyz_rpy([x, y, z], 0.0, 0.0, yaw_rad)
}

/// A linear arm move.
pub fn arm_to(sim: &mut Simulation, arm: Arm, target: Pose, guards: Vec<Guard>) -> CommandResult {
    sim.arm(&ArmCommand {
        arm,
        target,
        speed_mps: 0.2,
        yaw: OrientationChange::AlongLine,
        pitch: OrientationChange::AtStart,
        guards,
    })
}

/// Opens a gripper to `width_m`.
pub fn open(sim: &mut Simulation, arm: Arm, width_m: f64) -> CommandResult {
    sim.gripper(&GripperCommand {
        arm,
        action: GripperAction::Open { width_m },
    })
}

/// Closes a gripper.
pub fn close(sim: &mut Simulation, arm: Arm) -> CommandResult {
    sim.gripper(&GripperCommand {
        arm,
        action: GripperAction::Close,
    })
}

/// A side grasp of an object centred at base-frame `(x, y)` whose support is at `support_z`:
/// pre-grasp 0.1 m behind along +x, gripper 0.055 m above the support, open, approach, close.
pub fn side_grasp(
    sim: &mut Simulation,
    arm: Arm,
    x: f64,
    y: f64,
    support_z: f64,
) -> (CommandResult, CommandResult) {
    let z = support_z + 0.055;
    open(sim, arm, 0.11);
    let up = arm_to(sim, arm, level(0.25, y, z, 0.0), vec![]);
    assert!(up.outcome.is_reached(), "raise: {}", up.outcome);
    let pre = arm_to(sim, arm, level(x - 0.12, y, z, 0.0), vec![]);
    assert!(pre.outcome.is_reached(), "pre-grasp: {}", pre.outcome);
    let approach = arm_to(sim, arm, level(x, y, z, 0.0), vec![]);
    let closed = close(sim, arm);
    (approach, closed)
}

/// Opens the right hand and moves it level 0.04 m above the table top along y = −0.2 m, from
/// x = 0.25 m through 0.45 m to 0.58 m: a low push of what stands at x ≈ 0.6 m. The last move's
/// result.
pub fn push_low(sim: &mut Simulation) -> CommandResult {
    open(sim, Arm::Right, 0.11);
    for x in [0.25, 0.45] {
        arm_to(sim, Arm::Right, level(x, -0.2, 0.79, 0.0), vec![]);
    }
    arm_to(sim, Arm::Right, level(0.58, -0.2, 0.79, 0.0), vec![])
}

/// Lowers the torso so the shoulders are 0.05 m above `z` (within reach of a table top).
pub fn torso_for(sim: &mut Simulation, z: f64) -> CommandResult {
    let r = sim.torso(&interfaces::TorsoCommand {
        lift_m: Some(z + 0.05 - 0.45),
        yaw_rad: None,
    });
    assert!(r.outcome.is_reached(), "torso: {}", r.outcome);
    r
}

/// Names of the world events of a kind.
pub fn events(sim: &Simulation, kind: &str) -> Vec<String> {
    sim.world
        .events
        .iter()
        .filter(|e| e.kind == kind)
        .map(|e| format!("{} {}", e.subject, e.detail))
        .collect()
}
