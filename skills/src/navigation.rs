//! Moving the body: the base, the torso, the head, an arm back home, and leaving a room.

use executive::{LeafContext, LeafError, NodeModel, Registry, RegistryError};
use interfaces::{
    Arm, ArmCommand, BaseCommand, BaseTarget, HeadCommand, OrientationChange, Pose, Pose2,
    RobotState, TorsoCommand,
};

use crate::error::require_reached;
use crate::link::RobotLink;
use crate::values::ArmChoice;

/// Registers the navigation and posture skills.
pub fn register(registry: &mut Registry) -> Result<(), RegistryError> {
    registry.register_async(
        NodeModel::action("MoveBase")
            .describe("Drive the base to a pose in the map (as localisation believes it).")
            .input::<Pose2>("goal", "target pose in the map, x;y;yaw (m, m, rad)"),
        move_base,
    )?;
    registry.register_async(
        NodeModel::action("MoveBaseRelative")
            .describe("Drive the base by a displacement in its own frame.")
            .input::<Pose2>(
                "delta",
                "displacement dx;dy;dyaw in the base frame (m, m, rad)",
            ),
        move_base_relative,
    )?;
    registry.register_async(
        NodeModel::action("SetTorso")
            .describe("Move the torso lift (0 to 0.9 m) and yaw.")
            .input::<f64>("lift_m", "lift above its lowest position, metres")
            .input_default::<f64>("yaw_rad", "0", "torso yaw, radians"),
        set_torso,
    )?;
    registry.register_async(
        NodeModel::action("LookAt")
            .describe("Point the head.")
            .input_default::<f64>("pan_rad", "0", "pan, radians, positive left")
            .input_default::<f64>("tilt_rad", "0.7", "tilt, radians, positive down"),
        look_at,
    )?;
    registry.register_async(
        NodeModel::action("ArmHome")
            .describe("Move an arm (or both) back to its rest pose beside the torso.")
            .input_default::<ArmChoice>("arm", "auto", "right, left, or auto for both"),
        arm_home,
    )?;
    registry.register_async(
        NodeModel::action("GoThroughDoor")
            .describe("Leave a room: drive to the pose in front of a door, then through it.")
            .input::<Pose2>(
                "door_pose",
                "pose in front of the door, facing through it (map)",
            )
            .input::<Pose2>("exit_pose", "pose beyond the door (map)"),
        go_through_door,
    )?;
    Ok(())
}

/// Registers a halt cleanup that stops the robot and waits for its reply (the halt completes
/// only then).
pub(crate) fn stop_on_halt(ctx: &LeafContext, link: &RobotLink) {
    let (ctx2, link) = (ctx.clone(), link.clone());
    ctx.on_halt(async move {
        stop_after_halt(&ctx2, &link).await;
    });
}

/// Sends `cmd/stop` after a halt and waits for the reply: the state the robot stopped in, or
/// `None` (logged) when the driver did not answer.
pub(crate) async fn stop_after_halt(ctx: &LeafContext, link: &RobotLink) -> Option<RobotState> {
    match link.stop().await {
        Ok(result) => {
            tracing::info!(node = ctx.path(), stop = %result.outcome, "halted: the robot stopped");
            Some(result.state)
        }
        Err(e) => {
            tracing::warn!(node = ctx.path(), error = %e, "halted: cannot stop the robot");
            None
        }
    }
}

async fn move_base(ctx: LeafContext) -> Result<(), LeafError> {
    let goal: Pose2 = ctx.input("goal")?;
    let link = ctx.resource::<RobotLink>()?.clone();
    stop_on_halt(&ctx, &link);
    drive(&link, BaseTarget::Absolute(goal), "drive to the goal").await
}

async fn move_base_relative(ctx: LeafContext) -> Result<(), LeafError> {
    let delta: Pose2 = ctx.input("delta")?;
    let link = ctx.resource::<RobotLink>()?.clone();
    stop_on_halt(&ctx, &link);
    drive(
        &link,
        BaseTarget::Relative(delta),
        "drive by the displacement",
    )
    .await
}

pub(crate) async fn drive(
    link: &RobotLink,
    target: BaseTarget,
    step: &str,
) -> Result<(), LeafError> {
    let result = link
        .base(&BaseCommand {
            target,
            max_speed_mps: None,
        })
        .await?;
    require_reached(result, step)?;
    Ok(())
}

async fn set_torso(ctx: LeafContext) -> Result<(), LeafError> {
    let lift_m: f64 = ctx.input("lift_m")?;
    let yaw_rad: f64 = ctx.input("yaw_rad")?;
    let link = ctx.resource::<RobotLink>()?.clone();
    stop_on_halt(&ctx, &link);
    let result = link
        .torso(&TorsoCommand {
            lift_m: Some(lift_m),
            yaw_rad: Some(yaw_rad),
        })
        .await?;
    require_reached(result, "move the torso")?;
    Ok(())
}

async fn look_at(ctx: LeafContext) -> Result<(), LeafError> {
    let pan_rad: f64 = ctx.input("pan_rad")?;
    let tilt_rad: f64 = ctx.input("tilt_rad")?;
    let link = ctx.resource::<RobotLink>()?.clone();
    let result = link.head(&HeadCommand { pan_rad, tilt_rad }).await?;
    require_reached(result, "point the head")?;
    Ok(())
}

/// The rest pose of an arm in the base frame for a torso lift: beside the torso, forward,
/// level, 0.3 m below the shoulder.
pub(crate) fn home_pose(link: &RobotLink, arm: Arm, lift_m: f64) -> Pose {
    let g = link.geometry().with_lift(lift_m);
    let s = g.arm(arm).shoulder_base_m;
    let side = if arm == Arm::Right { -1.0 } else { 1.0 };
    Pose::from_xyz_rpy([0.2, side * 0.26, s[2] - 0.30], 0.0, 0.0, 0.0)
}

/// Moves an arm home: back at its current height to above the rest pose, then down, so the
/// hand never cuts through the table's edge on the way.
pub(crate) async fn move_home(link: &RobotLink, arm: Arm) -> Result<(), LeafError> {
    let state = link.state().await?;
    let target = home_pose(link, arm, state.torso_lift_m);
    let here = state.arm(arm).ee_pose;
    let above = Pose {
        position: [
            target.position[0],
            target.position[1],
            here.position[2].max(target.position[2]),
        ],
        ..target
    };
    for (waypoint, step) in [(above, "withdraw the arm"), (target, "lower the arm home")] {
        let result = link
            .arm(&ArmCommand {
                arm,
                target: waypoint,
                speed_mps: 0.3,
                yaw: OrientationChange::AlongLine,
                pitch: OrientationChange::AtStart,
                guards: vec![],
            })
            .await?;
        require_reached(result, &format!("{step} ({arm})"))?;
    }
    Ok(())
}

async fn arm_home(ctx: LeafContext) -> Result<(), LeafError> {
    let choice: ArmChoice = ctx.input("arm")?;
    let link = ctx.resource::<RobotLink>()?.clone();
    stop_on_halt(&ctx, &link);
    let arms = match choice {
        ArmChoice::Auto => vec![Arm::Right, Arm::Left],
        one => one.arms(),
    };
    for arm in arms {
        move_home(&link, arm).await?;
    }
    Ok(())
}

async fn go_through_door(ctx: LeafContext) -> Result<(), LeafError> {
    let door_pose: Pose2 = ctx.input("door_pose")?;
    let exit_pose: Pose2 = ctx.input("exit_pose")?;
    let link = ctx.resource::<RobotLink>()?.clone();
    stop_on_halt(&ctx, &link);
    drive(&link, BaseTarget::Absolute(door_pose), "drive to the door").await?;
    drive(
        &link,
        BaseTarget::Absolute(exit_pose),
        "drive through the door",
    )
    .await
}
