//! Placing bodies on their supports, fixed or drawn at random, refusing overlaps and bodies
//! that would rest on nothing.

use parry3d::math::{Pose as Iso, Rotation, Vector};
use parry3d::query;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::{Body, BodyId, World, WorldError};
use crate::scenario::PlacementSpec;

/// Random draws before giving up on a free spot.
pub const PLACEMENT_TRIES: usize = 200;
/// Bodies are tested for overlap lifted by this much, so touching the support is not overlap.
const CONTACT_SLACK_M: f32 = 0.002;

impl World {
    /// The first body that `candidate` at `pose` intersects (lifted by a little, so resting on
    /// a support is not an intersection), skipping `skip`.
    pub fn first_overlap(
        &self,
        candidate: &Body,
        pose: &Iso,
        skip: Option<BodyId>,
    ) -> Option<BodyId> {
        let lifted = Iso::from_parts(
            pose.translation + Vector::new(0.0, 0.0, CONTACT_SLACK_M),
            pose.rotation,
        );
        let aabb = candidate.aabb_at(&lifted);
        self.bodies.iter().enumerate().find_map(|(id, other)| {
            if Some(id) == skip || !aabb_overlap(&aabb, &other.aabb()) {
                return None;
            }
            let hit = candidate.parts.iter().any(|p| {
                other.parts.iter().any(|q| {
                    query::intersection_test(
                        &(lifted * p.local),
                        p.shape.as_ref(),
                        &other.part_pose(q),
                        q.shape.as_ref(),
                    )
                    .is_ok_and(|i| i.intersecting)
                })
            });
            hit.then_some(id)
        })
    }

    /// Places `body` on the support named `on` as `placement` says and adds it to the world.
    pub fn place(
        &mut self,
        mut body: Body,
        on: &str,
        placement: &PlacementSpec,
        rng: &mut ChaCha8Rng,
    ) -> Result<BodyId, WorldError> {
        let support = self.support(on).ok_or_else(|| WorldError::RestsOnNothing {
            body: body.name.clone(),
            support: on.to_owned(),
            x_m: 0.0,
            y_m: 0.0,
        })?;
        let bottom = body.local_aabb().mins.z;
        let pose_at = |x: f64, y: f64, yaw_deg: f64| {
            Iso::from_parts(
                Vector::new(x as f32, y as f32, support.z_m - bottom),
                Rotation::from_rotation_z((yaw_deg as f32).to_radians()),
            )
        };
        let pose = match placement {
            PlacementSpec::Fixed { x_m, y_m, yaw_deg } => {
                let pose = pose_at(*x_m, *y_m, *yaw_deg);
                if !self.support_contains(&support, pose.translation) {
                    return Err(WorldError::RestsOnNothing {
                        body: body.name.clone(),
                        support: on.to_owned(),
                        x_m: *x_m,
                        y_m: *y_m,
                    });
                }
                if let Some(other) = self.first_overlap(&body, &pose, None) {
                    return Err(WorldError::Overlap {
                        a: body.name.clone(),
                        b: self.bodies[other].name.clone(),
                    });
                }
                pose
            }
            PlacementSpec::Random { x_m, y_m, yaw_deg } => {
                let mut found = None;
                for _ in 0..PLACEMENT_TRIES {
                    let pose = pose_at(draw(rng, *x_m), draw(rng, *y_m), draw(rng, *yaw_deg));
                    if self.support_contains(&support, pose.translation)
                        && self.first_overlap(&body, &pose, None).is_none()
                    {
                        found = Some(pose);
                        break;
                    }
                }
                found.ok_or_else(|| WorldError::NoFreeSpot {
                    body: body.name.clone(),
                    support: on.to_owned(),
                    tries: PLACEMENT_TRIES,
                })?
            }
        };
        body.pose = pose;
        self.bodies.push(body);
        Ok(self.bodies.len() - 1)
    }
}

fn draw(rng: &mut ChaCha8Rng, range: [f64; 2]) -> f64 {
    if range[1] > range[0] {
        rng.random_range(range[0]..=range[1])
    } else {
        range[0]
    }
}

fn aabb_overlap(a: &parry3d::bounding_volume::Aabb, b: &parry3d::bounding_volume::Aabb) -> bool {
    a.mins.x <= b.maxs.x
        && a.maxs.x >= b.mins.x
        && a.mins.y <= b.maxs.y
        && a.maxs.y >= b.mins.y
        && a.mins.z <= b.maxs.z
        && a.maxs.z >= b.mins.z
}
