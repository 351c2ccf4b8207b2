//! What a monitor knows about the run it watches, updated event by event.

use std::collections::BTreeMap;

use interfaces::{
    BlackboardChange, GraspPlan, NodeStatus, NodeTransition, RunOutcome, RunSnapshot, SceneObjects,
    ServiceCall, TreeStructure,
};

/// Something the monitor received.
#[derive(Debug, Clone)]
pub enum Event {
    /// The executive's liveliness token appeared (`true`) or went away.
    Alive(bool),
    /// The tree's structure (queried, or published at the start of a run).
    Structure(TreeStructure),
    /// Where the run stood when the monitor joined (queried after the structure).
    Snapshot(RunSnapshot),
    /// A node changed status.
    Transition(NodeTransition),
    /// A blackboard entry changed.
    Blackboard(BlackboardChange),
    /// The run ended.
    Outcome(RunOutcome),
    /// Perception published a scene.
    Scene(Box<SceneObjects>),
    /// The planner answered with a plan.
    Plan(Box<GraspPlan>),
    /// A skill called a service.
    Call(ServiceCall),
    /// A message on `key` did not decode.
    Undecodable {
        /// The key expression.
        key: String,
        /// The decoder's message.
        error: String,
    },
    /// Nothing has been heard of an executive for a while; the text says why, as far as the
    /// monitor can tell.
    Waiting(String),
}

/// The monitor's picture of the run.
#[derive(Debug, Default)]
pub struct RunState {
    pub alive: bool,
    pub structure: Option<TreeStructure>,
    /// Depth of each node below the root, by uid.
    pub depth: Vec<usize>,
    /// Status of each node, by uid.
    pub status: Vec<NodeStatus>,
    /// The run the transitions belong to.
    pub run_id: Option<u64>,
    pub transitions: u64,
    /// Transitions missed (gaps in the sequence numbers).
    pub lost: u64,
    next_sequence: Option<u64>,
    /// Nodes with a transition received in this run (a snapshot leaves them alone: what came
    /// on `executive/status` is newer).
    heard: Vec<bool>,
    /// Sequence number of the first transition received, when it came before the snapshot
    /// that says which ones came before it.
    joined_at: Option<u64>,
    /// The run's first transition (sequence 0) was received.
    pub saw_start: bool,
    /// Why the monitor is still waiting, while it is.
    pub waiting: Option<String>,
    /// Root blackboard and subtree entries: `(scope, key)` to JSON value.
    pub blackboard: BTreeMap<(String, String), String>,
    pub outcome: Option<RunOutcome>,
    pub scene: Option<SceneObjects>,
    pub plan: Option<GraspPlan>,
    pub last_call: Option<ServiceCall>,
    pub last_transition: Option<NodeTransition>,
    pub undecodable: u64,
}

impl RunState {
    /// Applies one event; returns the number of transitions lost before it (a gap).
    pub fn apply(&mut self, event: &Event) -> u64 {
        match event {
            Event::Alive(alive) => {
                self.alive = *alive;
                self.waiting = None;
            }
            Event::Structure(s) => self.set_structure(s),
            Event::Snapshot(s) => return self.snapshot(s),
            Event::Waiting(why) => self.waiting = Some(why.clone()),
            Event::Transition(t) => return self.transition(t),
            Event::Blackboard(b) => {
                self.blackboard
                    .insert((b.scope.clone(), b.key.clone()), b.value_json.clone());
            }
            Event::Outcome(o) => self.outcome = Some(o.clone()),
            Event::Scene(s) => self.scene = Some((**s).clone()),
            Event::Plan(p) => self.plan = Some((**p).clone()),
            Event::Call(c) => self.last_call = Some(c.clone()),
            Event::Undecodable { .. } => self.undecodable += 1,
        }
        0
    }

    /// A new run starts over; the same run's structure again changes nothing.
    fn set_structure(&mut self, s: &TreeStructure) {
        if self
            .structure
            .as_ref()
            .is_some_and(|old| old.run_id == s.run_id)
        {
            return;
        }
        if self.run_id != Some(s.run_id) {
            self.new_run(s.run_id);
        }
        let mut depth = vec![0usize; s.nodes.len()];
        for n in &s.nodes {
            // Depth-first order: a parent comes before its children.
            if let Some(p) = n.parent.and_then(|p| depth.get(p as usize).copied())
                && let Some(d) = depth.get_mut(n.uid as usize)
            {
                *d = p + 1;
            }
        }
        self.depth = depth;
        self.status.resize(s.nodes.len(), NodeStatus::Idle);
        self.structure = Some(s.clone());
    }

    /// Takes in where the run stood: statuses of the nodes not heard of since, blackboard
    /// entries not received since, and the transitions it covers (no gap for them). Returns
    /// the transitions lost between the snapshot and the first one received.
    fn snapshot(&mut self, s: &RunSnapshot) -> u64 {
        if self.run_id != Some(s.run_id) {
            self.new_run(s.run_id);
        }
        if self.status.len() < s.status.len() {
            self.status.resize(s.status.len(), NodeStatus::Idle);
        }
        for (uid, status) in s.status.iter().enumerate() {
            if !self.heard.get(uid).copied().unwrap_or(false) {
                self.status[uid] = match status {
                    NodeStatus::Skipped => NodeStatus::Idle,
                    s => *s,
                };
            }
        }
        for b in &s.blackboard {
            self.blackboard
                .entry((b.scope.clone(), b.key.clone()))
                .or_insert_with(|| b.value_json.clone());
        }
        let lost = match (self.joined_at.take(), self.next_sequence) {
            (Some(first), _) => first.saturating_sub(s.next_sequence),
            (None, None) => {
                self.next_sequence = Some(s.next_sequence);
                0
            }
            (None, Some(_)) => 0,
        };
        self.lost += lost;
        lost
    }

    fn new_run(&mut self, run_id: u64) {
        *self = RunState {
            alive: self.alive,
            scene: self.scene.take(),
            plan: self.plan.take(),
            ..RunState::default()
        };
        self.run_id = Some(run_id);
    }

    fn transition(&mut self, t: &NodeTransition) -> u64 {
        if self.run_id != Some(t.run_id) {
            self.new_run(t.run_id);
        }
        let lost = match self.next_sequence {
            Some(next) if t.sequence > next => t.sequence - next,
            // Joined mid-run: the snapshot will say which transitions came before.
            None if t.sequence > 0 => {
                self.joined_at = Some(t.sequence);
                0
            }
            _ => 0,
        };
        self.lost += lost;
        self.next_sequence = Some(t.sequence + 1);
        self.transitions += 1;
        let uid = t.uid as usize;
        if self.status.len() <= uid {
            self.status.resize(uid + 1, NodeStatus::Idle);
        }
        // SKIPPED is reported while the node stays IDLE.
        self.status[uid] = match t.status {
            NodeStatus::Skipped => NodeStatus::Idle,
            s => s,
        };
        if self.heard.len() <= uid {
            self.heard.resize(uid + 1, false);
        }
        self.heard[uid] = true;
        self.saw_start |= t.sequence == 0;
        self.last_transition = Some(t.clone());
        lost
    }

    /// Paths of the running nodes none of whose children run: where the tree is busy.
    pub fn running_paths(&self) -> Vec<&str> {
        let Some(s) = &self.structure else {
            return Vec::new();
        };
        let running = |uid: usize| self.status.get(uid) == Some(&NodeStatus::Running);
        let mut has_running_child = vec![false; s.nodes.len()];
        for n in &s.nodes {
            if running(n.uid as usize)
                && let Some(flag) = n.parent.and_then(|p| has_running_child.get_mut(p as usize))
            {
                *flag = true;
            }
        }
        s.nodes
            .iter()
            .filter(|n| running(n.uid as usize) && !has_running_child[n.uid as usize])
            .map(|n| n.path.as_str())
            .collect()
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use interfaces::TreeNodeInfo;

    fn node(uid: u32, parent: Option<u32>, path: &str) -> TreeNodeInfo {
        TreeNodeInfo {
            uid,
            parent,
            name: path.rsplit('/').next().unwrap().to_owned(),
            registration_id: "X".to_owned(),
            kind: "action".to_owned(),
            path: path.to_owned(),
            ports: Vec::new(),
        }
    }

    fn transition(run_id: u64, sequence: u64, uid: u32, status: NodeStatus) -> Event {
        Event::Transition(NodeTransition {
            run_id,
            sequence,
            stamp_s: 0.0,
            uid,
            path: String::new(),
            previous: NodeStatus::Idle,
            status,
            reason: None,
        })
    }

    #[test]
    fn running_leaf_gaps_and_restart() {
        let mut s = RunState::default();
        s.apply(&Event::Structure(TreeStructure {
            run_id: 1,
            tree_id: "T".to_owned(),
            nodes: vec![
                node(0, None, "Seq"),
                node(1, Some(0), "Seq/A"),
                node(2, Some(0), "Seq/B"),
            ],
        }));
        assert_eq!(s.depth, vec![0, 1, 1]);
        assert_eq!(s.apply(&transition(1, 0, 0, NodeStatus::Running)), 0);
        assert_eq!(s.apply(&transition(1, 1, 1, NodeStatus::Running)), 0);
        assert_eq!(s.running_paths(), vec!["Seq/A"]);
        assert_eq!(s.apply(&transition(1, 4, 1, NodeStatus::Success)), 2);
        assert_eq!(s.lost, 2);
        assert_eq!(s.running_paths(), vec!["Seq"]);
        // The executive restarted: a new run id starts over.
        assert_eq!(s.apply(&transition(2, 0, 2, NodeStatus::Running)), 0);
        assert_eq!(s.transitions, 1);
        assert!(s.structure.is_none());
    }

    fn snapshot(run_id: u64, next_sequence: u64, status: Vec<NodeStatus>) -> Event {
        Event::Snapshot(RunSnapshot {
            run_id,
            next_sequence,
            stamp_s: 1.0,
            status,
            blackboard: vec![BlackboardChange {
                run_id,
                sequence: 4,
                stamp_s: 0.9,
                scope: "/".to_owned(),
                key: "steps".to_owned(),
                value_json: "3".to_owned(),
            }],
        })
    }

    /// A monitor joining a running tree reported `gap ... lost=9` for the transitions before
    /// it joined; the snapshot covers them.
    #[test]
    fn a_late_join_takes_the_snapshot_and_reports_no_gap() {
        use NodeStatus::{Idle, Running, Success};
        // The first transition overtakes the snapshot.
        let mut s = RunState::default();
        assert_eq!(s.apply(&transition(5, 9, 2, Success)), 0);
        assert_eq!(s.apply(&snapshot(5, 9, vec![Running, Running, Running])), 0);
        assert_eq!(
            s.status,
            vec![Running, Running, Success],
            "uid 2 was heard of since"
        );
        assert_eq!(s.blackboard[&("/".to_owned(), "steps".to_owned())], "3");
        assert_eq!(s.apply(&transition(5, 10, 1, Success)), 0);
        assert_eq!(s.lost, 0);
        // The snapshot first: the next transition continues it.
        let mut s = RunState::default();
        assert_eq!(s.apply(&snapshot(6, 9, vec![Running, Idle])), 0);
        assert_eq!(s.apply(&transition(6, 9, 1, Running)), 0);
        assert_eq!(s.apply(&transition(6, 12, 1, Success)), 2);
        // Transitions lost between the snapshot and the first one received are a gap.
        let mut s = RunState::default();
        assert_eq!(s.apply(&transition(7, 12, 0, Running)), 0);
        assert_eq!(s.apply(&snapshot(7, 9, vec![Running])), 3);
        assert_eq!(s.lost, 3);
    }
}
