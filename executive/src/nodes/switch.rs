//! Switch2…Switch6: the child of the first case equal to `variable`, else the last child.

use interfaces::NodeStatus;

use super::{Behavior, Builtin, NodeType, PortArg};
use crate::model::NodeModel;
use crate::tree::Tree;

pub(crate) struct Switch;

#[derive(Debug)]
pub(crate) struct SwitchState {
    pub variable: Option<PortArg<String>>,
    pub cases: Vec<Option<PortArg<String>>>,
    /// The enum value of each case written as a registered enum name.
    pub case_enums: Vec<Option<i64>>,
    pub running: Option<u32>,
}

impl NodeType for Switch {
    type State = Box<SwitchState>;

    fn builtins() -> Vec<Builtin> {
        (2..=6u8).map(switch).collect()
    }

    /// Strings are compared as text, or numbers and enum values as numbers.
    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        let n = tree.child_count(id);
        let cases = n - 1;
        let matched = switch_match(tree, id).unwrap_or(cases);
        let running = tree.state::<Self>(id).running;
        if let Some(r) = running.filter(|r| *r != matched) {
            let c = tree.child(id, r);
            tree.halt_child(c);
        }
        tree.set_status(id, NodeStatus::Running);
        let child = tree.child(id, matched);
        let status = tree.execute(child);
        let s = tree.state::<Self>(id);
        match status {
            NodeStatus::Skipped => s.running = None,
            NodeStatus::Running => s.running = Some(matched),
            _ => {
                s.running = None;
                if status == NodeStatus::Failure {
                    tree.fail_from(id, child);
                }
                tree.reset_children(id);
            }
        }
        status
    }

    fn halt(tree: &mut Tree, id: u32) {
        tree.state::<Self>(id).running = None;
        tree.reset_children(id);
    }
}

/// The built-in `Switch{cases}`.
fn switch(cases: u8) -> Builtin {
    let mut model = NodeModel::control(&format!("Switch{cases}"))
        .describe("Runs the child of the case equal to `variable`, else the last child")
        .input::<String>("variable", "value compared with the cases");
    for k in 1..=cases {
        model = model.input::<String>(&format!("case_{k}"), "");
    }
    let children = usize::from(cases) + 1;
    Builtin::new(model, move |c| {
        Behavior::Switch(Box::new(SwitchState {
            variable: Some(c.arg("variable")),
            cases: (1..=cases)
                .map(|k| Some(c.arg(&format!("case_{k}"))))
                .collect(),
            case_enums: (1..=cases)
                .map(|k| c.enum_value(&format!("case_{k}")))
                .collect(),
            running: None,
        }))
    })
    .children(
        children,
        children,
        format!("exactly {children} ({cases} cases and the default)"),
    )
}

fn switch_match(tree: &Tree, id: u32) -> Option<u32> {
    let s = tree.state_ref::<Switch>(id);
    let variable = s.variable.as_ref()?.read(&tree.board).ok()?;
    let number = variable.trim().parse::<f64>().ok();
    s.cases
        .iter()
        .zip(&s.case_enums)
        .position(|(case, enum_value)| {
            let by_enum = matches!((number, enum_value), (Some(n), Some(e)) if n == *e as f64);
            by_enum
                || case
                    .as_ref()
                    .and_then(|c| c.read(&tree.board).ok())
                    .is_some_and(|c| switch_equal(&variable, &c))
        })
        .map(|p| p as u32)
}

/// BehaviorTree.CPP's `CheckStringEquality`: equal text, or equal as numbers.
fn switch_equal(a: &str, b: &str) -> bool {
    if a == b {
        return true;
    }
    match (a.trim().parse::<f64>(), b.trim().parse::<f64>()) {
        (Ok(x), Ok(y)) => (x - y).abs() <= f64::from(f32::EPSILON),
        _ => false,
    }
}
