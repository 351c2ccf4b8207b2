//! `cmd/base`: omnidirectional base moves, absolute in the map or relative to the base.
//!
//! The robot drives by its localisation: an absolute move ends where localisation believes
//! the target is, and a new localisation error (bounded, seeded) separates that belief from
//! the true pose. A relative move is executed by odometry: true and believed pose move alike.

use interfaces::{BaseCommand, BaseTarget, CommandResult, Pose2};

use super::path::{angle_diff, lerp};
use crate::physics::sweep::Motion;
use crate::robot::limits::within;
use crate::simulation::Simulation;
use crate::world::draw_localisation_error;

/// Lever arm that converts turning into travel of the farthest piece, metres.
const TURN_LEVER_M: f32 = 0.8;

/// How localisation follows a base move.
#[derive(Debug, Clone, Copy)]
enum Belief {
    /// An absolute move: localisation is off by this new error.
    Localised(Pose2),
    /// A relative move: odometry believes the base made this motion (its frame at the start).
    Odometry(Pose2),
}

impl Simulation {
    /// The speed limit of a base command, or the refusal naming the limit.
    fn base_speed(&self, cmd: &BaseCommand) -> Result<f32, String> {
        let max = self.limits.base_speed_mps;
        match cmd.max_speed_mps {
            None => Ok(max),
            Some(v) if v > 0.0 => {
                within("base max_speed_mps", v, 0.0, max, "m/s").map(|()| v as f32)
            }
            Some(v) => Err(format!(
                "base max_speed_mps {v} m/s must be > 0 (limit {max} m/s)"
            )),
        }
    }

    /// Where the base truly ends and how localisation follows: for absolute moves the new
    /// localisation error, for relative ones the commanded motion odometry believes it made
    /// (the true one is off by the odometry error).
    fn base_target(&mut self, target: &BaseTarget) -> Result<(Pose2, Belief), String> {
        match *target {
            BaseTarget::Absolute(p) | BaseTarget::Relative(p) if !p.is_finite() => {
                Err("base target must be finite".to_owned())
            }
            BaseTarget::Absolute(p) => {
                let s = &self.settings;
                let e = draw_localisation_error(
                    &mut self.localisation_rng,
                    s.localisation_error_m as f32,
                    s.localisation_error_deg as f32,
                );
                Ok((
                    p.compose(&e.relative_to_self(&Pose2::default())),
                    Belief::Localised(e),
                ))
            }
            BaseTarget::Relative(p) => {
                let truly = self
                    .settings
                    .execution_error()
                    .draw_odometry(&mut self.execution_rng, &p);
                let end = self.world.robot.base_true.compose(&truly);
                Ok((end, Belief::Odometry(p)))
            }
        }
    }

    /// Executes a base command.
    pub fn base(&mut self, cmd: &BaseCommand) -> CommandResult {
        self.tick();
        let l = self.limits;
        let (speed, (target, new_error)) = match self
            .base_speed(cmd)
            .and_then(|s| Ok((s, self.base_target(&cmd.target)?)))
        {
            Ok(v) => v,
            Err(limit) => return self.refuse(limit),
        };
        let start = self.world.robot.base_true;
        let dist = (target.x_m - start.x_m).hypot(target.y_m - start.y_m) as f32;
        if let Err(e) = within(
            "base move distance",
            f64::from(dist),
            0.0,
            l.base_move_m,
            "m",
        ) {
            return self.refuse(e);
        }
        let dyaw = angle_diff(start.yaw_rad as f32, target.yaw_rad as f32);
        let duration = (dist / speed).max(dyaw.abs() / l.base_turn_radps);
        let pose_at = |s: f32| {
            Pose2::new(
                f64::from(lerp(start.x_m as f32, target.x_m as f32, s)),
                f64::from(lerp(start.y_m as f32, target.y_m as f32, s)),
                interfaces::wrap_angle(start.yaw_rad + f64::from(dyaw * s)),
            )
        };
        let robot0 = self.world.robot.clone();
        let at = |s: f32| {
            let mut r = robot0.clone();
            r.base_true = pose_at(s);
            r
        };
        let motion = Motion {
            at: &at,
            travel_m: dist + dyaw.abs() * TURN_LEVER_M,
            guards: None,
            ir_sample_m: 0.0,
        };
        let fraction = self.run_fraction(duration);
        let result = self.sweep_part(&motion, fraction);
        let end = pose_at(result.s_stop);
        self.world.robot.base_true = end;
        self.update_localisation(&start, &end, new_error, result.s_stop);
        self.record_doors(&start, &end);
        let outcome = self.sweep_outcome(&result, "cmd/base");
        let outcome = self.part_outcome(outcome, fraction);
        self.finish(outcome, f64::from(duration * result.s_stop))
    }

    /// After an absolute move localisation is off by the new error; after a relative one
    /// odometry carries the belief along the commanded motion, as far as it went (`s` of it):
    /// believed ∘ s·commanded, whatever the base truly did.
    fn update_localisation(&mut self, start: &Pose2, end: &Pose2, belief: Belief, s: f32) {
        self.world.robot.localisation_error = match belief {
            Belief::Localised(e) => e,
            Belief::Odometry(commanded) => {
                let s = f64::from(s);
                let measured =
                    Pose2::new(commanded.x_m * s, commanded.y_m * s, commanded.yaw_rad * s);
                let believed_start = start.compose(&self.world.robot.localisation_error);
                end.relative_to_self(&believed_start.compose(&measured))
            }
        };
    }

    /// Records the doors whose opening the segment from `a` to `b` crosses.
    fn record_doors(&mut self, a: &Pose2, b: &Pose2) {
        let (p, q) = ([a.x_m as f32, a.y_m as f32], [b.x_m as f32, b.y_m as f32]);
        let crossed: Vec<String> = self
            .world
            .doors
            .iter()
            .filter(|d| segments_cross(p, q, d.a_m, d.b_m))
            .map(|d| d.name.clone())
            .collect();
        for name in crossed {
            if self.world.doors_passed.insert(name.clone()) {
                self.world.event("through_door", "robot", name);
            }
        }
    }
}

/// True when segment `p–q` crosses segment `a–b`.
fn segments_cross(p: [f32; 2], q: [f32; 2], a: [f32; 2], b: [f32; 2]) -> bool {
    let cross = |o: [f32; 2], u: [f32; 2], v: [f32; 2]| {
        (u[0] - o[0]) * (v[1] - o[1]) - (u[1] - o[1]) * (v[0] - o[0])
    };
    let d1 = cross(a, b, p);
    let d2 = cross(a, b, q);
    let d3 = cross(p, q, a);
    let d4 = cross(p, q, b);
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}
