//! The scenario file format: every table and field, as serde reads it.
//!
//! Every struct rejects unknown fields. Lengths are metres (`_m`), angles degrees (`_deg`),
//! masses kilograms, times seconds; positions are in the map frame (z up, floor at z = 0).

use serde::{Deserialize, Serialize};

/// A whole scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// What the run is: name, tree, time limit, robot start.
    pub scenario: ScenarioInfo,
    /// Simulator settings (camera, localisation error, speed).
    #[serde(default)]
    pub sim: SimSettings,
    /// Rooms with walls and doors.
    #[serde(default, rename = "room")]
    pub rooms: Vec<RoomSpec>,
    /// Tables and shelves.
    #[serde(default, rename = "furniture")]
    pub furniture: Vec<FurnitureSpec>,
    /// Bowls, baskets, trash bins, cups: open boxes or cylinders.
    #[serde(default, rename = "container")]
    pub containers: Vec<ContainerSpec>,
    /// Graspable objects.
    #[serde(default, rename = "object")]
    pub objects: Vec<ObjectSpec>,
    /// People who hand over or take objects.
    #[serde(default, rename = "person")]
    pub people: Vec<PersonSpec>,
    /// Scripted operator messages.
    #[serde(default, rename = "operator")]
    pub operator: Vec<OperatorSpec>,
    /// The score sheet's items.
    #[serde(default, rename = "score")]
    pub score: Vec<ScoreItemSpec>,
    /// Penalties counted from world events.
    #[serde(default)]
    pub penalties: PenaltySpec,
    /// Repeated trials instead of one run (the seed paper's Table II).
    #[serde(default)]
    pub trials: Option<TrialsSpec>,
}

/// The `[trials]` table: run the tree once per object and orientation, each object alone on
/// its support, turned evenly through `yaw_deg`, and count the grasps that hold.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialsSpec {
    /// The `[[object]]` names to try, in order.
    pub objects: Vec<String>,
    /// Trials per object.
    pub per_object: u32,
    /// Yaw range the orientations cover, degrees.
    pub yaw_deg: [f64; 2],
    /// Trials that must hold for the run to succeed.
    pub min_successes: u32,
    /// The arm that must hold the object (`right` or `left`); either when absent.
    #[serde(default)]
    pub arm: Option<interfaces::Arm>,
}

/// The `[scenario]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioInfo {
    /// Short name (used in reports).
    pub name: String,
    /// What the task is.
    #[serde(default)]
    pub description: String,
    /// The behavior tree, relative to the scenario file.
    pub tree: String,
    /// The robot's name (key expressions `mantis/<robot>/`).
    #[serde(default = "default_robot")]
    pub robot: String,
    /// Time limit of the run on the simulated clock, seconds.
    pub time_limit_s: f64,
    /// Seed used when the command line gives none.
    #[serde(default)]
    pub seed: u64,
    /// Where the robot starts in the map.
    #[serde(default)]
    pub start: Pose2Spec,
}

fn default_robot() -> String {
    "cosero".to_owned()
}

/// A planar pose: `{ x_m, y_m, yaw_deg }`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose2Spec {
    /// x in the map, metres.
    pub x_m: f64,
    /// y in the map, metres.
    pub y_m: f64,
    /// Heading, degrees.
    #[serde(default)]
    pub yaw_deg: f64,
}

/// The optional `[sim]` table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimSettings {
    /// Streamed camera resolution `[width, height]`, 16x12 to 1280x960 (the Kinect's
    /// `[640, 480]` by default).
    pub camera: [u32; 2],
    /// The camera's horizontal field of view, degrees (20–120); by default the Kinect's
    /// (525 px focal length at 640 px wide, 62.7°).
    pub camera_hfov_deg: Option<f64>,
    /// Simulated camera rate, frames per second.
    pub camera_rate_hz: f64,
    /// Bound of the localisation position error, metres.
    pub localisation_error_m: f64,
    /// Bound of the localisation heading error, degrees.
    pub localisation_error_deg: f64,
    /// Simulated seconds per wall second between commands (0 freezes time between commands).
    pub speed: f64,
    /// The depth camera's noise (`[sim.depth_noise]`; Kinect-like by default).
    pub depth_noise: crate::noise::NoiseModel,
    /// The arm's, the odometry's and the head's execution error (`[sim.execution_error]`);
    /// none when the table is absent, its documented defaults for the fields it leaves out.
    pub execution_error: Option<crate::execution_error::ExecutionError>,
}

impl SimSettings {
    /// The execution error in effect: the scenario's, or none.
    pub fn execution_error(&self) -> crate::execution_error::ExecutionError {
        self.execution_error
            .unwrap_or_else(crate::execution_error::ExecutionError::none)
    }
}

impl Default for SimSettings {
    fn default() -> Self {
        SimSettings {
            camera: [640, 480],
            camera_hfov_deg: None,
            camera_rate_hz: 30.0,
            localisation_error_m: 0.05,
            localisation_error_deg: 2.0,
            speed: 1.0,
            depth_noise: crate::noise::NoiseModel::default(),
            execution_error: None,
        }
    }
}

/// A `[[room]]`: an axis-aligned rectangle walled on four sides.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoomSpec {
    /// Unique name.
    pub name: String,
    /// Inner corner with the smallest x and y, metres.
    pub min_m: [f64; 2],
    /// Inner corner with the largest x and y, metres.
    pub max_m: [f64; 2],
    /// Wall height, metres.
    #[serde(default = "default_wall_height")]
    pub wall_height_m: f64,
    /// Wall thickness, metres.
    #[serde(default = "default_wall_thickness")]
    pub wall_thickness_m: f64,
    /// Wall colour.
    #[serde(default = "default_wall_colour")]
    pub colour: [u8; 3],
    /// Openings in the walls.
    #[serde(default, rename = "door")]
    pub doors: Vec<DoorSpec>,
}

fn default_wall_height() -> f64 {
    2.0
}
fn default_wall_thickness() -> f64 {
    0.1
}
fn default_wall_colour() -> [u8; 3] {
    [220, 210, 190]
}

/// Which wall of a room.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WallSide {
    /// The wall at `max_m[1]` (+y).
    North,
    /// The wall at `min_m[1]` (−y).
    South,
    /// The wall at `max_m[0]` (+x).
    East,
    /// The wall at `min_m[0]` (−x).
    West,
}

/// A `[[room.door]]`: an opening in one wall.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DoorSpec {
    /// Unique name (score predicates refer to it).
    pub name: String,
    /// The wall.
    pub wall: WallSide,
    /// Centre of the opening along the wall, as a map coordinate (x for north/south, y for
    /// east/west), metres.
    pub center_m: f64,
    /// Width of the opening, metres.
    pub width_m: f64,
}

/// What a piece of furniture is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FurnitureKind {
    /// A top on four legs.
    Table,
    /// Boards between two side panels, open at the front (−x of the shelf frame).
    Shelf,
}

/// A `[[furniture]]` entry: a table or a shelf.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FurnitureSpec {
    /// Unique name.
    pub name: String,
    /// Table or shelf.
    pub kind: FurnitureKind,
    /// Centre of the footprint in the map, metres.
    pub center_m: [f64; 2],
    /// Heading, degrees.
    #[serde(default)]
    pub yaw_deg: f64,
    /// Footprint `[length along x, depth along y]` in its own frame, metres.
    pub size_m: [f64; 2],
    /// Table: height of the top surface; shelf: height of the highest board, metres (0.3–1.0).
    pub height_m: f64,
    /// Shelf only: heights of the lower boards' top surfaces, metres.
    #[serde(default)]
    pub levels_m: Vec<f64>,
    /// Thickness of the top and boards, metres.
    #[serde(default = "default_board_thickness")]
    pub thickness_m: f64,
    /// Colour.
    #[serde(default = "default_furniture_colour")]
    pub colour: [u8; 3],
}

fn default_board_thickness() -> f64 {
    0.03
}
fn default_furniture_colour() -> [u8; 3] {
    [150, 110, 70]
}

/// A solid shape in the object's own frame (z up, origin at the centre of the bounding box).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeSpec {
    /// A box `size_m = [x, y, z]`.
    Box {
        /// Full extents, metres.
        size_m: [f64; 3],
    },
    /// An upright cylinder.
    Cylinder {
        /// Radius, metres.
        radius_m: f64,
        /// Height, metres.
        height_m: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius, metres.
        radius_m: f64,
    },
    /// A capsule lying along x (a banana, a carrot, a pen).
    Capsule {
        /// Radius, metres.
        radius_m: f64,
        /// Length of the cylindrical part (total length is this plus two radii), metres.
        length_m: f64,
    },
    /// The convex hull of points given relative to the object's origin.
    ConvexHull {
        /// At least four points not in one plane, metres.
        points_m: Vec<[f64; 3]>,
    },
    /// A mesh of convex parts read from a Wavefront OBJ file, one part per object or group (a
    /// cup with its handle, a curved banana, a bowl with a rim): z up, metres times `scale`,
    /// recentred on its bounding box (`scenario::meshes`).
    Mesh {
        /// The OBJ file, relative to the scenario file (or absolute).
        file: String,
        /// Factor from the file's units to metres (0.001 for a file in millimetres).
        #[serde(default = "default_mesh_scale")]
        scale: f64,
    },
    /// Shapes joined into one rigid body (a mug with its handle, a banana of tilted capsules).
    /// Unlike the others it is not recentred: the object's origin is where the parts' offsets
    /// start (a mug's axis, say), and its lowest point rests on the support.
    Compound {
        /// One to [`MAX_COMPOUND_PARTS`] parts, none itself a compound or a mesh.
        parts: Vec<PartSpec>,
    },
}

fn default_mesh_scale() -> f64 {
    1.0
}

/// Most parts a compound shape may have.
pub const MAX_COMPOUND_PARTS: usize = 16;

/// One part of a compound shape: a shape placed in the object's frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartSpec {
    /// The part's shape, in its own frame (origin at the centre of its bounding box).
    pub shape: ShapeSpec,
    /// Where the part's origin is in the object's frame, metres.
    pub at_m: [f64; 3],
    /// The part's roll, pitch and yaw in the object's frame (applied z·y·x), degrees.
    #[serde(default)]
    pub rpy_deg: [f64; 3],
}

/// Where a body goes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum PlacementSpec {
    /// At this position and heading.
    Fixed {
        /// Map x, metres.
        x_m: f64,
        /// Map y, metres.
        y_m: f64,
        /// Heading, degrees.
        #[serde(default)]
        yaw_deg: f64,
    },
    /// Drawn uniformly from the region and yaw range with the run's seed.
    Random {
        /// `[min, max]` map x, metres.
        x_m: [f64; 2],
        /// `[min, max]` map y, metres.
        y_m: [f64; 2],
        /// `[min, max]` heading, degrees.
        #[serde(default)]
        yaw_deg: [f64; 2],
    },
    /// Drawn uniformly over the whole support (a table top, a container's inside, the floor
    /// of a room) with the run's seed: the body's footprint stays on the support `margin_m`
    /// inside its edges and at least `gap_m` from every other body (0: it may touch them).
    Anywhere {
        /// Distance the footprint keeps from the support's edges, metres.
        #[serde(default)]
        margin_m: f64,
        /// Smallest distance to every other body, metres (0: touching is allowed).
        #[serde(default)]
        gap_m: f64,
        /// `[min, max]` heading, degrees.
        #[serde(default)]
        yaw_deg: [f64; 2],
    },
    /// Beside another body placed before it: in a direction drawn from `direction_deg` (map
    /// frame, 0 = +x) from that body's centre, `gap_m` from it (0: touching, 1 mm apart), its
    /// footprint on the support; drawn with the run's seed.
    NextTo {
        /// The `[[object]]` or `[[container]]` it stands beside.
        object: String,
        /// Distance to that body, metres (0: touching).
        #[serde(default)]
        gap_m: f64,
        /// `[min, max]` direction from that body's centre, map degrees.
        #[serde(default = "all_directions")]
        direction_deg: [f64; 2],
        /// `[min, max]` heading, degrees.
        #[serde(default)]
        yaw_deg: [f64; 2],
    },
}

fn all_directions() -> [f64; 2] {
    [0.0, 360.0]
}

/// What kind of container.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContainerKind {
    /// A bowl.
    Bowl,
    /// A basket.
    Basket,
    /// A trash bin (releasing into it counts as disposing).
    TrashBin,
    /// A cup or mug that can be grasped and poured from.
    Cup,
}

/// The shape of a container: an open box or an open cylinder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ContainerShapeSpec {
    /// An open box `size_m = [x, y, z]` (outer extents).
    Box {
        /// Outer extents, metres.
        size_m: [f64; 3],
    },
    /// An open cylinder (outer radius and height).
    Cylinder {
        /// Outer radius, metres.
        radius_m: f64,
        /// Height, metres.
        height_m: f64,
    },
}

/// A `[[container]]` entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContainerSpec {
    /// Unique name.
    pub name: String,
    /// Label as perception or the task would name it.
    #[serde(default)]
    pub label: String,
    /// Bowl, basket, trash bin or cup.
    pub kind: ContainerKind,
    /// Outer shape.
    pub shape: ContainerShapeSpec,
    /// Wall and bottom thickness, metres.
    #[serde(default = "default_container_wall")]
    pub wall_m: f64,
    /// Mass, kilograms (a container at most the payload can be grasped).
    #[serde(default = "default_container_mass")]
    pub mass_kg: f64,
    /// Coulomb friction coefficient of its surface against the fingers and its support.
    #[serde(default = "default_friction")]
    pub friction: f64,
    /// Tilt from upright past which the content spills, degrees.
    #[serde(default = "default_spill_angle")]
    pub spill_angle_deg: f64,
    /// Colour.
    pub colour: [u8; 3],
    /// What it stands on: a furniture name (shelves: `name` for the top board, `name:N` for
    /// level N of `levels_m`), or `floor`.
    pub on: String,
    /// Where.
    pub placement: PlacementSpec,
}

fn default_container_wall() -> f64 {
    0.005
}
fn default_container_mass() -> f64 {
    0.3
}
fn default_spill_angle() -> f64 {
    60.0
}
/// Friction coefficient of objects and containers when the scenario gives none.
pub const DEFAULT_FRICTION: f64 = 0.5;
fn default_friction() -> f64 {
    DEFAULT_FRICTION
}

/// An `[[object]]` entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// Unique name.
    pub name: String,
    /// Label (category) as the task names it: `cup`, `tea_box`, `banana`.
    #[serde(default)]
    pub label: String,
    /// Shape and dimensions.
    pub shape: ShapeSpec,
    /// Mass, kilograms.
    pub mass_kg: f64,
    /// Coulomb friction coefficient of its surface against the fingers and its support.
    #[serde(default = "default_friction")]
    pub friction: f64,
    /// Colour.
    pub colour: [u8; 3],
    /// Rigid, or deformable like cloth (it conforms to the fingers: no friction cone on its
    /// contact normals, but both fingers must touch it and friction must carry its weight).
    #[serde(default)]
    pub deformable: bool,
    /// The depth camera gets no reading from it, as from glass or matte black surfaces; the
    /// IR distance sensors and contacts still do.
    #[serde(default)]
    pub depth_invisible: bool,
    /// What it rests on: furniture (`name` or `name:N` for a shelf level), a container, or
    /// `floor`. Absent when a person holds it.
    #[serde(default)]
    pub on: Option<String>,
    /// Where; absent when a person holds it.
    #[serde(default)]
    pub placement: Option<PlacementSpec>,
}

/// A `[[person]]` entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PersonSpec {
    /// Unique name.
    pub name: String,
    /// Where the person stands, facing along the heading.
    pub pose: Pose2Spec,
    /// Height, metres.
    #[serde(default = "default_person_height")]
    pub height_m: f64,
    /// How far from the hand the person reaches for an offered object, metres.
    #[serde(default = "default_reach")]
    pub reach_m: f64,
    /// True when the person takes objects offered within reach.
    #[serde(default)]
    pub takes: bool,
    /// The object the person holds out to the robot.
    #[serde(default)]
    pub holds: Option<String>,
    /// Colour of clothes.
    #[serde(default = "default_person_colour")]
    pub colour: [u8; 3],
}

fn default_person_height() -> f64 {
    1.7
}
fn default_reach() -> f64 {
    0.25
}
fn default_person_colour() -> [u8; 3] {
    [60, 80, 160]
}

/// When a scripted operator message is sent.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum OperatorWhen {
    /// When the robot asks (a query on `operator/<topic>`).
    Asked,
    /// Published once the simulated clock reaches this time, seconds.
    At {
        /// Simulated time, seconds.
        time_s: f64,
    },
}

/// An `[[operator]]` entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OperatorSpec {
    /// Topic: the key is `mantis/<robot>/operator/<topic>`.
    pub topic: String,
    /// Who speaks.
    #[serde(default = "default_speaker")]
    pub from: String,
    /// What is said (empty when `one_of` gives the choices).
    #[serde(default)]
    pub text: String,
    /// Instead of `text`: the answers one of which is said, drawn with the run's seed (the
    /// same seed, the same answer); a `[[score]]` item's `if_answer` can depend on it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub one_of: Vec<String>,
    /// When.
    pub when: OperatorWhen,
}

fn default_speaker() -> String {
    "operator".to_owned()
}

/// A condition on the world that earns a score item's points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum PredicateSpec {
    /// The object is inside the container.
    InContainer {
        /// Object name.
        object: String,
        /// Container name.
        container: String,
    },
    /// The object rests upright on the surface, optionally within `within_m` of another object.
    OnSurface {
        /// Object name.
        object: String,
        /// Furniture name (`name:N` for a shelf level) or `floor`.
        surface: String,
        /// Another object it must be near.
        #[serde(default)]
        near: Option<String>,
        /// Horizontal distance bound for `near`, metres.
        #[serde(default = "default_near")]
        within_m: f64,
    },
    /// A person holds the object.
    HeldByPerson {
        /// Object name.
        object: String,
        /// Person name.
        person: String,
    },
    /// The robot's base centre is in the rectangle.
    RobotInRegion {
        /// Smallest corner, map metres.
        min_m: [f64; 2],
        /// Largest corner, map metres.
        max_m: [f64; 2],
    },
    /// The robot drove through the door at least once.
    RobotThroughDoor {
        /// Door name.
        door: String,
    },
    /// The robot holds the object (in either gripper, or the one named).
    HeldByRobot {
        /// Object name.
        object: String,
        /// `right` or `left`; either when absent.
        #[serde(default)]
        arm: Option<interfaces::Arm>,
    },
}

fn default_near() -> f64 {
    0.15
}

/// A `[[score]]` item.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScoreItemSpec {
    /// What the task asks, as the score sheet prints it.
    pub task: String,
    /// Points for achieving it.
    pub points: i64,
    /// The condition, evaluated on the world at the end of the run.
    pub predicate: PredicateSpec,
    /// The item is on the sheet only when the operator's answer on this topic is this text
    /// (an `[[operator]]` entry with `one_of`); always on it when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub if_answer: Option<AnswerSpec>,
}

/// An operator answer a score item depends on: `{ topic, text }`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnswerSpec {
    /// The `[[operator]]` topic.
    pub topic: String,
    /// One of that entry's `one_of` answers (or its `text`).
    pub text: String,
}

/// The `[penalties]` table: points subtracted per event.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PenaltySpec {
    /// Per `dropped` event.
    pub dropped: i64,
    /// Per `knocked_over` event.
    pub knocked_over: i64,
    /// Per `collision` event.
    pub collision: i64,
    /// Per `pushed` event (the robot moved a body it did not grasp).
    pub pushed: i64,
}

impl Default for PenaltySpec {
    fn default() -> Self {
        PenaltySpec {
            dropped: 10,
            knocked_over: 10,
            collision: 5,
            pushed: 2,
        }
    }
}
