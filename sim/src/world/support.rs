//! What holds bodies up: named surfaces, container interiors, the floor; and dropping a
//! released body onto whatever is below it.

use parry3d::math::{Pose as Iso, Vector};
use parry3d::query::{self, ShapeCastOptions};

use super::{BodyId, BodyKind, World};

/// A place a body can stand on, resolved in the map.
#[derive(Debug, Clone, PartialEq)]
pub struct Support {
    /// Height of the surface, map metres.
    pub z_m: f32,
    /// The body it belongs to (`None` for the floor).
    pub owner: Option<BodyId>,
    /// Its name as the scenario writes it.
    pub name: String,
}

/// Tolerance for "resting on", metres.
pub const REST_TOLERANCE_M: f32 = 0.01;

impl World {
    /// Resolves a support name: `floor`, a furniture surface (`table`, `shelf:1`) or a container.
    pub fn support(&self, name: &str) -> Option<Support> {
        if name == "floor" {
            return Some(Support {
                z_m: 0.0,
                owner: None,
                name: name.to_owned(),
            });
        }
        let base = name.split(':').next().unwrap_or(name);
        let id = self.body_id(base)?;
        let body = &self.bodies[id];
        match &body.kind {
            BodyKind::Furniture { surfaces } => {
                surfaces.iter().find(|s| s.name == name).map(|s| Support {
                    z_m: body.pose.translation.z + s.z_m,
                    owner: Some(id),
                    name: name.to_owned(),
                })
            }
            BodyKind::Container(o) if base == name => Some(Support {
                z_m: (body.pose * Vector::new(0.0, 0.0, o.bottom_z_m)).z,
                owner: Some(id),
                name: name.to_owned(),
            }),
            BodyKind::Object if base == name && !body.deformable => Some(Support {
                z_m: body.aabb().maxs.z,
                owner: Some(id),
                name: name.to_owned(),
            }),
            _ => None,
        }
    }

    /// The top of an upright object as a rectangle in its own frame: centre and half extents
    /// `[x, y]` of its bounding box's top face.
    pub(crate) fn object_top(&self, id: BodyId) -> (Vector, [f32; 2]) {
        let local = self.bodies[id].local_aabb();
        let half = local.half_extents();
        (local.center(), [half.x, half.y])
    }

    /// True when the map point's x, y lies over the support's usable area.
    pub fn support_contains(&self, support: &Support, p: Vector) -> bool {
        let Some(id) = support.owner else {
            return self.rooms.is_empty()
                || self.rooms.iter().any(|r| {
                    p.x >= r.min_m[0] && p.x <= r.max_m[0] && p.y >= r.min_m[1] && p.y <= r.max_m[1]
                });
        };
        let body = &self.bodies[id];
        let local = body.pose.inverse_transform_point(p);
        match &body.kind {
            BodyKind::Furniture { surfaces } => surfaces
                .iter()
                .find(|s| s.name == support.name)
                .is_some_and(|s| local.x.abs() <= s.half_m[0] && local.y.abs() <= s.half_m[1]),
            BodyKind::Container(o) => o.contains_xy(local),
            BodyKind::Object => {
                let (c, half) = self.object_top(id);
                (local.x - c.x).abs() <= half[0] && (local.y - c.y).abs() <= half[1]
            }
            _ => false,
        }
    }

    /// The container the body is in: its centre over the opening and its bottom between the
    /// container's inner bottom and rim.
    pub fn container_of(&self, id: BodyId) -> Option<BodyId> {
        let body = self.bodies.get(id)?;
        let centre = body.aabb().center();
        let bottom = body.aabb().mins.z;
        self.bodies.iter().enumerate().find_map(|(cid, c)| {
            let o = c.opening()?;
            if cid == id {
                return None;
            }
            let local = c.pose.inverse_transform_point(centre);
            let lo = (c.pose * Vector::new(0.0, 0.0, o.bottom_z_m)).z - REST_TOLERANCE_M;
            let hi = (c.pose * Vector::new(0.0, 0.0, o.rim_z_m)).z;
            (o.contains_xy(local) && bottom >= lo && bottom <= hi).then_some(cid)
        })
    }

    /// The named surface (furniture surface or `floor`) the body rests on, if any; a body in a
    /// container rests on none.
    pub fn surface_of(&self, id: BodyId) -> Option<String> {
        let body = self.bodies.get(id)?;
        if self.container_of(id).is_some() {
            return None;
        }
        let aabb = body.aabb();
        let centre = aabb.center();
        if aabb.mins.z.abs() <= REST_TOLERANCE_M {
            return Some("floor".to_owned());
        }
        self.bodies.iter().find_map(|f| {
            let BodyKind::Furniture { surfaces } = &f.kind else {
                return None;
            };
            let local = f.pose.inverse_transform_point(centre);
            surfaces.iter().find_map(|s| {
                let z = f.pose.translation.z + s.z_m;
                let over = local.x.abs() <= s.half_m[0] && local.y.abs() <= s.half_m[1];
                (over && (aabb.mins.z - z).abs() <= REST_TOLERANCE_M).then(|| s.name.clone())
            })
        })
    }

    /// How far below its current pose body `id` would first touch something (or the floor),
    /// and what: `(distance_m, body or None for the floor)`.
    pub fn clearance_below(&self, id: BodyId) -> (f32, Option<BodyId>) {
        let body = &self.bodies[id];
        let aabb = body.aabb();
        let mut best = (aabb.mins.z.max(0.0), None);
        let down = Vector::NEG_Z;
        for (oid, other) in self.bodies.iter().enumerate() {
            if oid == id || matches!(other.state, super::BodyState::HeldByRobot(_)) {
                continue;
            }
            let oa = other.aabb();
            let overlaps_xy = oa.mins.x <= aabb.maxs.x
                && oa.maxs.x >= aabb.mins.x
                && oa.mins.y <= aabb.maxs.y
                && oa.maxs.y >= aabb.mins.y;
            if !overlaps_xy || oa.mins.z > aabb.maxs.z {
                continue;
            }
            for p in &body.parts {
                for q in &other.parts {
                    let hit = query::cast_shapes(
                        &body.part_pose(p),
                        down,
                        p.shape.as_ref(),
                        &other.part_pose(q),
                        Vector::ZERO,
                        q.shape.as_ref(),
                        ShapeCastOptions {
                            max_time_of_impact: best.0,
                            stop_at_penetration: false,
                            ..Default::default()
                        },
                    );
                    if let Ok(Some(h)) = hit
                        && h.time_of_impact < best.0
                    {
                        best = (h.time_of_impact, Some(oid));
                    }
                }
            }
        }
        best
    }

    /// Lowers body `id` until it rests on what is below it; returns the fall and the support.
    pub fn drop_to_rest(&mut self, id: BodyId) -> (f32, Option<BodyId>) {
        let (fall, onto) = self.clearance_below(id);
        let body = &mut self.bodies[id];
        body.pose = Iso::from_parts(
            body.pose.translation - Vector::new(0.0, 0.0, fall),
            body.pose.rotation,
        );
        (fall, onto)
    }

    /// Where a released body landed, as an event detail: `on table`, `in bowl`, `on floor`.
    pub fn describe_rest(&self, id: BodyId, onto: Option<BodyId>) -> String {
        if let Some(c) = self.container_of(id) {
            return format!("in {}", self.bodies[c].name);
        }
        if let Some(s) = self.surface_of(id) {
            return format!("on {s}");
        }
        match onto {
            Some(o) => format!("on {}", self.bodies[o].name),
            None => "on floor".to_owned(),
        }
    }
}
