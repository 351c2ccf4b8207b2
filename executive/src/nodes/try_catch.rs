//! TryCatch: children but the last run as a Sequence; if one fails, the last child (the
//! catch) runs and TryCatch then fails.

use interfaces::NodeStatus;

use super::sequence::SeqState;
use super::{Behavior, Builtin, NodeType, PortArg};
use crate::model::NodeModel;
use crate::tree::Tree;

pub(crate) struct TryCatch;

#[derive(Debug)]
pub(crate) struct TryCatchState {
    pub seq: SeqState,
    pub in_catch: bool,
    pub catch_on_halt: PortArg<bool>,
}

impl NodeType for TryCatch {
    type State = Box<TryCatchState>;

    fn builtins() -> Vec<Builtin> {
        vec![
            Builtin::new(
                NodeModel::control("TryCatch")
                    .describe(
                        "Children but the last as a sequence; on failure the last child runs",
                    )
                    .input_default::<bool>(
                        "catch_on_halt",
                        "false",
                        "run the catch child when halted",
                    ),
                |c| {
                    Behavior::TryCatch(Box::new(TryCatchState {
                        seq: SeqState::new(false),
                        in_catch: false,
                        catch_on_halt: c.arg("catch_on_halt"),
                    }))
                },
            )
            .children(2, usize::MAX, "at least 2"),
        ]
    }

    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        let n = tree.child_count(id);
        if tree.status_of(id) != NodeStatus::Running {
            let t = tree.state::<Self>(id);
            t.seq.skipped = 0;
            t.in_catch = false;
        }
        tree.set_status(id, NodeStatus::Running);
        if !tree.state::<Self>(id).in_catch {
            match tick_try_block(tree, id, n - 1) {
                Some(status) => return status,
                None => tree.state::<Self>(id).in_catch = true,
            }
        }
        let catch = tree.child(id, n - 1);
        if tree.execute(catch) == NodeStatus::Running {
            return NodeStatus::Running;
        }
        tree.reset_children(id);
        let t = tree.state::<Self>(id);
        t.seq.index = 0;
        t.in_catch = false;
        NodeStatus::Failure
    }

    /// With `catch_on_halt`, the catch child runs once before halting.
    fn halt(tree: &mut Tree, id: u32) {
        let n = tree.child_count(id);
        let t = tree.state::<Self>(id);
        let in_catch = t.in_catch;
        let catch_on_halt = t.catch_on_halt.clone().read(&tree.board).unwrap_or(false);
        if catch_on_halt && !in_catch && tree.status_of(id) == NodeStatus::Running && n >= 2 {
            for k in 0..n - 1 {
                let c = tree.child(id, k);
                tree.halt_child(c);
            }
            let catch = tree.child(id, n - 1);
            if tree.execute(catch) == NodeStatus::Running {
                tree.halt_child(catch);
            }
        }
        let t = tree.state::<Self>(id);
        t.seq.index = 0;
        t.seq.skipped = 0;
        t.in_catch = false;
        tree.reset_children(id);
    }
}

/// The try block; `None` when a child failed and the catch must run.
fn tick_try_block(tree: &mut Tree, id: u32, tries: u32) -> Option<NodeStatus> {
    loop {
        let index = tree.state::<TryCatch>(id).seq.index;
        if index >= tries {
            break;
        }
        let child = tree.child(id, index);
        match tree.execute(child) {
            NodeStatus::Running => return Some(NodeStatus::Running),
            NodeStatus::Failure => {
                tree.fail_from(id, child);
                for k in 0..tries {
                    let c = tree.child(id, k);
                    tree.halt_child(c);
                }
                tree.state::<TryCatch>(id).seq.index = 0;
                return None;
            }
            NodeStatus::Skipped => tree.state::<TryCatch>(id).seq.skip(),
            _ => tree.state::<TryCatch>(id).seq.index += 1,
        }
    }
    let all_skipped = tree.state::<TryCatch>(id).seq.finish_pass(tries);
    tree.reset_children(id);
    Some(if all_skipped {
        NodeStatus::Skipped
    } else {
        NodeStatus::Success
    })
}
