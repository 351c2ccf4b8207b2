//! The engine's records as the monitoring messages of `interfaces`: the tree's structure,
//! node transitions, blackboard writes and the run's outcome.

use executive::{BlackboardWrite, RunOutcome, Transition, Tree, Value};

/// The tree's structure as `executive/structure` publishes it.
pub fn tree_structure(tree: &Tree, run_id: u64) -> interfaces::TreeStructure {
    let nodes = tree
        .nodes()
        .into_iter()
        .map(|n| interfaces::TreeNodeInfo {
            uid: n.uid,
            parent: n.parent,
            name: n.name,
            registration_id: n.id,
            kind: n.kind.as_str().to_string(),
            path: n.path,
            ports: n.ports,
        })
        .collect();
    interfaces::TreeStructure {
        run_id,
        tree_id: tree.tree_id().to_string(),
        nodes,
    }
}

/// A transition as a `NodeTransition` message.
pub fn transition_message(
    t: &Transition<'_>,
    run_id: u64,
    sequence: u64,
) -> interfaces::NodeTransition {
    interfaces::NodeTransition {
        run_id,
        sequence,
        stamp_s: t.stamp.as_secs_f64(),
        uid: t.uid,
        path: t.path().to_string(),
        previous: t.previous,
        status: t.status,
        reason: t.reason.map(str::to_string),
    }
}

/// A blackboard write as a `BlackboardChange` message.
pub fn write_message(
    w: &BlackboardWrite<'_>,
    run_id: u64,
    sequence: u64,
) -> interfaces::BlackboardChange {
    interfaces::BlackboardChange {
        run_id,
        sequence,
        stamp_s: w.stamp.as_secs_f64(),
        scope: w.scope.to_string(),
        key: w.key.to_string(),
        value_json: value_json(w.value),
    }
}

/// A blackboard value as the JSON text monitors show (`null` when the entry was removed).
pub fn value_json(value: Option<&Value>) -> String {
    value
        .map_or(serde_json::Value::Null, Value::to_json)
        .to_string()
}

/// The run's outcome as a `RunOutcome` message.
pub fn outcome_message(
    outcome: &RunOutcome,
    run_id: u64,
    stamp_s: f64,
    dropped_messages: u64,
) -> interfaces::RunOutcome {
    interfaces::RunOutcome {
        run_id,
        status: outcome.status,
        reason: outcome.reason.clone(),
        stamp_s,
        dropped_messages,
    }
}
