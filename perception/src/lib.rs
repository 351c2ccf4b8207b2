//! Real-time table-top perception (Sec. IV-A of the seed paper).
mod cloud;
mod lzf;
mod pcd;

pub use cloud::{CloudError, DepthRange, OrganizedCloud};
pub use lzf::LzfError;
pub use pcd::{PcdError, parse_pcd, read_pcd};
