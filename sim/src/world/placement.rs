//! Placing bodies on their supports, fixed, drawn from a region or drawn over the whole
//! support, refusing overlaps and bodies that would rest on nothing.

use parry3d::bounding_volume::Aabb;
use parry3d::math::{Pose as Iso, Rotation, Vector};
use parry3d::query;
use parry3d::shape::Shape;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::support::Support;
use super::{Body, BodyId, BodyKind, World, WorldError};
use crate::scenario::PlacementSpec;

/// A rectangle or disc a body can be drawn on: its frame in the map (only x, y and yaw
/// matter) and half extents (`[r, r]` of a disc).
#[derive(Debug, Clone, Copy)]
struct Area {
    frame: Iso,
    half_m: [f32; 2],
    round: bool,
}

impl Area {
    /// True when the map point lies on the area, `margin_m` inside its edges.
    fn holds(&self, p: Vector, margin_m: f32) -> bool {
        let l = self.frame.inverse_transform_point(p);
        let (hx, hy) = (self.half_m[0] - margin_m, self.half_m[1] - margin_m);
        if self.round {
            hx >= 0.0 && l.x * l.x + l.y * l.y <= hx * hx
        } else {
            l.x.abs() <= hx && l.y.abs() <= hy
        }
    }

    /// True when the corners of the body's own bounding box, at `pose`, lie on the area,
    /// `margin_m` inside its edges.
    fn holds_footprint(&self, body: &Body, pose: &Iso, margin_m: f32) -> bool {
        let b = body.local_aabb();
        [
            (b.mins.x, b.mins.y),
            (b.mins.x, b.maxs.y),
            (b.maxs.x, b.mins.y),
            (b.maxs.x, b.maxs.y),
        ]
        .iter()
        .all(|&(x, y)| self.holds(pose * Vector::new(x, y, b.mins.z), margin_m))
    }

    /// A uniformly drawn map point (x, y) on the area, `margin_m` inside its edges.
    fn draw(&self, rng: &mut ChaCha8Rng, margin_m: f32) -> (f64, f64) {
        let (hx, hy) = (
            (self.half_m[0] - margin_m).max(0.0),
            (self.half_m[1] - margin_m).max(0.0),
        );
        let mut l = Vector::new(0.0, 0.0, 0.0);
        for _ in 0..PLACEMENT_TRIES {
            l = Vector::new(
                draw(rng, [-f64::from(hx), f64::from(hx)]) as f32,
                draw(rng, [-f64::from(hy), f64::from(hy)]) as f32,
                0.0,
            );
            if !self.round || l.x * l.x + l.y * l.y <= hx * hx {
                break;
            }
        }
        let p = self.frame * l;
        (f64::from(p.x), f64::from(p.y))
    }
}

/// Random draws before giving up on a free spot.
pub const PLACEMENT_TRIES: usize = 200;
/// Bodies are tested for overlap lifted by this much, so touching the support is not overlap.
const CONTACT_SLACK_M: f32 = 0.002;
/// How far apart `next_to` sets bodies with no gap: touching, as far as any sensor can tell.
const TOUCHING_M: f32 = 0.001;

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
        self.first_body(candidate, &lifted, aabb, skip, |p, ps, q, qs| {
            query::intersection_test(p, ps, q, qs).is_ok_and(|i| i.intersecting)
        })
    }

    /// The first body other than `skip` that `candidate` at `pose` comes nearer than `gap_m`
    /// to (none when `gap_m` is 0).
    fn first_within(
        &self,
        candidate: &Body,
        pose: &Iso,
        gap_m: f32,
        skip: Option<BodyId>,
    ) -> Option<BodyId> {
        if gap_m <= 0.0 {
            return None;
        }
        let mut aabb = candidate.aabb_at(pose);
        aabb.mins -= Vector::new(gap_m, gap_m, gap_m);
        aabb.maxs += Vector::new(gap_m, gap_m, gap_m);
        self.first_body(candidate, pose, aabb, skip, |p, ps, q, qs| {
            query::distance(p, ps, q, qs).is_ok_and(|d| d.distance < gap_m)
        })
    }

    /// The first body other than `skip` whose bounding box meets `aabb` and one of whose parts
    /// passes `test` against one of `candidate`'s parts at `pose`.
    fn first_body(
        &self,
        candidate: &Body,
        pose: &Iso,
        aabb: Aabb,
        skip: Option<BodyId>,
        test: impl Fn(&Iso, &dyn Shape, &Iso, &dyn Shape) -> bool,
    ) -> Option<BodyId> {
        self.bodies.iter().enumerate().find_map(|(id, other)| {
            if Some(id) == skip || !aabb_overlap(&aabb, &other.aabb()) {
                return None;
            }
            let hit = candidate.parts.iter().any(|p| {
                other.parts.iter().any(|q| {
                    test(
                        &(pose * p.local),
                        p.shape.as_ref(),
                        &other.part_pose(q),
                        q.shape.as_ref(),
                    )
                })
            });
            hit.then_some(id)
        })
    }

    /// The map (x, y) where `candidate`, turned to `yaw_deg` at `other`'s height, stands
    /// `gap_m` from `other` in the map direction `direction_rad` from its centre: cast in from
    /// beyond both bounding boxes until it touches, then set back by the gap.
    fn beside(
        &self,
        candidate: &Body,
        other: BodyId,
        direction_rad: f32,
        yaw_deg: f64,
        gap_m: f32,
    ) -> Option<(f64, f64)> {
        let target = &self.bodies[other];
        let centre = target.aabb().center();
        let dir = Vector::new(direction_rad.cos(), direction_rad.sin(), 0.0);
        let reach = target.aabb().half_extents().length()
            + candidate.local_aabb().half_extents().length()
            + gap_m
            + 0.01;
        let rotation = Rotation::from_rotation_z((yaw_deg as f32).to_radians());
        // The candidate's bounding-box centre over the line, at the target's centre height.
        let offset = rotation * candidate.local_aabb().center();
        let start = Iso::from_parts(centre + dir * reach - offset, rotation);
        let opts = query::ShapeCastOptions {
            max_time_of_impact: reach,
            stop_at_penetration: false,
            ..Default::default()
        };
        let toi = candidate
            .parts
            .iter()
            .flat_map(|p| target.parts.iter().map(move |q| (p, q)))
            .filter_map(|(p, q)| {
                query::cast_shapes(
                    &(start * p.local),
                    -dir,
                    p.shape.as_ref(),
                    &target.part_pose(q),
                    Vector::ZERO,
                    q.shape.as_ref(),
                    opts,
                )
                .ok()
                .flatten()
                .map(|hit| hit.time_of_impact)
            })
            .reduce(f32::min)?;
        let at = start.translation - dir * (toi - gap_m);
        Some((f64::from(at.x), f64::from(at.y)))
    }

    /// Where on `support` bodies can stand: the rooms for the floor (the whole plane when
    /// there are none, as a 20 m square), a furniture surface, a container's inside.
    fn support_areas(&self, support: &Support) -> Vec<Area> {
        let Some(id) = support.owner else {
            if self.rooms.is_empty() {
                return vec![Area {
                    frame: Iso::IDENTITY,
                    half_m: [10.0, 10.0],
                    round: false,
                }];
            }
            return self
                .rooms
                .iter()
                .map(|r| Area {
                    frame: Iso::translation(
                        (r.min_m[0] + r.max_m[0]) / 2.0,
                        (r.min_m[1] + r.max_m[1]) / 2.0,
                        0.0,
                    ),
                    half_m: [
                        (r.max_m[0] - r.min_m[0]) / 2.0,
                        (r.max_m[1] - r.min_m[1]) / 2.0,
                    ],
                    round: false,
                })
                .collect();
        };
        let body = &self.bodies[id];
        match &body.kind {
            BodyKind::Furniture { surfaces } => surfaces
                .iter()
                .filter(|s| s.name == support.name)
                .map(|s| Area {
                    frame: body.pose,
                    half_m: s.half_m,
                    round: false,
                })
                .collect(),
            BodyKind::Container(o) => vec![Area {
                frame: body.pose,
                half_m: o.inner_half_m,
                round: o.round,
            }],
            BodyKind::Object => {
                let (centre, half_m) = self.object_top(id);
                vec![Area {
                    frame: body.pose * Iso::translation(centre.x, centre.y, 0.0),
                    half_m,
                    round: false,
                }]
            }
            _ => Vec::new(),
        }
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
            PlacementSpec::Anywhere {
                margin_m,
                gap_m,
                yaw_deg,
            } => {
                let areas = self.support_areas(&support);
                let margin = *margin_m as f32;
                let mut found = None;
                for _ in 0..PLACEMENT_TRIES {
                    let Some(area) = areas.get(rng.random_range(0..areas.len().max(1))) else {
                        break;
                    };
                    let (x, y) = area.draw(rng, margin);
                    let pose = pose_at(x, y, draw(rng, *yaw_deg));
                    if area.holds_footprint(&body, &pose, margin)
                        && self.first_overlap(&body, &pose, None).is_none()
                        && self
                            .first_within(&body, &pose, *gap_m as f32, support.owner)
                            .is_none()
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
            PlacementSpec::NextTo {
                object,
                gap_m,
                direction_deg,
                yaw_deg,
            } => {
                let other = self
                    .body_id(object)
                    .ok_or_else(|| WorldError::RestsOnNothing {
                        body: body.name.clone(),
                        support: object.clone(),
                        x_m: 0.0,
                        y_m: 0.0,
                    })?;
                let gap = (*gap_m as f32).max(TOUCHING_M);
                let areas = self.support_areas(&support);
                let mut found = None;
                for _ in 0..PLACEMENT_TRIES {
                    let direction = (draw(rng, *direction_deg) as f32).to_radians();
                    let yaw = draw(rng, *yaw_deg);
                    let Some((x, y)) = self.beside(&body, other, direction, yaw, gap) else {
                        continue;
                    };
                    let pose = pose_at(x, y, yaw);
                    if areas.iter().any(|a| a.holds_footprint(&body, &pose, 0.0))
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
