//! What the executive publishes under `mantis/<robot>/executive/` for monitors and recorders,
//! and what the simulated world reports under `sim/`: its events and its score.

use serde::{Deserialize, Serialize};

/// A node's status, as BehaviorTree.CPP names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "SCREAMING_SNAKE_CASE")]
pub enum NodeStatus {
    /// Not ticked yet, or reset after finishing or halting.
    #[default]
    Idle,
    /// Ticked and not finished.
    Running,
    /// Finished successfully.
    Success,
    /// Finished with a failure.
    Failure,
    /// Skipped by a pre-condition.
    Skipped,
}

impl NodeStatus {
    /// The upper-case name.
    pub fn as_str(self) -> &'static str {
        match self {
            NodeStatus::Idle => "IDLE",
            NodeStatus::Running => "RUNNING",
            NodeStatus::Success => "SUCCESS",
            NodeStatus::Failure => "FAILURE",
            NodeStatus::Skipped => "SKIPPED",
        }
    }
}

impl std::fmt::Display for NodeStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One node of the running tree.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TreeNodeInfo {
    /// Unique id within the run, depth-first order.
    pub uid: u32,
    /// Parent's uid (`None` for the root).
    pub parent: Option<u32>,
    /// The node's `name` attribute, or its registration id.
    pub name: String,
    /// Registration id (`Sequence`, `PickObject`, …).
    pub registration_id: String,
    /// `control`, `decorator`, `action`, `condition` or `subtree`.
    pub kind: String,
    /// Path from the root, `/`-separated names.
    pub path: String,
    /// Port remappings as written in the file, `(port, value)`.
    pub ports: Vec<(String, String)>,
}

/// The structure of the running tree: the answer to `executive/structure`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TreeStructure {
    /// Identifies the run (changes when the executive restarts).
    pub run_id: u64,
    /// The main tree's ID.
    pub tree_id: String,
    /// Every node, depth first.
    pub nodes: Vec<TreeNodeInfo>,
}

/// A node changed status: published on `executive/status`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NodeTransition {
    /// The run.
    pub run_id: u64,
    /// Counts every transition of the run from 0; a gap means the monitor lost messages.
    pub sequence: u64,
    /// Time on the executive's clock (simulated time in simulation), seconds.
    pub stamp_s: f64,
    /// The node.
    pub uid: u32,
    /// Its path.
    pub path: String,
    /// Status before.
    pub previous: NodeStatus,
    /// Status now.
    pub status: NodeStatus,
    /// Why it failed, when it did.
    pub reason: Option<String>,
}

/// A blackboard entry was written: published on `executive/blackboard`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BlackboardChange {
    /// The run.
    pub run_id: u64,
    /// Counts blackboard changes of the run from 0.
    pub sequence: u64,
    /// Time on the executive's clock, seconds.
    pub stamp_s: f64,
    /// The scope (`/` for the root, subtree path otherwise).
    pub scope: String,
    /// The key.
    pub key: String,
    /// The new value as JSON (`null` when removed).
    pub value_json: String,
}

/// Where a running tree stands: served on `executive/state`, so that a monitor joining a run
/// late starts from the current state instead of a gap.
///
/// A monitor subscribes first, then queries: every transition from `next_sequence` on reaches
/// it on `executive/status`; the snapshot covers those before.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RunSnapshot {
    /// The run.
    pub run_id: u64,
    /// Sequence number of the first transition the snapshot does not include.
    pub next_sequence: u64,
    /// Time on the executive's clock of the last included transition, seconds.
    pub stamp_s: f64,
    /// Status of each node, by uid.
    pub status: Vec<NodeStatus>,
    /// The latest value of every blackboard entry written so far, in `(scope, key)` order.
    pub blackboard: Vec<BlackboardChange>,
}

/// The run ended: published on `executive/outcome`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunOutcome {
    /// The run.
    pub run_id: u64,
    /// Final status of the root.
    pub status: NodeStatus,
    /// The failure reason chain, when it failed.
    pub reason: Option<String>,
    /// Time on the executive's clock, seconds.
    pub stamp_s: f64,
    /// Transitions the publisher dropped because a subscriber was slow.
    pub dropped_messages: u64,
}

/// One service call a skill made, published on `executive/calls` for monitors and the replay.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ServiceCall {
    /// The service's key expression.
    pub key: String,
    /// When the call started, wall-clock seconds since the Unix epoch.
    pub started_unix_s: f64,
    /// Time from the request to the reply (or the error), milliseconds.
    pub latency_ms: f64,
    /// Why the call failed (the [`CallError`](crate::CallError) text); `None` when it succeeded.
    pub error: Option<String>,
}

impl ServiceCall {
    /// True when the call returned a reply.
    pub fn ok(&self) -> bool {
        self.error.is_none()
    }
}

/// A message from a person or an operator on `operator/<topic>` (for example which door to take).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct OperatorMessage {
    /// Who speaks.
    pub from: String,
    /// What was said.
    pub text: String,
}

/// Something that happened in the simulated world, for scoring and logs (`sim/events`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorldEvent {
    /// Simulated time, seconds.
    pub stamp_s: f64,
    /// What kind: `grasped`, `released`, `dropped`, `knocked_over`, `pushed`, `collision`,
    /// `poured`, `handed_over`, `received`, `placed`, `disposed`.
    pub kind: String,
    /// The object or body concerned.
    pub subject: String,
    /// Where or with what (`into basket_red`, `on table_2`).
    pub detail: String,
}

/// The score of a simulated run as it stands (`sim/score`): items minus penalties.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScoreReport {
    /// Items minus penalties, never below zero.
    pub points: i64,
    /// Sum of the items' points.
    pub max: i64,
    /// Each item.
    pub items: Vec<ItemScore>,
    /// Each penalty kind.
    pub penalties: Vec<PenaltyScore>,
}

/// One score item's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ItemScore {
    /// The task text.
    pub task: String,
    /// Points earned.
    pub points: i64,
    /// Points possible.
    pub max: i64,
}

/// One kind of penalty's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PenaltyScore {
    /// Event kind: `dropped`, `knocked_over`, `collision`, `pushed`.
    pub kind: String,
    /// How many such events.
    pub count: usize,
    /// Points subtracted.
    pub points: i64,
}
