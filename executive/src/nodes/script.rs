//! Script (SUCCESS unless the script fails) and ScriptCondition (SUCCESS if its boolean
//! expression is true): a script compiled when the tree is loaded.

use interfaces::NodeStatus;

use super::{Behavior, Builtin, NodeType};
use crate::model::NodeModel;
use crate::tree::Tree;

pub(crate) struct Script;

#[derive(Debug)]
pub(crate) struct ScriptState {
    pub script: crate::script::Script,
    /// ScriptCondition: the script's value decides.
    pub condition: bool,
}

impl NodeType for Script {
    type State = Box<ScriptState>;

    fn builtins() -> Vec<Builtin> {
        vec![
            Builtin::new(
                NodeModel::action("Script")
                    .input::<String>("code", "script")
                    .describe("Runs a script"),
                |c| construct(c, false),
            ),
            Builtin::new(
                NodeModel::condition("ScriptCondition")
                    .input::<String>("code", "boolean expression")
                    .describe("SUCCESS if the script is true"),
                |c| construct(c, true),
            ),
        ]
    }

    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        let s = tree.state_ref::<Self>(id);
        let result = if s.condition {
            tree.board.run_condition(&s.script)
        } else {
            tree.board.run_script(&s.script).map(|_| true)
        };
        match result {
            Ok(true) => NodeStatus::Success,
            Ok(false) => tree.fail_without_reason(id),
            Err(e) => {
                tree.fail_with(id, &format!("script error: {e}"));
                NodeStatus::Failure
            }
        }
    }
}

fn construct(c: &mut crate::xml::construct::Construct<'_, '_>, condition: bool) -> Behavior {
    match c.script_port("code") {
        Some(script) => Behavior::Script(Box::new(ScriptState { script, condition })),
        None => Behavior::unbuilt(),
    }
}
