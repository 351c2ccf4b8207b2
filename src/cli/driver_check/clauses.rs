//! The numbered clauses of docs/robot-interface.md that `mantis driver-check` checks, and the
//! verdict of each.

/// One clause of the robot interface.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Clause {
    /// Its number in docs/robot-interface.md: `D1`, `D2`, …
    pub id: &'static str,
    /// What a driver must do, in a few words (the clause's heading in the document).
    pub title: &'static str,
    /// Only a driver whose commands take their duration in wall time can show it.
    pub realtime: bool,
}

const fn clause(id: &'static str, title: &'static str, realtime: bool) -> Clause {
    Clause {
        id,
        title,
        realtime,
    }
}

/// Every clause, in the order driver-check runs them.
pub const CLAUSES: [Clause; 18] = [
    clause("D1", "robot/state is published at 10 Hz or more", false),
    clause("D2", "stamp_s never decreases", false),
    clause("D3", "robot/state/query answers, also an empty get", false),
    clause("D4", "every served key has a liveliness token", false),
    clause("D5", "cmd/head reaches its target", false),
    clause(
        "D6",
        "cmd/torso reaches its target and carries the arms",
        false,
    ),
    clause(
        "D7",
        "cmd/arm moves the gripper on a line to its target",
        false,
    ),
    clause("D8", "cmd/gripper opens to the width asked", false),
    clause(
        "D9",
        "cmd/compliance sets and clears the compliant axes",
        false,
    ),
    clause(
        "D10",
        "cmd/base moves the base by a relative displacement",
        false,
    ),
    clause(
        "D11",
        "a command outside a limit is refused, naming it",
        false,
    ),
    clause("D12", "a malformed request gets an error reply", false),
    clause("D13", "a guarded move stops on its sensor", false),
    clause("D14", "cmd/stop preempts a running command", true),
    clause("D15", "a newer command preempts a running one", true),
    clause("D16", "robot/state at 50 Hz or more while moving", true),
    clause(
        "D17",
        "the watchdog stops motion when heartbeats stop",
        true,
    ),
    clause(
        "D18",
        "the watchdog stops motion when the executive's token ends",
        true,
    ),
];

/// The clause numbered `id`.
pub fn by_id(id: &str) -> Option<&'static Clause> {
    CLAUSES.iter().find(|c| c.id == id)
}

/// What driver-check found for one clause.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// The driver does what the clause says; what was measured.
    Pass(String),
    /// It does not; what happened instead.
    Fail(String),
    /// The clause does not apply (an instant-mode driver's timing); why.
    NotApplicable(String),
}

impl Verdict {
    /// `PASS`, `FAIL` or `N/A`.
    pub fn label(&self) -> &'static str {
        match self {
            Verdict::Pass(_) => "PASS",
            Verdict::Fail(_) => "FAIL",
            Verdict::NotApplicable(_) => "N/A",
        }
    }

    /// What was measured or went wrong.
    pub fn detail(&self) -> &str {
        match self {
            Verdict::Pass(d) | Verdict::Fail(d) | Verdict::NotApplicable(d) => d,
        }
    }

    /// True for `Fail`.
    pub fn failed(&self) -> bool {
        matches!(self, Verdict::Fail(_))
    }
}

/// A check's result: `Err` is a failure with its reason (so checks can use `?`).
pub type Checked = Result<String, String>;

impl From<Checked> for Verdict {
    fn from(checked: Checked) -> Self {
        match checked {
            Ok(detail) => Verdict::Pass(detail),
            Err(reason) => Verdict::Fail(reason),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clauses_are_numbered_in_order_without_gaps() {
        for (i, c) in CLAUSES.iter().enumerate() {
            assert_eq!(c.id, format!("D{}", i + 1));
            assert_eq!(by_id(c.id), Some(c));
        }
    }
}
