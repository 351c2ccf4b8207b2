//! The robot interface: state, commands and their results, as a driver (the simulator or a
//! real robot) serves them under `mantis/<robot>/robot/`.

use serde::{Deserialize, Serialize};

use crate::geometry::{Pose, Pose2};
use crate::robot_model::Arm;

/// How far behind the finger tips the `tip_down` sensors sit on the fingers' lower edge,
/// metres: a reading starts there, along the gripper's −z.
pub const TIP_DOWN_IR_INSET_M: f64 = 0.01;

/// The infrared distance sensors of one gripper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IrSensor {
    /// On the finger tips, looking down (along the gripper's −z).
    TipDown,
    /// On the finger tips, looking forward (along the gripper's x).
    TipForward,
    /// In the palm, looking forward between the fingers.
    Palm,
}

impl IrSensor {
    /// `"tip_down"`, `"tip_forward"` or `"palm"`.
    pub fn as_str(self) -> &'static str {
        match self {
            IrSensor::TipDown => "tip_down",
            IrSensor::TipForward => "tip_forward",
            IrSensor::Palm => "palm",
        }
    }
}

impl std::fmt::Display for IrSensor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for IrSensor {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "tip_down" => Ok(IrSensor::TipDown),
            "tip_forward" => Ok(IrSensor::TipForward),
            "palm" => Ok(IrSensor::Palm),
            _ => Err(format!(
                "unknown IR sensor `{s}`; expected `tip_down`, `tip_forward` or `palm`"
            )),
        }
    }
}

/// Distance readings of one gripper's IR sensors, metres; the sensor's maximum range when
/// nothing is in view.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct IrReadings {
    /// Finger tips, down.
    pub tip_down_m: f64,
    /// Finger tips, forward.
    pub tip_forward_m: f64,
    /// Palm, forward.
    pub palm_m: f64,
}

impl IrReadings {
    /// The reading of one sensor.
    pub fn get(&self, sensor: IrSensor) -> f64 {
        match sensor {
            IrSensor::TipDown => self.tip_down_m,
            IrSensor::TipForward => self.tip_forward_m,
            IrSensor::Palm => self.palm_m,
        }
    }
}

/// One arm as the driver reports it.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ArmState {
    /// Gripper (grasp frame) pose in the base frame.
    pub ee_pose: Pose,
    /// Shoulder position in the base frame (moves with the torso lift and yaw), metres.
    pub shoulder_base_m: [f64; 3],
    /// Opening between the fingers, metres.
    pub gripper_width_m: f64,
    /// True when the gripper closed on something and holds it.
    pub holding: bool,
    /// IR distance readings.
    pub ir: IrReadings,
    /// Compliant directions (x, y, z in the base frame).
    pub compliant: [bool; 3],
    /// How far external forces displaced the hand from its commanded pose, metres (base frame).
    pub compliance_displacement_m: [f64; 3],
}

/// The robot's state, published on `robot/state` after every change and at the camera rate.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RobotState {
    /// The robot's clock (simulated time in simulation), seconds.
    pub stamp_s: f64,
    /// Base pose in the map as localisation believes it.
    pub t_map_base: Pose2,
    /// Torso lift above its lowest position, metres.
    pub torso_lift_m: f64,
    /// Torso yaw, radians.
    pub torso_yaw_rad: f64,
    /// Head pan, radians (positive left).
    pub head_pan_rad: f64,
    /// Head tilt, radians (positive down).
    pub head_tilt_rad: f64,
    /// Right arm.
    pub right: ArmState,
    /// Left arm.
    pub left: ArmState,
}

impl RobotState {
    /// The state of one arm.
    pub fn arm(&self, arm: Arm) -> &ArmState {
        match arm {
            Arm::Right => &self.right,
            Arm::Left => &self.left,
        }
    }
}

/// Where a base move goes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BaseTarget {
    /// To a pose in the map.
    Absolute(Pose2),
    /// By a displacement in the current base frame.
    Relative(Pose2),
}

/// `cmd/base`: drive the omnidirectional base.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BaseCommand {
    /// Where to go.
    pub target: BaseTarget,
    /// Speed limit, m/s; the robot's maximum when absent.
    pub max_speed_mps: Option<f64>,
}

/// `cmd/torso`: lift and yaw; an absent field keeps its value.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct TorsoCommand {
    /// Lift above the lowest position, metres.
    pub lift_m: Option<f64>,
    /// Yaw, radians.
    pub yaw_rad: Option<f64>,
}

/// `cmd/head`: pan and tilt.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct HeadCommand {
    /// Pan, radians (positive left).
    pub pan_rad: f64,
    /// Tilt, radians (positive down).
    pub tilt_rad: f64,
}

/// When an orientation component changes along a linear move.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OrientationChange {
    /// Interpolated smoothly along the line.
    #[default]
    AlongLine,
    /// Established before the hand moves.
    AtStart,
    /// Established after the hand arrives.
    AtEnd,
}

/// Stop a move as soon as `sensor` reads below `below_m`: with `samples` = 1 (the default) on
/// one reading, with more on the mean of that many consecutive readings (a filter against the
/// sensor's noise; the driver samples the sensor at its rate along the move).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Guard {
    /// The sensor to watch.
    pub sensor: IrSensor,
    /// Threshold, metres.
    pub below_m: f64,
    /// How many consecutive readings are averaged before they are compared (1–32).
    #[serde(default = "one_sample")]
    pub samples: u32,
}

fn one_sample() -> u32 {
    1
}

impl Guard {
    /// A guard on one reading of `sensor`.
    pub fn below(sensor: IrSensor, below_m: f64) -> Self {
        Guard {
            sensor,
            below_m,
            samples: 1,
        }
    }
}

/// `cmd/arm`: a linear move of the gripper to `target` (grasp frame, base frame).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmCommand {
    /// Which arm.
    pub arm: Arm,
    /// Target gripper pose in the base frame.
    pub target: Pose,
    /// Speed along the line, m/s.
    pub speed_mps: f64,
    /// How the yaw changes.
    pub yaw: OrientationChange,
    /// How roll and pitch change (`AtStart` or `AtEnd`; `AlongLine` is refused by drivers
    /// that cannot do it).
    pub pitch: OrientationChange,
    /// Guards: the move stops when any of them fires.
    pub guards: Vec<Guard>,
}

/// What a gripper command does.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GripperAction {
    /// Open to this width, metres.
    Open {
        /// Target opening, metres.
        width_m: f64,
    },
    /// Close until the fingers meet or are blocked.
    Close,
}

/// `cmd/gripper`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GripperCommand {
    /// Which arm.
    pub arm: Arm,
    /// Open or close.
    pub action: GripperAction,
}

/// `cmd/compliance`: make the arm compliant along base-frame axes (x, y, z).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ComplianceCommand {
    /// Which arm.
    pub arm: Arm,
    /// Compliant directions; all false makes the arm stiff again.
    pub axes: [bool; 3],
}

/// `cmd/pour`: tilt the container the gripper holds by rolling the wrist `tilt_rad` about the
/// grasp x axis (positive: the container's top turns towards the grasp −y), hold it there
/// while the content runs out, and turn it back upright.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PourCommand {
    /// Which arm holds the container.
    pub arm: Arm,
    /// Wrist roll at full tilt, radians.
    pub tilt_rad: f64,
}

/// `cmd/stop`: stop every motion now.
///
/// The driver replies once nothing moves any more, after the reply to the command it stopped
/// (that one says [`CommandOutcome::Stopped`] with [`StopCause::StopCommand`]); the reply to
/// the stop itself is `Reached` with the state the robot stands in.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StopCommand {}

/// `camera/trigger`: render or capture one depth frame now.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct CameraTrigger {
    /// Capture at this resolution `(width, height)` instead of the camera's current one.
    pub resolution: Option<(u32, u32)>,
}

/// How a command ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum CommandOutcome {
    /// The target was reached.
    Reached,
    /// A guard fired: the sensor read `reading_m` below the threshold.
    Guarded {
        /// The sensor.
        sensor: IrSensor,
        /// Its reading, metres.
        reading_m: f64,
    },
    /// The command was refused before anything moved.
    Refused {
        /// The limit that was exceeded, with its value.
        limit: String,
    },
    /// The motion stopped on contact with something it should not touch.
    Collided {
        /// What was hit.
        with: String,
    },
    /// Stopped before its end: by `cmd/stop`, a newer command or the driver's watchdog. The
    /// result's `state` holds the pose the robot actually reached, `duration_s` the time it
    /// moved.
    Stopped {
        /// What stopped it.
        by: StopCause,
    },
}

/// What stopped a running command ([`CommandOutcome::Stopped`]).
///
/// On the wire a string: `"stop_command"`, `"newer_command"`, `"executive_gone"` or
/// `"heartbeat_lost"`, so a reply reads `{"outcome": {"stopped": {"by": "newer_command"}}, …}`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum StopCause {
    /// A `cmd/stop` request.
    StopCommand,
    /// A newer command on any `cmd/<name>` key: the driver runs one command at a time.
    NewerCommand,
    /// The watchdog: the liveliness token of the executive ([`Keys::executive_alive`]) ended
    /// (the process exited, was killed, or lost its connection).
    ///
    /// [`Keys::executive_alive`]: crate::Keys::executive_alive
    ExecutiveGone,
    /// The watchdog: no [`Heartbeat`](crate::Heartbeat) for longer than the driver's watchdog
    /// timeout ([`DEFAULT_WATCHDOG_TIMEOUT`](crate::DEFAULT_WATCHDOG_TIMEOUT) by default).
    HeartbeatLost,
}

impl StopCause {
    /// `"stop_command"`, `"newer_command"`, `"executive_gone"` or `"heartbeat_lost"`.
    pub fn as_str(self) -> &'static str {
        match self {
            StopCause::StopCommand => "stop_command",
            StopCause::NewerCommand => "newer_command",
            StopCause::ExecutiveGone => "executive_gone",
            StopCause::HeartbeatLost => "heartbeat_lost",
        }
    }

    /// True when the driver's watchdog stopped the command (no request asked for it).
    pub fn is_watchdog(self) -> bool {
        matches!(self, StopCause::ExecutiveGone | StopCause::HeartbeatLost)
    }
}

impl std::fmt::Display for StopCause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StopCause::StopCommand => "cmd/stop",
            StopCause::NewerCommand => "a newer command",
            StopCause::ExecutiveGone => "the watchdog (the executive's liveliness token ended)",
            StopCause::HeartbeatLost => "the watchdog (the executive's heartbeat stopped)",
        })
    }
}

impl CommandOutcome {
    /// True for `Reached`.
    pub fn is_reached(&self) -> bool {
        matches!(self, CommandOutcome::Reached)
    }

    /// What stopped the command, for `Stopped`.
    pub fn stopped_by(&self) -> Option<StopCause> {
        match self {
            CommandOutcome::Stopped { by } => Some(*by),
            _ => None,
        }
    }
}

impl std::fmt::Display for CommandOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CommandOutcome::Reached => f.write_str("reached"),
            CommandOutcome::Guarded { sensor, reading_m } => {
                write!(f, "stopped by the {sensor} IR sensor at {reading_m:.3} m")
            }
            CommandOutcome::Refused { limit } => write!(f, "refused: {limit}"),
            CommandOutcome::Collided { with } => write!(f, "collided with {with}"),
            CommandOutcome::Stopped { by } => write!(f, "stopped by {by}"),
        }
    }
}

/// The reply to every robot command.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CommandResult {
    /// How it ended.
    pub outcome: CommandOutcome,
    /// How long it took on the robot's clock, seconds.
    pub duration_s: f64,
    /// The state when it ended.
    pub state: RobotState,
}
