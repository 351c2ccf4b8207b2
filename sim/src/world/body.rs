//! Bodies of the world: walls, furniture, containers, objects and people, each a set of
//! primitive parts at a pose.

use interfaces::Arm;
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::math::{Pose as Iso, Vector};
use parry3d::shape::SharedShape;

use crate::scenario::ContainerKind;

/// Index of a body in [`crate::World::bodies`].
pub type BodyId = usize;

/// One primitive of a body, placed in the body's frame.
#[derive(Clone)]
pub struct Part {
    /// The primitive (cuboid, cylinder, ball, capsule or convex polyhedron).
    pub shape: SharedShape,
    /// Its pose in the body frame.
    pub local: Iso,
}

impl std::fmt::Debug for Part {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Part")
            .field("shape", &self.shape.shape_type())
            .field("local", &self.local)
            .finish()
    }
}

/// A horizontal surface things can stand on, in the owning body's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    /// `table`, or `shelf:1` for a shelf level.
    pub name: String,
    /// Height of the surface above the body's origin, metres.
    pub z_m: f32,
    /// Half extents of the usable area in the body's x and y, centred on the body origin.
    pub half_m: [f32; 2],
}

/// The opening of a container, in the container's frame (origin at its bounding-box centre).
#[derive(Debug, Clone, PartialEq)]
pub struct Opening {
    /// Bowl, basket, trash bin or cup.
    pub kind: ContainerKind,
    /// Inner half extents `[x, y]` of a box, or `[r, r]` of a cylinder, metres.
    pub inner_half_m: [f32; 2],
    /// True for a cylinder.
    pub round: bool,
    /// Height of the inner bottom above the origin, metres.
    pub bottom_z_m: f32,
    /// Height of the rim above the origin, metres.
    pub rim_z_m: f32,
    /// Tilt past which the content spills, radians.
    pub spill_angle_rad: f32,
}

impl Opening {
    /// True when a point in the container's frame lies inside its inner footprint.
    pub fn contains_xy(&self, p: Vector) -> bool {
        if self.round {
            p.x * p.x + p.y * p.y <= self.inner_half_m[0] * self.inner_half_m[0]
        } else {
            p.x.abs() <= self.inner_half_m[0] && p.y.abs() <= self.inner_half_m[1]
        }
    }
}

/// What a body is.
#[derive(Debug, Clone, PartialEq)]
pub enum BodyKind {
    /// A wall segment of a room.
    Wall,
    /// A table or shelf with surfaces.
    Furniture {
        /// The surfaces, top first.
        surfaces: Vec<Surface>,
    },
    /// An open container; it can be moved like an object.
    Container(Opening),
    /// A graspable object.
    Object,
    /// A person (index into [`crate::World::people`]).
    Person(usize),
}

/// Where a movable body is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyState {
    /// Standing as placed (possibly pushed).
    Upright,
    /// Knocked over: lying on its side, and it stays so.
    Fallen,
    /// In a robot gripper.
    HeldByRobot(Arm),
    /// In a person's hand (index into people).
    HeldByPerson(usize),
}

/// One body.
#[derive(Debug, Clone)]
pub struct Body {
    /// Unique name.
    pub name: String,
    /// Category label (the name when none was given).
    pub label: String,
    /// What it is.
    pub kind: BodyKind,
    /// Its primitives.
    pub parts: Vec<Part>,
    /// Pose of the body frame in the map.
    pub pose: Iso,
    /// Colour.
    pub colour: [u8; 3],
    /// Mass, kilograms (0 for static bodies).
    pub mass_kg: f32,
    /// Coulomb friction coefficient against the fingers and supports.
    pub friction: f32,
    /// Deformable like cloth.
    pub deformable: bool,
    /// The depth camera gets no reading from it (glass, matte black); the IR distance sensors
    /// and contacts still do.
    pub depth_invisible: bool,
    /// Where it is.
    pub state: BodyState,
}

/// Bodies heavier than this are not pushed: touching them is a collision, kilograms.
pub const PUSHABLE_MASS_KG: f32 = 5.0;

impl Body {
    /// True for objects and containers: things that can be pushed, grasped or dropped.
    pub fn is_movable(&self) -> bool {
        matches!(self.kind, BodyKind::Object | BodyKind::Container(_))
    }

    /// True when touching the body pushes it rather than counting as a collision.
    pub fn is_pushable(&self) -> bool {
        self.is_movable() && self.mass_kg <= PUSHABLE_MASS_KG
    }

    /// The map pose of one of the body's parts.
    pub fn part_pose(&self, part: &Part) -> Iso {
        self.pose * part.local
    }

    /// The body's bounding box in the map.
    pub fn aabb(&self) -> Aabb {
        self.aabb_at(&self.pose)
    }

    /// The bounding box the body would have at `pose`.
    pub fn aabb_at(&self, pose: &Iso) -> Aabb {
        let mut parts = self.parts.iter();
        let Some(first) = parts.next() else {
            return Aabb::new(pose.translation, pose.translation);
        };
        let mut aabb = first.shape.compute_aabb(&(pose * first.local));
        for p in parts {
            aabb.merge(&p.shape.compute_aabb(&(pose * p.local)));
        }
        aabb
    }

    /// The bounding box in the body's own frame.
    pub fn local_aabb(&self) -> Aabb {
        self.aabb_at(&Iso::IDENTITY)
    }

    /// The opening when the body is a container.
    pub fn opening(&self) -> Option<&Opening> {
        match &self.kind {
            BodyKind::Container(o) => Some(o),
            _ => None,
        }
    }
}
