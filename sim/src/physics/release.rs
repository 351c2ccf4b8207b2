//! Opening a gripper that holds something: a person who has grabbed the object keeps it
//! (handover); otherwise it drops onto whatever is below it.

use interfaces::Arm;
use parry3d::math::Vector;

use super::ContactModel;
use crate::scenario::ContainerKind;
use crate::world::{BodyId, BodyState, World};

/// Releases what the gripper of `arm` holds; returns the body released.
pub fn release(world: &mut World, arm: Arm, model: &ContactModel) -> Option<BodyId> {
    let held = world.robot.arm_mut(arm).held.take()?;
    let id = held.body;
    world.robot.arm_mut(arm).displacement_m = Vector::ZERO;
    let grabbing = world.people.iter().position(|p| p.grabbing == Some(arm));
    if let Some(pi) = grabbing {
        super::people::take_from_robot(world, pi, id);
        return Some(id);
    }
    drop_body(world, id, model);
    Some(id)
}

/// Lets a body fall onto what is below it and records `placed`, `disposed` or `dropped`.
pub fn drop_body(world: &mut World, id: BodyId, model: &ContactModel) {
    world.bodies[id].state = BodyState::Upright;
    straighten(world, id);
    let (fall, onto) = world.drop_to_rest(id);
    let settled = super::push::settle(world, id).unwrap_or(0.0);
    let name = world.bodies[id].name.clone();
    let place = world.describe_rest(id, onto);
    let container = world.container_of(id).map(|c| {
        (
            world.bodies[c].opening().map(|o| o.kind),
            world.bodies[c].name.clone(),
        )
    });
    match container {
        Some((Some(ContainerKind::TrashBin), bin)) => {
            world.event("disposed", &name, format!("into {bin}"))
        }
        Some((_, c)) => world.event("placed", &name, format!("into {c}")),
        None if fall + settled <= model.place_fall_m => world.event("placed", &name, place),
        None => world.event(
            "dropped",
            &name,
            format!("fell {:.2} m and landed {place}", fall + settled),
        ),
    }
}

/// A released body that was nearly upright stands upright again (its roll and pitch go to
/// zero); one tilted more keeps its orientation.
fn straighten(world: &mut World, id: BodyId) {
    let body = &mut world.bodies[id];
    let up = body.pose.rotation * Vector::Z;
    if up.z > 0.94 {
        let (_, _, yaw) = crate::convert::rpy(&body.pose.rotation);
        let centre = body.aabb().center();
        body.pose.rotation = parry3d::math::Rotation::from_rotation_z(yaw);
        let shift = centre - body.aabb().center();
        body.pose.translation += shift;
    }
}
