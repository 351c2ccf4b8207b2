//! Guards that average several IR readings: the driver samples their sensors at its rate
//! along the motion (every `Motion::ir_sample_m` of travel) and a guard fires when the mean of
//! its last `samples` readings is below its threshold — a filter against the sensors' noise
//! that a real driver runs the same way.

use std::collections::VecDeque;

use interfaces::{Guard, IrSensor};

use super::sweep::Motion;
use crate::robot::ir;
use crate::world::World;

/// Shortest travel between two samples, metres (a very slow move samples no finer).
const MIN_SAMPLE_M: f32 = 0.0005;

/// Where an averaged guard fired.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fired {
    /// Fraction of the motion at the reading that fired it.
    pub s: f32,
    /// The sensor.
    pub sensor: IrSensor,
    /// The mean reading, metres.
    pub mean_m: f32,
}

/// The averaged guards of one motion with their latest readings.
pub struct AveragedGuards {
    windows: Vec<(Guard, VecDeque<f32>)>,
    /// Travel at the next sample, metres.
    next_m: f32,
    sample_m: f32,
    range_m: f32,
}

impl AveragedGuards {
    /// The guards of `motion` with more than one sample, each with its reading at the start.
    pub fn new(world: &World, motion: &Motion<'_>, range_m: f32) -> Self {
        let windows = motion
            .guards
            .map(|(_, guards)| {
                guards
                    .iter()
                    .filter(|g| g.samples > 1)
                    .map(|g| (*g, VecDeque::with_capacity(g.samples as usize)))
                    .collect()
            })
            .unwrap_or_default();
        let mut guards = AveragedGuards {
            windows,
            next_m: 0.0,
            sample_m: motion.ir_sample_m.max(MIN_SAMPLE_M),
            range_m,
        };
        if !guards.windows.is_empty() {
            // The reading at the start cannot fire a guard of several samples.
            let _ = guards.sample_until(world, motion, 0.0);
        }
        guards
    }

    /// Takes the samples due up to the fraction `s_end` of the motion; the first at which a
    /// guard fires.
    pub fn sample_until(
        &mut self,
        world: &World,
        motion: &Motion<'_>,
        s_end: f32,
    ) -> Option<Fired> {
        let (arm, _) = motion.guards?;
        if self.windows.is_empty() {
            return None;
        }
        let travel = motion.travel_m.max(1e-6);
        while self.next_m <= s_end * travel + 1e-7 {
            let s = (self.next_m / travel).min(1.0);
            self.next_m += self.sample_m;
            let robot = (motion.at)(s);
            let a = robot.arm(arm);
            let grasp = robot.t_map_base() * a.t_base_grasp_actual();
            for (guard, window) in &mut self.windows {
                let r = ir::reading(
                    world,
                    &world.geometry.gripper,
                    &grasp,
                    a.width_m,
                    guard.sensor,
                    self.range_m,
                );
                if window.len() == guard.samples as usize {
                    window.pop_front();
                }
                window.push_back(r);
                if window.len() == guard.samples as usize {
                    let mean_m = window.iter().sum::<f32>() / window.len() as f32;
                    if f64::from(mean_m) < guard.below_m {
                        return Some(Fired {
                            s,
                            sensor: guard.sensor,
                            mean_m,
                        });
                    }
                }
            }
        }
        None
    }
}
