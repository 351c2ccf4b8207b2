//! Key expressions, all under `mantis/<robot>/`: the robot's name, and the keys built from an
//! argument or with a wildcard; the fixed keys come from the tables of [`crate::topics`].

use serde::{Deserialize, Serialize};

/// The key expressions of one robot.
///
/// ```
/// let keys = interfaces::Keys::new("cosero").unwrap();
/// assert_eq!(keys.perception_objects(), "mantis/cosero/perception/objects");
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Keys {
    robot: String,
}

/// A robot name that cannot be part of a key expression.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("robot name `{0}` is not valid in a key expression; use letters, digits, `_` and `-` only")]
pub struct RobotNameError(pub String);

impl Keys {
    /// Keys for the robot `robot` (letters, digits, `_`, `-`).
    pub fn new(robot: &str) -> Result<Self, RobotNameError> {
        let ok = !robot.is_empty()
            && robot
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
        if ok {
            Ok(Keys {
                robot: robot.to_owned(),
            })
        } else {
            Err(RobotNameError(robot.to_owned()))
        }
    }

    /// The robot's name.
    pub fn robot(&self) -> &str {
        &self.robot
    }

    pub(crate) fn key(&self, suffix: &str) -> String {
        format!("mantis/{}/{suffix}", self.robot)
    }

    /// Everything of this robot: `mantis/<robot>/**`.
    pub fn all(&self) -> String {
        self.key("**")
    }

    /// A command queryable by name: `robot/cmd/<name>`; the commands with their message types
    /// are the table's (`topics::COMMANDS`, `topics::ARM_COMMAND` …).
    pub fn robot_cmd(&self, name: &str) -> String {
        self.key(&format!("robot/cmd/{name}"))
    }
    /// Every robot command key: `robot/cmd/**`.
    pub fn robot_cmd_all(&self) -> String {
        self.key("robot/cmd/**")
    }
    /// Liveliness token of a running executive; a robot driver whose watchdog is armed stops
    /// every motion when it ends.
    pub fn executive_alive(&self) -> String {
        self.key("executive/alive")
    }
    /// Every executive key: `executive/**`.
    pub fn executive_all(&self) -> String {
        self.key("executive/**")
    }
    /// A remote leaf type's node model (queryable and liveliness token of the process that
    /// serves it): `nodes/<id>`.
    pub fn node_model(&self, id: &str) -> String {
        self.key(&format!("nodes/{id}"))
    }
    /// Query: tick or halt a remote leaf (`nodes/<id>/tick`).
    pub fn node_tick(&self, id: &str) -> String {
        self.key(&format!("nodes/{id}/tick"))
    }
    /// Every remote leaf model: `nodes/*` (discovery).
    pub fn node_models(&self) -> String {
        self.key("nodes/*")
    }
    /// Query: one command of the execution server (`mantis exec --serve`): `executor/<command>`
    /// with `<command>` one of [`EXECUTOR_COMMANDS`](crate::executor::EXECUTOR_COMMANDS).
    pub fn executor_command(&self, command: &str) -> String {
        self.key(&format!("executor/{command}"))
    }
    /// Every command of the execution server: `executor/*` (its one queryable).
    pub fn executor_commands(&self) -> String {
        self.key("executor/*")
    }
    /// An operator or person speaking on a topic.
    pub fn operator(&self, topic: &str) -> String {
        self.key(&format!("operator/{topic}"))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn rejects_wildcards_and_slashes() {
        for bad in ["", "a/b", "*", "ro bot", "$x", "a#"] {
            assert!(Keys::new(bad).is_err(), "{bad}");
        }
        assert_eq!(
            Keys::new("r2-d2").unwrap().robot_cmd("arm"),
            "mantis/r2-d2/robot/cmd/arm"
        );
    }
}
