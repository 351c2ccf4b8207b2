//! People: someone who takes objects grabs one offered within reach of their hand and pulls
//! it; the pull displaces a compliant hand (the driver reports the displacement) and the
//! person keeps the object once the robot opens. Someone who holds an object out lets go when
//! the robot's gripper holds it.

use interfaces::Arm;
use parry3d::math::{Pose as Iso, Vector};

use crate::world::{BodyId, BodyState, World};

/// How far a person's pull displaces a compliant hand, metres.
pub const PULL_DISPLACEMENT_M: f32 = 0.06;

/// Lets every person react to the robot: grab offered objects, pull, let go of given ones.
pub fn update(world: &mut World) {
    for pi in 0..world.people.len() {
        let hand = world.people[pi].hand_map();
        if let Some(given) = world.people[pi].holds
            && let BodyState::HeldByRobot(_) = world.bodies[given].state
        {
            let name = world.bodies[given].name.clone();
            let person = world.people[pi].name.clone();
            world.people[pi].holds = None;
            world.event("received", &name, format!("from {person}"));
        }
        if !world.people[pi].takes || world.people[pi].holds.is_some() {
            continue;
        }
        for arm in [Arm::Right, Arm::Left] {
            let Some(held) = world.robot.arm(arm).held.as_ref() else {
                continue;
            };
            let centre = world.bodies[held.body].aabb().center();
            let within = (centre - hand).length() <= world.people[pi].reach_m;
            if within && world.people[pi].grabbing.is_none() {
                world.people[pi].grabbing = Some(arm);
            }
            if world.people[pi].grabbing == Some(arm) {
                pull(world, arm, hand, centre);
            }
        }
    }
}

/// The person pulls the held object towards their hand: the hand moves along its compliant
/// axes (base frame) by up to [`PULL_DISPLACEMENT_M`].
fn pull(world: &mut World, arm: Arm, hand_map: Vector, object_map: Vector) {
    let base = world.robot.t_map_base();
    let dir_base = base.rotation.inverse() * (hand_map - object_map).normalize_or_zero();
    let a = world.robot.arm_mut(arm);
    let mut d = dir_base * PULL_DISPLACEMENT_M;
    for k in 0..3 {
        if !a.compliant[k] {
            d[k] = 0.0;
        }
    }
    a.displacement_m = d;
}

/// A person takes the body from the robot: it goes to their hand.
pub fn take_from_robot(world: &mut World, pi: usize, id: BodyId) {
    let person = &mut world.people[pi];
    person.grabbing = None;
    person.holds = Some(id);
    let hand = person.hand_map();
    let name = person.name.clone();
    let body = &mut world.bodies[id];
    let lift = -body.local_aabb().mins.z + 0.02;
    body.pose = Iso::from_parts(hand + Vector::new(0.0, 0.0, lift), body.pose.rotation);
    body.state = BodyState::HeldByPerson(pi);
    let object = body.name.clone();
    world.event("handed_over", &object, format!("to {name}"));
}
