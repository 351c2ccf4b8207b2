//! The simulated world: bodies, people, rooms and doors, the robot's true state, and the log
//! of world events.
//!
//! [`World::build`] makes a world from a checked scenario and a seed (random placements are
//! drawn from it), refusing overlapping bodies and bodies that rest on nothing.

mod body;
mod build;
mod placement;
pub mod ray_cast;
mod shapes;
pub mod support;

use std::collections::BTreeSet;

use interfaces::{Arm, Pose2, RobotGeometry, WorldEvent};
use parry3d::bounding_volume::Aabb;
use parry3d::math::{Pose as Iso, Vector};
use parry3d::query::{Ray, RayCast};

pub use body::{Body, BodyId, BodyKind, BodyState, Opening, Part};
pub use build::draw_localisation_error;
pub use shapes::person_hand_local;

use crate::robot::Robot;

/// A world that cannot be built from its scenario.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum WorldError {
    /// Two bodies intersect where they were placed.
    #[error("`{a}` overlaps `{b}` where it is placed; move one of them apart")]
    Overlap {
        /// The body placed.
        a: String,
        /// The body it intersects.
        b: String,
    },
    /// A body's centre is not above its support.
    #[error(
        "`{body}` at ({x_m:.3}, {y_m:.3}) rests on nothing: its centre is not above `{support}`"
    )]
    RestsOnNothing {
        /// The body.
        body: String,
        /// The support it names.
        support: String,
        /// Map x, metres.
        x_m: f64,
        /// Map y, metres.
        y_m: f64,
    },
    /// Random placement found no free spot.
    #[error(
        "cannot place `{body}` on `{support}` within its random region: {tries} draws all overlapped or missed the support"
    )]
    NoFreeSpot {
        /// The body.
        body: String,
        /// Its support.
        support: String,
        /// Draws tried.
        tries: usize,
    },
    /// A shape cannot be built.
    #[error("`{body}`: {message}")]
    Shape {
        /// The body.
        body: String,
        /// What is wrong.
        message: String,
    },
}

/// A room: its inner rectangle in the map.
#[derive(Debug, Clone, PartialEq)]
pub struct Room {
    /// Name.
    pub name: String,
    /// Smallest inner corner, metres.
    pub min_m: [f32; 2],
    /// Largest inner corner, metres.
    pub max_m: [f32; 2],
}

/// A door: an opening between two points on a wall's centre line.
#[derive(Debug, Clone, PartialEq)]
pub struct Door {
    /// Name.
    pub name: String,
    /// One side of the opening, map metres.
    pub a_m: [f32; 2],
    /// The other side.
    pub b_m: [f32; 2],
}

/// A person.
#[derive(Debug, Clone, PartialEq)]
pub struct Person {
    /// Name.
    pub name: String,
    /// Their body.
    pub body: BodyId,
    /// Where they stand.
    pub pose: Pose2,
    /// Height, metres.
    pub height_m: f32,
    /// Reach around the hand, metres.
    pub reach_m: f32,
    /// True when they take offered objects.
    pub takes: bool,
    /// What they hold.
    pub holds: Option<BodyId>,
    /// The robot arm whose held object they have grabbed and pull at.
    pub grabbing: Option<Arm>,
}

impl Person {
    /// Their hand in the map.
    pub fn hand_map(&self) -> Vector {
        crate::convert::iso_from_pose2(&self.pose) * person_hand_local(self.height_m)
    }
}

/// The whole simulated world.
#[derive(Debug, Clone)]
pub struct World {
    /// Every body; the index is the body id (per-pixel ids are `id + 1`).
    pub bodies: Vec<Body>,
    /// People.
    pub people: Vec<Person>,
    /// Rooms.
    pub rooms: Vec<Room>,
    /// Doors.
    pub doors: Vec<Door>,
    /// The robot's true state.
    pub robot: Robot,
    /// The robot's geometry.
    pub geometry: RobotGeometry,
    /// Every event so far, in order.
    pub events: Vec<WorldEvent>,
    /// Doors the robot drove through.
    pub doors_passed: BTreeSet<String>,
    /// The current simulated time, seconds (stamps of new events).
    pub time_s: f64,
    /// Noise of the IR distance sensors: standard deviation in metres and the seed it is
    /// drawn from (a function of the hand's pose, so the same run reads the same).
    pub ir_noise: (f32, u64),
}

impl World {
    /// The body named `name`.
    pub fn body_id(&self, name: &str) -> Option<BodyId> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// Records an event at the current time.
    pub fn event(&mut self, kind: &str, subject: &str, detail: String) {
        tracing::debug!(kind, subject, %detail, "world event");
        self.events.push(WorldEvent {
            stamp_s: self.time_s,
            kind: kind.to_owned(),
            subject: subject.to_owned(),
            detail,
        });
    }

    /// The nearest hit of a map-frame ray within `max_m` against every body and the floor,
    /// skipping `exclude`: distance along the (unit) ray and the body (`None` for the floor).
    pub fn cast_ray(
        &self,
        ray: &Ray,
        max_m: f32,
        exclude: Option<BodyId>,
    ) -> Option<(f32, Option<BodyId>)> {
        let mut best: Option<(f32, Option<BodyId>)> = None;
        let mut limit = max_m;
        if ray.dir.z < -1e-6 {
            let t = -ray.origin.z / ray.dir.z;
            if t >= 0.0 && t < limit {
                limit = t;
                best = Some((t, None));
            }
        }
        for (id, body) in self.bodies.iter().enumerate() {
            if Some(id) == exclude || body.aabb().cast_local_ray(ray, limit, true).is_none() {
                continue;
            }
            for part in &body.parts {
                let pose = body.part_pose(part);
                let shape = part.shape.as_ref();
                let planes = ray_cast::FacePlanes::of_shape(shape);
                if let Some(hit) = ray_cast::cast_ray_and_get_normal(
                    shape,
                    planes.as_ref(),
                    &pose,
                    ray,
                    limit,
                    true,
                ) {
                    let t = hit.time_of_impact;
                    limit = t;
                    best = Some((t, Some(id)));
                }
            }
        }
        best
    }

    /// Bounding boxes of every body, by id.
    pub fn aabbs(&self) -> Vec<Aabb> {
        self.bodies.iter().map(Body::aabb).collect()
    }

    /// The pose of the robot's base in the map.
    pub fn t_map_base(&self) -> Iso {
        self.robot.t_map_base()
    }
}
