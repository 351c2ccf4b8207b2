//! Handing an object to a person (the arm goes compliant, the person pulls, the hand opens)
//! and receiving one a person holds out (perceived in free space in front of the robot,
//! approached and grasped from the side; the person lets go once the gripper holds it).

use std::time::Duration;

use executive::{LeafContext, LeafError, NodeModel, Registry, RegistryError, Seconds};
use interfaces::{
    Arm, BaseBox, BaseTarget, ComplianceCommand, Grasp, GraspKind, OrientationChange,
    PerceivedObject, Pose, Pose2, SceneObjects, TorsoCommand,
};

use crate::error::{SkillError, require_reached};
use crate::grasp_primitives;
use crate::motion::{ArmMotion, TRANSFER_SPEED_MPS};
use crate::navigation::{drive, move_home, stop_on_halt};
use crate::scene::look_at_point;
use crate::values::{ArmChoice, Held, Object};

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
            .input_default::<Seconds>("timeout_s", "20", "how long to wait for the person"),
        hand_over,
    )?;
    registry.register_async(
        NodeModel::action("ReceiveObject")
            .describe(
                "Take an object a person holds out in front of the robot: perceive it in free \
                 space (no support plane), drive so that it comes into the arm's workspace, \
                 grasp it from the side; the person lets go once the gripper holds it.",
            )
            .input_default::<f64>(
                "min_height_m",
                "0.7",
                "lowest height of the offered object, metres",
            )
            .input_default::<f64>(
                "max_height_m",
                "1.5",
                "highest height of the offered object, metres",
            )
            .input_default::<f64>(
                "max_distance_m",
                "1.3",
                "farthest the object may be ahead of the robot, metres",
            )
            .input_default::<ArmChoice>("arm", "auto", "right, left, or auto (the object's side)")
            .output::<Held>("held", "what the arm now holds")
            .output::<String>("chosen_arm", "the arm that took it")
            .output::<Object>("object", "the object as perceived before the grasp"),
        receive_object,
    )?;
    Ok(())
}

/// Where the offered object should end up ahead of the base centre, metres.
const RECEIVE_AHEAD_M: f64 = 0.55;
/// How far behind the object's near face the side grasp starts, metres.
const RECEIVE_PREGRASP_M: f64 = 0.1;

/// The free-space box in front of the robot where an offered object is looked for.
fn offer_region(min_height_m: f64, max_height_m: f64, max_distance_m: f64) -> BaseBox {
    BaseBox {
        min_m: [0.25, -0.6, min_height_m],
        max_m: [max_distance_m, 0.6, max_height_m],
    }
}

/// The nearest object of `scene` ahead of the robot.
fn nearest(scene: &SceneObjects) -> Option<PerceivedObject> {
    scene
        .objects
        .iter()
        .min_by(|a, b| a.centroid_m[0].total_cmp(&b.centroid_m[0]))
        .cloned()
}

async fn receive_object(ctx: LeafContext) -> Result<(), LeafError> {
    let min_height_m: f64 = ctx.input("min_height_m")?;
    let max_height_m: f64 = ctx.input("max_height_m")?;
    let max_distance_m: f64 = ctx.input("max_distance_m")?;
    let choice: ArmChoice = ctx.input("arm")?;
    if !(min_height_m < max_height_m && max_distance_m > 0.3) {
        return Err(SkillError::Task(format!(
            "min_height_m {min_height_m} must be below max_height_m {max_height_m}, and \
             max_distance_m {max_distance_m} beyond 0.3 m"
        ))
        .into());
    }
    let link = ctx.resource::<crate::RobotLink>()?.clone();
    stop_on_halt(&ctx, &link);
    let region = offer_region(min_height_m, max_height_m, max_distance_m);
    let middle = 0.5 * (min_height_m + max_height_m);
    look_at_point(&link, [0.7, 0.0, middle]).await?;
    let scene = link.perceive_region(region).await?;
    let object = nearest(&scene).ok_or_else(|| {
        SkillError::Task(format!(
            "nobody holds an object out: nothing between {min_height_m:.2} and \
             {max_height_m:.2} m within {max_distance_m:.2} m ahead ({})",
            scene.note.as_deref().unwrap_or("no points there")
        ))
    })?;
    let [x, y, _] = object.box_center_m;
    let arm = match choice {
        ArmChoice::Right => Arm::Right,
        ArmChoice::Left => Arm::Left,
        ArmChoice::Auto if y >= 0.0 => Arm::Left,
        ArmChoice::Auto => Arm::Right,
    };
    // Bring the object in front of the arm's shoulder, at a comfortable reach.
    let shoulder_y = link.geometry().arm(arm).shoulder_base_m[1];
    let (dx, dy) = (x - RECEIVE_AHEAD_M, y - 0.5 * shoulder_y);
    let object = if dx.abs() > 0.01 || dy.abs() > 0.01 {
        drive(
            &link,
            BaseTarget::Relative(Pose2::new(dx, dy, 0.0)),
            "drive to the offered object",
        )
        .await?;
        look_at_point(&link, [RECEIVE_AHEAD_M, y - dy, middle]).await?;
        let scene = link.perceive_region(region).await?;
        nearest(&scene).ok_or_else(|| {
            SkillError::Task(format!(
                "lost the offered object after driving to it ({})",
                scene.note.as_deref().unwrap_or("no points in the region")
            ))
        })?
    } else {
        object
    };
    // In free space the object does not stand on the region's bottom: its heights come from
    // its points.
    let [x, y, _] = object.box_center_m;
    let points = object
        .points
        .to_points()
        .ok()
        .filter(|ps| !ps.is_empty())
        .ok_or_else(|| SkillError::Task("the offered object came without its points".into()))?;
    // Its extent along each base axis: the fingers close along y, the hand comes along x.
    let range = |k: usize| {
        points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(f64::from(p[k])), hi.max(f64::from(p[k])))
            })
    };
    let ((x0, x1), (y0, y1), (bottom_m, top_m)) = (range(0), range(1), range(2));
    let z = 0.5 * (bottom_m + top_m);
    let depth = x1 - x0;
    let width = y1 - y0;
    let opening = link.geometry().gripper.max_opening_m;
    if width > opening {
        return Err(SkillError::Task(format!(
            "the offered object is {width:.3} m wide across the gripper, which opens to \
             {opening:.3} m"
        ))
        .into());
    }
    let grasp = Grasp {
        kind: GraspKind::Side,
        arm,
        grasp_pose: Pose::from_xyz_rpy([x, y, z], 0.0, 0.0, 0.0),
        pregrasp_pose: Pose::from_xyz_rpy(
            [x - depth / 2.0 - RECEIVE_PREGRASP_M, y, z],
            0.0,
            0.0,
            0.0,
        ),
        width_m: width,
        // Built here, not ranked by the planner: the only candidate.
        score: 1.0,
        yaw_clamped: false,
    };
    let motion = ArmMotion::new(&link, arm);
    let outcome = grasp_primitives::execute(&motion, &grasp, bottom_m, None).await;
    crate::manipulation::log_attempt(&ctx, &link, &grasp, &object, &outcome, false).await;
    let (holding, result) = grasp_primitives::holding_after(outcome);
    if let Some(done) = holding {
        ctx.output("object", Object(object.clone()))?;
        ctx.output("chosen_arm", arm.as_str().to_owned())?;
        ctx.output("held", Held::new(grasp, &object, done.grip_height_m))?;
    }
    result.map_err(Into::into)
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
    let Seconds(timeout) = ctx.input::<Seconds>("timeout_s")?;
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
