//! The models of BehaviorTree.CPP's built-in nodes: names, kinds, ports, defaults.

use interfaces::NodeStatus;

use crate::model::{NodeModel, PortDirection};
use crate::registry::Builtin;

fn control(id: &str, description: &str) -> NodeModel {
    NodeModel::control(id).describe(description)
}

fn decorator(id: &str, description: &str) -> NodeModel {
    NodeModel::decorator(id).describe(description)
}

fn loop_model<T: crate::PortValue>(id: &str) -> NodeModel {
    let mut m = decorator(
        id,
        "Pops each element of `queue` into `value` and runs the child for it",
    );
    m.ports.push(crate::model::PortModel {
        name: "queue".into(),
        direction: PortDirection::InOut,
        type_name: <Vec<T> as crate::PortValue>::type_name(),
        default: None,
        description: "elements, `a;b;c` or a blackboard list".into(),
        required: true,
        check: Some(|text| <Vec<T> as crate::PortValue>::parse_port(text).map(|_| ())),
    });
    m.input_default::<NodeStatus>(
        "if_empty",
        "SUCCESS",
        "status when the queue is empty: SUCCESS, FAILURE, SKIPPED",
    )
    .output::<T>("value", "the current element")
}

fn switch_model(cases: u8) -> NodeModel {
    let mut m = control(
        &format!("Switch{cases}"),
        "Runs the child of the case equal to `variable`, else the last child",
    )
    .input::<String>("variable", "value compared with the cases");
    for k in 1..=cases {
        m = m.input::<String>(&format!("case_{k}"), "");
    }
    m
}

/// Every built-in model with its implementation.
pub(crate) fn builtin_models() -> Vec<(NodeModel, Builtin)> {
    let mut v = vec![
        (
            control(
                "Sequence",
                "Ticks children in order; fails at the first failure",
            ),
            Builtin::Sequence,
        ),
        (
            control(
                "SequenceWithMemory",
                "Sequence that does not restart children that already succeeded",
            ),
            Builtin::SequenceWithMemory,
        ),
        (
            control(
                "ReactiveSequence",
                "Re-ticks every child from the first on every tick",
            ),
            Builtin::ReactiveSequence,
        ),
        (
            control("Fallback", "Ticks children in order until one succeeds"),
            Builtin::Fallback,
        ),
        (
            control(
                "ReactiveFallback",
                "Fallback that re-ticks every child from the first on every tick",
            ),
            Builtin::ReactiveFallback,
        ),
        (
            control("Parallel", "Ticks all children; thresholds decide")
                .input_default::<i64>(
                    "success_count",
                    "-1",
                    "children that must succeed (-1: all)",
                )
                .input_default::<i64>("failure_count", "1", "children that must fail (-1: all)"),
            Builtin::Parallel,
        ),
        (
            control("ParallelAll", "Runs all children to completion").input_default::<i64>(
                "max_failures",
                "1",
                "failures that make it fail (-1: all)",
            ),
            Builtin::ParallelAll,
        ),
        (
            control(
                "IfThenElse",
                "If child 1 succeeds run child 2, else child 3",
            ),
            Builtin::IfThenElse,
        ),
        (
            control(
                "WhileDoElse",
                "While child 1 succeeds run child 2, else child 3; re-checked every tick",
            ),
            Builtin::WhileDoElse,
        ),
        (
            control(
                "TryCatch",
                "Children but the last as a sequence; on failure the last child runs",
            )
            .input_default::<bool>(
                "catch_on_halt",
                "false",
                "run the catch child when halted",
            ),
            Builtin::TryCatch,
        ),
        (
            decorator("Inverter", "SUCCESS becomes FAILURE and back"),
            Builtin::Inverter,
        ),
        (
            decorator("ForceSuccess", "Returns SUCCESS when the child completes"),
            Builtin::ForceSuccess,
        ),
        (
            decorator("ForceFailure", "Returns FAILURE when the child completes"),
            Builtin::ForceFailure,
        ),
        (
            decorator(
                "Repeat",
                "Runs the child num_cycles times while it succeeds",
            )
            .input::<i64>("num_cycles", "repetitions, -1 for ever"),
            Builtin::Repeat,
        ),
        (
            decorator(
                "RetryUntilSuccessful",
                "Runs the child again after a failure",
            )
            .input::<i64>("num_attempts", "attempts, -1 for ever"),
            Builtin::RetryUntilSuccessful,
        ),
        (
            decorator(
                "KeepRunningUntilFailure",
                "RUNNING while the child succeeds",
            ),
            Builtin::KeepRunningUntilFailure,
        ),
        (
            decorator("Timeout", "Halts the child and fails after msec")
                .input::<u64>("msec", "time limit, ms (0: none)"),
            Builtin::Timeout,
        ),
        (
            decorator("Delay", "Waits delay_msec before ticking the child")
                .input::<u64>("delay_msec", "delay, ms"),
            Builtin::Delay,
        ),
        (
            decorator("RunOnce", "Runs the child once").input_default::<bool>(
                "then_skip",
                "true",
                "afterwards SKIPPED instead of the first result",
            ),
            Builtin::RunOnce,
        ),
        (
            decorator("Precondition", "Runs the child if the script `if` is true")
                .input::<String>("if", "condition script")
                .input_default::<NodeStatus>(
                    "else",
                    "FAILURE",
                    "status when the condition is false",
                ),
            Builtin::Precondition,
        ),
        (loop_model::<i64>("LoopInt"), Builtin::LoopInt),
        (loop_model::<f64>("LoopDouble"), Builtin::LoopDouble),
        (loop_model::<String>("LoopString"), Builtin::LoopString),
        (loop_model::<bool>("LoopBool"), Builtin::LoopBool),
        (
            NodeModel::action("AlwaysSuccess").describe("Returns SUCCESS"),
            Builtin::AlwaysSuccess,
        ),
        (
            NodeModel::action("AlwaysFailure").describe("Returns FAILURE"),
            Builtin::AlwaysFailure,
        ),
        (
            NodeModel::action("Sleep")
                .input::<u64>("msec", "duration, ms")
                .describe("RUNNING for msec"),
            Builtin::Sleep,
        ),
        (
            NodeModel::action("SetBlackboard")
                .input::<String>("value", "value, or {entry} to copy")
                .input::<String>("output_key", "entry to write")
                .describe("Writes a blackboard entry"),
            Builtin::SetBlackboard,
        ),
        (
            NodeModel::action("UnsetBlackboard")
                .input::<String>("key", "entry to remove")
                .describe("Removes a blackboard entry"),
            Builtin::UnsetBlackboard,
        ),
        (
            NodeModel::action("WasEntryUpdated")
                .input::<String>("entry", "the blackboard entry, `key` or `{key}`")
                .describe("SUCCESS if the entry was written since this node last ran"),
            Builtin::WasEntryUpdated,
        ),
        (
            decorator(
                "SkipUnlessUpdated",
                "Runs the child if the entry was written since it last looked, else SKIPPED",
            )
            .input::<String>("entry", "the blackboard entry, `key` or `{key}`"),
            Builtin::SkipUnlessUpdated,
        ),
        (
            decorator(
                "WaitValueUpdate",
                "RUNNING until the entry is written, then runs the child",
            )
            .input::<String>("entry", "the blackboard entry, `key` or `{key}`"),
            Builtin::WaitValueUpdate,
        ),
        (
            NodeModel::action("Script")
                .input::<String>("code", "script")
                .describe("Runs a script"),
            Builtin::Script,
        ),
        (
            NodeModel::condition("ScriptCondition")
                .input::<String>("code", "boolean expression")
                .describe("SUCCESS if the script is true"),
            Builtin::ScriptCondition,
        ),
    ];
    for cases in 2..=6 {
        v.push((switch_model(cases), Builtin::Switch(cases)));
    }
    v
}
