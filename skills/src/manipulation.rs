//! Grasping, placing, putting into containers and pouring: the arm skills built on the
//! primitives.

use executive::{LeafContext, LeafError, NodeModel, Registry, RegistryError};
use interfaces::{Arm, Grasp, Guard, IrSensor, OrientationChange, Pose, Pose2, PourCommand};

use crate::container_drop::{DropSpot, drop_spot};
use crate::error::{SkillError, require_reached};
use crate::grasp_log::{GraspAttempt, GraspLog};
use crate::grasp_primitives;
use crate::motion::{APPROACH_SPEED_MPS, ArmMotion, TRANSFER_SPEED_MPS, shifted};
use crate::navigation::{move_home, stop_after_halt, stop_on_halt};
use crate::stacking::standing_on;
use crate::touching::away_from_touching;
use crate::values::{ArmChoice, Held, Object, PlannedGrasp, Scene};

/// Height of a held object's bottom above the surface when it is released, metres.
const PLACE_CLEARANCE_M: f64 = 0.01;
/// Height of a held object's bottom above a container's rim when it is dropped, metres.
const DROP_CLEARANCE_M: f64 = 0.03;
/// Height of the pre-place pose above the place pose, metres.
const ABOVE_M: f64 = 0.08;
/// Gap left between a placed object and the object it is placed next to, metres: the arm's
/// ±5 mm, the perceived extents' shortfall (a centimetre on each of the two objects) and the
/// hand around the held object.
const NEAR_GAP_M: f64 = 0.04;
/// How much wider than the grasp the gripper opens to release, metres.
const RELEASE_MARGIN_M: f64 = 0.03;

/// Registers `ExecuteGrasp`, `PlaceOnSurface`, `PutInto`, `PourInto` and `IsHolding`.
pub fn register(registry: &mut Registry) -> Result<(), RegistryError> {
    registry.register_async(
        NodeModel::action("ExecuteGrasp")
            .describe(
                "Run the side- or top-grasp primitive of a planned grasp: open, pre-grasp, \
                 guarded approach (abort and retreat on premature IR contact), close, check, \
                 lift (backing off 2 cm from what touches the object in `scene`, or else \
                 from what lies behind it), move back. A failed grasp lets go, backs out \
                 and moves the arm back, unless the robot stopped it (cmd/stop, its \
                 watchdog): then nothing more moves; one that still holds the object \
                 outputs `held` and `arm`.",
            )
            .input::<PlannedGrasp>("grasp", "the planned grasp")
            .input::<Object>("object", "the object being grasped")
            .input::<f64>(
                "surface_height_m",
                "height of the surface it stands on (an object standing on another: that one's \
                 top face, found in `scene`, instead)",
            )
            .input_optional::<Scene>(
                "scene",
                "the scene the object was perceived in: an object standing on another is \
                 grasped and held from that one's top face",
            )
            .output::<Held>("held", "what the arm now holds")
            .output::<String>("arm", "the arm that holds it (the grasp's)"),
        execute_grasp,
    )?;
    registry.register_async(
        NodeModel::action("PlaceOnSurface")
            .describe(
                "Put the held object down: above the spot, lower until the finger-tip IR \
                 sensors see the surface, open, withdraw.",
            )
            .input::<Held>("held", "what the arm holds")
            .input::<f64>(
                "surface_height_m",
                "height of the surface in the base frame",
            )
            .input_optional::<Pose2>("position", "spot x;y;0 in the base frame")
            .input_optional::<Object>("near", "place next to this object instead")
            .input_default::<Pose2>("offset", "0;0.15;0", "direction and least distance from `near`, x;y;0 metres (lengthened so the held object clears it)"),
        place_on_surface,
    )?;
    registry.register_async(
        NodeModel::action("PutInto")
            .describe(
                "Drop the held object into a container (bowl, basket, trash bin) from above \
                 whatever already sticks out of it, and withdraw.",
            )
            .input::<Held>("held", "what the arm holds")
            .input::<Object>("container", "the perceived container")
            .input_optional::<Scene>("scene", "the scene the container was perceived in")
            .input::<f64>(
                "surface_height_m",
                "height of the surface the container stands on",
            ),
        put_into,
    )?;
    registry.register_async(
        NodeModel::action("PourInto")
            .describe(
                "Pour the held container's content into another: hold it beside the target so \
                 that, tilted, its opening is over the target's, tilt, turn back.",
            )
            .input::<Held>("held", "the held container (a bottle, a cup)")
            .input::<Object>("container", "the perceived target container")
            .input::<f64>(
                "surface_height_m",
                "height of the surface the target stands on",
            )
            .input_default::<f64>("tilt_deg", "110", "tilt of the held container, degrees"),
        pour_into,
    )?;
    registry.register_async(
        NodeModel::condition("IsHolding")
            .describe("SUCCESS when the arm's gripper holds something.")
            .input_default::<ArmChoice>("arm", "auto", "right, left, or auto (either)"),
        is_holding,
    )?;
    Ok(())
}

async fn execute_grasp(ctx: LeafContext) -> Result<(), LeafError> {
    let PlannedGrasp(grasp) = ctx.input("grasp")?;
    let Object(object) = ctx.input("object")?;
    let mut surface_height_m: f64 = ctx.input("surface_height_m")?;
    let mut lift_away = None;
    if ctx.has_input("scene") {
        let Scene(scene) = ctx.input("scene")?;
        if let Some((_, face_z)) = standing_on(&object, &scene.objects) {
            surface_height_m = face_z;
        }
        lift_away = away_from_touching(&scene, &object, surface_height_m);
    }
    let link = ctx.resource::<crate::RobotLink>()?.clone();
    log_halted_attempt(&ctx, &link, &grasp, &object);
    let motion = ArmMotion::new(&link, grasp.arm);
    let outcome = grasp_primitives::execute(&motion, &grasp, surface_height_m, lift_away).await;
    log_attempt(&ctx, &link, &grasp, &object, &outcome, false).await;
    let (holding, result) = grasp_primitives::holding_after(outcome);
    if let Some(done) = holding {
        ctx.output("held", Held::new(grasp, &object, done.grip_height_m))?;
        ctx.output("arm", grasp.arm.as_str().to_owned())?;
    }
    result.map_err(Into::into)
}

/// Registers the halt of a grasp: stop the robot, wait for its reply, and record the attempt
/// as halted (when the tree has a [`GraspLog`]) with the gripper's pose where it stopped.
fn log_halted_attempt(
    ctx: &LeafContext,
    link: &crate::RobotLink,
    grasp: &Grasp,
    target: &interfaces::PerceivedObject,
) {
    let (ctx2, link, grasp, target) = (ctx.clone(), link.clone(), *grasp, target.clone());
    ctx.on_halt(async move {
        let reason = match stop_after_halt(&ctx2, &link).await {
            Some(state) => {
                let p = state.arm(grasp.arm).ee_pose.position;
                format!(
                    "halted by the tree; the robot stopped with the {} gripper at ({:.3}, {:.3}, {:.3}) m in the base frame",
                    grasp.arm, p[0], p[1], p[2]
                )
            }
            None => "halted by the tree; the robot did not confirm the stop".to_owned(),
        };
        let halted = Err(SkillError::Task(reason).into());
        log_attempt(&ctx2, &link, &grasp, &target, &halted, true).await;
    });
}

/// Records a grasp attempt at `target` in the run's [`GraspLog`] (when the tree has one),
/// placed in the map; `halted` when the tree halted it.
pub(crate) async fn log_attempt(
    ctx: &LeafContext,
    link: &crate::RobotLink,
    grasp: &Grasp,
    target: &interfaces::PerceivedObject,
    outcome: &Result<grasp_primitives::Grasped, grasp_primitives::GraspFailure>,
    halted: bool,
) {
    if let Ok(log) = ctx.resource::<GraspLog>() {
        let t_map_base = link.state().await.map(|s| s.t_map_base).unwrap_or_default();
        let (s, c) = t_map_base.yaw_rad.sin_cos();
        let to_map = |p: [f64; 3]| {
            [
                t_map_base.x_m + c * p[0] - s * p[1],
                t_map_base.y_m + s * p[0] + c * p[1],
                p[2],
            ]
        };
        log.push(GraspAttempt {
            kind: grasp.kind,
            arm: grasp.arm,
            success: outcome.is_ok(),
            reason: outcome.as_ref().err().map(|f| f.error.to_string()),
            halted,
            position_map_m: to_map(grasp.grasp_pose.position),
            target_map_m: to_map(target.box_center_m),
            stamp_s: ctx.now().as_secs_f64(),
        });
    }
}

/// The gripper pose that puts the held object's bottom `bottom_z_m` high at `xy`, with the
/// orientation it was grasped with.
fn holding_pose(held: &Held, xy: [f64; 2], bottom_z_m: f64) -> Pose {
    Pose {
        position: [xy[0], xy[1], bottom_z_m + held.grip_height_m],
        orientation: held.grasp.grasp_pose.orientation,
    }
}

async fn place_on_surface(ctx: LeafContext) -> Result<(), LeafError> {
    let held: Held = ctx.input("held")?;
    let surface_height_m: f64 = ctx.input("surface_height_m")?;
    let xy = if ctx.has_input("near") {
        let Object(near) = ctx.input("near")?;
        let offset: Pose2 = ctx.input("offset")?;
        // Lengthen the offset so that the held object, turned any way, clears `near`.
        let radius = |e: [f64; 3]| e[0].max(e[1]) / 2.0;
        let clear = radius(near.extents_m) + radius(held.extents_m) + NEAR_GAP_M;
        let length = offset.x_m.hypot(offset.y_m);
        let scale = if length > 1e-6 {
            (clear / length).max(1.0)
        } else {
            1.0
        };
        [
            near.box_center_m[0] + scale * offset.x_m,
            near.box_center_m[1] + scale * offset.y_m,
        ]
    } else if ctx.has_input("position") {
        let p: Pose2 = ctx.input("position")?;
        [p.x_m, p.y_m]
    } else {
        return Err(SkillError::Task("PlaceOnSurface needs `position` or `near`".into()).into());
    };
    let link = ctx.resource::<crate::RobotLink>()?.clone();
    stop_on_halt(&ctx, &link);
    let motion = ArmMotion::new(&link, held.arm);
    let target = holding_pose(&held, xy, surface_height_m + PLACE_CLEARANCE_M);
    let above = shifted(&target, [0.0, 0.0, ABOVE_M]);
    motion
        .line_to(
            above,
            TRANSFER_SPEED_MPS,
            OrientationChange::AtStart,
            "move above the spot",
        )
        .await?;
    // The finger tips' lower edge is half the gripper height below the grasp frame.
    let tips_above_surface_m =
        held.grip_height_m + PLACE_CLEARANCE_M - link.geometry().gripper.height_m / 2.0;
    let guard = Guard {
        sensor: IrSensor::TipDown,
        below_m: (tips_above_surface_m - 0.004).max(0.003),
        samples: 1,
    };
    let lowered = motion
        .line(
            target,
            APPROACH_SPEED_MPS,
            OrientationChange::AtStart,
            vec![guard],
        )
        .await?;
    if !matches!(
        lowered.outcome,
        interfaces::CommandOutcome::Reached | interfaces::CommandOutcome::Guarded { .. }
    ) {
        return Err(SkillError::Robot {
            step: "lower onto the surface".into(),
            outcome: lowered.outcome,
        }
        .into());
    }
    release_and_withdraw(&motion, &held, ABOVE_M).await
}

/// Opens just wider than the grasp (so the fingers do not sweep into what stands beside the
/// object), lifts the hand by `up_m` and moves the arm home.
async fn release_and_withdraw(motion: &ArmMotion, held: &Held, up_m: f64) -> Result<(), LeafError> {
    let link = motion.link();
    let opening =
        (held.grasp.width_m + RELEASE_MARGIN_M).min(link.geometry().gripper.max_opening_m);
    motion.open(opening).await?;
    let here = motion.pose().await?;
    motion
        .line_to(
            shifted(&here, [0.0, 0.0, up_m]),
            APPROACH_SPEED_MPS,
            OrientationChange::AtStart,
            "withdraw from the released object",
        )
        .await?;
    move_home(link, motion.arm()).await
}

async fn put_into(ctx: LeafContext) -> Result<(), LeafError> {
    let held: Held = ctx.input("held")?;
    let Object(container) = ctx.input("container")?;
    let surface_height_m: f64 = ctx.input("surface_height_m")?;
    let link = ctx.resource::<crate::RobotLink>()?.clone();
    stop_on_halt(&ctx, &link);
    let scene = if ctx.has_input("scene") {
        Some(ctx.input::<Scene>("scene")?.0)
    } else {
        None
    };
    let motion = ArmMotion::new(&link, held.arm);
    let held_radius_m = held.extents_m[0].max(held.extents_m[1]) / 2.0;
    let spot = match &scene {
        Some(scene) => {
            let shoulder = link.state().await?.arm(held.arm).shoulder_base_m;
            // The highest the hand may have to go over this container, and the horizontal
            // reach that leaves the arm there.
            let top_z = surface_height_m + container.height_m.max(0.2) + held.grip_height_m;
            // Both the pose above the container and the drop pose must be within reach.
            let dz_drop = top_z + DROP_CLEARANCE_M - shoulder[2];
            let dz = dz_drop.abs().max((dz_drop + ABOVE_M).abs());
            let arm = link.geometry().arm(held.arm);
            let reach = (arm.upper_arm_m + arm.forearm_m - 0.02).max(0.0);
            let reach_xy = (reach * reach - dz * dz).max(0.0).sqrt();
            let from = [shoulder[0], shoulder[1]];
            drop_spot(
                scene,
                &container,
                surface_height_m,
                held_radius_m,
                from,
                reach_xy,
            )
        }
        None => DropSpot {
            xy_m: [container.box_center_m[0], container.box_center_m[1]],
            clear_height_m: container.height_m,
        },
    };
    let rim_z = surface_height_m + spot.clear_height_m;
    let xy = spot.xy_m;
    tracing::debug!(
        ?xy,
        rim_z,
        box_center = ?container.box_center_m,
        extents = ?container.extents_m,
        "drop spot"
    );
    let target = holding_pose(&held, xy, rim_z + DROP_CLEARANCE_M);
    let above = shifted(&target, [0.0, 0.0, ABOVE_M]);
    // Rise first when the hand is lower than the pose above the container, so that the held
    // object does not sweep through the container's wall on the way.
    let here = motion.pose().await?;
    let rise_m = above.position[2] - here.position[2];
    if rise_m > 0.01 {
        motion
            .line_to(
                shifted(&here, [0.0, 0.0, rise_m]),
                TRANSFER_SPEED_MPS,
                OrientationChange::AtEnd,
                "rise above the container's rim",
            )
            .await?;
    }
    motion
        .line_to(
            above,
            TRANSFER_SPEED_MPS,
            OrientationChange::AtStart,
            "move above the container",
        )
        .await?;
    motion
        .line_to(
            target,
            APPROACH_SPEED_MPS,
            OrientationChange::AtStart,
            "lower into the container",
        )
        .await?;
    release_and_withdraw(&motion, &held, ABOVE_M).await
}

async fn pour_into(ctx: LeafContext) -> Result<(), LeafError> {
    let held: Held = ctx.input("held")?;
    let Object(target) = ctx.input("container")?;
    let surface_height_m: f64 = ctx.input("surface_height_m")?;
    let tilt_rad = ctx.input::<f64>("tilt_deg")?.to_radians();
    let link = ctx.resource::<crate::RobotLink>()?.clone();
    stop_on_halt(&ctx, &link);
    let motion = ArmMotion::new(&link, held.arm);
    // The held container's opening, `a` above the grasp frame, swings towards the grasp −y
    // as the wrist rolls: put the grasp frame `a·sin(tilt)` to the +y side of the target.
    let a = (held.extents_m[2] - held.grip_height_m).max(0.02);
    let (_, _, yaw) = held.grasp.grasp_pose.rpy();
    let y_axis = [-yaw.sin(), yaw.cos()];
    let side = a * tilt_rad.sin();
    let rim_z = surface_height_m + target.height_m;
    let pour_pose = Pose {
        position: [
            target.box_center_m[0] + side * y_axis[0],
            target.box_center_m[1] + side * y_axis[1],
            rim_z + 0.04 - a * tilt_rad.cos().min(0.0),
        ],
        orientation: held.grasp.grasp_pose.orientation,
    };
    let above = shifted(&pour_pose, [0.0, 0.0, 0.05]);
    motion
        .line_to(
            above,
            TRANSFER_SPEED_MPS,
            OrientationChange::AtStart,
            "move beside the container",
        )
        .await?;
    motion
        .line_to(
            pour_pose,
            APPROACH_SPEED_MPS,
            OrientationChange::AtStart,
            "move to the pouring pose",
        )
        .await?;
    let poured = link
        .pour(&PourCommand {
            arm: held.arm,
            tilt_rad,
        })
        .await?;
    require_reached(poured, "pour")?;
    motion
        .line_to(
            above,
            APPROACH_SPEED_MPS,
            OrientationChange::AtStart,
            "withdraw after pouring",
        )
        .await?;
    Ok(())
}

async fn is_holding(ctx: LeafContext) -> Result<bool, LeafError> {
    let choice: ArmChoice = ctx.input("arm")?;
    let link = ctx.resource::<crate::RobotLink>()?.clone();
    let state = link.state().await?;
    Ok(match choice {
        ArmChoice::Auto => state.right.holding || state.left.holding,
        ArmChoice::Right => state.arm(Arm::Right).holding,
        ArmChoice::Left => state.arm(Arm::Left).holding,
    })
}
