//! The nodes of a tree: one module per built-in node (its model, its construction from the
//! element's attributes, its tick and halt) and the ticking of registered leaves.
//!
//! Every node lives in the tree's flat arena; its behaviour is one variant of [`Behavior`]
//! holding its parsed port arguments and its running state, so a tick allocates nothing and
//! dispatches with one `match` (no virtual call). The variants, the dispatch and the list of
//! built-ins the registry starts with are all generated from the one list at the end of this
//! file: adding a built-in is a module implementing [`NodeType`] and one line there.

pub(crate) mod leaves;
mod timer;

use std::sync::Arc;

use interfaces::NodeStatus;

use crate::blackboard::SlotId;
use crate::leaf::{AsyncLeaf, SyncLeaf};
use crate::mock::TestLeaf;
use crate::model::NodeModel;
use crate::tree::{Board, Tree};
use crate::value::PortValue;
use crate::xml::construct::Construct;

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

/// A built-in node type: what its [`Behavior`] variant holds, the models it registers, how it
/// ticks and how it halts. Called through the generated `match`, never through a vtable.
pub(crate) trait NodeType {
    /// The variant's payload: parsed port arguments and running state (boxed when large, so
    /// that every node of the arena stays small).
    type State;

    /// The IDs this type implements, each with its model and its constructor.
    fn builtins() -> Vec<Builtin>;

    /// One tick of node `id` (BehaviorTree.CPP's `tick`).
    fn tick(tree: &mut Tree, id: u32) -> NodeStatus;

    /// Halting node `id` (BehaviorTree.CPP's `halt`): by default its children are halted
    /// and reset; a node with running state forgets it first.
    #[inline]
    fn halt(tree: &mut Tree, id: u32) {
        tree.reset_children(id);
    }
}

/// Access to a node type's state in its [`Behavior`] variant (generated for every type of
/// the list).
pub(crate) trait Stored: NodeType {
    fn stored(behavior: &Behavior) -> Option<&Self::State>;
    fn stored_mut(behavior: &mut Behavior) -> Option<&mut Self::State>;
}

/// Builds a built-in's behaviour from its element's bound ports.
pub(crate) type Constructor = Arc<dyn Fn(&mut Construct<'_, '_>) -> Behavior + Send + Sync>;

/// How many children a built-in takes, where its kind's rule (at least one for a control,
/// exactly one for a decorator, none for a leaf) does not say it.
#[derive(Debug, Clone)]
pub(crate) struct ChildRule {
    pub min: usize,
    pub max: usize,
    /// The rule as the load error says it ("2 or 3").
    pub expected: String,
}

/// What the registry keeps of a built-in besides its model.
#[derive(Clone)]
pub(crate) struct Construction {
    pub construct: Constructor,
    pub children: Option<ChildRule>,
}

/// One built-in ID: its model and how a node of it is built.
pub(crate) struct Builtin {
    pub model: NodeModel,
    pub construction: Construction,
}

impl Builtin {
    /// A built-in with this model, built by `construct`.
    pub fn new(
        model: NodeModel,
        construct: impl Fn(&mut Construct<'_, '_>) -> Behavior + Send + Sync + 'static,
    ) -> Self {
        Self {
            model,
            construction: Construction {
                construct: Arc::new(construct),
                children: None,
            },
        }
    }

    /// The same with its own rule for the number of children.
    pub fn children(mut self, min: usize, max: usize, expected: impl Into<String>) -> Self {
        self.construction.children = Some(ChildRule {
            min,
            max,
            expected: expected.into(),
        });
        self
    }
}

/// A node type's code reached a node of another type: a bug of the engine, not of a tree
/// (every node's type is fixed when it is built). Kept out of line, off the tick path.
#[cold]
#[inline(never)]
fn wrong_type<N>() -> ! {
    unreachable!("a node is not a {}", std::any::type_name::<N>())
}

/// Whether a status completes a child's run.
#[inline]
pub(crate) fn completed(s: NodeStatus) -> bool {
    matches!(s, NodeStatus::Success | NodeStatus::Failure)
}

impl Tree {
    /// The state of node `id`, of type `N` (the node was built as one).
    #[inline]
    pub(crate) fn state<N: Stored>(&mut self, id: u32) -> &mut N::State {
        match N::stored_mut(&mut self.nodes[id as usize].behavior) {
            Some(s) => s,
            None => wrong_type::<N>(),
        }
    }

    /// The same, shared, borrowing only the node.
    #[inline]
    pub(crate) fn state_ref<N: Stored>(&self, id: u32) -> &N::State {
        match N::stored(&self.nodes[id as usize].behavior) {
            Some(s) => s,
            None => wrong_type::<N>(),
        }
    }

    /// A decorator's usual tick: RUNNING, its child ticked, and when the child completed,
    /// the child halted and reset and its status returned as `Ok` (else the status as `Err`).
    #[inline]
    pub(crate) fn tick_only_child(&mut self, id: u32) -> Result<(u32, NodeStatus), NodeStatus> {
        self.set_status(id, NodeStatus::Running);
        let child = self.child(id, 0);
        let status = self.execute(child);
        if !completed(status) {
            return Err(status);
        }
        self.halt_child(child);
        Ok((child, status))
    }

    /// Returns a child's completed status, inheriting its reason when it failed.
    #[inline]
    pub(crate) fn pass_on(&mut self, id: u32, child: u32, status: NodeStatus) -> NodeStatus {
        if status == NodeStatus::Failure {
            self.fail_from(id, child);
        }
        status
    }
}

macro_rules! node_types {
    ($($variant:ident => $module:ident :: $node:ident,)*) => {
        $(pub(crate) mod $module;)*

        /// What a node does when ticked, with its state.
        #[derive(Debug)]
        pub(crate) enum Behavior {
            $($variant(<$module::$node as NodeType>::State),)*
            Sync(Box<SyncLeaf>),
            Async(Box<AsyncLeaf>),
            Test(Box<TestLeaf>),
            /// A control or decorator registered from Rust.
            Custom(Box<crate::custom_node::CustomState>),
        }

        $(impl Stored for $module::$node {
            #[inline]
            fn stored(behavior: &Behavior) -> Option<&Self::State> {
                match behavior {
                    Behavior::$variant(s) => Some(s),
                    _ => None,
                }
            }
            #[inline]
            fn stored_mut(behavior: &mut Behavior) -> Option<&mut Self::State> {
                match behavior {
                    Behavior::$variant(s) => Some(s),
                    _ => None,
                }
            }
        })*

        /// Every built-in ID with its model and construction.
        pub(crate) fn builtins() -> Vec<Builtin> {
            let mut all = Vec::new();
            $(all.extend(<$module::$node as NodeType>::builtins());)*
            all
        }

        impl Tree {
            /// The node's own tick.
            pub(crate) fn tick_behavior(&mut self, id: u32) -> NodeStatus {
                match &self.nodes[id as usize].behavior {
                    $(Behavior::$variant(_) => <$module::$node as NodeType>::tick(self, id),)*
                    Behavior::Sync(_) => self.tick_sync_leaf(id),
                    Behavior::Async(_) => self.tick_async_leaf(id),
                    Behavior::Test(_) => self.tick_test_leaf(id),
                    Behavior::Custom(_) => self.tick_custom(id),
                }
            }

            /// The node's own halt (its children included).
            pub(crate) fn halt_behavior(&mut self, id: u32) {
                match &self.nodes[id as usize].behavior {
                    $(Behavior::$variant(_) => <$module::$node as NodeType>::halt(self, id),)*
                    Behavior::Sync(_) => self.reset_children(id),
                    Behavior::Async(_) => self.cancel_async_leaf(id),
                    Behavior::Test(_) => self.halt_test_leaf(id),
                    Behavior::Custom(_) => self.halt_custom(id),
                }
            }
        }
    };
}

/// The most bytes a node's [`Behavior`] may take (four words on a 64-bit target): a state
/// larger than that is boxed, so the tree's node arena stays small and ticks stay in cache.
pub(crate) const MAX_BEHAVIOR_BYTES: usize = 32;

const _: () = assert!(
    std::mem::size_of::<Behavior>() <= MAX_BEHAVIOR_BYTES,
    "a node type's state made `Behavior` larger than MAX_BEHAVIOR_BYTES: box it"
);

impl Behavior {
    /// What a node that could not be built does (the load reports why): fail.
    pub(crate) fn unbuilt() -> Self {
        Behavior::AlwaysFailure(())
    }
}

// The node types: one line each, `Variant => module::Type`.
node_types! {
    Sequence => sequence::Sequence,
    Fallback => fallback::Fallback,
    Reactive => reactive::Reactive,
    Parallel => parallel::Parallel,
    ParallelAll => parallel_all::ParallelAll,
    IfThenElse => if_then_else::IfThenElse,
    WhileDoElse => while_do_else::WhileDoElse,
    TryCatch => try_catch::TryCatch,
    Switch => switch::Switch,
    Inverter => inverter::Inverter,
    ForceSuccess => force_success::ForceSuccess,
    ForceFailure => force_failure::ForceFailure,
    KeepRunningUntilFailure => keep_running_until_failure::KeepRunningUntilFailure,
    SubTree => subtree::SubTree,
    Repeat => repeat::Repeat,
    RetryUntilSuccessful => retry_until_successful::RetryUntilSuccessful,
    Timeout => timeout::Timeout,
    Delay => delay::Delay,
    RunOnce => run_once::RunOnce,
    Precondition => precondition::Precondition,
    Loop => loop_queue::Loop,
    WasEntryUpdated => was_entry_updated::WasEntryUpdated,
    EntryUpdated => entry_updated::EntryUpdated,
    AlwaysSuccess => always_success::AlwaysSuccess,
    AlwaysFailure => always_failure::AlwaysFailure,
    Sleep => sleep::Sleep,
    SetBlackboard => set_blackboard::SetBlackboard,
    UnsetBlackboard => unset_blackboard::UnsetBlackboard,
    Script => script::Script,
}
