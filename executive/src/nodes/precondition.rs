//! Precondition: the `if` script is checked until the child starts; while the child runs
//! it is not checked again (BehaviorTree.CPP 4.10).

use interfaces::NodeStatus;

use super::{Behavior, Builtin, NodeType, PortArg, completed};
use crate::model::NodeModel;
use crate::script::Script;
use crate::tree::Tree;

pub(crate) struct Precondition;

#[derive(Debug)]
pub(crate) struct PreconditionState {
    pub condition: Script,
    pub else_status: PortArg<NodeStatus>,
    pub children_running: bool,
}

impl NodeType for Precondition {
    type State = Box<PreconditionState>;

    fn builtins() -> Vec<Builtin> {
        vec![Builtin::new(
            NodeModel::decorator("Precondition")
                .describe("Runs the child if the script `if` is true")
                .input::<String>("if", "condition script")
                .input_default::<NodeStatus>(
                    "else",
                    "FAILURE",
                    "status when the condition is false",
                ),
            |c| match c.script_port("if") {
                Some(condition) => Behavior::Precondition(Box::new(PreconditionState {
                    condition,
                    else_status: c.arg::<NodeStatus>("else"),
                    children_running: false,
                })),
                None => Behavior::unbuilt(),
            },
        )]
    }

    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        if !tree.state_ref::<Self>(id).children_running {
            let p = tree.state_ref::<Self>(id);
            match tree.board.run_condition(&p.condition) {
                Ok(true) => tree.state::<Self>(id).children_running = true,
                Ok(false) => {
                    let status = p
                        .else_status
                        .read(&tree.board)
                        .unwrap_or(NodeStatus::Failure);
                    if status == NodeStatus::Failure {
                        tree.fail_with(id, "its `if` condition is false");
                    }
                    return status;
                }
                Err(e) => {
                    tree.fail_with(id, &format!("script error in `if`: {e}"));
                    return NodeStatus::Failure;
                }
            }
        }
        let child = tree.child(id, 0);
        let status = tree.execute(child);
        if completed(status) {
            tree.halt_child(child);
            tree.state::<Self>(id).children_running = false;
            return tree.pass_on(id, child, status);
        }
        status
    }

    fn halt(tree: &mut Tree, id: u32) {
        tree.state::<Self>(id).children_running = false;
        tree.reset_children(id);
    }
}
