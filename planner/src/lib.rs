//! Efficient grasp planning after Stückler et al. (ECMR 2011), Sec. V: feasible,
//! collision-free side and top grasps from an object's raw points in a millisecond.
//!
//! Data enters as the object's points, the obstacle points (every other point above the
//! support plane) and the support height, all in the base frame (x forward, y left, z up),
//! with the robot's [`RobotGeometry`](interfaces::RobotGeometry) as data. [`plan`] measures the
//! object (principal axes of the horizontal projection, bounding box, height), samples side
//! grasps on an ellipse around the box and top grasps along both principal axes, rejects
//! each infeasible or colliding candidate with its [`RejectReason`](interfaces::RejectReason)
//! (grasp width, object height, reachability, shoulder circle, forearm cone, gripper circle,
//! checked against the obstacles projected into a 2-D grid), ranks the rest and chooses
//! between the best side and the best top grasp. It returns an
//! [`interfaces::GraspPlan`]. [`service`] answers the same over Zenoh; [`render_top_down`]
//! draws the candidates like the paper's Fig. 3.
//!
//! ```
//! use interfaces::RobotGeometry;
//! use planner::{PlannerOptions, plan};
//!
//! // The top of a pen lying in front of the right arm (14 cm long, 8 mm wide, 1 cm high).
//! let pen: Vec<[f32; 3]> = (0..140)
//!     .flat_map(|i| (0..5).map(move |j| [0.446 + 0.002 * j as f32, -0.27 + 0.001 * i as f32, 0.76]))
//!     .collect();
//! let plan = plan(&pen, &[], 0.75, &RobotGeometry::cosero(), &PlannerOptions::default()).unwrap();
//! let grasp = plan.chosen.unwrap();
//! assert_eq!(grasp.kind.as_str(), "top");
//! assert!(grasp.width_m < 0.02);
//! ```

mod candidate;
mod choice;
mod convex_polygon;
mod error;
mod filters;
mod footprint;
mod obstacle_grid;
mod options;
mod plan;
mod ranking;
mod render;
mod sampling;
pub mod service;

pub use error::PlanError;
pub use options::PlannerOptions;
pub use plan::plan;
pub use render::{RenderOptions, TopDownImage, render_top_down, top_down_colours};
