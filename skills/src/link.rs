//! The skills' connection to the robot and the services: typed calls over Zenoh with explicit
//! timeouts, each failure turned into a [`SkillError`] that names what went wrong.

use std::time::Duration;

use interfaces::topics;
use interfaces::zenoh::Session;
use interfaces::{
    ArmCommand, BaseBox, BaseCommand, CameraTrigger, CommandResult, ComplianceCommand, DepthFrame,
    GraspPlan, GraspRequest, GripperCommand, HeadCommand, Keys, PerceptionQuery, PourCommand,
    RobotGeometry, RobotState, SceneObjects, StopCommand, SupportBand, TorsoCommand,
};

use crate::error::SkillError;

/// Half sizes (horizontal, vertical) of the self-filter box around a gripper that holds something (a carton held low
/// reaches 0.13 m above the grasp), metres.
const SELF_FILTER_HOLDING_M: [f64; 2] = [0.12, 0.15];

/// How long the skills wait for each kind of call.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timeouts {
    /// A robot command: the reply comes when the motion ends, which on a real robot takes seconds.
    pub command: Duration,
    /// A perception query (with a fresh frame: capture plus segmentation).
    pub perception: Duration,
    /// A grasp plan.
    pub planner: Duration,
    /// A state query.
    pub state: Duration,
}

impl Default for Timeouts {
    fn default() -> Self {
        Timeouts {
            command: Duration::from_secs(60),
            perception: Duration::from_secs(5),
            planner: Duration::from_secs(5),
            state: Duration::from_secs(2),
        }
    }
}

/// A handle on the robot, perception and the planner, shared by every skill of a tree.
#[derive(Debug, Clone)]
pub struct RobotLink {
    session: Session,
    keys: Keys,
    timeouts: Timeouts,
    geometry: RobotGeometry,
}

impl RobotLink {
    /// A link over `session` to the robot whose keys are `keys`, with the Cosero-like
    /// geometry ([`RobotGeometry::cosero`]).
    pub fn new(session: Session, keys: Keys, timeouts: Timeouts) -> Self {
        RobotLink {
            session,
            keys,
            timeouts,
            geometry: RobotGeometry::cosero(),
        }
    }

    /// The same link for a robot of another geometry.
    pub fn with_geometry(mut self, geometry: RobotGeometry) -> Self {
        self.geometry = geometry;
        self
    }

    /// The robot's geometry (shoulders placed for the default lift; see
    /// [`RobotGeometry::with_lift`]).
    pub fn geometry(&self) -> &RobotGeometry {
        &self.geometry
    }

    /// The key expressions in use.
    pub fn keys(&self) -> &Keys {
        &self.keys
    }

    /// The Zenoh session.
    pub fn session(&self) -> &Session {
        &self.session
    }

    /// The timeouts in use.
    pub fn timeouts(&self) -> &Timeouts {
        &self.timeouts
    }

    async fn command<C: serde::Serialize>(
        &self,
        command: topics::Service<C, CommandResult>,
        cmd: &C,
    ) -> Result<CommandResult, SkillError> {
        command
            .call(&self.session, &self.keys, cmd, self.timeouts.command)
            .await
            .map_err(|source| SkillError::Call {
                what: "the robot driver",
                source,
            })
    }

    /// Drives the base; the reply comes when the base stops.
    pub async fn base(&self, cmd: &BaseCommand) -> Result<CommandResult, SkillError> {
        self.command(topics::BASE_COMMAND, cmd).await
    }

    /// Moves the torso lift and yaw.
    pub async fn torso(&self, cmd: &TorsoCommand) -> Result<CommandResult, SkillError> {
        self.command(topics::TORSO_COMMAND, cmd).await
    }

    /// Points the head.
    pub async fn head(&self, cmd: &HeadCommand) -> Result<CommandResult, SkillError> {
        self.command(topics::HEAD_COMMAND, cmd).await
    }

    /// A linear end-effector move, possibly guarded by IR sensors.
    pub async fn arm(&self, cmd: &ArmCommand) -> Result<CommandResult, SkillError> {
        self.command(topics::ARM_COMMAND, cmd).await
    }

    /// Opens or closes a gripper.
    pub async fn gripper(&self, cmd: &GripperCommand) -> Result<CommandResult, SkillError> {
        self.command(topics::GRIPPER_COMMAND, cmd).await
    }

    /// Sets an arm's compliance.
    pub async fn compliance(&self, cmd: &ComplianceCommand) -> Result<CommandResult, SkillError> {
        self.command(topics::COMPLIANCE_COMMAND, cmd).await
    }

    /// Tilts a held container to pour and turns it back.
    pub async fn pour(&self, cmd: &PourCommand) -> Result<CommandResult, SkillError> {
        self.command(topics::POUR_COMMAND, cmd).await
    }

    /// Stops every motion.
    pub async fn stop(&self) -> Result<CommandResult, SkillError> {
        self.command(topics::STOP_COMMAND, &StopCommand {}).await
    }

    /// The robot's current state.
    pub async fn state(&self) -> Result<RobotState, SkillError> {
        topics::ROBOT_STATE_QUERY
            .call(&self.session, &self.keys, &(), self.timeouts.state)
            .await
            .map_err(|source| SkillError::Call {
                what: "the robot driver",
                source,
            })
    }

    /// One depth frame captured now.
    pub async fn capture(&self) -> Result<DepthFrame, SkillError> {
        topics::CAMERA_TRIGGER
            .call(
                &self.session,
                &self.keys,
                &CameraTrigger::default(),
                self.timeouts.perception,
            )
            .await
            .map_err(|source| SkillError::Call {
                what: "the robot's camera",
                source,
            })
    }

    /// The scene perceived in a frame captured now, with every object's points.
    ///
    /// A hand that holds something is filtered out of the view with what it holds (a
    /// self-filter). Empty hands are not: after a failed grasp one waits near the object.
    pub async fn perceive(&self, support: Option<SupportBand>) -> Result<SceneObjects, SkillError> {
        self.query_perception(support, None).await
    }

    /// A fresh scene in free space: the objects are the clusters of points inside `region`
    /// (base frame), no support plane is looked for.
    pub async fn perceive_region(&self, region: BaseBox) -> Result<SceneObjects, SkillError> {
        self.query_perception(None, Some(region)).await
    }

    async fn query_perception(
        &self,
        support: Option<SupportBand>,
        region: Option<BaseBox>,
    ) -> Result<SceneObjects, SkillError> {
        let state = self.state().await?;
        let exclude = [&state.right, &state.left]
            .into_iter()
            .filter(|arm| arm.holding)
            .map(|arm| {
                let p = arm.ee_pose.position;
                let [hx, hz] = SELF_FILTER_HOLDING_M;
                BaseBox {
                    min_m: [p[0] - hx, p[1] - hx, p[2] - hz],
                    max_m: [p[0] + hx, p[1] + hx, p[2] + hz],
                }
            })
            .collect();
        let query = PerceptionQuery {
            with_points: true,
            fresh: true,
            support,
            exclude,
            region,
        };
        topics::PERCEPTION_QUERY
            .call(&self.session, &self.keys, &query, self.timeouts.perception)
            .await
            .map_err(|source| SkillError::Call {
                what: "perception",
                source,
            })
    }

    /// A grasp plan for one object.
    pub async fn plan(&self, request: &GraspRequest) -> Result<GraspPlan, SkillError> {
        topics::PLANNER_GRASP
            .call(&self.session, &self.keys, request, self.timeouts.planner)
            .await
            .map_err(|source| SkillError::Call {
                what: "the grasp planner",
                source,
            })
    }
}
