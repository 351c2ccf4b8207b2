//! Outcomes judged from geometry: swept contacts, pushes and tipping, grasps with a friction
//! cone, slip, drops, pouring and handover.

pub mod averaged_guard;
pub mod grasp;
pub mod people;
pub mod pour;
pub mod push;
pub mod release;
pub mod sweep;

/// Constants of the contact model (the friction coefficients are the bodies' own, the grip
/// force is the robot's, [`crate::robot::RobotLimits::grip_force_n`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactModel {
    /// Radius of a finger's contact patch on a long, round object, metres (torsional friction).
    pub patch_radius_m: f32,
    /// How far the finger pads yield under the grip, metres: the surface within this depth of
    /// the first contact touches the pad.
    pub pad_compliance_m: f32,
    /// Spacing of the points sampled over a finger's pad to find its contact patch, metres.
    pub pad_sample_m: f32,
    /// Smallest contact patch on each finger that holds, square metres: the pad area touching a
    /// face of the body that lies within its friction cone.
    pub min_patch_m2: f32,
    /// Longest over second-longest extent from which an object counts as long (it can slip).
    pub long_ratio: f32,
    /// Releases that fall at most this far count as placing, farther as dropping, metres.
    pub place_fall_m: f32,
    /// Largest hand motion per collision-check step, metres.
    pub step_m: f32,
}

impl Default for ContactModel {
    fn default() -> Self {
        ContactModel {
            patch_radius_m: 0.005,
            pad_compliance_m: 0.0015,
            pad_sample_m: 0.001,
            min_patch_m2: 16e-6,
            long_ratio: 2.0,
            place_fall_m: 0.08,
            step_m: 0.005,
        }
    }
}

/// Standard gravity, m/s².
pub const GRAVITY_MPS2: f32 = 9.81;
