//! Pushing: a body touched by a moving piece slides along with it, or, when the contact is
//! high enough for friction at its base to hold, tips about its far edge — past its tipping
//! point it falls over and stays fallen.
//!
//! Quasi-static rule: a push at height `h` above the support tips a body of base half-width
//! `b` (along the push) when `μ·h > b`; it falls once the pusher has advanced `d` with
//! `d / h > b / h_com` (the centre of mass passes over the edge).

use parry3d::bounding_volume::Aabb;
use parry3d::math::{Pose as Iso, Rotation, Vector};
use parry3d::query::Ray;

use super::ContactModel;
use super::sweep::PieceOwner;
use crate::world::{BodyId, BodyState, World};

/// How a pushed body moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PushMode {
    /// It slides with the pusher.
    Slide,
    /// It tilts about its far edge; `contact_h_m` above its base, falls at `fall_ratio`.
    Tip {
        /// Height of the contact above the body's base, metres.
        contact_h_m: f32,
        /// `b / h_com`: advance over contact height at which it falls.
        fall_ratio: f32,
    },
    /// It fell over and no longer follows the pusher.
    Fallen,
}

/// One body being pushed during a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Push {
    /// The body.
    pub body: BodyId,
    /// What pushes it.
    pub pusher: PieceOwner,
    /// How it moves.
    pub mode: PushMode,
    /// Horizontal push direction (unit).
    pub dir: Vector,
    /// Distance the pusher advanced since contact, metres.
    pub travel_m: f32,
}

/// Half-width of a body's footprint along a horizontal direction, and its centre-of-mass
/// height above its base, metres.
fn base_half_and_com(world: &World, id: BodyId, dir: Vector) -> (f32, f32) {
    let body = &world.bodies[id];
    let local = body.local_aabb();
    let he = local.half_extents();
    let axes = [
        body.pose.rotation * Vector::X,
        body.pose.rotation * Vector::Y,
        body.pose.rotation * Vector::Z,
    ];
    let b = (0..3)
        .map(|i| (axes[i].dot(dir)).abs() * he[i])
        .sum::<f32>();
    let aabb = body.aabb();
    (b, aabb.center().z - aabb.mins.z)
}

impl Push {
    /// Starts a push of `body` by `pusher` (whose bounding box is `pusher_aabb`), moving by
    /// `vel` per step. The push acts at the middle of the heights they share.
    pub fn start(
        world: &World,
        body: BodyId,
        pusher: PieceOwner,
        pusher_aabb: &Aabb,
        vel: Vector,
        model: &ContactModel,
    ) -> Push {
        let dir = Vector::new(vel.x, vel.y, 0.0).normalize_or_zero();
        let (b, h_com) = base_half_and_com(world, body, dir);
        let target = &world.bodies[body];
        let t = target.aabb();
        let contact_z = (pusher_aabb.mins.z.max(t.mins.z) + pusher_aabb.maxs.z.min(t.maxs.z)) / 2.0;
        let contact_h = contact_z - t.mins.z;
        let upright = target.state == BodyState::Upright && !target.deformable;
        let mode = if upright && model.friction * contact_h > b && h_com > 0.0 {
            PushMode::Tip {
                contact_h_m: contact_h,
                fall_ratio: b / h_com,
            }
        } else {
            PushMode::Slide
        };
        Push {
            body,
            pusher,
            mode,
            dir,
            travel_m: 0.0,
        }
    }

    /// The pusher moved by `delta` (map): slide along or tilt further, falling past the tipping point.
    pub fn advance(&mut self, world: &mut World, delta: Vector) {
        let along = Vector::new(delta.x, delta.y, 0.0).dot(self.dir).max(0.0);
        self.travel_m += along;
        match self.mode {
            PushMode::Slide => {
                let b = &mut world.bodies[self.body];
                b.pose.translation += self.dir * along;
            }
            PushMode::Tip {
                contact_h_m,
                fall_ratio,
            } => {
                if self.travel_m / contact_h_m > fall_ratio {
                    topple(world, self.body, self.dir);
                    self.mode = PushMode::Fallen;
                }
            }
            PushMode::Fallen => {}
        }
    }

    /// Settles the body after the sweep and records what happened to it.
    pub fn finish(&self, world: &mut World) {
        let name = world.bodies[self.body].name.clone();
        let by = self.pusher.describe(world);
        match self.mode {
            PushMode::Fallen => world.event("knocked_over", &name, format!("by the {by}")),
            PushMode::Tip { .. } => world.event(
                "pushed",
                &name,
                format!("tilted by the {by} and stood back up"),
            ),
            PushMode::Slide => world.event(
                "pushed",
                &name,
                format!("{:.3} m by the {by}", self.travel_m),
            ),
        }
        if let Some(fall) = settle(world, self.body)
            && fall > 0.05
        {
            world.event(
                "dropped",
                &name,
                format!("fell {fall:.2} m off its support after the push"),
            );
        }
    }
}

/// Lays a body on its side, rotated 90° about its far bottom edge in the push direction.
pub fn topple(world: &mut World, id: BodyId, dir: Vector) {
    let (b, h_com) = base_half_and_com(world, id, dir);
    let body = &mut world.bodies[id];
    let support_z = body.aabb().mins.z;
    let axis = Vector::Z.cross(dir).normalize_or_zero();
    let turn = Rotation::from_axis_angle(axis, std::f32::consts::FRAC_PI_2);
    let centre = body.aabb().center() + dir * (b + h_com) - Vector::new(0.0, 0.0, h_com);
    let rotation = turn * body.pose.rotation;
    let offset = body.pose.translation - body.aabb().center();
    body.pose = Iso::from_parts(centre + turn * offset, rotation);
    let lift = support_z - body.aabb().mins.z;
    body.pose.translation.z += lift;
    body.state = BodyState::Fallen;
}

/// Drops a body whose centre of mass is no longer over anything it touches onto what is below
/// its centre; returns the fall in metres when it fell.
pub fn settle(world: &mut World, id: BodyId) -> Option<f32> {
    let aabb = world.bodies[id].aabb();
    let centre = aabb.center();
    let ray = Ray::new(
        Vector::new(centre.x, centre.y, aabb.mins.z + 0.001),
        Vector::NEG_Z,
    );
    let (below, _) = world.cast_ray(&ray, 20.0, Some(id))?;
    if below <= 0.02 {
        let (fall, _) = world.drop_to_rest(id);
        return (fall > 0.001).then_some(fall);
    }
    let body = &mut world.bodies[id];
    body.pose.translation.z -= below + 0.001;
    body.state = BodyState::Fallen;
    Some(below)
}
