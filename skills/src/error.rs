//! Why a skill failed, in words that name the part that went wrong.

use interfaces::CallError;

/// A skill's failure; its `Display` is the reason the tree reports.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SkillError {
    /// A service or the robot did not answer, or answered with an error.
    #[error("{what}: {source}")]
    Call {
        /// Which part (`the grasp planner`, `perception`, `the robot driver`).
        what: &'static str,
        /// The call's error.
        source: CallError,
    },
    /// The robot refused or stopped a command.
    #[error("{step}: {outcome}")]
    Robot {
        /// The step of the skill (`approach`, `move to pre-grasp`).
        step: String,
        /// What the robot said.
        outcome: interfaces::CommandOutcome,
    },
    /// The skill could not do its job for a reason of its own.
    #[error("{0}")]
    Task(String),
}

/// Turns a command result into an error unless the motion reached its target.
pub fn require_reached(
    result: interfaces::CommandResult,
    step: &str,
) -> Result<interfaces::CommandResult, SkillError> {
    if result.outcome.is_reached() {
        Ok(result)
    } else {
        Err(SkillError::Robot {
            step: step.to_owned(),
            outcome: result.outcome,
        })
    }
}
