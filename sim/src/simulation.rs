//! The simulation: world, robot, clock, camera and the scripted operator, driven one command
//! at a time.

use interfaces::{Arm, ArmState, DepthFrame, RobotState, StopCause};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::clock::Clock;
use crate::convert::pose_from_iso;
use crate::noise::NoiseModel;
use crate::operator::OperatorScript;
use crate::physics::ContactModel;
use crate::render::{Draw, Rendered, render};
use crate::robot::kinematics::shoulder_base;
use crate::robot::{RobotLimits, ir};
use crate::scenario::{Scenario, SimSettings};
use crate::score::{ScoreReport, ScoreSheet};
use crate::world::{World, WorldError};

/// A running simulation of one scenario.
#[derive(Debug)]
pub struct Simulation {
    /// The world and the robot's true state.
    pub world: World,
    pub(crate) clock: Clock,
    /// Depth noise.
    pub noise: NoiseModel,
    /// Contact constants.
    pub contact: ContactModel,
    /// Robot limits.
    pub limits: RobotLimits,
    pub(crate) settings: SimSettings,
    pub(crate) seed: u64,
    pub(crate) localisation_rng: ChaCha8Rng,
    /// Draws the execution error of each motion.
    pub(crate) execution_rng: ChaCha8Rng,
    /// Frames rendered so far, of each kind: the published sequence number counts both.
    frames: FrameCounts,
    /// Scripted operator messages.
    pub operator: OperatorScript,
    /// The scenario's score sheet.
    pub score_sheet: ScoreSheet,
    /// Real-time mode: commands leave the clock alone (it runs with the wall at its speed)
    /// instead of advancing it by their duration.
    pub(crate) realtime: bool,
    /// Set while a command is executed only up to a stop: the simulated seconds it may move,
    /// and what stopped it.
    pub(crate) stop_at: Option<(f64, StopCause)>,
}

/// Frames rendered, by kind.
#[derive(Debug, Clone, Copy, Default)]
struct FrameCounts {
    on_demand: u64,
    streamed: u64,
}

/// Marks the noise draws of streamed frames (on-demand frames count from 0 without it).
const STREAMED_NOISE: u64 = 1 << 63;

impl Simulation {
    /// Builds the world of `scenario` with `seed` (random placements, localisation error and
    /// depth noise all follow it). The clock runs at the scenario's `sim.speed`.
    pub fn new(scenario: &Scenario, seed: u64) -> Result<Simulation, WorldError> {
        let world = World::build(scenario, seed)?;
        let settings = scenario.file.sim;
        let operator = OperatorScript::new(&scenario.file.operator, seed);
        let score_sheet = ScoreSheet::for_answers(&scenario.file, &operator);
        Ok(Simulation {
            world,
            clock: Clock::new(settings.speed),
            noise: settings.depth_noise,
            contact: ContactModel::default(),
            limits: RobotLimits::default(),
            settings,
            seed,
            localisation_rng: ChaCha8Rng::seed_from_u64(seed ^ 0x10CA_715E),
            execution_rng: ChaCha8Rng::seed_from_u64(seed ^ 0xE7EC_E770),
            frames: FrameCounts::default(),
            operator,
            score_sheet,
            realtime: false,
            stop_at: None,
        })
    }

    /// The same simulation with a fresh clock at 0 s running at `speed` (0 freezes time
    /// between commands: runs then depend on the commands only).
    pub fn with_speed(mut self, speed: f64) -> Simulation {
        self.clock = Clock::new(speed);
        self.world.time_s = 0.0;
        self
    }

    /// The same simulation in real-time mode (`on`) or in instant mode: in real-time mode
    /// [`serve`](crate::serve) executes each command over its duration ÷ the clock's speed in
    /// wall time, and the clock never jumps; in instant mode (the default) every command ends
    /// at once and the clock jumps by its duration.
    pub fn with_realtime(mut self, on: bool) -> Simulation {
        self.realtime = on;
        self
    }

    /// True in real-time mode ([`Simulation::with_realtime`]).
    pub fn is_realtime(&self) -> bool {
        self.realtime
    }

    /// A handle on the simulated clock (share it with the executive).
    pub fn clock(&self) -> Clock {
        self.clock.clone()
    }

    /// The run's seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The scenario's simulator settings.
    pub fn settings(&self) -> &SimSettings {
        &self.settings
    }

    /// Brings the world up to the clock: stamps, people's reactions, held bodies.
    pub fn tick(&mut self) {
        self.world.time_s = self.clock.now_s();
        crate::physics::people::update(&mut self.world);
        self.world.sync_held();
    }

    /// Renders a frame on demand (a camera trigger or a snapshot) at `width × height`.
    ///
    /// Its depth noise is drawn from the seed and the number of on-demand frames before it,
    /// not from the frames streamed in between: whether a recorder or a monitor watches the
    /// stream (and how many frames it gets, which follows the wall clock) leaves the frames a
    /// task perceives, and so the run, as they are.
    pub fn render(&mut self, width: u32, height: u32) -> Rendered {
        let draw = self.frames.on_demand;
        self.frames.on_demand += 1;
        self.render_with_noise(width, height, draw)
    }

    /// How many frames have been rendered (streamed, triggered or snapshot).
    pub fn frames_rendered(&self) -> u64 {
        self.frames.on_demand + self.frames.streamed
    }

    /// Renders the next streamed frame at the streamed resolution (noise drawn apart from the
    /// on-demand frames', see [`Self::render`]).
    pub fn frame(&mut self) -> DepthFrame {
        let [w, h] = self.settings.camera;
        let draw = STREAMED_NOISE | self.frames.streamed;
        self.frames.streamed += 1;
        self.render_with_noise(w, h, draw).frame
    }

    fn render_with_noise(&mut self, width: u32, height: u32, noise_draw: u64) -> Rendered {
        self.tick();
        let sequence = self.frames_rendered() - 1;
        let intrinsics = crate::render::intrinsics(width, height, self.settings.camera_hfov_deg);
        render(
            &self.world,
            &self.noise,
            intrinsics,
            (width, height),
            Draw {
                seed: self.seed,
                noise_draw,
                sequence,
            },
        )
    }

    /// The robot's state as the driver publishes it.
    pub fn state(&self) -> RobotState {
        let r = &self.world.robot;
        let arm_state = |arm: Arm| {
            let a = r.arm(arm);
            let s = shoulder_base(&self.world.geometry, arm, r.torso_lift_m, r.torso_yaw_rad);
            let grasp = r.t_map_grasp(arm);
            let d = a.displacement_m;
            ArmState {
                ee_pose: pose_from_iso(&a.t_base_grasp_reported()),
                shoulder_base_m: [f64::from(s.x), f64::from(s.y), f64::from(s.z)],
                gripper_width_m: f64::from(a.width_m),
                holding: a.held.is_some(),
                ir: ir::readings(
                    &self.world,
                    &self.world.geometry.gripper,
                    &grasp,
                    a.width_m,
                    self.limits.ir_range_m,
                ),
                compliant: a.compliant,
                compliance_displacement_m: [f64::from(d.x), f64::from(d.y), f64::from(d.z)],
            }
        };
        RobotState {
            stamp_s: self.world.time_s,
            t_map_base: r.base_believed(),
            torso_lift_m: f64::from(r.torso_lift_m),
            torso_yaw_rad: f64::from(r.torso_yaw_rad),
            head_pan_rad: f64::from(r.head_pan_rad),
            head_tilt_rad: f64::from(r.head_tilt_rad),
            right: arm_state(Arm::Right),
            left: arm_state(Arm::Left),
        }
    }

    /// Scores the world now against the scenario's sheet.
    pub fn score(&self) -> ScoreReport {
        self.world.score(&self.score_sheet)
    }
}

impl World {
    /// Moves held bodies (and the contents of held containers) with their grippers.
    pub fn sync_held(&mut self) {
        for arm in [Arm::Right, Arm::Left] {
            let grasp = self.robot.t_map_grasp(arm);
            let Some(held) = self.robot.arm(arm).held.clone() else {
                continue;
            };
            self.bodies[held.body].pose = grasp * held.t_grasp_body;
            for (id, t) in &held.contents {
                self.bodies[*id].pose = grasp * *t;
            }
        }
    }
}
