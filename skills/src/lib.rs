//! The leaf nodes of mantis trees: skills that perceive, plan and move the robot over Zenoh.
//!
//! Every skill is an async function registered with a node model (typed ports, so
//! `mantis check` and Groot2 see it). Skills reach perception, the planner and the robot only
//! through a [`RobotLink`] (typed Zenoh calls with explicit timeouts) supplied to the tree as a
//! resource; they never link those crates. A failing skill returns a [`SkillError`] whose text
//! names what went wrong ("premature contact: the tip_forward IR sensor read 0.011 m …"), and
//! the engine prefixes it with the node's path.
//!
//! | skill | does |
//! | --- | --- |
//! | `ApproachTable`, `AlignToObject` | the coarse-to-fine table approach |
//! | `PerceiveScene`, `SelectObject`, `SceneHasObject`, `SearchObject` | perception and object choice (`SearchObject`: turn the head through a list of pans until an object passes the filters) |
//! | `PlanGrasp`, `ExecuteGrasp` | grasp planning and the side/top primitives |
//! | `PlaceOnSurface`, `PutInto`, `PourInto`, `IsHolding` | after the grasp |
//! | `HandOver`, `ReceiveObject` | giving an object to a person, taking one from a person |
//! | `WaitForInstruction` | asking the operator |
//! | `MoveBase`, `MoveBaseRelative`, `SetTorso`, `LookAt`, `ArmHome`, `GoThroughDoor` | the body |
//!
//! ```
//! let mut registry = executive::Registry::with_builtins();
//! skills::register(&mut registry).unwrap();
//! assert!(registry.model("ExecuteGrasp").is_some());
//! ```

mod approach;
mod container_drop;
mod error;
mod footprint;
mod grasp_log;
mod grasp_plan;
mod grasp_primitives;
mod heartbeat;
mod link;
mod manipulation;
mod motion;
mod navigation;
mod operator;
mod people;
mod robot_clock;
mod scene;
mod selection;
mod stacking;
mod table_edge;
mod touching;
mod values;

pub use error::SkillError;
pub use grasp_log::{GraspAttempt, GraspLog};
pub use heartbeat::Heartbeats;
pub use link::{RobotLink, Timeouts};
pub use robot_clock::RobotClock;
pub use values::{ArmChoice, Colour, Held, KindChoice, Object, PlannedGrasp, Preference, Scene};

/// Registers every skill in `registry`.
pub fn register(registry: &mut executive::Registry) -> Result<(), executive::RegistryError> {
    navigation::register(registry)?;
    approach::register(registry)?;
    scene::register(registry)?;
    grasp_plan::register(registry)?;
    manipulation::register(registry)?;
    people::register(registry)?;
    operator::register(registry)?;
    Ok(())
}

/// The services besides the robot driver that a skill calls.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ServicesCalled {
    /// Perception (`perception/query`).
    pub perception: bool,
    /// The grasp planner (`planner/grasp`).
    pub planner: bool,
}

/// The services the skill registered as `id` calls besides the robot driver; none for an id
/// that is not a skill.
///
/// ```
/// assert!(skills::services_called("PerceiveScene").perception);
/// assert!(skills::services_called("PlanGrasp").planner);
/// assert_eq!(skills::services_called("MoveBase"), skills::ServicesCalled::default());
/// ```
pub fn services_called(id: &str) -> ServicesCalled {
    let registered_by =
        |register: fn(&mut executive::Registry) -> Result<(), executive::RegistryError>| {
            let mut registry = executive::Registry::empty();
            register(&mut registry).is_ok() && registry.model(id).is_some()
        };
    ServicesCalled {
        perception: registered_by(approach::register)
            || registered_by(scene::register)
            || registered_by(people::register),
        planner: registered_by(grasp_plan::register),
    }
}

#[cfg(test)]
mod tests {
    /// The table of skills in this crate's documentation names every registered skill.
    #[test]
    fn the_crate_documentation_lists_every_skill() {
        let builtins = executive::Registry::with_builtins();
        let mut registry = executive::Registry::with_builtins();
        assert!(super::register(&mut registry).is_ok());
        let doc = include_str!("lib.rs");
        let missing: Vec<&str> = registry
            .ids()
            .filter(|id| builtins.model(id).is_none())
            .filter(|id| !doc.contains(&format!("`{id}`")))
            .collect();
        assert!(
            missing.is_empty(),
            "not in the table of skills: {missing:?}"
        );
    }
}
