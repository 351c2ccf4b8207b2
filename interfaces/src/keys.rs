//! Key expressions, all under `mantis/<robot>/`.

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

    fn key(&self, suffix: &str) -> String {
        format!("mantis/{}/{suffix}", self.robot)
    }

    /// Everything of this robot: `mantis/<robot>/**`.
    pub fn all(&self) -> String {
        self.key("**")
    }

    /// Published depth frames.
    pub fn camera_depth(&self) -> String {
        self.key("robot/camera/depth")
    }
    /// Query: capture one depth frame now.
    pub fn camera_trigger(&self) -> String {
        self.key("robot/camera/trigger")
    }
    /// Published robot state.
    pub fn robot_state(&self) -> String {
        self.key("robot/state")
    }
    /// Query: the current robot state.
    pub fn robot_state_query(&self) -> String {
        self.key("robot/state/query")
    }
    /// Command queryables: `robot/cmd/<name>` for base, torso, head, arm, gripper, compliance,
    /// stop and pour.
    pub fn robot_cmd(&self, name: &str) -> String {
        self.key(&format!("robot/cmd/{name}"))
    }
    /// Every robot command key: `robot/cmd/**`.
    pub fn robot_cmd_all(&self) -> String {
        self.key("robot/cmd/**")
    }
    /// Published scenes (tracked objects at frame rate).
    pub fn perception_objects(&self) -> String {
        self.key("perception/objects")
    }
    /// Published frames a fresh query triggered, with the query's settings
    /// ([`PerceptionInput`](crate::PerceptionInput)), so that a recording can perceive them
    /// again; only put while something subscribes (a recorder).
    pub fn perception_input(&self) -> String {
        self.key("perception/input")
    }
    /// Query: the latest scene.
    pub fn perception_query(&self) -> String {
        self.key("perception/query")
    }
    /// Query: plan a grasp.
    pub fn planner_grasp(&self) -> String {
        self.key("planner/grasp")
    }
    /// Published grasp plans: every plan the planner service answered with.
    pub fn planner_plans(&self) -> String {
        self.key("planner/plans")
    }
    /// Published node transitions.
    pub fn executive_status(&self) -> String {
        self.key("executive/status")
    }
    /// Query: the tree structure.
    pub fn executive_structure(&self) -> String {
        self.key("executive/structure")
    }
    /// Query: where the running tree stands ([`RunSnapshot`](crate::RunSnapshot)).
    pub fn executive_state(&self) -> String {
        self.key("executive/state")
    }
    /// Published blackboard changes.
    pub fn executive_blackboard(&self) -> String {
        self.key("executive/blackboard")
    }
    /// Published run outcome.
    pub fn executive_outcome(&self) -> String {
        self.key("executive/outcome")
    }
    /// Liveliness token of a running executive; a robot driver whose watchdog is armed stops
    /// every motion when it ends.
    pub fn executive_alive(&self) -> String {
        self.key("executive/alive")
    }
    /// Published [`Heartbeat`](crate::Heartbeat)s of an executive that commands the robot, every
    /// [`HEARTBEAT_PERIOD`](crate::HEARTBEAT_PERIOD) while its run is live: the robot driver's
    /// watchdog stops every motion when they stop (module docs of [`Heartbeat`](crate::Heartbeat)).
    pub fn executive_heartbeat(&self) -> String {
        self.key("executive/heartbeat")
    }
    /// Published service calls of the skills, with their latency ([`ServiceCall`](crate::ServiceCall)).
    pub fn executive_calls(&self) -> String {
        self.key("executive/calls")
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
    /// An operator or person speaking on a topic.
    pub fn operator(&self, topic: &str) -> String {
        self.key(&format!("operator/{topic}"))
    }
    /// Events of the simulated world.
    pub fn world_events(&self) -> String {
        self.key("sim/events")
    }
    /// Query: the simulated run's score sheet as it stands.
    pub fn sim_score(&self) -> String {
        self.key("sim/score")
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
