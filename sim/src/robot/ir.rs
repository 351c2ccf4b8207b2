//! The IR distance sensors of a gripper, as ray casts against the world.
//!
//! Two sensors in the finger tips look down (grasp −z) and two look forward (grasp +x); a
//! reading is the nearer of the two fingers. The palm sensor looks forward between the fingers.
//! Readings are clipped to the sensors' range; the robot's own body is not seen.

use interfaces::{GripperGeometry, IrReadings, IrSensor};
use parry3d::math::{Pose as Iso, Vector};
use parry3d::query::Ray;
use rand::rngs::SmallRng;
use rand::{RngCore, SeedableRng};

use super::hand::{finger_y, half_finger};
use crate::world::World;

/// The rays of one sensor in the grasp frame: origins and one direction.
pub fn sensor_rays(g: &GripperGeometry, width_m: f32, sensor: IrSensor) -> ([Vector; 2], Vector) {
    let hl = half_finger(g);
    let hz = g.height_m as f32 / 2.0;
    let y = finger_y(width_m);
    let inset = interfaces::TIP_DOWN_IR_INSET_M as f32;
    match sensor {
        IrSensor::TipDown => (
            [
                Vector::new(hl - inset, y, -hz),
                Vector::new(hl - inset, -y, -hz),
            ],
            Vector::NEG_Z,
        ),
        IrSensor::TipForward => (
            [Vector::new(hl, y, 0.0), Vector::new(hl, -y, 0.0)],
            Vector::X,
        ),
        IrSensor::Palm => (
            [Vector::new(-hl, 0.0, 0.0), Vector::new(-hl, 0.0, 0.0)],
            Vector::X,
        ),
    }
}

/// One sensor's reading for a grasp frame at `t_map_grasp`, metres (the range when nothing is seen).
pub fn reading(
    world: &World,
    g: &GripperGeometry,
    t_map_grasp: &Iso,
    width_m: f32,
    sensor: IrSensor,
    range_m: f32,
) -> f32 {
    let (origins, dir) = sensor_rays(g, width_m, sensor);
    let dir_map = t_map_grasp.rotation * dir;
    let exact = origins
        .iter()
        .map(|o| {
            let ray = Ray::new(t_map_grasp * *o, dir_map);
            world
                .cast_ray(&ray, range_m, None)
                .map_or(range_m, |(t, _)| t)
        })
        .fold(range_m, f32::min);
    let (sigma_m, seed) = world.ir_noise;
    if sigma_m <= 0.0 || exact >= range_m {
        return exact;
    }
    (exact + sigma_m * noise_at(seed, t_map_grasp, sensor)).clamp(0.0, range_m)
}

/// A standard normal number that is a function of the seed, the sensor and the hand's pose
/// (to 0.1 mm and 0.1 mrad): the same pose reads the same noise, another pose other noise.
fn noise_at(seed: u64, t_map_grasp: &Iso, sensor: IrSensor) -> f32 {
    let t = t_map_grasp.translation;
    let r = t_map_grasp.rotation;
    let mut h = seed ^ (sensor as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    for v in [t.x, t.y, t.z, r.x, r.y, r.z, r.w] {
        h = SmallRng::seed_from_u64(h ^ ((v * 1e4).round() as i64 as u64)).next_u64();
    }
    crate::noise::gaussian(h)
}

/// All three readings.
pub fn readings(
    world: &World,
    g: &GripperGeometry,
    t_map_grasp: &Iso,
    width_m: f32,
    range_m: f32,
) -> IrReadings {
    let r = |s| f64::from(reading(world, g, t_map_grasp, width_m, s, range_m));
    IrReadings {
        tip_down_m: r(IrSensor::TipDown),
        tip_forward_m: r(IrSensor::TipForward),
        palm_m: r(IrSensor::Palm),
    }
}
