//! What `mantis run` shows while a tree runs: the running leaf's path (on a terminal) and one
//! line per finished sub-task (subtrees and nodes given a name of their own), stamped with the
//! tree clock's time when the sub-task finished.

use std::io::{IsTerminal, Write};

use executive::{Clock, NodeDescription, NodeKind, NodeStatus, Observer, Transition};

use super::sim_time::SimTime;

/// Prints progress to stderr.
#[derive(Debug)]
pub struct Progress {
    /// Per uid: print a line when it finishes.
    subtask: Vec<bool>,
    /// Per uid: a leaf whose running path is shown.
    leaf: Vec<bool>,
    names: Vec<String>,
    terminal: bool,
    /// Read when a sub-task finishes: a transition's own stamp is its tick's start, and a leaf
    /// whose robot command ended during the tick finished later than that (the simulated clock
    /// jumps by the command's duration).
    clock: SimTime,
}

impl Progress {
    /// Progress of a tree with these nodes, on the tree's (simulated) clock.
    pub fn new(nodes: &[NodeDescription], clock: SimTime) -> Self {
        let mut subtask = vec![false; nodes.len()];
        let mut leaf = vec![false; nodes.len()];
        let mut names = vec![String::new(); nodes.len()];
        for n in nodes {
            let i = n.uid as usize;
            if i >= subtask.len() {
                continue;
            }
            let named = n.name != n.id && n.parent.is_some();
            subtask[i] = n.kind == NodeKind::SubTree || (named && n.kind != NodeKind::Condition);
            leaf[i] = matches!(n.kind, NodeKind::Action);
            names[i] = n.path.clone();
        }
        Progress {
            subtask,
            leaf,
            names,
            terminal: std::io::stderr().is_terminal(),
            clock,
        }
    }
}

impl Observer for Progress {
    fn on_transition(&mut self, t: &Transition<'_>) {
        let i = t.uid as usize;
        let mut err = std::io::stderr().lock();
        if self.terminal && t.status == NodeStatus::Running && self.leaf.get(i) == Some(&true) {
            let _ = write!(err, "\r\x1b[K  … {}", t.path());
            let _ = err.flush();
        }
        if self.subtask.get(i) != Some(&true) {
            return;
        }
        let mark = match t.status {
            NodeStatus::Success => "ok  ",
            NodeStatus::Failure => "FAIL",
            _ => return,
        };
        let clear = if self.terminal { "\r\x1b[K" } else { "" };
        let name = self.names.get(i).map_or("", String::as_str);
        let stamp_s = self.clock.now().max(t.stamp).as_secs_f64();
        let _ = match t.reason {
            Some(r) if t.status == NodeStatus::Failure => {
                writeln!(err, "{clear}{mark} {stamp_s:7.1} s  {name}: {r}")
            }
            _ => writeln!(err, "{clear}{mark} {stamp_s:7.1} s  {name}"),
        };
    }
}
