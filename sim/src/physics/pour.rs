//! Pouring: a held container is tilted by rolling the wrist; past its spill angle its content
//! leaves over the lowest point of the rim and lands in the container whose opening is below
//! that point, or spills onto whatever is there.

use interfaces::Arm;
use parry3d::math::{Pose as Iso, Rotation, Vector};

use crate::world::{BodyId, BodyState, Opening, World};

/// What a pour did.
#[derive(Debug, Clone, PartialEq)]
pub struct PourOutcome {
    /// Tilt of the container's axis from vertical at full tilt, radians.
    pub tilt_from_vertical_rad: f32,
    /// The container's spill angle, radians.
    pub spill_angle_rad: f32,
    /// Bodies that left the container.
    pub poured: Vec<BodyId>,
    /// The container they landed in, if any.
    pub into: Option<BodyId>,
}

/// Pours from the container held by `arm`, rolled by `tilt_rad` about the grasp x axis, then
/// back upright. `None` when the arm holds no container.
pub fn pour(world: &mut World, arm: Arm, tilt_rad: f32) -> Option<PourOutcome> {
    let held = world.robot.arm(arm).held.clone()?;
    let opening = world.bodies[held.body].opening()?.clone();
    let tilted_grasp =
        world.robot.t_map_grasp(arm) * Iso::from_rotation(Rotation::from_rotation_x(tilt_rad));
    let pose = tilted_grasp * held.t_grasp_body;
    let up = pose.rotation * Vector::Z;
    let tilt_from_vertical = up.z.clamp(-1.0, 1.0).acos();
    let mut outcome = PourOutcome {
        tilt_from_vertical_rad: tilt_from_vertical,
        spill_angle_rad: opening.spill_angle_rad,
        poured: Vec::new(),
        into: None,
    };
    if tilt_from_vertical < opening.spill_angle_rad || held.contents.is_empty() {
        return Some(outcome);
    }
    let lip = lip_point(&opening, &pose);
    let target = target_below(world, held.body, &held.contents, lip);
    outcome.into = target;
    let source = world.bodies[held.body].name.clone();
    for (k, (id, _)) in held.contents.iter().enumerate() {
        let landing = match target {
            Some(t) => {
                world.bodies[t].pose * Vector::new(0.01 * k as f32, 0.0, 0.0)
                    + Vector::new(0.0, 0.0, 0.05 + 0.03 * k as f32)
            }
            None => lip + Vector::new(0.0, 0.0, -0.01),
        };
        let body = &mut world.bodies[*id];
        let centre_offset = body.pose.translation - body.aabb().center();
        body.pose.translation = landing + centre_offset;
        body.state = BodyState::Upright;
        let (_fall, _) = world.drop_to_rest(*id);
        let name = world.bodies[*id].name.clone();
        match target {
            Some(t) => {
                let into = world.bodies[t].name.clone();
                world.event("poured", &name, format!("from {source} into {into}"));
            }
            None => {
                let place = world.describe_rest(*id, None);
                world.event(
                    "dropped",
                    &name,
                    format!("spilled from {source}, landed {place}"),
                );
            }
        }
        outcome.poured.push(*id);
    }
    if let Some(h) = world.robot.arm_mut(arm).held.as_mut() {
        h.contents.clear();
    }
    Some(outcome)
}

/// The lowest point of the rim of a container at `pose`, in the map: where content leaves.
fn lip_point(opening: &Opening, pose: &Iso) -> Vector {
    let down_local = pose.rotation.inverse() * Vector::NEG_Z;
    let horiz = Vector::new(down_local.x, down_local.y, 0.0).normalize_or_zero();
    let edge = if opening.round {
        horiz * opening.inner_half_m[0]
    } else {
        let tx = opening.inner_half_m[0] / horiz.x.abs().max(1e-6);
        let ty = opening.inner_half_m[1] / horiz.y.abs().max(1e-6);
        horiz * tx.min(ty)
    };
    pose * (edge + Vector::new(0.0, 0.0, opening.rim_z_m))
}

/// The container (other than the source and its contents) whose opening lies under `lip`.
fn target_below(
    world: &World,
    source: BodyId,
    contents: &[(BodyId, Iso)],
    lip: Vector,
) -> Option<BodyId> {
    world.bodies.iter().enumerate().find_map(|(id, b)| {
        let o = b.opening()?;
        if id == source || contents.iter().any(|(c, _)| *c == id) {
            return None;
        }
        let local = b.pose.inverse_transform_point(lip);
        (o.contains_xy(local) && local.z > o.bottom_z_m).then_some(id)
    })
}
