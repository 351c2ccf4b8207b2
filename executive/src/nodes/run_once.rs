//! RunOnce: the child once; afterwards SKIPPED (`then_skip`) or the first result.

use interfaces::NodeStatus;

use super::{Behavior, Builtin, NodeType, PortArg, completed};
use crate::model::NodeModel;
use crate::tree::Tree;

pub(crate) struct RunOnce;

#[derive(Debug)]
pub(crate) struct RunOnceState {
    pub then_skip: PortArg<bool>,
    /// The child's result once it completed.
    pub done: Option<NodeStatus>,
}

impl NodeType for RunOnce {
    type State = RunOnceState;

    fn builtins() -> Vec<Builtin> {
        vec![Builtin::new(
            NodeModel::decorator("RunOnce")
                .describe("Runs the child once")
                .input_default::<bool>(
                    "then_skip",
                    "true",
                    "afterwards SKIPPED instead of the first result",
                ),
            |c| {
                Behavior::RunOnce(RunOnceState {
                    then_skip: c.arg("then_skip"),
                    done: None,
                })
            },
        )]
    }

    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        let s = tree.state_ref::<Self>(id);
        let (then_skip, done) = (s.then_skip.clone(), s.done);
        let skip = then_skip.read(&tree.board).unwrap_or(true);
        if let Some(done) = done {
            return if skip { NodeStatus::Skipped } else { done };
        }
        tree.set_status(id, NodeStatus::Running);
        let child = tree.child(id, 0);
        let status = tree.execute(child);
        if completed(status) {
            tree.state::<Self>(id).done = Some(status);
            tree.halt_child(child);
            return tree.pass_on(id, child, status);
        }
        status
    }
}
