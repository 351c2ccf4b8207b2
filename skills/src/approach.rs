//! The coarse-to-fine approach of the seed paper: drive to the table's approximate pose in the
//! map, then set the torso height and the distance to the table from the perceived plane and
//! its edge, then align sideways so the chosen object comes into the arm's workspace.

use executive::{LeafContext, LeafError, NodeModel, Registry, RegistryError};
use interfaces::{
    Arm, BaseTarget, HeadCommand, PerceivedObject, Pose2, SceneObjects, SupportBand, TorsoCommand,
};

use crate::error::{SkillError, require_reached};
use crate::link::RobotLink;
use crate::navigation::{drive, stop_on_halt};
use crate::scene::{
    find_again, look_at_point, look_towards, perceive_plane, support_band, with_support_ports,
};
use crate::table_edge::near_edge;
use crate::values::{ArmChoice, Object, Scene};

/// Lateral offset of the object from the grasping arm's shoulder that `AlignToObject` aims
/// for, towards the robot's middle, metres.
const INWARD_OF_SHOULDER_M: f64 = 0.06;
/// Closest the base origin may come to a table edge, metres (half the base plus a margin).
const MIN_EDGE_DISTANCE_M: f64 = 0.34;
/// A support plane lower than this is the floor, metres.
const FLOOR_BELOW_M: f64 = 0.1;
/// Nearest the base centre comes to an object on the floor (the base's half length and a
/// margin for the localisation and perception error), metres.
const FLOOR_CLEARANCE_M: f64 = 0.40;
/// Edges turned further than this are not trusted for a heading correction, radians.
const MAX_EDGE_YAW_RAD: f64 = 0.3;
/// Base moves shorter than this are not made, metres (below the base's own accuracy).
const MIN_MOVE_M: f64 = 0.005;
/// Moves `AlignToObject` makes at most towards an object on the floor (one towards an
/// object on a table, whose edge fixes the distance).
const MAX_FLOOR_STEPS: usize = 3;
/// After the first move towards an object on the floor, a further one only when it is off by
/// more than this along either axis, metres.
const FLOOR_STEP_TOLERANCE_M: f64 = 0.03;

/// Registers `ApproachTable` and `AlignToObject`.
pub fn register(registry: &mut Registry) -> Result<(), RegistryError> {
    registry.register_async(
        with_support_ports(NodeModel::action("ApproachTable"))
            .describe(
                "Coarse-to-fine approach: drive to the approximate pose in the map, set the \
                 torso height from the perceived support plane, then square up to its edge at \
                 the given distance. Works for the floor too (no edge: distance is kept).",
            )
            .input::<Pose2>("approach", "approximate pose in front of the surface (map)")
            .input_default::<f64>("edge_distance_m", "0.36", "base origin to the edge, metres")
            .input_default::<f64>(
                "shoulder_above_m",
                "0.30",
                "shoulder height above the surface to set the torso for, metres",
            )
            .input_default::<f64>("tilt_rad", "0.75", "head tilt while perceiving, radians")
            .output::<f64>(
                "surface_height_m",
                "height of the perceived surface in the base frame",
            )
            .output::<Scene>("scene", "the scene perceived at the final pose"),
        approach_table,
    )?;
    registry.register_async(
        NodeModel::action("AlignToObject")
            .describe(
                "Move the base sideways (and forward while the table edge allows) so the object \
                 comes into the workspace of the arm that will grasp it; re-perceives and finds \
                 the object again. On the floor (no edge) coarse to fine: up to three moves, \
                 each from the view after the last, while the object is more than 3 cm off.",
            )
            .inout::<Object>("object", "the object; updated to its pose after the move")
            .inout::<Scene>("scene", "the scene; updated after the move")
            .input_default::<ArmChoice>("arm", "auto", "right, left, or auto (the nearer shoulder)")
            .input_default::<f64>(
                "reach_m",
                "0.48",
                "preferred distance of the object ahead, metres",
            )
            .output::<String>("chosen_arm", "the arm the object was aligned to"),
        align_to_object,
    )?;
    Ok(())
}

async fn approach_table(ctx: LeafContext) -> Result<(), LeafError> {
    let approach: Pose2 = ctx.input("approach")?;
    let edge_distance_m: f64 = ctx.input("edge_distance_m")?;
    let shoulder_above_m: f64 = ctx.input("shoulder_above_m")?;
    let tilt_rad: f64 = ctx.input("tilt_rad")?;
    let support = support_band(&ctx)?;
    let link = ctx.resource::<RobotLink>()?.clone();
    stop_on_halt(&ctx, &link);

    // Coarse: the map pose, with whatever error localisation has.
    drive(&link, BaseTarget::Absolute(approach), "drive to the table").await?;
    let head = link
        .head(&HeadCommand {
            pan_rad: 0.0,
            tilt_rad,
        })
        .await?;
    require_reached(head, "look at the table")?;
    let scene = perceive_plane(&link, "after driving to the table", support).await?;
    let Some(plane) = &scene.plane else {
        return Err(SkillError::Task("no support plane in view".into()).into());
    };

    // Fine 1: torso height from the plane.
    let geometry = link.geometry();
    let lift_m =
        (plane.height_m + shoulder_above_m - geometry.shoulder_height_over_lift_m).clamp(0.0, 0.9);
    let torso = link
        .torso(&TorsoCommand {
            lift_m: Some(lift_m),
            yaw_rad: None,
        })
        .await?;
    require_reached(torso, "set the torso height for the table")?;
    let scene = perceive_plane(&link, "after setting the torso height", support).await?;

    // Fine 2: distance and heading from the plane's edge. The floor has none: the nearest
    // edge of its outline is only where the view meets it.
    let edge = scene
        .plane
        .as_ref()
        .filter(|p| p.height_m >= FLOOR_BELOW_M)
        .and_then(|p| near_edge(&p.hull));
    let scene = match edge {
        Some(edge) if edge.distance_m < 1.5 => {
            let yaw = if edge.yaw_rad.abs() <= MAX_EDGE_YAW_RAD {
                edge.yaw_rad
            } else {
                0.0
            };
            let dx = edge.distance_m - edge_distance_m.max(MIN_EDGE_DISTANCE_M);
            if dx.abs() > MIN_MOVE_M || yaw.abs() > 0.01 {
                let delta = Pose2::new(dx, 0.0, yaw);
                drive(&link, BaseTarget::Relative(delta), "move to the table edge").await?;
                perceive_plane(&link, "at the table edge", support).await?
            } else {
                scene
            }
        }
        _ => scene,
    };
    let height = scene.plane.as_ref().map(|p| p.height_m).unwrap_or_default();
    ctx.output("surface_height_m", height)?;
    ctx.output("scene", Scene(scene))?;
    Ok(())
}

/// The shoulder-relative lateral target for an arm.
fn lateral_target_m(link: &RobotLink, arm: Arm) -> f64 {
    let y = link.geometry().arm(arm).shoulder_base_m[1];
    y - y.signum() * INWARD_OF_SHOULDER_M
}

async fn align_to_object(ctx: LeafContext) -> Result<(), LeafError> {
    let Object(object) = ctx.input("object")?;
    let Scene(scene) = ctx.input("scene")?;
    let choice: ArmChoice = ctx.input("arm")?;
    let reach_m: f64 = ctx.input("reach_m")?;
    let link = ctx.resource::<RobotLink>()?.clone();
    stop_on_halt(&ctx, &link);

    let arm = match choice {
        ArmChoice::Right => Arm::Right,
        ArmChoice::Left => Arm::Left,
        ArmChoice::Auto if object.centroid_m[1] >= 0.0 => Arm::Left,
        ArmChoice::Auto => Arm::Right,
    };
    let lateral_m = lateral_target_m(&link, arm);
    let (mut found, mut scene) = (object, scene);
    // Coarse to fine: on the floor the first view, from afar, can place the object's near side
    // several centimetres off (what the hand holds in front of it, the inside of an open bin),
    // and the clearance kept from it then stops the base short; the view after the move
    // corrects it.
    for step in 0..MAX_FLOOR_STEPS {
        let (dx, dy, on_floor) = alignment(&found, &scene, lateral_m, reach_m);
        let tolerance = if step == 0 {
            MIN_MOVE_M
        } else {
            FLOOR_STEP_TOLERANCE_M
        };
        if (step > 0 && !on_floor) || (dx.abs() <= tolerance && dy.abs() <= tolerance) {
            break;
        }
        let expected = [found.centroid_m[0] - dx, found.centroid_m[1] - dy];
        let delta = Pose2::new(dx, dy, 0.0);
        drive(&link, BaseTarget::Relative(delta), "align with the object").await?;
        if on_floor {
            // Near an object on the floor the view must drop to keep it whole.
            look_at_point(&link, [expected[0], expected[1], found.height_m / 2.0]).await?;
        } else {
            look_towards(&link, expected).await?;
        }
        // The same support as before the move (the base frame's heights do not change).
        let support = scene.plane.as_ref().map(|p| SupportBand {
            min_height_m: p.height_m - 0.1,
            max_height_m: p.height_m + 0.1,
        });
        scene = perceive_plane(&link, "after aligning with the object", support).await?;
        found = find_again(&scene, expected, &found).ok_or_else(|| {
            SkillError::Task(format!(
                "lost the object after aligning (move {}): nothing near ({:.2}, {:.2}) m \
                 among {} objects",
                step + 1,
                expected[0],
                expected[1],
                scene.objects.len()
            ))
        })?;
    }
    ctx.output("object", Object(found))?;
    ctx.output("scene", Scene(scene))?;
    ctx.output("chosen_arm", arm.as_str().to_owned())?;
    Ok(())
}

/// The base move `(dx, dy)` (base frame, metres) that brings `object` to `reach_m` ahead and
/// `lateral_m` to the side, forward only as far as a table edge seen ahead allows (backing
/// off if it is too near), and whether the support is the floor.
fn alignment(
    object: &PerceivedObject,
    scene: &SceneObjects,
    lateral_m: f64,
    reach_m: f64,
) -> (f64, f64, bool) {
    let [x, y, _] = object.centroid_m;
    let dy = y - lateral_m;
    let edge = scene.plane.as_ref().and_then(|p| near_edge(&p.hull));
    let on_floor = scene
        .plane
        .as_ref()
        .is_some_and(|p| p.height_m < FLOOR_BELOW_M);
    let dx = match edge {
        // On the floor there is no edge to stand at: bring the object to the preferred reach,
        // backing off when it is nearer, keeping the base's front clear of it.
        _ if on_floor => {
            // Its nearest point (the perceived centroid of an open bin lies towards its far
            // wall, the side the camera sees inside).
            let half = object.extents_m[0].max(object.extents_m[1]) / 2.0;
            let nearest_x = object
                .points
                .to_points()
                .ok()
                .and_then(|ps| ps.iter().map(|p| f64::from(p[0])).reduce(f64::min))
                .map_or(x - half, |n| n.min(x - half));
            (x - reach_m).min(nearest_x - FLOOR_CLEARANCE_M)
        }
        Some(e) if e.yaw_rad.abs() <= MAX_EDGE_YAW_RAD && e.distance_m < 1.0 => (x - reach_m)
            .max(0.0)
            .min(e.distance_m - MIN_EDGE_DISTANCE_M),
        _ => 0.0,
    };
    (dx, dy, on_floor)
}
