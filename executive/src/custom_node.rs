//! Control and decorator nodes written in Rust: a [`CustomNode`] decides which children to tick
//! and what its status is; the engine keeps the halting guarantees of the built-ins.
//!
//! - When the node completes (SUCCESS, FAILURE or SKIPPED), every child still running is
//!   halted and every child reset to IDLE, as BehaviorTree.CPP's controls do, so a node cannot
//!   leave a running child behind.
//! - When the node is halted (by its parent, a Timeout, the tree stopping), [`CustomNode::halt`]
//!   is called and then every running child is halted; halted async leaves' cleanups are
//!   awaited before another leaf starts, as everywhere in the tree.
//! - A FAILURE carries the reason the node gave ([`Children::fail`]), else the reason of the
//!   child that failed last.

use interfaces::NodeStatus;

use crate::leaf::{LeafContext, PortError};
use crate::tree::Tree;
use crate::value::PortValue;

/// A control or decorator node. One value per node of a tree (made by the registered factory),
/// so it may keep state between ticks.
pub trait CustomNode: Send + 'static {
    /// One tick: tick children through `children` and say where the node stands.
    fn tick(&mut self, children: &mut Children<'_>) -> NodeStatus;
    /// The node is halted: forget the run's state (the engine then halts its children).
    fn halt(&mut self) {}
}

/// Makes the [`CustomNode`] of one node of a tree.
pub(crate) type CustomNodeFactory = std::sync::Arc<dyn Fn() -> Box<dyn CustomNode> + Send + Sync>;

/// A custom node in the tree: its value and its ports.
pub(crate) struct CustomState {
    pub node: Box<dyn CustomNode>,
    pub ctx: LeafContext,
}

impl std::fmt::Debug for CustomState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CustomState")
            .field("ctx", &self.ctx)
            .finish()
    }
}

/// What a [`CustomNode`] sees while it ticks: its children and its ports.
pub struct Children<'a> {
    tree: &'a mut Tree,
    id: u32,
    ctx: &'a LeafContext,
    reason: Option<String>,
    last_failed: Option<u32>,
}

impl std::fmt::Debug for Children<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Children")
            .field("node", &self.ctx.path())
            .finish()
    }
}

impl Children<'_> {
    /// How many children the node has.
    pub fn len(&self) -> usize {
        self.tree.child_count(self.id) as usize
    }

    /// Whether the node has no children (never true: loading requires one).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn child(&self, index: usize) -> Option<u32> {
        let k = u32::try_from(index).ok()?;
        (k < self.tree.child_count(self.id)).then(|| self.tree.child(self.id, k))
    }

    /// Ticks child `index`; an index past the last child is a FAILURE with a reason.
    pub fn tick(&mut self, index: usize) -> NodeStatus {
        let Some(child) = self.child(index) else {
            self.reason = Some(format!(
                "ticked child {index}, it has {} children",
                self.len()
            ));
            return NodeStatus::Failure;
        };
        let status = self.tree.execute(child);
        if status == NodeStatus::Failure {
            self.last_failed = Some(child);
        }
        status
    }

    /// The status child `index` had after its last tick (IDLE once reset).
    pub fn status(&self, index: usize) -> NodeStatus {
        self.child(index)
            .map_or(NodeStatus::Idle, |c| self.tree.status_of(c))
    }

    /// Halts child `index` if it is running and resets it to IDLE.
    pub fn halt(&mut self, index: usize) {
        if let Some(child) = self.child(index) {
            self.tree.halt_child(child);
        }
    }

    /// Halts every running child and resets all to IDLE.
    pub fn halt_all(&mut self) {
        self.tree.reset_children(self.id);
    }

    /// Asks for another tick right after this one (as a Repeat between cycles does).
    pub fn tick_again(&mut self) {
        self.tree.retick = true;
    }

    /// The reason of a FAILURE this tick returns.
    pub fn fail(&mut self, reason: impl Into<String>) {
        self.reason = Some(reason.into());
    }

    /// Reads an input port as `T` (literal, default or `{entry}`), as leaves do.
    pub fn input<T: PortValue>(&self, port: &str) -> Result<T, PortError> {
        self.ctx.input(port)
    }

    /// Writes an output port.
    pub fn output<T: PortValue>(&self, port: &str, value: T) -> Result<(), PortError> {
        self.ctx.output(port, value)
    }
}

impl Tree {
    /// Ticks a custom node, then keeps the guarantees of the module docs.
    pub(crate) fn tick_custom(&mut self, id: u32) -> NodeStatus {
        let crate::nodes::Behavior::Custom(state) = std::mem::replace(
            &mut self.nodes[id as usize].behavior,
            crate::nodes::Behavior::unbuilt(),
        ) else {
            return NodeStatus::Failure;
        };
        let mut state = state;
        self.set_status(id, NodeStatus::Running);
        let (status, reason, last_failed) = {
            let mut children = Children {
                tree: self,
                id,
                ctx: &state.ctx,
                reason: None,
                last_failed: None,
            };
            let status = state.node.tick(&mut children);
            (status, children.reason, children.last_failed)
        };
        self.nodes[id as usize].behavior = crate::nodes::Behavior::Custom(state);
        match status {
            NodeStatus::Running => {}
            NodeStatus::Idle => {
                self.fail_with(id, "returned IDLE, which a node may not return from a tick");
                self.reset_children(id);
                return NodeStatus::Failure;
            }
            _ => self.reset_children(id),
        }
        if status == NodeStatus::Failure {
            match (reason, last_failed) {
                (Some(reason), _) => self.fail_with(id, &reason),
                (None, Some(child)) => self.fail_from(id, child),
                (None, None) => {
                    self.fail_without_reason(id);
                }
            }
        }
        status
    }

    /// Halts a custom node: its own halt, then its children.
    pub(crate) fn halt_custom(&mut self, id: u32) {
        if let crate::nodes::Behavior::Custom(state) = &mut self.nodes[id as usize].behavior {
            state.node.halt();
        }
        self.reset_children(id);
    }
}
