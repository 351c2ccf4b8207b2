//! Closing a parallel gripper. The fingers close until they touch; each finger is cast across
//! the opening against every body, so a finger that reaches a neighbour before the object
//! between the fingers is a collision and the grasp is refused. The gripper holds a rigid body
//! only when both fingers touch it and each finger's contact patch — the pad area that touches
//! a face of the body within the friction cone of the closing direction — is large enough
//! (the faces are found by casting rays from points over the pad, so an edge or a corner
//! under a finger shows its own faces, not the finger's). A deformable body conforms to the
//! pads, so its faces need no cone, but both fingers must still press on it. Every grasp must
//! carry its weight by friction (`m·g ≤ 2·μ·F`), else the body slips out when lifted; long
//! bodies grasped across their principal axis far from the centre of mass slip by torque.

use interfaces::Arm;
use parry3d::bounding_volume::BoundingVolume;
use parry3d::math::{Pose as Iso, Vector};
use parry3d::query::{self, Ray, ShapeCastOptions};

use super::{ContactModel, GRAVITY_MPS2};
use crate::robot::hand::{FINGER_THICKNESS_M, HandPart, hand_pieces};
use crate::robot::{Held, RobotLimits};
use crate::world::ray_cast::{FacePlanes, cast_ray_and_get_normal};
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
    /// A finger that closed into a body other than the one between the fingers.
    pub collision: Option<FingerCollision>,
}

/// A finger that ran into a body while closing.
#[derive(Debug, Clone, PartialEq)]
pub struct FingerCollision {
    /// The body it ran into.
    pub body: BodyId,
    /// The finger.
    pub finger: HandPart,
}

/// One finger's first contact with one body while closing.
#[derive(Debug, Clone, Copy)]
struct FingerHit {
    body: BodyId,
    distance_m: f32,
    point_map: Vector,
}

/// One closing finger: its pose, shape and closing direction in the map.
struct Finger {
    part: HandPart,
    pose: Iso,
    shape: parry3d::shape::SharedShape,
    dir_map: Vector,
}

impl Finger {
    fn name(&self) -> &'static str {
        match self.part {
            HandPart::RightFinger => "right",
            _ => "left",
        }
    }
}

/// The two fingers of `arm` as they are now.
fn fingers(world: &World, arm: Arm) -> Vec<Finger> {
    let width = world.robot.arm(arm).width_m;
    let grasp = world.robot.t_map_grasp(arm);
    let y_map = grasp.rotation * Vector::Y;
    hand_pieces(&world.geometry.gripper, width)
        .into_iter()
        .filter_map(|p| {
            let dir_map = match p.part {
                HandPart::RightFinger => y_map,
                HandPart::LeftFinger => -y_map,
                _ => return None,
            };
            Some(Finger {
                part: p.part,
                pose: grasp * p.t_grasp_part,
                shape: p.shape,
                dir_map,
            })
        })
        .collect()
}

/// Every body one finger touches when cast along its closing direction over `width_m`,
/// nearest first. Bodies the robot holds are skipped; a contact the finger only grazes at the
/// start (moving along the surface) does not count.
fn finger_hits(world: &World, finger: &Finger, width_m: f32) -> Vec<FingerHit> {
    let start = finger.shape.compute_aabb(&finger.pose);
    let end_pose = Iso::from_parts(
        finger.pose.translation + finger.dir_map * width_m,
        finger.pose.rotation,
    );
    let swept = start.merged(&finger.shape.compute_aabb(&end_pose));
    let mut hits: Vec<FingerHit> = world
        .bodies
        .iter()
        .enumerate()
        .filter(|(_, b)| !matches!(b.state, BodyState::HeldByRobot(_)))
        .filter(|(_, b)| b.aabb().intersects(&swept))
        .filter_map(|(id, body)| {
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
                        &finger.pose,
                        finger.dir_map,
                        finger.shape.as_ref(),
                        &pose,
                        Vector::ZERO,
                        p.shape.as_ref(),
                        opts,
                    )
                    .ok()??;
                    let normal = pose.rotation * hit.normal2;
                    let grazing = hit.time_of_impact < 1e-4 && normal.dot(finger.dir_map) > -0.05;
                    (!grazing).then(|| FingerHit {
                        body: id,
                        distance_m: hit.time_of_impact,
                        point_map: pose * hit.witness2,
                    })
                })
                .min_by(|a, b| a.distance_m.total_cmp(&b.distance_m))
        })
        .collect();
    hits.sort_by(|a, b| a.distance_m.total_cmp(&b.distance_m));
    hits
}

/// The movable body both fingers touch first while closing.
fn straddled(world: &World, hits: [&[FingerHit]; 2]) -> Option<(FingerHit, FingerHit)> {
    let mut best: Option<(FingerHit, FingerHit)> = None;
    for hr in hits[0] {
        let body = &world.bodies[hr.body];
        if !body.is_movable() {
            continue;
        }
        let Some(hl) = hits[1].iter().find(|h| h.body == hr.body) else {
            continue;
        };
        if best
            .as_ref()
            .is_none_or(|(r, l)| hr.distance_m + hl.distance_m < r.distance_m + l.distance_m)
        {
            best = Some((*hr, *hl));
        }
    }
    best
}

/// What one finger's pad touches on a body: the sampled pad area within the pads' compliance
/// of the first contact, the part of it on faces within the friction cone, that part's extent
/// along the finger and across it, and the steepest face under the contact.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Patch {
    touching_m2: f32,
    in_cone_m2: f32,
    in_cone_extent_m: [f32; 2],
    worst_angle_rad: f32,
}

/// Casts rays from points over the inner face of `finger` along its closing direction against
/// `body`; `depth_m` is how far past the first contact the surface still touches the pad.
fn pad_patch(
    world: &World,
    finger: &Finger,
    body: BodyId,
    width_m: f32,
    depth_m: f32,
    cone_rad: f32,
    sample_m: f32,
) -> Patch {
    let g = &world.geometry.gripper;
    let (hl, hz) = (g.finger_length_m as f32 / 2.0, g.height_m as f32 / 2.0);
    let face_y = match finger.part {
        HandPart::RightFinger => FINGER_THICKNESS_M / 2.0,
        _ => -FINGER_THICKNESS_M / 2.0,
    };
    let nx = ((2.0 * hl / sample_m).round() as usize).max(1);
    let nz = ((2.0 * hz / sample_m).round() as usize).max(1);
    let b = &world.bodies[body];
    let poses: Vec<Iso> = b.parts.iter().map(|p| b.part_pose(p)).collect();
    let planes: Vec<Option<FacePlanes>> = b
        .parts
        .iter()
        .map(|p| FacePlanes::of_shape(p.shape.as_ref()))
        .collect();
    // (pad x, pad z, distance, angle off the closing direction) of every ray that hits.
    let mut rays: Vec<(f32, f32, f32, f32)> = Vec::with_capacity((nx + 1) * (nz + 1));
    for ix in 0..=nx {
        for iz in 0..=nz {
            let x = -hl + 2.0 * hl * ix as f32 / nx as f32;
            let z = -hz + 2.0 * hz * iz as f32 / nz as f32;
            let origin = finger.pose * Vector::new(x, face_y, z);
            let ray = Ray::new(origin, finger.dir_map);
            let nearest = b
                .parts
                .iter()
                .zip(poses.iter().zip(&planes))
                .filter_map(|(p, (pose, planes))| {
                    let shape = p.shape.as_ref();
                    cast_ray_and_get_normal(shape, planes.as_ref(), pose, &ray, width_m, true)
                })
                .min_by(|a, b| a.time_of_impact.total_cmp(&b.time_of_impact));
            if let Some(hit) = nearest {
                let c = (-hit.normal.dot(finger.dir_map)).clamp(-1.0, 1.0);
                rays.push((x, z, hit.time_of_impact, c.acos()));
            }
        }
    }
    let cell = sample_m * sample_m;
    let first = rays.iter().map(|r| r.2).fold(f32::INFINITY, f32::min);
    let mut patch = Patch {
        touching_m2: 0.0,
        in_cone_m2: 0.0,
        in_cone_extent_m: [0.0; 2],
        worst_angle_rad: 0.0,
    };
    let (mut lo, mut hi) = ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2]);
    for &(x, z, _, angle) in rays.iter().filter(|r| r.2 <= first + depth_m) {
        patch.touching_m2 += cell;
        patch.worst_angle_rad = patch.worst_angle_rad.max(angle);
        if angle <= cone_rad {
            patch.in_cone_m2 += cell;
            lo = [lo[0].min(x), lo[1].min(z)];
            hi = [hi[0].max(x), hi[1].max(z)];
        }
    }
    if patch.in_cone_m2 > 0.0 {
        patch.in_cone_extent_m = [hi[0] - lo[0] + sample_m, hi[1] - lo[1] + sample_m];
    }
    patch
}

/// Smallest extent of a contact patch along the finger and across it, metres.
pub const MIN_PATCH_EXTENT_M: f32 = 0.005;

/// Why the pads do not hold the body: a finger whose contact patch is on faces outside the
/// friction cone (an edge or a corner, a slanted face) or too small.
fn patch_miss(
    name: &str,
    finger: &str,
    p: &Patch,
    cone_rad: f32,
    model: &ContactModel,
) -> Option<String> {
    let mm2 = |a: f32| a * 1e6;
    if p.in_cone_m2 <= 0.0 {
        return Some(format!(
            "{name} slipped out: under the {finger} finger's contact its faces are up to {:.1}° off the closing direction (an edge, a corner or a slanted face), outside the friction cone of {:.1}°",
            p.worst_angle_rad.to_degrees(),
            cone_rad.to_degrees()
        ));
    }
    let narrow = p.in_cone_extent_m[0].min(p.in_cone_extent_m[1]);
    if p.in_cone_m2 < model.min_patch_m2 || narrow < MIN_PATCH_EXTENT_M {
        return Some(format!(
            "{name} slipped out: the {finger} finger touches it over {:.0} mm² within the friction cone, {:.1} × {:.1} mm (along × across the finger); a grip needs {:.0} mm² at least {:.0} mm each way",
            mm2(p.in_cone_m2),
            p.in_cone_extent_m[0] * 1e3,
            p.in_cone_extent_m[1] * 1e3,
            mm2(model.min_patch_m2),
            MIN_PATCH_EXTENT_M * 1e3
        ));
    }
    None
}

/// Closes the gripper of `arm` where it is.
pub fn close(world: &World, arm: Arm, model: &ContactModel, limits: &RobotLimits) -> CloseOutcome {
    let width = world.robot.arm(arm).width_m;
    let grasp = world.robot.t_map_grasp(arm);
    let y_map = grasp.rotation * Vector::Y;
    let fingers = fingers(world, arm);
    let [right, left] = fingers.as_slice() else {
        return CloseOutcome {
            width_m: width,
            held: None,
            miss: Some("the hand has no fingers".into()),
            collision: None,
        };
    };
    let hits = [
        finger_hits(world, right, width),
        finger_hits(world, left, width),
    ];
    let target = straddled(world, [&hits[0], &hits[1]]);
    // A finger reaching another body before the straddled one (or any body, with none
    // straddled) stops there: the fingers move together, so the gripper stops.
    let limit = |i: usize| target.map_or(width, |(r, l)| [r, l][i].distance_m) - 1e-4;
    let blocker = [0usize, 1]
        .into_iter()
        .filter_map(|i| {
            hits[i]
                .iter()
                .find(|h| target.is_none_or(|(r, _)| h.body != r.body) && h.distance_m < limit(i))
                .map(|h| (i, *h))
        })
        .min_by(|a, b| a.1.distance_m.total_cmp(&b.1.distance_m));
    if let Some((i, h)) = blocker {
        let finger = [right, left][i];
        let straddled_note = target.map_or(String::new(), |(r, _)| {
            format!(
                " before `{}` between the fingers",
                world.bodies[r.body].name
            )
        });
        return CloseOutcome {
            width_m: (width - 2.0 * h.distance_m).max(0.0),
            held: None,
            miss: Some(format!(
                "the {} finger closed into `{}`{straddled_note}; the grasp is refused",
                finger.name(),
                world.bodies[h.body].name
            )),
            collision: Some(FingerCollision {
                body: h.body,
                finger: finger.part,
            }),
        };
    }
    let Some((hr, hl)) = target else {
        return CloseOutcome {
            width_m: 0.0,
            held: None,
            miss: Some("the fingers closed on nothing".into()),
            collision: None,
        };
    };
    let id = hr.body;
    let body = &world.bodies[id];
    let gap = width - hr.distance_m - hl.distance_m;
    let squeeze = if body.deformable { 0.6 * gap } else { 0.0 };
    let width_m = (gap - squeeze).max(0.0);
    let cone = body.friction.atan();
    let depth = if body.deformable {
        squeeze / 2.0 + model.pad_compliance_m
    } else {
        model.pad_compliance_m
    };
    for finger in [right, left] {
        let p = pad_patch(world, finger, id, width, depth, cone, model.pad_sample_m);
        // A deformable body conforms to the pad: its faces need no cone, its patch is all the
        // pad area pressing into it.
        let p = if body.deformable {
            Patch {
                in_cone_m2: p.touching_m2,
                worst_angle_rad: 0.0,
                in_cone_extent_m: if p.touching_m2 > 0.0 {
                    [f32::INFINITY; 2]
                } else {
                    [0.0; 2]
                },
                ..p
            }
        } else {
            p
        };
        if let Some(miss) = patch_miss(&body.name, finger.name(), &p, cone, model) {
            return CloseOutcome {
                width_m: gap,
                held: None,
                miss: Some(miss),
                collision: None,
            };
        }
    }
    let shift = y_map * ((hr.distance_m - hl.distance_m) / 2.0) + Vector::new(0.0, 0.0, 0.002);
    let mut object_pose = body.pose;
    object_pose.translation += shift;
    let mid = (hr.point_map + hl.point_map) / 2.0 + shift;
    let slip = slip_reason(world, id, &object_pose, mid, y_map, model, limits);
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
        collision: None,
    }
}

/// Mass of a body with what rests inside it, kilograms.
fn carried_mass_kg(world: &World, id: BodyId) -> f32 {
    let inside: f32 = (0..world.bodies.len())
        .filter(|b| *b != id && world.container_of(*b) == Some(id))
        .map(|b| world.bodies[b].mass_kg)
        .sum();
    world.bodies[id].mass_kg + inside
}

/// Why the body would slip out when lifted: over the payload, heavier than the grip's
/// friction carries (`m·g > 2·μ·F`), or a long body grasped across its principal axis whose
/// gravity torque about the grasp axis exceeds the torsional friction of the two contact
/// patches (`2·μ·F·r`).
fn slip_reason(
    world: &World,
    id: BodyId,
    pose: &Iso,
    grasp_mid: Vector,
    axis: Vector,
    model: &ContactModel,
    limits: &RobotLimits,
) -> Option<String> {
    let body = &world.bodies[id];
    let mass = carried_mass_kg(world, id);
    if mass > limits.payload_kg {
        return Some(format!(
            "{} weighs {mass:.2} kg, over the {:.1} kg payload",
            body.name, limits.payload_kg
        ));
    }
    let weight = mass * GRAVITY_MPS2;
    let grip = 2.0 * body.friction * limits.grip_force_n;
    if weight > grip {
        return Some(format!(
            "{} slipped: its weight {weight:.1} N ({mass:.2} kg) exceeds the grip's friction 2·μ·F = {grip:.1} N (μ = {:.2}, F = {:.0} N)",
            body.name, body.friction, limits.grip_force_n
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
    let torque = mass * GRAVITY_MPS2 * r.cross(Vector::NEG_Z).dot(axis).abs();
    let capacity = 2.0 * body.friction * limits.grip_force_n * model.patch_radius_m;
    (torque > capacity).then(|| {
        format!(
            "{} slipped: grasped {:.3} m from its centre of mass across its long axis, gravity torque {torque:.3} N·m exceeds the grip's {capacity:.3} N·m",
            body.name,
            r.length()
        )
    })
}
