//! A record of every grasp attempt of a run, for score sheets and the paper's Table II.

use std::sync::{Arc, Mutex, PoisonError};

use interfaces::{Arm, GraspKind};
use serde::Serialize;

/// One execution of a grasp primitive.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GraspAttempt {
    /// Side or top.
    pub kind: GraspKind,
    /// The arm.
    pub arm: Arm,
    /// Whether the object was held and lifted.
    pub success: bool,
    /// Why it failed, or where the robot stopped when the tree halted it.
    pub reason: Option<String>,
    /// True when the tree halted the grasp while it ran (a reactive condition, a timeout, a
    /// cancel): the primitive did not fail, the robot was stopped (`cmd/stop`). A guarded move
    /// that its IR sensor stopped is a failure with the sensor in `reason`, not a halt.
    pub halted: bool,
    /// The grasp position in the map as the robot believed it, metres.
    pub position_map_m: [f64; 3],
    /// The centre of the perceived box of the object the grasp was aimed at, in the map as
    /// the robot believed it, metres: what names the attempt, since the grasp position of a
    /// side grasp lies beside its object, nearer to a neighbour at times.
    pub target_map_m: [f64; 3],
    /// Tree clock time when it ended, seconds.
    pub stamp_s: f64,
}

/// The attempts of a run; supply it as a tree resource to have `ExecuteGrasp` fill it.
#[derive(Debug, Clone, Default)]
pub struct GraspLog(Arc<Mutex<Vec<GraspAttempt>>>);

impl GraspLog {
    /// An empty log.
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends an attempt.
    pub fn push(&self, attempt: GraspAttempt) {
        self.0
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .push(attempt);
    }

    /// Every attempt so far, in order.
    pub fn attempts(&self) -> Vec<GraspAttempt> {
        self.0
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }
}
