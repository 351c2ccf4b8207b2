//! Handing an object to a person: the arm goes compliant, the person pulls, the hand opens.

use std::time::Duration;

use executive::{LeafContext, LeafError, NodeModel, Registry, RegistryError};
use interfaces::{Arm, ComplianceCommand, OrientationChange, Pose, TorsoCommand};

use crate::error::{SkillError, require_reached};
use crate::motion::{ArmMotion, TRANSFER_SPEED_MPS};
use crate::navigation::{move_home, stop_on_halt};
use crate::values::Held;

/// A compliance displacement larger than this means the person pulls, metres.
const PULL_M: f64 = 0.02;

/// Registers `HandOver`.
pub fn register(registry: &mut Registry) -> Result<(), RegistryError> {
    registry.register_async(
        NodeModel::action("HandOver")
            .describe(
                "Offer the held object to the person in front: extend the arm, make it \
                 compliant, and open the gripper once the person pulls at the object.",
            )
            .input::<Held>("held", "what the arm holds")
            .input_default::<f64>(
                "reach_m",
                "0.45",
                "how far ahead to hold the object, metres",
            )
            .input_default::<f64>("height_m", "1.0", "height to hold it at, metres")
            .input_default::<f64>("timeout_s", "20", "how long to wait for the person"),
        hand_over,
    )?;
    Ok(())
}

fn offer_pose(arm: Arm, reach_m: f64, height_m: f64) -> Pose {
    let y = if arm == Arm::Right { -0.1 } else { 0.1 };
    Pose::from_xyz_rpy([reach_m, y, height_m], 0.0, 0.0, 0.0)
}

async fn set_compliance(link: &crate::RobotLink, arm: Arm, on: bool) -> Result<(), SkillError> {
    let result = link
        .compliance(&ComplianceCommand { arm, axes: [on; 3] })
        .await?;
    require_reached(result, "set the arm's compliance").map(|_| ())
}

async fn hand_over(ctx: LeafContext) -> Result<(), LeafError> {
    let held: Held = ctx.input("held")?;
    let reach_m: f64 = ctx.input("reach_m")?;
    let height_m: f64 = ctx.input("height_m")?;
    let timeout = Duration::from_secs_f64(ctx.input::<f64>("timeout_s")?.max(0.0));
    let link = ctx.resource::<crate::RobotLink>()?.clone();
    stop_on_halt(&ctx, &link);
    let arm = held.arm;
    let g = link.geometry();
    let lift_m = (height_m + 0.1 - g.shoulder_height_over_lift_m).clamp(0.0, 0.9);
    let torso = link
        .torso(&TorsoCommand {
            lift_m: Some(lift_m),
            yaw_rad: None,
        })
        .await?;
    require_reached(torso, "raise the torso to hand over")?;
    let motion = ArmMotion::new(&link, arm);
    motion
        .line_to(
            offer_pose(arm, reach_m, height_m),
            TRANSFER_SPEED_MPS,
            OrientationChange::AtEnd,
            "offer the object",
        )
        .await?;
    set_compliance(&link, arm, true).await?;
    let until = ctx.now().saturating_add(timeout);
    loop {
        let state = link.state().await?;
        let d = state.arm(arm).compliance_displacement_m;
        if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() > PULL_M {
            break;
        }
        if ctx.now() >= until {
            set_compliance(&link, arm, false).await?;
            return Err(SkillError::Task(format!(
                "nobody pulled at the offered object within {} s",
                timeout.as_secs_f64()
            ))
            .into());
        }
        ctx.sleep(Duration::from_millis(250)).await;
    }
    motion.open(g.gripper.max_opening_m).await?;
    set_compliance(&link, arm, false).await?;
    move_home(&link, arm).await
}
