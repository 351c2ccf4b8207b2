//! The run summary: per node, ticks, successes, failures and time spent RUNNING.

use std::fmt;
use std::time::Duration;

use crate::tree::Tree;

/// One node's counters.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeSummary {
    /// uid.
    pub uid: u32,
    /// Full path.
    pub path: String,
    /// Registration ID.
    pub id: String,
    /// Times ticked.
    pub ticks: u64,
    /// Times it ended in SUCCESS.
    pub successes: u64,
    /// Times it ended in FAILURE.
    pub failures: u64,
    /// Tree clock time spent RUNNING.
    pub running: Duration,
}

/// Counters of every node, depth first.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// One entry per node.
    pub nodes: Vec<NodeSummary>,
}

impl Tree {
    /// The summary of everything ticked so far.
    pub fn summary(&self) -> RunSummary {
        let nodes = self
            .nodes
            .iter()
            .zip(&self.info)
            .enumerate()
            .map(|(uid, (n, i))| {
                let open = n
                    .stats
                    .running_since
                    .map_or(Duration::ZERO, |since| self.now.saturating_sub(since));
                NodeSummary {
                    uid: uid as u32,
                    path: i.path.to_string(),
                    id: i.id.clone(),
                    ticks: n.stats.ticks,
                    successes: n.stats.successes,
                    failures: n.stats.failures,
                    running: n.stats.running + open,
                }
            })
            .collect();
        RunSummary { nodes }
    }
}

impl fmt::Display for RunSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{:>4}  {:>7} {:>7} {:>7} {:>10}  node",
            "uid", "ticks", "success", "failure", "running_s"
        )?;
        for n in &self.nodes {
            writeln!(
                f,
                "{:>4}  {:>7} {:>7} {:>7} {:>10.3}  {} ({})",
                n.uid,
                n.ticks,
                n.successes,
                n.failures,
                n.running.as_secs_f64(),
                n.path,
                n.id
            )?;
        }
        Ok(())
    }
}
