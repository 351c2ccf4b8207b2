//! The depth camera: ray casts from the head camera against the world, Kinect-like noise,
//! and a colour image from the bodies' colours.
//!
//! The robot's own body is not rendered (a driver would mask it); what it holds is. Frames
//! carry the exact camera pose in the base frame and the base pose as localisation believes
//! it, like a real driver's.

mod raster;

use interfaces::{DepthFrame, Intrinsics};
use parry3d::math::Pose as Iso;

pub use raster::{FLOOR_ID, RayImage, cast_image};

use crate::convert::pose_from_iso;
use crate::noise::NoiseModel;
use crate::robot::kinematics::t_base_camera;
use crate::world::World;

/// Colour of the floor.
pub const FLOOR_RGB: [u8; 3] = [120, 120, 115];

/// Smallest image the camera renders, pixels (width, height).
pub const MIN_RESOLUTION: (u32, u32) = (16, 12);

/// Largest image the camera renders, pixels (width, height).
pub const MAX_RESOLUTION: (u32, u32) = (1280, 960);

/// The horizontal fields of view the camera may have, degrees.
pub const HFOV_RANGE_DEG: (f64, f64) = (20.0, 120.0);

/// Why `width × height` is not an image the camera renders, naming the valid sizes.
pub fn resolution_error(width: u32, height: u32) -> Option<String> {
    let ((lw, lh), (hw, hh)) = (MIN_RESOLUTION, MAX_RESOLUTION);
    if (lw..=hw).contains(&width) && (lh..=hh).contains(&height) {
        None
    } else {
        Some(format!(
            "resolution {width}x{height} is outside {lw}x{lh} to {hw}x{hh}"
        ))
    }
}

/// The camera's intrinsics at `width × height`: square pixels, the principal point at the
/// centre, the focal length from the horizontal field of view, or the Kinect's (525 px at
/// 640 px wide, 62.7°) when none is given.
pub fn intrinsics(width: u32, height: u32, hfov_deg: Option<f64>) -> Intrinsics {
    let mut intrinsics = Intrinsics::kinect(width, height);
    if let Some(hfov_deg) = hfov_deg {
        let f = f64::from(width) / 2.0 / (hfov_deg.to_radians() / 2.0).tan();
        intrinsics.fx = f;
        intrinsics.fy = f;
    }
    intrinsics
}

/// A rendered frame with its ground truth.
#[derive(Debug, Clone, PartialEq)]
pub struct Rendered {
    /// The frame as published.
    pub frame: DepthFrame,
    /// Per-pixel body id + 1 ([`FLOOR_ID`] for the floor, 0 for nothing).
    pub ids: Vec<u16>,
    /// The true camera pose in the map.
    pub t_map_camera: Iso,
}

/// The true camera pose in the base frame for the robot's current torso and head (with the
/// head's execution error).
pub fn t_base_camera_of(world: &World) -> Iso {
    let r = &world.robot;
    t_base_camera(
        r.torso_lift_m,
        r.torso_yaw_rad,
        r.head_pan_rad + r.head_error_rad[0],
        r.head_tilt_rad + r.head_error_rad[1],
    )
}

/// The camera pose in the base frame as the robot reports it: from the commanded head angles.
pub fn t_base_camera_reported(world: &World) -> Iso {
    let r = &world.robot;
    t_base_camera(
        r.torso_lift_m,
        r.torso_yaw_rad,
        r.head_pan_rad,
        r.head_tilt_rad,
    )
}

/// Which noise a frame gets and the sequence number it is published with.
#[derive(Debug, Clone, Copy)]
pub struct Draw {
    /// The run's seed.
    pub seed: u64,
    /// The frame's draw of the noise under that seed.
    pub noise_draw: u64,
    /// The frame's sequence number.
    pub sequence: u64,
}

impl Draw {
    /// Frame `n` of `seed`: noise draw and sequence number `n`.
    pub fn numbered(seed: u64, n: u64) -> Self {
        Draw {
            seed,
            noise_draw: n,
            sequence: n,
        }
    }
}

/// Renders the head camera's view at `width × height` through `intrinsics`: noisy depth
/// (deterministic in the draw's seed and noise draw), colour and ground-truth ids.
pub fn render(
    world: &World,
    noise: &NoiseModel,
    intrinsics: Intrinsics,
    (width, height): (u32, u32),
    draw: Draw,
) -> Rendered {
    let t_base_cam = t_base_camera_of(world);
    let t_map_camera = world.t_map_base() * t_base_cam;
    let intr = [
        intrinsics.fx as f32,
        intrinsics.fy as f32,
        intrinsics.cx as f32,
        intrinsics.cy as f32,
    ];
    let img = cast_image(world, &t_map_camera, intr, width, height);
    let depth_mm = noise.apply(&img, intr[0], draw.seed, draw.noise_draw);
    let rgb = colour_image(world, &img);
    let mut frame = DepthFrame::from_depth_mm(
        width,
        height,
        &depth_mm,
        intrinsics,
        pose_from_iso(&t_base_camera_reported(world)),
    );
    frame.t_map_base = world.robot.base_believed();
    frame.stamp_s = world.time_s;
    frame.sequence = draw.sequence;
    frame.rgb = Some(rgb.into());
    Rendered {
        frame,
        ids: img.ids,
        t_map_camera,
    }
}

/// Flat colours shaded by the incidence angle.
fn colour_image(world: &World, img: &RayImage) -> Vec<u8> {
    let mut rgb = vec![0u8; img.ids.len() * 3];
    for (k, id) in img.ids.iter().enumerate() {
        let base = match *id {
            0 => continue,
            FLOOR_ID => FLOOR_RGB,
            i => world
                .bodies
                .get(usize::from(i) - 1)
                .map_or([0; 3], |b| b.colour),
        };
        let shade = 0.45 + 0.55 * img.cos_incidence[k];
        for c in 0..3 {
            rgb[3 * k + c] = (f32::from(base[c]) * shade + 0.5).min(255.0) as u8;
        }
    }
    rgb
}
