//! Turns a built-in node's bound ports into its behaviour with parsed arguments.

use interfaces::NodeStatus;

use super::build::{Builder, blackboard_key};
use super::document::{Element, Loc};
use crate::blackboard::ScopeId;
use crate::leaf::PortBinding;
use crate::nodes::{
    Behavior, LoopElement, LoopQueue, LoopState, ParallelAllState, ParallelState, PortArg,
    PreconditionState, SeqState, SetValue, SwitchState, TimerState, TryCatchState,
};
use crate::registry::Builtin;
use crate::value::{PortValue, Value};

type Bindings = [(String, PortBinding)];

fn binding<'b>(bindings: &'b Bindings, port: &str) -> Option<&'b PortBinding> {
    bindings.iter().find(|(n, _)| n == port).map(|(_, b)| b)
}

/// A typed argument; literals were already checked against the port type, so a literal
/// that still fails (only possible after an earlier diagnostic) falls back to the default.
fn arg<T: PortValue + Default>(bindings: &Bindings, port: &str) -> PortArg<T> {
    match binding(bindings, port) {
        Some(PortBinding::Slot(slot, _)) => PortArg::Slot(*slot),
        Some(PortBinding::Literal(text)) => PortArg::Value(T::parse_port(text).unwrap_or_default()),
        _ => PortArg::Value(T::default()),
    }
}

fn timer(bindings: &Bindings, port: &str) -> Box<TimerState> {
    Box::new(TimerState {
        msec: arg::<u64>(bindings, port),
        deadline: None,
        msec_now: 0,
        child_done: false,
    })
}

fn attr_loc(elem: &Element, port: &str) -> Loc {
    elem.attr(port).map_or(elem.loc, |a| a.loc)
}

impl Builder<'_> {
    /// The behaviour of built-in `b`.
    pub(crate) fn construct(
        &mut self,
        b: Builtin,
        elem: &Element,
        bindings: &Bindings,
        scope: ScopeId,
    ) -> Behavior {
        let seq = |memory| SeqState {
            memory,
            ..SeqState::default()
        };
        let children = elem.children.len();
        match b {
            Builtin::Sequence => Behavior::Sequence(seq(false)),
            Builtin::SequenceWithMemory => Behavior::Sequence(seq(true)),
            Builtin::Fallback => Behavior::Fallback(seq(false)),
            Builtin::ReactiveSequence => Behavior::ReactiveSequence { running: None },
            Builtin::ReactiveFallback => Behavior::ReactiveFallback { running: None },
            Builtin::Parallel => Behavior::Parallel(Box::new(ParallelState {
                success_count: arg(bindings, "success_count"),
                failure_count: arg(bindings, "failure_count"),
                completed: vec![false; children],
                successes: 0,
                failures: 0,
            })),
            Builtin::ParallelAll => Behavior::ParallelAll(Box::new(ParallelAllState {
                max_failures: arg(bindings, "max_failures"),
                completed: vec![false; children],
                failures: 0,
            })),
            Builtin::IfThenElse => Behavior::IfThenElse { child_index: 0 },
            Builtin::WhileDoElse => Behavior::WhileDoElse,
            Builtin::TryCatch => Behavior::TryCatch(Box::new(TryCatchState {
                seq: seq(false),
                in_catch: false,
                catch_on_halt: arg(bindings, "catch_on_halt"),
            })),
            Builtin::Switch(cases) => Behavior::Switch(Box::new(SwitchState {
                variable: Some(arg(bindings, "variable")),
                cases: (1..=cases)
                    .map(|k| Some(arg(bindings, &format!("case_{k}"))))
                    .collect(),
                case_enums: (1..=cases)
                    .map(|k| match binding(bindings, &format!("case_{k}")) {
                        Some(PortBinding::Literal(t)) => self.registry.enums.get(t.trim()).copied(),
                        _ => None,
                    })
                    .collect(),
                running: None,
            })),
            other => self.construct_decorator_or_leaf(other, elem, bindings, scope),
        }
    }

    /// Decorators and leaves among the built-ins.
    fn construct_decorator_or_leaf(
        &mut self,
        b: Builtin,
        elem: &Element,
        bindings: &Bindings,
        scope: ScopeId,
    ) -> Behavior {
        match b {
            Builtin::Inverter => Behavior::Inverter,
            Builtin::ForceSuccess => Behavior::ForceSuccess,
            Builtin::ForceFailure => Behavior::ForceFailure,
            Builtin::KeepRunningUntilFailure => Behavior::KeepRunningUntilFailure,
            Builtin::Repeat => Behavior::Repeat {
                cycles: arg(bindings, "num_cycles"),
                count: 0,
            },
            Builtin::RetryUntilSuccessful => Behavior::Retry {
                attempts: arg(bindings, "num_attempts"),
                count: 0,
            },
            Builtin::Timeout => Behavior::Timeout(timer(bindings, "msec")),
            Builtin::Delay => Behavior::Delay(timer(bindings, "delay_msec")),
            Builtin::Sleep => Behavior::Sleep(timer(bindings, "msec")),
            Builtin::RunOnce => Behavior::RunOnce {
                then_skip: arg(bindings, "then_skip"),
                done: None,
            },
            Builtin::Precondition => self.precondition(elem, bindings, scope),
            Builtin::LoopInt => self.loop_node(elem, bindings, LoopElement::Int),
            Builtin::LoopDouble => self.loop_node(elem, bindings, LoopElement::Double),
            Builtin::LoopString => self.loop_node(elem, bindings, LoopElement::Str),
            Builtin::LoopBool => self.loop_node(elem, bindings, LoopElement::Bool),
            Builtin::AlwaysSuccess => Behavior::AlwaysSuccess,
            Builtin::AlwaysFailure => Behavior::AlwaysFailure,
            Builtin::SetBlackboard => self.set_blackboard(elem, bindings, scope),
            Builtin::UnsetBlackboard => {
                let key = self.key_port(elem, bindings, scope, "key");
                Behavior::UnsetBlackboard { key }
            }
            Builtin::Script => match self.script_port(elem, bindings, scope, "code") {
                Some(s) => Behavior::Script(Box::new(s)),
                None => Behavior::AlwaysFailure,
            },
            Builtin::ScriptCondition => match self.script_port(elem, bindings, scope, "code") {
                Some(s) => Behavior::ScriptCondition(Box::new(s)),
                None => Behavior::AlwaysFailure,
            },
            Builtin::WasEntryUpdated => Behavior::WasEntryUpdated {
                entry: self.key_port(elem, bindings, scope, "entry"),
                seen: 0,
            },
            Builtin::SkipUnlessUpdated | Builtin::WaitValueUpdate => {
                Behavior::EntryUpdated(Box::new(crate::nodes::EntryUpdatedState {
                    entry: self.key_port(elem, bindings, scope, "entry"),
                    seen: 0,
                    if_not_updated: if b == Builtin::SkipUnlessUpdated {
                        NodeStatus::Skipped
                    } else {
                        NodeStatus::Running
                    },
                    child_running: false,
                }))
            }
            _ => Behavior::AlwaysFailure,
        }
    }

    /// A port holding a script, compiled now so syntax errors are found before the first tick.
    fn script_port(
        &mut self,
        elem: &Element,
        bindings: &Bindings,
        scope: ScopeId,
        port: &str,
    ) -> Option<crate::script::Script> {
        match binding(bindings, port) {
            Some(PortBinding::Literal(text)) => {
                let text = text.clone();
                self.compile(&text, attr_loc(elem, port), scope, &format!("`{port}`"))
            }
            Some(PortBinding::Slot(_, key)) => {
                let msg = format!(
                    "port `{port}` must hold a script written in the file, not the blackboard entry `{key}`"
                );
                self.diag(attr_loc(elem, port), msg);
                None
            }
            _ => None,
        }
    }

    /// A port naming a blackboard key: `key`, `{key}` or `@key` all name the entry.
    fn key_port(
        &mut self,
        elem: &Element,
        bindings: &Bindings,
        scope: ScopeId,
        port: &str,
    ) -> crate::blackboard::SlotId {
        let key = match binding(bindings, port) {
            Some(PortBinding::Literal(text)) => text.trim().to_string(),
            Some(PortBinding::Slot(_, key)) => key.clone(),
            _ => String::new(),
        };
        if key.is_empty() && elem.attr(port).is_some() {
            self.diag(
                attr_loc(elem, port),
                format!("port `{port}` must name a blackboard entry"),
            );
        }
        self.layout.resolve(scope, &key)
    }

    fn set_blackboard(&mut self, elem: &Element, bindings: &Bindings, scope: ScopeId) -> Behavior {
        let key = self.key_port(elem, bindings, scope, "output_key");
        let value = match elem.attr("value") {
            Some(a) => match blackboard_key(&a.value, "value") {
                Some(k) => SetValue::Copy(self.layout.resolve(scope, k)),
                None => SetValue::Literal(Value::str(&a.value)),
            },
            None => SetValue::Literal(Value::str("")),
        };
        Behavior::SetBlackboard { value, key }
    }

    fn precondition(&mut self, elem: &Element, bindings: &Bindings, scope: ScopeId) -> Behavior {
        match self.script_port(elem, bindings, scope, "if") {
            Some(condition) => Behavior::Precondition(Box::new(PreconditionState {
                condition,
                else_status: arg::<NodeStatus>(bindings, "else"),
                children_running: false,
            })),
            None => Behavior::AlwaysFailure,
        }
    }

    fn loop_node(&mut self, elem: &Element, bindings: &Bindings, element: LoopElement) -> Behavior {
        let queue = match binding(bindings, "queue") {
            Some(PortBinding::Slot(slot, _)) => LoopQueue::Slot(*slot),
            Some(PortBinding::Literal(text)) => LoopQueue::Static(parse_queue(text, element)),
            _ => LoopQueue::Static(Vec::new()),
        };
        let value_out = match binding(bindings, "value") {
            Some(PortBinding::Slot(slot, _)) => Some(*slot),
            _ => None,
        };
        let _ = elem;
        Behavior::Loop(Box::new(LoopState {
            queue,
            element,
            if_empty: arg::<NodeStatus>(bindings, "if_empty"),
            value_out,
            current: None,
            child_running: false,
        }))
    }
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
