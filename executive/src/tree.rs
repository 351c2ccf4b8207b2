//! A loaded tree: the flat arena of nodes, the blackboard, the clock and the observers.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::task::Waker;
use std::time::Duration;

use futures::future::BoxFuture;
use interfaces::NodeStatus;

use crate::blackboard::{BlackboardData, BlackboardLayout, ROOT_SCOPE, SlotId};
use crate::clock::Clock;
use crate::model::NodeKind;
use crate::nodes::Behavior;
use crate::observer::{Observer, TickJournal};
use crate::run::WakeSignal;
use crate::script::{Env, Script};
use crate::value::{PortValue, Value};

/// No node.
pub(crate) const NO_NODE: u32 = u32::MAX;

/// The blackboard values shared by the tree and its running leaves.
#[derive(Debug, Default)]
pub(crate) struct SharedBoard {
    pub data: Mutex<BlackboardData>,
    /// Set when an observed write happened, so the tree looks at the log only then.
    pub dirty: AtomicBool,
}

impl SharedBoard {
    /// Runs `f` on the values; flags observed writes.
    pub fn with<R>(&self, f: impl FnOnce(&mut BlackboardData) -> R) -> R {
        let mut guard = self.lock();
        let r = f(&mut guard);
        if guard.observed && !guard.written.is_empty() {
            self.dirty.store(true, Ordering::Release);
        }
        r
    }

    pub fn lock(&self) -> MutexGuard<'_, BlackboardData> {
        self.data.lock().unwrap_or_else(|p| p.into_inner())
    }
}

/// Layout plus values.
#[derive(Debug)]
pub(crate) struct Board {
    pub layout: BlackboardLayout,
    pub shared: Arc<SharedBoard>,
}

impl Board {
    /// Reads a slot through `convert`; names the entry when unset or of the wrong type.
    pub fn read_slot<T>(
        &self,
        slot: SlotId,
        convert: impl Fn(&Value) -> Result<T, String>,
    ) -> Result<T, String> {
        let guard = self.shared.lock();
        match guard.get(slot) {
            Some(v) => convert(v)
                .map_err(|e| format!("blackboard entry `{}`: {e}", self.layout.describe(slot))),
            None => Err(format!(
                "blackboard entry `{}` is not set",
                self.layout.describe(slot)
            )),
        }
    }

    /// Runs a script on the values.
    pub fn run_script(&self, script: &Script) -> Result<Option<Value>, String> {
        self.shared.with(|data| script.run(&mut Env { data }))
    }

    /// Runs a script and reads the result as a boolean.
    pub fn run_condition(&self, script: &Script) -> Result<bool, String> {
        self.shared.with(|data| script.run_bool(&mut Env { data }))
    }
}

/// Compiled `_skipIf`, `_successIf`, `_failureIf`, `_while`, `_onSuccess`, `_onFailure`,
/// `_onHalted`, `_post` of one node.
#[derive(Debug, Default)]
pub(crate) struct NodeScripts {
    pub failure_if: Option<Script>,
    pub success_if: Option<Script>,
    pub skip_if: Option<Script>,
    pub while_true: Option<Script>,
    pub on_success: Option<Script>,
    pub on_failure: Option<Script>,
    pub on_halted: Option<Script>,
    pub post: Option<Script>,
}

/// Counters kept for the run summary.
#[derive(Debug, Default, Clone)]
pub(crate) struct NodeStats {
    pub ticks: u64,
    pub successes: u64,
    pub failures: u64,
    pub running_since: Option<Duration>,
    pub running: Duration,
}

/// One node of the arena (hot data).
#[derive(Debug)]
pub(crate) struct Node {
    pub behavior: Behavior,
    pub status: NodeStatus,
    pub first_child: u32,
    pub child_count: u32,
    pub scripts: Option<Box<NodeScripts>>,
    /// Why the node failed last, as `path failed: message`.
    pub reason: Option<Arc<str>>,
    /// The child whose failure made this node fail.
    pub failed_child: u32,
    pub stats: NodeStats,
}

/// A running child of a reactive node, to be halted before a leaf starts elsewhere below it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Guard {
    pub node: u32,
    pub fired: bool,
}

/// Descriptive data of a node (cold data).
#[derive(Debug, Clone)]
pub(crate) struct NodeInfo {
    pub parent: Option<u32>,
    pub name: String,
    pub id: String,
    pub kind: NodeKind,
    pub path: Arc<str>,
    pub ports: Vec<(String, String)>,
}

/// A tree ready to tick, built by [`Registry::load_file`](crate::Registry::load_file) or
/// [`Registry::load_str`](crate::Registry::load_str).
pub struct Tree {
    pub(crate) nodes: Vec<Node>,
    pub(crate) info: Vec<NodeInfo>,
    pub(crate) child_ids: Vec<u32>,
    pub(crate) board: Board,
    pub(crate) clock: Arc<dyn Clock>,
    /// Observers that see transitions one by one.
    pub(crate) observers: Vec<Box<dyn Observer>>,
    /// Observers that take each tick's [`TickJournal`].
    pub(crate) journal_observers: Vec<Box<dyn Observer>>,
    /// This tick's transitions, kept while a journal observer is attached.
    pub(crate) journal: TickJournal,
    /// Any observer is attached.
    pub(crate) observed: bool,
    pub(crate) wake: Arc<WakeSignal>,
    pub(crate) waker: Waker,
    /// The clock's time at the start of the current tick.
    pub(crate) now: Duration,
    pub(crate) next_deadline: Option<Duration>,
    pub(crate) retick: bool,
    /// Entries that nodes waiting for a write looked at in this tick, with the write count
    /// they saw.
    pub(crate) watches: Vec<(crate::blackboard::SlotId, u64)>,
    /// Cleanups of halted leaves still running; no leaf starts until they finish.
    pub(crate) cleanups: Vec<BoxFuture<'static, ()>>,
    /// Running children of the reactive nodes being ticked (see `fire_guards`).
    pub(crate) guards: Vec<Guard>,
    pub(crate) tree_id: String,
    pub(crate) ticks: u64,
    /// What loaded but is probably a mistake.
    pub(crate) warnings: Vec<crate::Diagnostic>,
}

impl std::fmt::Debug for Tree {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Tree")
            .field("tree_id", &self.tree_id)
            .field("nodes", &self.nodes.len())
            .field("status", &self.status())
            .field("ticks", &self.ticks)
            .finish()
    }
}

/// A node of a loaded tree, as monitors and Groot2 see it.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeDescription {
    /// Unique id, depth-first order from 0 (the root).
    pub uid: u32,
    /// The parent's uid.
    pub parent: Option<u32>,
    /// The `name` attribute, or the registration ID.
    pub name: String,
    /// Registration ID.
    pub id: String,
    /// Control, decorator, action, condition or subtree.
    pub kind: NodeKind,
    /// BehaviorTree.CPP's full path: subtree instance names and the node name, `/`-separated.
    pub path: String,
    /// Port attributes as written in the file.
    pub ports: Vec<(String, String)>,
}

impl Tree {
    /// The main tree's ID.
    pub fn tree_id(&self) -> &str {
        &self.tree_id
    }

    /// What loaded but is probably a mistake (an unknown attribute starting with `_`, which
    /// is ignored), with file:line:column and the nearest known name.
    pub fn load_warnings(&self) -> &[crate::Diagnostic] {
        &self.warnings
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the tree has no nodes (never true for a loaded tree).
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The root's status.
    pub fn status(&self) -> NodeStatus {
        self.nodes.first().map_or(NodeStatus::Idle, |n| n.status)
    }

    /// The status of node `uid`.
    pub fn node_status(&self, uid: u32) -> Option<NodeStatus> {
        self.nodes.get(uid as usize).map(|n| n.status)
    }

    /// The first node whose path is `path`.
    pub fn find(&self, path: &str) -> Option<u32> {
        self.info
            .iter()
            .position(|i| &*i.path == path)
            .map(|p| p as u32)
    }

    /// Every node, depth first.
    pub fn nodes(&self) -> Vec<NodeDescription> {
        self.info
            .iter()
            .enumerate()
            .map(|(uid, i)| NodeDescription {
                uid: uid as u32,
                parent: i.parent,
                name: i.name.clone(),
                id: i.id.clone(),
                kind: i.kind,
                path: i.path.to_string(),
                ports: i.ports.clone(),
            })
            .collect()
    }

    /// Ticks since the tree was built.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// The clock the tree runs on.
    pub fn clock(&self) -> &Arc<dyn Clock> {
        &self.clock
    }

    /// Attaches an observer; it sees every later status transition and blackboard write.
    pub fn attach_observer(&mut self, observer: Box<dyn Observer>) {
        if observer.takes_journal() {
            self.journal_observers.push(observer);
        } else {
            self.observers.push(observer);
        }
        self.observed = true;
        self.board.shared.lock().observed = true;
    }

    /// Writes a root blackboard entry (before or between ticks).
    pub fn set<T: PortValue>(&mut self, key: &str, value: T) {
        let slot = self.board.layout.local_slot(ROOT_SCOPE, key);
        self.board.shared.with(|d| d.set(slot, value.into_value()));
    }

    /// Writes a root blackboard entry the tree uses (before or between ticks); refuses a key
    /// the tree does not use, naming the nearest one and those it uses.
    pub fn set_root_entry(&mut self, key: &str, value: Value) -> Result<(), String> {
        let Some(slot) = self.board.layout.root_slot(key) else {
            let keys = self.root_keys();
            let hint =
                crate::validate::did_you_mean(&crate::validate::nearest(key, keys.iter().copied()));
            let known = if keys.is_empty() {
                "none".to_string()
            } else {
                keys.join(", ")
            };
            return Err(format!(
                "the tree uses no root blackboard entry `{key}`{hint} (its root entries: {known})"
            ));
        };
        self.board.shared.with(|d| d.set(slot, value));
        Ok(())
    }

    /// Every blackboard scope (`/` for the root, the subtree path otherwise) with the
    /// entries that hold a value, in scope order.
    pub fn blackboard_scopes(&self) -> Vec<(String, BTreeMap<String, Value>)> {
        let layout = &self.board.layout;
        let mut scopes: Vec<(String, BTreeMap<String, Value>)> = layout
            .scopes
            .iter()
            .map(|s| (s.path.clone(), BTreeMap::new()))
            .collect();
        let data = self.board.shared.lock();
        for (slot, info) in layout.slots.iter().enumerate() {
            if let (Some(v), Some((_, entries))) = (
                data.get(slot as crate::blackboard::SlotId),
                scopes.get_mut(info.scope as usize),
            ) {
                entries.insert(info.key.clone(), v.clone());
            }
        }
        scopes
    }

    /// The keys of the root blackboard entries the tree uses, sorted.
    pub fn root_keys(&self) -> Vec<&str> {
        let mut keys: Vec<&str> = self
            .board
            .layout
            .slots
            .iter()
            .filter(|s| s.scope == ROOT_SCOPE)
            .map(|s| s.key.as_str())
            .collect();
        keys.sort_unstable();
        keys.dedup();
        keys
    }

    /// Reads a root blackboard entry as `T`.
    pub fn get<T: PortValue>(&self, key: &str) -> Result<T, String> {
        let Some(slot) = self.board.layout.root_slot(key) else {
            return Err(format!("the tree uses no root blackboard entry `{key}`"));
        };
        self.board.read_slot(slot, T::from_value)
    }

    /// A root blackboard entry as a raw value.
    pub fn value(&self, key: &str) -> Option<Value> {
        let slot = self.board.layout.root_slot(key)?;
        self.board.shared.lock().get(slot).cloned()
    }

    /// The root blackboard as a JSON object (numbers as numbers, strings as strings, bools as
    /// bools), keys sorted.
    pub fn blackboard_json(&self) -> serde_json::Value {
        let data = self.board.shared.lock();
        let entries: BTreeMap<&str, &Value> = data.root_entries(&self.board.layout);
        serde_json::Value::Object(
            entries
                .into_iter()
                .map(|(k, v)| (k.to_string(), v.to_json()))
                .collect(),
        )
    }

    /// The children of node `uid`, in order (none for a leaf or an unknown uid).
    pub fn children(&self, uid: u32) -> &[u32] {
        let Some(node) = self.nodes.get(uid as usize) else {
            return &[];
        };
        let first = node.first_child as usize;
        self.child_ids
            .get(first..first + node.child_count as usize)
            .unwrap_or(&[])
    }

    #[inline]
    pub(crate) fn child(&self, id: u32, k: u32) -> u32 {
        self.child_ids[(self.nodes[id as usize].first_child + k) as usize]
    }

    #[inline]
    pub(crate) fn child_count(&self, id: u32) -> u32 {
        self.nodes[id as usize].child_count
    }

    #[inline]
    pub(crate) fn status_of(&self, id: u32) -> NodeStatus {
        self.nodes[id as usize].status
    }

    /// Requests a tick at `deadline` on the tree's clock.
    pub(crate) fn wake_at(&mut self, deadline: Duration) {
        self.next_deadline = Some(self.next_deadline.map_or(deadline, |d| d.min(deadline)));
    }

    /// This node failed because `child` did: inherit its reason.
    #[inline]
    pub(crate) fn fail_from(&mut self, id: u32, child: u32) {
        let reason = self.nodes[child as usize].reason.clone();
        let node = &mut self.nodes[id as usize];
        node.reason = reason;
        node.failed_child = child;
    }

    /// This node failed without a reason of its own (`path returned FAILURE`).
    #[inline]
    pub(crate) fn fail_without_reason(&mut self, id: u32) -> NodeStatus {
        let node = &mut self.nodes[id as usize];
        node.reason = None;
        node.failed_child = NO_NODE;
        NodeStatus::Failure
    }

    /// This node failed for its own reason.
    pub(crate) fn fail_with(&mut self, id: u32, message: &str) {
        let path = Arc::clone(&self.info[id as usize].path);
        let node = &mut self.nodes[id as usize];
        node.reason = Some(Arc::from(format!("{path} failed: {message}")));
        node.failed_child = NO_NODE;
    }

    /// Why node `uid` failed, following the chain of failing children down to the leaf.
    pub fn failure_reason(&self, uid: u32) -> Option<String> {
        let node = self.nodes.get(uid as usize)?;
        if let Some(r) = &node.reason {
            return Some(r.to_string());
        }
        let mut at = uid;
        while self.nodes[at as usize].failed_child != NO_NODE {
            at = self.nodes[at as usize].failed_child;
        }
        Some(format!("{} returned FAILURE", self.info[at as usize].path))
    }
}
