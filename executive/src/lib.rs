//! The behavior-tree engine of mantis: BehaviorTree.CPP v4 XML trees with async leaves.
//!
//! Data enters as tree files (or strings) and node registrations; a [`Registry`] holds the
//! built-in nodes (BehaviorTree.CPP's names, ports and semantics) and the leaves that skills
//! register as async functions of a [`LeafContext`]. Loading validates every node, port,
//! remapping and script and reports all problems at once with file:line:column
//! ([`LoadError`]). A [`Tree`] is a flat arena ticked on tokio: it sleeps until a leaf's
//! waker or a timer of its injected [`Clock`] fires. Data leaves as the run's
//! [`RunOutcome`] (with the failure reason chain), [`Observer`] callbacks for every status
//! transition and blackboard write, a [`RunSummary`] and the root blackboard as JSON.
//!
//! ```
//! use std::time::Duration;
//! use executive::{LeafContext, LeafError, ManualClock, NodeModel, NodeStatus, Registry, TreeOptions};
//!
//! async fn grasp(ctx: LeafContext) -> Result<(), LeafError> {
//!     let width_m: f64 = ctx.input("width_m")?;
//!     ctx.sleep(Duration::from_millis(200)).await;
//!     if width_m > 0.1 {
//!         return Err(format!("object is {width_m} m wide, the gripper opens 0.1 m").into());
//!     }
//!     ctx.output("grasped", true)?;
//!     Ok(())
//! }
//!
//! let mut registry = Registry::with_builtins();
//! let model = NodeModel::action("Grasp")
//!     .input::<f64>("width_m", "object width")
//!     .output::<bool>("grasped", "whether it holds the object");
//! registry.register_async(model, grasp).unwrap();
//!
//! let xml = r#"<root BTCPP_format="4"><BehaviorTree ID="Main">
//!     <Sequence><Grasp width_m="0.2" grasped="{held}"/></Sequence>
//! </BehaviorTree></root>"#;
//! let clock = ManualClock::new();
//! let mut tree = registry.load_str(xml, &TreeOptions::default().with_clock(clock.clone())).unwrap();
//! assert_eq!(tree.tick_once(), NodeStatus::Running);
//! clock.advance(Duration::from_millis(200));
//! assert_eq!(tree.tick_once(), NodeStatus::Failure);
//! assert_eq!(
//!     tree.failure_reason(0).unwrap(),
//!     "Grasp failed: object is 0.2 m wide, the gripper opens 0.1 m"
//! );
//! ```

mod blackboard;
mod clock;
mod custom_node;
mod leaf;
mod mock;
mod model;
mod nodes;
mod observer;
mod registry;
pub mod remote_leaf;
mod resources;
mod run;
mod script;
mod seconds;
mod summary;
mod tick;
mod tree;
mod tree_source;
mod validate;
mod value;
mod xml;
mod xsd;

pub use clock::{Clock, ManualClock, WallClock};
pub use custom_node::{Children, CustomNode};
pub use interfaces::NodeStatus;
pub use leaf::{IntoLeafStatus, LeafContext, LeafError, LeafInputs, PortError};
pub use mock::{MockError, Substitution, SubstitutionRules, TestNodeConfig};
pub use model::{NodeKind, NodeModel, PortDirection, PortModel, tree_nodes_model_xml, xml_escape};
pub use observer::{
    BlackboardWrite, JournalEntry, Observer, RecordedTransition, RecordedWrite, TickJournal,
    Transition, TransitionLog,
};
pub use registry::{Registry, RegistryError, TreeOptions};
pub use remote_leaf::{
    Discovered, RemoteLeafModel, discover_remote_leaves, remote_leaves_from_json_file,
};
pub use resources::Resources;
pub use run::{RunOptions, RunOutcome};
pub use script::ScriptSyntaxError;
pub use seconds::Seconds;
pub use summary::{NodeSummary, RunSummary};
pub use tree::{NodeDescription, Tree};
pub use tree_source::{TreeSource, TreeXml};
pub use validate::{Diagnostic, LoadError};
pub use value::{ObjectValue, PortValue, Value, format_double};
pub use xml::build::CheckSummary;
pub use xml::format::format_xml;

#[doc(hidden)]
pub use serde_json;
