//! The built-in nodes: their per-node state and how they tick and halt.
//!
//! Every node lives in the tree's flat arena; its behaviour is one variant of [`Behavior`]
//! holding its parsed port arguments and its running state, so a tick allocates nothing.

pub(crate) mod controls;
pub(crate) mod decorators;
pub(crate) mod entry_updated;
pub(crate) mod leaves;

use std::collections::VecDeque;
use std::time::Duration;

use interfaces::NodeStatus;

use crate::blackboard::SlotId;
use crate::leaf::{AsyncLeaf, SyncLeaf};
use crate::mock::TestLeaf;
use crate::script::Script;
use crate::tree::Board;
use crate::value::{PortValue, Value};
pub(crate) use entry_updated::EntryUpdatedState;

/// A port argument: a literal parsed when the tree was built, or a blackboard entry.
#[derive(Debug, Clone)]
pub(crate) enum PortArg<T> {
    Value(T),
    Slot(SlotId),
}

impl<T: PortValue + Clone> PortArg<T> {
    /// The argument's current value; names the entry when it is unset or of the wrong type.
    pub fn read(&self, board: &Board) -> Result<T, String> {
        match self {
            PortArg::Value(v) => Ok(v.clone()),
            PortArg::Slot(slot) => board.read_slot(*slot, T::from_value),
        }
    }
}

/// Index state of Sequence, SequenceWithMemory, Fallback and TryCatch.
#[derive(Debug, Default, Clone)]
pub(crate) struct SeqState {
    pub index: u32,
    pub skipped: u32,
    pub memory: bool,
}

#[derive(Debug)]
pub(crate) struct ParallelState {
    pub success_count: PortArg<i64>,
    pub failure_count: PortArg<i64>,
    pub completed: Vec<bool>,
    pub successes: u32,
    pub failures: u32,
}

#[derive(Debug)]
pub(crate) struct ParallelAllState {
    pub max_failures: PortArg<i64>,
    pub completed: Vec<bool>,
    pub failures: u32,
}

#[derive(Debug)]
pub(crate) struct TryCatchState {
    pub seq: SeqState,
    pub in_catch: bool,
    pub catch_on_halt: PortArg<bool>,
}

#[derive(Debug)]
pub(crate) struct SwitchState {
    pub variable: Option<PortArg<String>>,
    pub cases: Vec<Option<PortArg<String>>>,
    /// The enum value of each case written as a registered enum name.
    pub case_enums: Vec<Option<i64>>,
    pub running: Option<u32>,
}

/// Timeout, Delay and Sleep: a duration and, once started, its deadline on the tree's clock.
#[derive(Debug)]
pub(crate) struct TimerState {
    pub msec: PortArg<u64>,
    pub deadline: Option<Duration>,
    pub msec_now: u64,
    pub child_done: bool,
}

#[derive(Debug)]
pub(crate) struct PreconditionState {
    pub condition: Script,
    pub else_status: PortArg<NodeStatus>,
    pub children_running: bool,
}

/// Element type of LoopInt, LoopDouble, LoopString, LoopBool.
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

/// SetBlackboard's `value`: a literal string or a copy of another entry.
#[derive(Debug)]
pub(crate) enum SetValue {
    Literal(Value),
    Copy(SlotId),
}

/// What a node does when ticked, with its state.
#[derive(Debug)]
pub(crate) enum Behavior {
    Sequence(SeqState),
    Fallback(SeqState),
    ReactiveSequence {
        running: Option<u32>,
    },
    ReactiveFallback {
        running: Option<u32>,
    },
    Parallel(Box<ParallelState>),
    ParallelAll(Box<ParallelAllState>),
    IfThenElse {
        child_index: u32,
    },
    WhileDoElse,
    TryCatch(Box<TryCatchState>),
    Switch(Box<SwitchState>),
    Inverter,
    ForceSuccess,
    ForceFailure,
    KeepRunningUntilFailure,
    SubTree,
    Repeat {
        cycles: PortArg<i64>,
        count: i64,
    },
    Retry {
        attempts: PortArg<i64>,
        count: i64,
    },
    Timeout(Box<TimerState>),
    Delay(Box<TimerState>),
    RunOnce {
        then_skip: PortArg<bool>,
        done: Option<NodeStatus>,
    },
    Precondition(Box<PreconditionState>),
    Loop(Box<LoopState>),
    /// SkipUnlessUpdated, WaitValueUpdate.
    EntryUpdated(Box<EntryUpdatedState>),
    WasEntryUpdated {
        entry: SlotId,
        seen: u64,
    },
    AlwaysSuccess,
    AlwaysFailure,
    Sleep(Box<TimerState>),
    SetBlackboard {
        value: SetValue,
        key: SlotId,
    },
    UnsetBlackboard {
        key: SlotId,
    },
    Script(Box<Script>),
    ScriptCondition(Box<Script>),
    Sync(Box<SyncLeaf>),
    Async(Box<AsyncLeaf>),
    Test(Box<TestLeaf>),
    /// A control or decorator registered from Rust.
    Custom(Box<crate::custom_node::CustomState>),
}
