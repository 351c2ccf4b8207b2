//! The timer Timeout, Delay and Sleep share: a duration and, once started, its deadline on
//! the tree's clock.

use std::time::Duration;

use super::{PortArg, Stored};
use crate::tree::Tree;
use crate::xml::construct::Construct;

#[derive(Debug)]
pub(crate) struct TimerState {
    pub msec: PortArg<u64>,
    pub deadline: Option<Duration>,
    pub msec_now: u64,
}

impl TimerState {
    /// A timer of the duration in port `port`, not started.
    pub fn new(c: &Construct<'_, '_>, port: &str) -> Box<Self> {
        Box::new(Self {
            msec: c.arg::<u64>(port),
            deadline: None,
            msec_now: 0,
        })
    }

    /// Not started.
    pub fn halt(&mut self) {
        self.deadline = None;
    }
}

/// Starts node `id`'s timer the first time; returns its deadline and duration (0 ms: no
/// deadline, `Duration::MAX`).
pub(crate) fn timer_deadline<N: Stored<State = Box<TimerState>>>(
    tree: &mut Tree,
    id: u32,
) -> Result<(Duration, u64), String> {
    let now = tree.now;
    let t = tree.state::<N>(id);
    if let Some(d) = t.deadline {
        return Ok((d, t.msec_now));
    }
    let msec = t.msec.clone();
    let msec = msec.read(&tree.board)?;
    let deadline = if msec == 0 {
        Duration::MAX
    } else {
        now.saturating_add(Duration::from_millis(msec))
    };
    let t = tree.state::<N>(id);
    t.deadline = Some(deadline);
    t.msec_now = msec;
    Ok((deadline, msec))
}
