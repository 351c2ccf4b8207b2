//! LoopInt, LoopDouble, LoopString, LoopBool: pop one element of `queue` into `value` per
//! run of the child.

use std::collections::VecDeque;

use interfaces::NodeStatus;

use super::{Behavior, Builtin, NodeType, PortArg, completed};
use crate::blackboard::SlotId;
use crate::leaf::PortBinding;
use crate::model::{NodeModel, PortDirection, PortModel};
use crate::tree::Tree;
use crate::value::{PortValue, Value};
use crate::xml::construct::Construct;

pub(crate) struct Loop;

/// The element type of LoopInt, LoopDouble, LoopString, LoopBool.
#[derive(Debug, Clone, Copy)]
pub(crate) enum LoopElement {
    Int,
    Double,
    Str,
    Bool,
}

#[derive(Debug)]
pub(crate) enum LoopQueue {
    Static(Vec<Value>),
    Slot(SlotId),
}

#[derive(Debug)]
pub(crate) struct LoopState {
    pub queue: LoopQueue,
    pub element: LoopElement,
    pub if_empty: PortArg<NodeStatus>,
    pub value_out: Option<SlotId>,
    pub current: Option<VecDeque<Value>>,
    pub child_running: bool,
}

impl NodeType for Loop {
    type State = Box<LoopState>;

    fn builtins() -> Vec<Builtin> {
        vec![
            loop_builtin::<i64>("LoopInt", LoopElement::Int),
            loop_builtin::<f64>("LoopDouble", LoopElement::Double),
            loop_builtin::<String>("LoopString", LoopElement::Str),
            loop_builtin::<bool>("LoopBool", LoopElement::Bool),
        ]
    }

    /// RUNNING while elements remain; `if_empty` (SUCCESS) once the queue is empty;
    /// FAILURE as soon as the child fails.
    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        if tree.status_of(id) == NodeStatus::Idle {
            let l = tree.state::<Self>(id);
            l.child_running = false;
            l.current = match &l.queue {
                LoopQueue::Static(items) => Some(items.iter().cloned().collect()),
                LoopQueue::Slot(_) => None,
            };
        }
        let popped = match loop_pop(tree, id) {
            Ok(p) => p,
            Err(e) => {
                tree.fail_with(id, &e);
                return NodeStatus::Failure;
            }
        };
        let l = tree.state::<Self>(id);
        if !popped && !l.child_running {
            let if_empty = l.if_empty.clone();
            return if_empty.read(&tree.board).unwrap_or(NodeStatus::Success);
        }
        tree.set_status(id, NodeStatus::Running);
        let child = tree.child(id, 0);
        let status = tree.execute(child);
        tree.state::<Self>(id).child_running = status == NodeStatus::Running;
        if completed(status) {
            tree.halt_child(child);
        }
        match status {
            NodeStatus::Failure => {
                tree.fail_from(id, child);
                NodeStatus::Failure
            }
            NodeStatus::Running => NodeStatus::Running,
            _ => {
                tree.retick = true;
                NodeStatus::Running
            }
        }
    }

    fn halt(tree: &mut Tree, id: u32) {
        tree.state::<Self>(id).child_running = false;
        tree.reset_children(id);
    }
}

/// The loop over elements of type `T`.
fn loop_builtin<T: PortValue>(id: &str, element: LoopElement) -> Builtin {
    let mut model = NodeModel::decorator(id)
        .describe("Pops each element of `queue` into `value` and runs the child for it");
    model.ports.push(PortModel {
        name: "queue".into(),
        direction: PortDirection::InOut,
        type_name: <Vec<T> as PortValue>::type_name(),
        default: None,
        description: "elements, `a;b;c` or a blackboard list".into(),
        required: true,
        check: Some(|text| <Vec<T> as PortValue>::parse_port(text).map(|_| ())),
    });
    let model = model
        .input_default::<NodeStatus>(
            "if_empty",
            "SUCCESS",
            "status when the queue is empty: SUCCESS, FAILURE, SKIPPED",
        )
        .output::<T>("value", "the current element");
    Builtin::new(model, move |c| construct(c, element))
}

fn construct(c: &mut Construct<'_, '_>, element: LoopElement) -> Behavior {
    let queue = match c.binding("queue") {
        Some(PortBinding::Slot(slot, _)) => LoopQueue::Slot(*slot),
        Some(PortBinding::Literal(text)) => LoopQueue::Static(parse_queue(text, element)),
        _ => LoopQueue::Static(Vec::new()),
    };
    let value_out = match c.binding("value") {
        Some(PortBinding::Slot(slot, _)) => Some(*slot),
        _ => None,
    };
    Behavior::Loop(Box::new(LoopState {
        queue,
        element,
        if_empty: c.arg::<NodeStatus>("if_empty"),
        value_out,
        current: None,
        child_running: false,
    }))
}

/// Takes the next element when the child is not running; writes it to `value`.
fn loop_pop(tree: &mut Tree, id: u32) -> Result<bool, String> {
    let l = tree.state::<Loop>(id);
    if l.child_running {
        return Ok(false);
    }
    if let (None, LoopQueue::Slot(slot)) = (&l.current, &l.queue) {
        let (slot, element) = (*slot, l.element);
        let items = tree.board.read_slot(slot, |v| queue_items(v, element))?;
        tree.state::<Loop>(id).current = Some(items);
    }
    let l = tree.state::<Loop>(id);
    let Some(item) = l.current.as_mut().and_then(VecDeque::pop_front) else {
        return Ok(false);
    };
    let element = l.element;
    let out = l.value_out;
    let value = convert_element(&item, element)?;
    if let Some(slot) = out {
        tree.board.shared.with(|d| d.set(slot, value));
    }
    Ok(true)
}

fn parse_queue(text: &str, element: LoopElement) -> Vec<Value> {
    let parts = text.split(';').filter(|p| !p.trim().is_empty());
    match element {
        LoopElement::Int => parts
            .filter_map(|p| i64::parse_port(p).ok())
            .map(Value::Int)
            .collect(),
        LoopElement::Double => parts
            .filter_map(|p| f64::parse_port(p).ok())
            .map(Value::Double)
            .collect(),
        LoopElement::Str => parts.map(Value::str).collect(),
        LoopElement::Bool => parts
            .filter_map(|p| bool::parse_port(p).ok())
            .map(Value::Bool)
            .collect(),
    }
}

fn queue_items(v: &Value, element: LoopElement) -> Result<VecDeque<Value>, String> {
    match v {
        Value::List(items) => Ok(items.iter().cloned().collect()),
        Value::Str(s) => s
            .split(';')
            .filter(|p| !p.is_empty())
            .map(|p| convert_element(&Value::str(p), element))
            .collect(),
        other => Err(format!("a {} value is not a queue", other.type_name())),
    }
}

fn convert_element(v: &Value, element: LoopElement) -> Result<Value, String> {
    Ok(match element {
        LoopElement::Int => Value::Int(i64::from_value(v)?),
        LoopElement::Double => Value::Double(f64::from_value(v)?),
        LoopElement::Str => String::from_value(v)?.into_value(),
        LoopElement::Bool => Value::Bool(bool::from_value(v)?),
    })
}
