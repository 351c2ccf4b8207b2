//! Pushing: a body touched by a moving piece slides along with it, or, when the contact is
//! high enough for friction at its base to hold, tips about its far edge — past its tipping
//! point it falls over and stays fallen. A sliding body is swept against the other bodies: one
//! it can push slides along with it, anything else stops it (and the robot pushing it).
//!
//! Quasi-static rule: a push at height `h` above the support tips a body of base half-width
//! `b` (along the push) when `μ·h > b`; it falls once the pusher has advanced `d` with
//! `d / h > b / h_com` (the centre of mass passes over the edge).

use parry3d::bounding_volume::Aabb;
use parry3d::math::{Pose as Iso, Rotation, Vector};
use parry3d::query::Ray;

use parry3d::query::{self, ShapeCastOptions};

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
    /// Where the pusher touches it, in the pushing piece's frame (a turning piece pushes with
    /// the speed of that point).
    pub pusher_point: Vector,
    /// How it moves.
    pub mode: PushMode,
    /// Horizontal push direction (unit).
    pub dir: Vector,
    /// Distance the pusher advanced since contact, metres.
    pub travel_m: f32,
    /// Bodies the sliding body pushes along in turn, in the order it reached them.
    pub carried: Vec<BodyId>,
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
    /// Starts a push of `body` by `pusher` touching it at `pusher_point` (in the pusher's
    /// frame; the pusher's bounding box is `pusher_aabb`), moving by
    /// `vel` per step. The push acts at the middle of the heights they share; the body's own
    /// friction coefficient decides between sliding and tipping.
    pub fn start(
        world: &World,
        body: BodyId,
        pusher: PieceOwner,
        pusher_point: Vector,
        pusher_aabb: &Aabb,
        vel: Vector,
    ) -> Push {
        let dir = Vector::new(vel.x, vel.y, 0.0).normalize_or_zero();
        let (b, h_com) = base_half_and_com(world, body, dir);
        let target = &world.bodies[body];
        let t = target.aabb();
        let contact_z = (pusher_aabb.mins.z.max(t.mins.z) + pusher_aabb.maxs.z.min(t.maxs.z)) / 2.0;
        let contact_h = contact_z - t.mins.z;
        let upright = target.state == BodyState::Upright && !target.deformable;
        let mode = if upright && target.friction * contact_h > b && h_com > 0.0 {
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
            pusher_point,
            mode,
            dir,
            travel_m: 0.0,
            carried: Vec::new(),
        }
    }

    /// The pushed body and the bodies it carries along.
    pub fn moved_bodies(&self) -> impl Iterator<Item = BodyId> + '_ {
        std::iter::once(self.body).chain(self.carried.iter().copied())
    }

    /// The pusher moved by `delta` (map): slide along or tilt further, falling past the
    /// tipping point. Returns the body that stopped the slide, when one did: the pushed bodies
    /// then stop at it, and so must the pusher.
    pub fn advance(&mut self, world: &mut World, delta: Vector) -> Option<BodyId> {
        let along = Vector::new(delta.x, delta.y, 0.0).dot(self.dir).max(0.0);
        self.travel_m += along;
        match self.mode {
            PushMode::Slide => return self.slide(world, self.dir * along),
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
        None
    }

    /// Slides the pushed bodies by `step`: each is cast along it against the others (lifted
    /// 1 mm clear of its support); a pushable body reached joins the slide, anything else
    /// stops it at the contact.
    fn slide(&mut self, world: &mut World, step: Vector) -> Option<BodyId> {
        if step.length_squared() < 1e-14 {
            return None;
        }
        for _ in 0..world.bodies.len() {
            let moving: Vec<BodyId> = self.moved_bodies().collect();
            let Some((toi, hit)) = first_hit(world, &moving, step) else {
                move_bodies(world, &moving, step);
                return None;
            };
            let other = &world.bodies[hit];
            if other.is_pushable() && other.state == BodyState::Upright {
                self.carried.push(hit);
                continue;
            }
            move_bodies(world, &moving, step * (toi - 1e-3).max(0.0));
            return Some(hit);
        }
        None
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
        for &c in &self.carried {
            let carried = world.bodies[c].name.clone();
            world.event("pushed", &carried, format!("by {name}, pushed by the {by}"));
        }
        for id in self.moved_bodies().collect::<Vec<_>>() {
            if let Some(fall) = settle(world, id)
                && fall > 0.05
            {
                let n = world.bodies[id].name.clone();
                world.event(
                    "dropped",
                    &n,
                    format!("fell {fall:.2} m off its support after the push"),
                );
            }
        }
    }
}

/// The earliest contact, as a fraction of `step`, of any of the `moving` bodies translated by
/// `step` with a body not among them (bodies held by the robot or a person are skipped).
fn first_hit(world: &World, moving: &[BodyId], step: Vector) -> Option<(f32, BodyId)> {
    let lift = Vector::new(0.0, 0.0, 0.001);
    let mut best: Option<(f32, BodyId)> = None;
    for &m in moving {
        let body = &world.bodies[m];
        let mut swept = body.aabb();
        swept.mins += step.min(Vector::ZERO) + lift;
        swept.maxs += step.max(Vector::ZERO) + lift;
        for (id, other) in world.bodies.iter().enumerate() {
            if moving.contains(&id)
                || matches!(
                    other.state,
                    BodyState::HeldByRobot(_) | BodyState::HeldByPerson(_)
                )
                || !parry3d::bounding_volume::BoundingVolume::intersects(&swept, &other.aabb())
            {
                continue;
            }
            for p in &body.parts {
                let mut pose = body.part_pose(p);
                pose.translation += lift;
                for q in &other.parts {
                    let opts = ShapeCastOptions {
                        max_time_of_impact: best.map_or(1.0, |b| b.0),
                        stop_at_penetration: false,
                        ..Default::default()
                    };
                    if let Ok(Some(hit)) = query::cast_shapes(
                        &pose,
                        step,
                        p.shape.as_ref(),
                        &other.part_pose(q),
                        Vector::ZERO,
                        q.shape.as_ref(),
                        opts,
                    ) && best.is_none_or(|b| hit.time_of_impact < b.0)
                    {
                        best = Some((hit.time_of_impact, id));
                    }
                }
            }
        }
    }
    best
}

fn move_bodies(world: &mut World, ids: &[BodyId], step: Vector) {
    for &id in ids {
        world.bodies[id].pose.translation += step;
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
