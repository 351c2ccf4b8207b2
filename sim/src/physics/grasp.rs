//! Closing a parallel gripper: the fingers close until they touch; the gripper holds a body
//! only when both fingers touch it (it is straddled within the opening) and both contact
//! normals lie within the friction cone of the closing direction. Long objects grasped across
//! their principal axis far from the centre of mass are marked to slip when lifted.

use interfaces::Arm;
use parry3d::math::{Pose as Iso, Vector};
use parry3d::query::{self, ShapeCastOptions};

use super::{ContactModel, GRAVITY_MPS2};
use crate::robot::Held;
use crate::robot::hand::{HandPart, hand_pieces};
use crate::world::{BodyId, BodyState, World};

/// How a close ended.
#[derive(Debug, Clone, PartialEq)]
pub struct CloseOutcome {
    /// Final opening, metres.
    pub width_m: f32,
    /// What is now held.
    pub held: Option<Held>,
    /// Why nothing is held, when nothing is.
    pub miss: Option<String>,
}

/// One finger's first contact while closing.
#[derive(Debug, Clone, Copy)]
struct FingerHit {
    distance_m: f32,
    normal_map: Vector,
    point_map: Vector,
}

/// Casts one finger along its closing direction over the full opening against one body.
fn finger_hit(
    world: &World,
    id: BodyId,
    finger_pose: &Iso,
    shape: &dyn parry3d::shape::Shape,
    dir_map: Vector,
    width_m: f32,
) -> Option<FingerHit> {
    let body = &world.bodies[id];
    body.parts
        .iter()
        .filter_map(|p| {
            let pose = body.part_pose(p);
            let opts = ShapeCastOptions {
                max_time_of_impact: width_m,
                stop_at_penetration: false,
                ..Default::default()
            };
            let hit = query::cast_shapes(
                finger_pose,
                dir_map,
                shape,
                &pose,
                Vector::ZERO,
                p.shape.as_ref(),
                opts,
            )
            .ok()??;
            Some(FingerHit {
                distance_m: hit.time_of_impact,
                normal_map: pose.rotation * hit.normal2,
                point_map: pose * hit.witness2,
            })
        })
        .min_by(|a, b| a.distance_m.total_cmp(&b.distance_m))
}

/// The movable body both fingers touch first while closing, with each finger's contact.
fn straddled_body(world: &World, arm: Arm) -> Option<(BodyId, FingerHit, FingerHit)> {
    let width = world.robot.arm(arm).width_m;
    let grasp = world.robot.t_map_grasp(arm);
    let pieces = hand_pieces(&world.geometry.gripper, width);
    let right = pieces.iter().find(|p| p.part == HandPart::RightFinger)?;
    let left = pieces.iter().find(|p| p.part == HandPart::LeftFinger)?;
    let y_map = grasp.rotation * Vector::Y;
    let mut best: Option<(BodyId, FingerHit, FingerHit)> = None;
    for (id, body) in world.bodies.iter().enumerate() {
        if !body.is_movable() || matches!(body.state, BodyState::HeldByRobot(_)) {
            continue;
        }
        let hr = finger_hit(
            world,
            id,
            &(grasp * right.t_grasp_part),
            right.shape.as_ref(),
            y_map,
            width,
        );
        let hl = finger_hit(
            world,
            id,
            &(grasp * left.t_grasp_part),
            left.shape.as_ref(),
            -y_map,
            width,
        );
        if let (Some(hr), Some(hl)) = (hr, hl)
            && best
                .as_ref()
                .is_none_or(|(_, r, l)| hr.distance_m + hl.distance_m < r.distance_m + l.distance_m)
        {
            best = Some((id, hr, hl));
        }
    }
    best
}

/// Why the contacts do not hold: a contact normal outside the friction cone of its finger's
/// closing direction.
fn outside_cone(name: &str, hits: [(&str, FingerHit, Vector); 2], friction: f32) -> Option<String> {
    let cone = friction.atan();
    hits.iter().find_map(|(finger, hit, closing)| {
        let c = -hit.normal_map.dot(*closing);
        (c < cone.cos()).then(|| {
            let angle = c.clamp(-1.0, 1.0).acos().to_degrees();
            format!(
                "{name} slipped out: the {finger} finger's contact is {angle:.1}° off the closing direction, outside the friction cone of {:.1}°",
                cone.to_degrees()
            )
        })
    })
}

/// Closes the gripper of `arm` where it is.
pub fn close(world: &World, arm: Arm, model: &ContactModel, payload_kg: f32) -> CloseOutcome {
    let width = world.robot.arm(arm).width_m;
    let grasp = world.robot.t_map_grasp(arm);
    let y_map = grasp.rotation * Vector::Y;
    let Some((id, hr, hl)) = straddled_body(world, arm) else {
        return CloseOutcome {
            width_m: 0.0,
            held: None,
            miss: Some("the fingers closed on nothing".into()),
        };
    };
    let body = &world.bodies[id];
    let gap = width - hr.distance_m - hl.distance_m;
    let squeeze = if body.deformable { 0.6 * gap } else { 0.0 };
    let width_m = (gap - squeeze).max(0.0);
    if !body.deformable
        && let Some(miss) = outside_cone(
            &body.name,
            [("right", hr, y_map), ("left", hl, -y_map)],
            model.friction,
        )
    {
        return CloseOutcome {
            width_m: 0.0,
            held: None,
            miss: Some(miss),
        };
    }
    let shift = y_map * ((hr.distance_m - hl.distance_m) / 2.0) + Vector::new(0.0, 0.0, 0.002);
    let mut object_pose = body.pose;
    object_pose.translation += shift;
    let mid = (hr.point_map + hl.point_map) / 2.0 + shift;
    let slip = slip_reason(world, id, &object_pose, mid, y_map, model, payload_kg);
    let held = Held {
        body: id,
        t_grasp_body: grasp.inv_mul(&object_pose),
        slip,
        contents: Vec::new(),
    };
    CloseOutcome {
        width_m,
        held: Some(held),
        miss: None,
    }
}

/// Why the body would slip out when lifted: over the payload, or a long body grasped across
/// its principal axis whose gravity torque about the grasp axis exceeds the torsional friction
/// of the two contact patches (`2 μ F r`).
fn slip_reason(
    world: &World,
    id: BodyId,
    pose: &Iso,
    grasp_mid: Vector,
    axis: Vector,
    model: &ContactModel,
    payload_kg: f32,
) -> Option<String> {
    let body = &world.bodies[id];
    if body.mass_kg > payload_kg {
        return Some(format!(
            "{} weighs {:.2} kg, over the {payload_kg:.1} kg payload",
            body.name, body.mass_kg
        ));
    }
    if body.deformable {
        return None;
    }
    let he = body.local_aabb().half_extents();
    let mut order = [0usize, 1, 2];
    order.sort_by(|a, b| he[*b].total_cmp(&he[*a]));
    if he[order[0]] < model.long_ratio * he[order[1]] {
        return None;
    }
    let long_axis = pose.rotation * [Vector::X, Vector::Y, Vector::Z][order[0]];
    if long_axis.dot(axis).abs() > 0.5 {
        return None;
    }
    let com = pose * body.local_aabb().center();
    let r = com - grasp_mid;
    let torque = body.mass_kg * GRAVITY_MPS2 * r.cross(Vector::NEG_Z).dot(axis).abs();
    let capacity = 2.0 * model.friction * model.grip_force_n * model.patch_radius_m;
    (torque > capacity).then(|| {
        format!(
            "{} slipped: grasped {:.3} m from its centre of mass across its long axis, gravity torque {torque:.3} N·m exceeds the grip's {capacity:.3} N·m",
            body.name,
            r.length()
        )
    })
}
