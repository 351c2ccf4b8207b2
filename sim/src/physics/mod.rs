//! Outcomes judged from geometry: swept contacts, pushes and tipping, grasps with a friction
//! cone, slip, drops, pouring and handover.

pub mod grasp;
pub mod people;
pub mod pour;
pub mod push;
pub mod release;
pub mod sweep;

/// Constants of the contact model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactModel {
    /// Friction coefficient between fingers and objects (and objects and supports).
    pub friction: f32,
    /// Grip force of a closed gripper, newtons.
    pub grip_force_n: f32,
    /// Radius of a finger's contact patch on a long, round object, metres (torsional friction).
    pub patch_radius_m: f32,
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
            friction: 0.5,
            grip_force_n: 10.0,
            patch_radius_m: 0.005,
            long_ratio: 2.0,
            place_fall_m: 0.08,
            step_m: 0.005,
        }
    }
}

/// Standard gravity, m/s².
pub const GRAVITY_MPS2: f32 = 9.81;
