//! A depth camera at any pose in a world: the head camera's ray caster and noise model
//! without the robot, for tests that need frames of known scenes (perception's accuracy
//! tests use it).

use interfaces::{DepthFrame, Intrinsics, Pose};

use crate::convert::iso_from_pose;
use crate::noise::NoiseModel;
use crate::render::{Rendered, cast_image};
use crate::world::World;

/// A pinhole depth camera standing free in a world, with the head camera's noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthCamera {
    /// Pose of the optical frame (x right, y down, z forward) in the map, which the frames
    /// also take for the base frame.
    pub t_map_camera: Pose,
    /// Pinhole intrinsics, pixels.
    pub intrinsics: Intrinsics,
    /// Image size, pixels.
    pub width: u32,
    /// Image size, pixels.
    pub height: u32,
    /// The depth noise; [`NoiseModel::exact`] for none.
    pub noise: NoiseModel,
}

impl DepthCamera {
    /// A Kinect (525 px focal length at 640 px wide, scaled to `width`) at `position_m`
    /// looking at `target_m` (map frame, metres) with its image rows horizontal, with the
    /// head camera's default noise. Refuses a target at the position or straight above or
    /// below it (no horizontal row direction).
    pub fn looking_at(
        position_m: [f64; 3],
        target_m: [f64; 3],
        (width, height): (u32, u32),
    ) -> Result<Self, String> {
        let forward = nalgebra::Vector3::from(target_m) - nalgebra::Vector3::from(position_m);
        let right = forward.cross(&nalgebra::Vector3::z());
        if forward.norm() < 1e-9 || right.norm() < 1e-9 * forward.norm() {
            return Err(format!(
                "a camera at {position_m:?} cannot look at {target_m:?}: give a target away from it and not straight above or below it"
            ));
        }
        let z = forward.normalize();
        let x = right.normalize();
        let y = z.cross(&x);
        let rotation = nalgebra::Rotation3::from_basis_unchecked(&[x, y, z]);
        let q = nalgebra::UnitQuaternion::from_rotation_matrix(&rotation);
        Ok(DepthCamera {
            t_map_camera: Pose {
                position: position_m,
                orientation: [q.i, q.j, q.k, q.w],
            },
            intrinsics: Intrinsics::kinect(width, height),
            width,
            height,
            noise: NoiseModel::default(),
        })
    }

    /// The same camera without noise (exact depth within the sensor's range).
    pub fn exact(self) -> Self {
        DepthCamera {
            noise: NoiseModel::exact(),
            ..self
        }
    }

    /// Renders `world` (its bodies and floor; not the robot): noisy depth deterministic in
    /// `seed`, with the ids of what each pixel sees. The frame's `t_base_camera` is
    /// [`Self::t_map_camera`] and its `t_map_base` the identity.
    pub fn render(&self, world: &World, seed: u64) -> Rendered {
        let t_map_camera = iso_from_pose(&self.t_map_camera);
        let i = &self.intrinsics;
        let intr = [i.fx as f32, i.fy as f32, i.cx as f32, i.cy as f32];
        let img = cast_image(world, &t_map_camera, intr, self.width, self.height);
        let depth_mm = self.noise.apply(&img, intr[0], seed, 0);
        let frame = DepthFrame::from_depth_mm(
            self.width,
            self.height,
            &depth_mm,
            self.intrinsics,
            self.t_map_camera,
        );
        Rendered {
            frame,
            ids: img.ids,
            t_map_camera,
        }
    }
}
