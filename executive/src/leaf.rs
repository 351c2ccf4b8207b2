//! Leaves written outside the engine: an async function of a [`LeafContext`].
//!
//! A leaf is RUNNING while its future is pending. Halting drops the future (cancelling it at
//! its current `.await`) and then runs the cleanups it registered with
//! [`LeafContext::on_halt`]; no other leaf starts until those cleanups have finished.

use std::fmt::Display;
use std::future::Future;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use futures::FutureExt;
use futures::future::BoxFuture;
use interfaces::NodeStatus;

use crate::blackboard::SlotId;
use crate::clock::Clock;
use crate::resources::Resources;
use crate::tree::SharedBoard;
use crate::value::PortValue;

/// The error type of leaf functions: anything that is an error, or a string.
pub type LeafError = Box<dyn std::error::Error + Send + Sync>;

/// What a leaf function may return: `()` (SUCCESS), `bool` (SUCCESS/FAILURE), a
/// [`NodeStatus`], or a `Result` of those whose error becomes the failure reason.
pub trait IntoLeafStatus {
    /// The status and, for a failure, its reason.
    fn into_leaf_status(self) -> (NodeStatus, Option<String>);
}

impl IntoLeafStatus for () {
    fn into_leaf_status(self) -> (NodeStatus, Option<String>) {
        (NodeStatus::Success, None)
    }
}

impl IntoLeafStatus for bool {
    fn into_leaf_status(self) -> (NodeStatus, Option<String>) {
        let status = if self {
            NodeStatus::Success
        } else {
            NodeStatus::Failure
        };
        (status, None)
    }
}

impl IntoLeafStatus for NodeStatus {
    fn into_leaf_status(self) -> (NodeStatus, Option<String>) {
        (self, None)
    }
}

impl<T: IntoLeafStatus, E: Display> IntoLeafStatus for Result<T, E> {
    fn into_leaf_status(self) -> (NodeStatus, Option<String>) {
        match self {
            Ok(v) => v.into_leaf_status(),
            Err(e) => (NodeStatus::Failure, Some(e.to_string())),
        }
    }
}

/// A port read or write that cannot be done.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PortError {
    /// The node's model has no such port.
    #[error("node {node} has no port `{port}` (its model declares: {declared})")]
    UnknownPort {
        /// Node path.
        node: String,
        /// Port asked for.
        port: String,
        /// Ports the model declares.
        declared: String,
    },
    /// The port is neither set in the file nor has a default.
    #[error("node {node}: input port `{port}` is not set and has no default")]
    Unbound {
        /// Node path.
        node: String,
        /// Port.
        port: String,
    },
    /// The port points at a blackboard entry that holds nothing yet.
    #[error("node {node}: input port `{port}` reads blackboard entry `{key}`, which is not set")]
    Unset {
        /// Node path.
        node: String,
        /// Port.
        port: String,
        /// The entry.
        key: String,
    },
    /// The value does not convert to the requested type.
    #[error("node {node}: port `{port}`: {message}")]
    Invalid {
        /// Node path.
        node: String,
        /// Port.
        port: String,
        /// Why.
        message: String,
    },
    /// A resource was asked for that the tree was not built with.
    #[error("resource {type_name} was not supplied when the tree was built (Resources::with)")]
    MissingResource {
        /// The Rust type asked for.
        type_name: &'static str,
    },
}

/// Where a leaf's port reads from.
#[derive(Debug, Clone)]
pub(crate) enum PortBinding {
    Literal(String),
    Slot(SlotId, String),
    Unbound,
}

#[derive(Default)]
pub(crate) struct RunState {
    pub reason: Option<String>,
    pub cleanups: Vec<BoxFuture<'static, ()>>,
}

pub(crate) struct LeafShared {
    pub path: Arc<str>,
    pub ports: Vec<(String, PortBinding)>,
    /// Input and inout port names in model order, for [`LeafInputs`] tuples.
    pub inputs: Vec<String>,
    pub board: Arc<SharedBoard>,
    pub clock: Arc<dyn Clock>,
    pub resources: Arc<Resources>,
    pub run: Mutex<RunState>,
}

/// What a leaf sees: its typed ports, the clock, shared resources, its failure reason and
/// cleanup registration. Cheap to clone.
#[derive(Clone)]
pub struct LeafContext {
    pub(crate) shared: Arc<LeafShared>,
}

impl std::fmt::Debug for LeafContext {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LeafContext")
            .field("path", &self.shared.path)
            .finish()
    }
}

impl LeafContext {
    /// The node's full path (`PickObject/TopGrasp`).
    pub fn path(&self) -> &str {
        &self.shared.path
    }

    fn binding(&self, port: &str) -> Result<&PortBinding, PortError> {
        self.shared
            .ports
            .iter()
            .find(|(name, _)| name == port)
            .map(|(_, b)| b)
            .ok_or_else(|| PortError::UnknownPort {
                node: self.shared.path.to_string(),
                port: port.to_string(),
                declared: self
                    .shared
                    .ports
                    .iter()
                    .map(|(n, _)| n.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// Whether an input port is set in the file, defaulted, or remapped.
    pub fn has_input(&self, port: &str) -> bool {
        self.binding(port)
            .is_ok_and(|b| !matches!(b, PortBinding::Unbound))
    }

    /// Reads an input port as `T`: a literal is parsed, a `{key}` entry converted.
    pub fn input<T: PortValue>(&self, port: &str) -> Result<T, PortError> {
        let node = || self.shared.path.to_string();
        let invalid = |message: String| PortError::Invalid {
            node: node(),
            port: port.to_string(),
            message,
        };
        match self.binding(port)? {
            PortBinding::Literal(text) => T::parse_port(text).map_err(invalid),
            PortBinding::Unbound => Err(PortError::Unbound {
                node: node(),
                port: port.to_string(),
            }),
            PortBinding::Slot(slot, key) => {
                let data = self.shared.board.lock();
                match data.get(*slot) {
                    Some(v) => T::from_value(v).map_err(invalid),
                    None => Err(PortError::Unset {
                        node: node(),
                        port: port.to_string(),
                        key: key.clone(),
                    }),
                }
            }
        }
    }

    /// Reads the `index`-th input port of the model (inputs and inouts, in declaration order).
    pub fn nth_input<T: PortValue>(&self, index: usize) -> Result<T, PortError> {
        match self.shared.inputs.get(index) {
            Some(name) => self.input(name),
            None => Err(PortError::UnknownPort {
                node: self.shared.path.to_string(),
                port: format!("#{index}"),
                declared: self.shared.inputs.join(", "),
            }),
        }
    }

    /// Writes an output port; a port left unconnected in the file drops the value.
    pub fn output<T: PortValue>(&self, port: &str, value: T) -> Result<(), PortError> {
        match self.binding(port)? {
            PortBinding::Slot(slot, _) => {
                let slot = *slot;
                self.shared.board.with(|d| d.set(slot, value.into_value()));
                Ok(())
            }
            PortBinding::Unbound => Ok(()),
            PortBinding::Literal(text) => Err(PortError::Invalid {
                node: self.shared.path.to_string(),
                port: port.to_string(),
                message: format!(
                    "output port is set to the literal `{text}`; write `{{key}}` to name an entry"
                ),
            }),
        }
    }

    /// The tree clock's time.
    pub fn now(&self) -> Duration {
        self.shared.clock.now()
    }

    /// The tree's clock.
    pub fn clock(&self) -> &Arc<dyn Clock> {
        &self.shared.clock
    }

    /// Sleeps for `duration` on the tree's clock (simulated time in simulation).
    pub fn sleep(&self, duration: Duration) -> BoxFuture<'static, ()> {
        let deadline = self.now().saturating_add(duration);
        self.shared.clock.sleep_until(deadline)
    }

    /// Sets the reason reported if the leaf ends in FAILURE without an error.
    pub fn set_failure_reason(&self, reason: impl Into<String>) {
        if let Ok(mut run) = self.shared.run.lock() {
            run.reason = Some(reason.into());
        }
    }

    /// Registers a cleanup (e.g. "stop the arm") that runs if the leaf is halted while
    /// running; the halt completes only after it finished.
    pub fn on_halt(&self, cleanup: impl Future<Output = ()> + Send + 'static) {
        if let Ok(mut run) = self.shared.run.lock() {
            run.cleanups.push(cleanup.boxed());
        }
    }

    /// A shared resource supplied when the tree was built.
    pub fn resource<T: std::any::Any + Send + Sync>(&self) -> Result<&T, PortError> {
        self.shared
            .resources
            .get::<T>()
            .ok_or(PortError::MissingResource {
                type_name: std::any::type_name::<T>(),
            })
    }

    pub(crate) fn take_run_state(&self) -> RunState {
        self.shared
            .run
            .lock()
            .map(|mut r| std::mem::take(&mut *r))
            .unwrap_or_default()
    }
}

/// Typed inputs read before a leaf function starts: `()` or a tuple of up to four
/// [`PortValue`]s, read from the model's input ports in declaration order.
///
/// ```
/// # use executive::{LeafContext, LeafError, NodeModel, Registry};
/// let mut registry = Registry::with_builtins();
/// registry.register_async_with(
///     NodeModel::action("Wave").input::<String>("arm", "").input_default::<u32>("times", "2", ""),
///     |(arm, times): (String, u32), _ctx: LeafContext| async move {
///         if times > 5 { Err(format!("{arm}: {times} waves is too many")) } else { Ok(()) }
///     },
/// ).unwrap();
/// ```
pub trait LeafInputs: Sized + Send + 'static {
    /// Reads the inputs from the context.
    fn read(ctx: &LeafContext) -> Result<Self, PortError>;
}

impl LeafInputs for () {
    fn read(_ctx: &LeafContext) -> Result<Self, PortError> {
        Ok(())
    }
}

macro_rules! tuple_inputs {
    ($($t:ident $i:tt),+) => {
        impl<$($t: PortValue),+> LeafInputs for ($($t,)+) {
            fn read(ctx: &LeafContext) -> Result<Self, PortError> {
                Ok(($(ctx.nth_input::<$t>($i)?,)+))
            }
        }
    };
}
tuple_inputs!(A 0);
tuple_inputs!(A 0, B 1);
tuple_inputs!(A 0, B 1, C 2);
tuple_inputs!(A 0, B 1, C 2, D 3);

/// The boxed future of a running leaf.
pub(crate) type LeafFuture = BoxFuture<'static, (NodeStatus, Option<String>)>;
/// Starts an async leaf.
pub(crate) type AsyncLeafFn = Arc<dyn Fn(LeafContext) -> LeafFuture + Send + Sync>;
/// Runs a synchronous leaf.
pub(crate) type SyncLeafFn =
    Arc<dyn Fn(&LeafContext) -> (NodeStatus, Option<String>) + Send + Sync>;

/// Wraps an async function into the boxed form the tree runs.
pub(crate) fn async_leaf_fn<F, Fut>(run: F) -> AsyncLeafFn
where
    F: Fn(LeafContext) -> Fut + Send + Sync + 'static,
    Fut: Future + Send + 'static,
    Fut::Output: IntoLeafStatus,
{
    Arc::new(move |ctx| run(ctx).map(IntoLeafStatus::into_leaf_status).boxed())
}

/// Wraps an async function of typed inputs and the context.
pub(crate) fn async_leaf_with_inputs<I, F, Fut>(run: F) -> AsyncLeafFn
where
    I: LeafInputs,
    F: Fn(I, LeafContext) -> Fut + Send + Sync + 'static,
    Fut: Future + Send + 'static,
    Fut::Output: IntoLeafStatus,
{
    let run = Arc::new(run);
    Arc::new(move |ctx: LeafContext| {
        let run = Arc::clone(&run);
        async move {
            match I::read(&ctx) {
                Ok(inputs) => run(inputs, ctx).await.into_leaf_status(),
                Err(e) => (NodeStatus::Failure, Some(e.to_string())),
            }
        }
        .boxed()
    })
}

/// Wraps a synchronous function.
pub(crate) fn sync_leaf_fn<F, R>(run: F) -> SyncLeafFn
where
    F: Fn(&LeafContext) -> R + Send + Sync + 'static,
    R: IntoLeafStatus,
{
    Arc::new(move |ctx| run(ctx).into_leaf_status())
}

/// A running or idle async leaf in the tree.
pub(crate) struct AsyncLeaf {
    pub run: AsyncLeafFn,
    pub ctx: LeafContext,
    pub future: Option<LeafFuture>,
}

impl std::fmt::Debug for AsyncLeaf {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AsyncLeaf")
            .field("running", &self.future.is_some())
            .finish()
    }
}

/// A synchronous leaf in the tree.
pub(crate) struct SyncLeaf {
    pub run: SyncLeafFn,
    pub ctx: LeafContext,
}

impl std::fmt::Debug for SyncLeaf {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SyncLeaf").finish()
    }
}
