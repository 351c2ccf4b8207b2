//! Real-time table-top perception (Sec. IV-A of the seed paper).
mod cloud;
mod lzf;
mod pcd;

pub use cloud::{CloudError, DepthRange, OrganizedCloud};
pub use lzf::LzfError;
pub use pcd::{PcdError, parse_pcd, read_pcd};
mod normals;
pub use normals::{IntegralNormals, NormalParams, Normals};
mod base_frame;
mod plane;
pub use base_frame::{BaseFrame, Orientation, UpError, UpSource, estimate_up};
pub use plane::{NoPlane, PlaneFinder, PlaneFit, PlaneParams, RegionOfInterest};
