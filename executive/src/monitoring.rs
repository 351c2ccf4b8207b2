//! Conversions to the monitoring messages of `interfaces`.

use crate::observer::{BlackboardWrite, Transition};
use crate::run::RunOutcome;
use crate::tree::Tree;

impl Tree {
    /// The tree's structure as `executive/structure` publishes it.
    pub fn structure(&self, run_id: u64) -> interfaces::TreeStructure {
        let nodes = self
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
            tree_id: self.tree_id.clone(),
            nodes,
        }
    }
}

impl Transition<'_> {
    /// As a `NodeTransition` message.
    pub fn to_message(&self, run_id: u64, sequence: u64) -> interfaces::NodeTransition {
        interfaces::NodeTransition {
            run_id,
            sequence,
            stamp_s: self.stamp.as_secs_f64(),
            uid: self.uid,
            path: self.path().to_string(),
            previous: self.previous,
            status: self.status,
            reason: self.reason.map(str::to_string),
        }
    }
}

impl BlackboardWrite<'_> {
    /// As a `BlackboardChange` message.
    pub fn to_message(&self, run_id: u64, sequence: u64) -> interfaces::BlackboardChange {
        interfaces::BlackboardChange {
            run_id,
            sequence,
            stamp_s: self.stamp.as_secs_f64(),
            scope: self.scope.to_string(),
            key: self.key.to_string(),
            value_json: self
                .value
                .map_or(serde_json::Value::Null, crate::Value::to_json)
                .to_string(),
        }
    }
}

impl RunOutcome {
    /// As a `RunOutcome` message.
    pub fn to_message(
        &self,
        run_id: u64,
        stamp_s: f64,
        dropped_messages: u64,
    ) -> interfaces::RunOutcome {
        interfaces::RunOutcome {
            run_id,
            status: self.status,
            reason: self.reason.clone(),
            stamp_s,
            dropped_messages,
        }
    }
}
