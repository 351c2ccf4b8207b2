//! The simulated Cosero-like robot and its world, served over Zenoh like a real driver.
//!
//! A [`Scenario`] (TOML) describes rooms, furniture, containers, objects, people, scripted
//! operator messages and the score sheet. [`Simulation::new`] builds the [`World`] from it with a
//! seed; commands ([`Simulation::arm`], [`Simulation::gripper`], [`Simulation::base`], …) take
//! the message types of [`interfaces`] and reply with a [`interfaces::CommandResult`] whose
//! outcome is judged from geometry (parry3d sweeps, friction cones, tipping). Depth frames are
//! ray cast from the head camera with Kinect-like noise ([`NoiseModel`]). [`serve`] puts all of
//! it on Zenoh under `mantis/<robot>/robot/`; [`snapshot::write`] writes a frame with its ground
//! truth to disk; [`DepthCamera`] renders a world from any pose (the scenes of perception's
//! tests). Simulated time ([`Clock`]) jumps by each command's duration; in real-time
//! mode ([`Simulation::with_realtime`]) each command runs over its duration in wall time
//! (scaled by the clock's speed), can be stopped part-way, and a watchdog stops the robot when
//! the executive commanding it is gone.
//!
//! ```
//! let scenario = sim::Scenario::parse(r#"
//! [scenario]
//! name = "doc"
//! tree = "tree.xml"
//! time_limit_s = 60
//! [[furniture]]
//! name = "table"
//! kind = "table"
//! center_m = [1.0, 0.0]
//! size_m = [0.8, 1.2]
//! height_m = 0.75
//! [[object]]
//! name = "cup"
//! shape = { cylinder = { radius_m = 0.04, height_m = 0.1 } }
//! mass_kg = 0.2
//! colour = [200, 30, 30]
//! on = "table"
//! placement = { fixed = { x_m = 0.8, y_m = 0.0 } }
//! "#).unwrap();
//! let mut sim = sim::Simulation::new(&scenario, 7).unwrap();
//! let frame = sim.render(160, 120).frame;
//! assert_eq!(frame.depth_mm().len(), 160 * 120);
//! let turn = interfaces::HeadCommand { pan_rad: 0.3, tilt_rad: 0.8 };
//! let done = sim.head(&turn);
//! assert!(done.outcome.is_reached() && done.duration_s > 0.0);
//! ```

mod clock;
mod commands;
mod convert;
mod depth_camera;
mod execution_error;
mod noise;
mod operator;
mod physics;
mod realtime;
mod render;
mod robot;
mod scenario;
mod score;
mod service;
mod simulation;
pub mod snapshot;
mod world;

pub use clock::{Clock, MAX_SPEED, MAX_TIME_LIMIT_S};
pub use depth_camera::DepthCamera;
pub use execution_error::{ArmPoseError, ExecutionError};
pub use noise::NoiseModel;
pub use operator::OperatorScript;
pub use realtime::WATCHDOG_RANGE_MS;
pub use render::{FLOOR_ID, Rendered, intrinsics, resolution_error};
pub use scenario::{
    BadValue, MAX_CONVEX_PARTS, MAX_HULL_POINTS, MAX_MESH_FILE_BYTES, MAX_MESH_VERTICES, MeshError,
    Meshes, ObjectMesh, PlacementSpec, PredicateSpec, Scenario, ScenarioError, ScoreItemSpec,
    Trial, TrialsSpec,
};
pub use score::{ItemScore, PenaltyScore, ScoreReport, ScoreSheet};
pub use service::{MIN_REALTIME_SPEED, ServeOptions, ServiceError, SimService, serve, serve_with};
pub use simulation::Simulation;
pub use world::{BodyState, World, WorldError};

/// The renderer's stages, for sim's own tests and benches that check them one by one; not a
/// stable interface.
#[doc(hidden)]
pub mod internals {
    pub use crate::render::{Draw, cast_image, render, t_base_camera_of};
}
