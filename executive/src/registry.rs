//! The registry: every node a tree may use, built-in or registered from outside (skills).

use std::collections::{BTreeMap, HashMap};
use std::future::Future;
use std::path::Path;
use std::sync::Arc;

use crate::clock::{Clock, WallClock};
use crate::custom_node::{CustomNode, CustomNodeFactory};
use crate::leaf::{
    AsyncLeafFn, IntoLeafStatus, LeafContext, LeafInputs, SyncLeafFn, async_leaf_fn,
    async_leaf_with_inputs, sync_leaf_fn,
};
use crate::mock::SubstitutionRules;
use crate::model::{NodeKind, NodeModel, tree_nodes_model_xml};
use crate::resources::Resources;
use crate::tree::Tree;
use crate::validate::LoadError;

/// How a registered node runs.
#[derive(Clone)]
pub(crate) enum Implementation {
    Builtin(crate::nodes::Construction),
    Async(AsyncLeafFn),
    Sync(SyncLeafFn),
    Custom(CustomNodeFactory),
}

/// A registration that cannot be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RegistryError {
    /// The ID is taken.
    #[error("node ID `{0}` is already registered")]
    Duplicate(String),
    /// Leaves must be actions or conditions.
    #[error(
        "node `{id}` is registered as a leaf but its model says {kind}; use NodeModel::action or NodeModel::condition"
    )]
    NotALeaf {
        /// The ID.
        id: String,
        /// The model's kind.
        kind: &'static str,
    },
    /// Custom nodes must be controls or decorators.
    #[error(
        "node `{id}` is registered as a control or decorator but its model says {kind}; use NodeModel::control or NodeModel::decorator (leaves: register_async or register_sync)"
    )]
    NotStructural {
        /// The ID.
        id: String,
        /// The model's kind.
        kind: &'static str,
    },
}

/// What a tree is built with: the clock, shared resources, substitution rules.
#[derive(Clone)]
pub struct TreeOptions {
    /// The clock Timeout, Delay, Sleep and leaves use (wall clock by default).
    pub clock: Arc<dyn Clock>,
    /// Resources leaves read with `ctx.resource::<T>()`.
    pub resources: Arc<Resources>,
    /// Substitution rules (`--mock`), applied to node paths while building.
    pub substitutions: Option<SubstitutionRules>,
}

impl std::fmt::Debug for TreeOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TreeOptions")
            .field("resources", &self.resources)
            .field("substitutions", &self.substitutions.is_some())
            .finish()
    }
}

impl Default for TreeOptions {
    fn default() -> Self {
        Self {
            clock: Arc::new(WallClock::new()),
            resources: Arc::new(Resources::new()),
            substitutions: None,
        }
    }
}

impl TreeOptions {
    /// Options with this clock.
    pub fn with_clock(mut self, clock: impl Clock) -> Self {
        self.clock = Arc::new(clock);
        self
    }

    /// Options with these resources.
    pub fn with_resources(mut self, resources: Resources) -> Self {
        self.resources = Arc::new(resources);
        self
    }

    /// Options with these substitution rules.
    pub fn with_substitutions(mut self, rules: SubstitutionRules) -> Self {
        self.substitutions = Some(rules);
        self
    }
}

/// Every node ID a tree may use, with its model and implementation.
#[derive(Clone, Default)]
pub struct Registry {
    pub(crate) entries: BTreeMap<String, (NodeModel, Implementation)>,
    pub(crate) enums: HashMap<String, i64>,
}

impl std::fmt::Debug for Registry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Registry")
            .field("ids", &self.entries.keys().collect::<Vec<_>>())
            .finish()
    }
}

impl Registry {
    /// A registry with no nodes at all.
    pub fn empty() -> Self {
        Self::default()
    }

    /// A registry with BehaviorTree.CPP's built-in nodes.
    pub fn with_builtins() -> Self {
        let mut r = Self::empty();
        for builtin in crate::nodes::builtins() {
            let implementation = Implementation::Builtin(builtin.construction);
            r.entries
                .insert(builtin.model.id.clone(), (builtin.model, implementation));
        }
        r
    }

    fn insert(
        &mut self,
        model: NodeModel,
        implementation: Implementation,
    ) -> Result<&mut Self, RegistryError> {
        if self.entries.contains_key(&model.id) {
            return Err(RegistryError::Duplicate(model.id));
        }
        self.entries
            .insert(model.id.clone(), (model, implementation));
        Ok(self)
    }

    fn insert_leaf(
        &mut self,
        model: NodeModel,
        implementation: Implementation,
    ) -> Result<&mut Self, RegistryError> {
        if !matches!(model.kind, NodeKind::Action | NodeKind::Condition) {
            return Err(RegistryError::NotALeaf {
                id: model.id,
                kind: model.kind.as_str(),
            });
        }
        self.insert(model, implementation)
    }

    /// Registers an async leaf (action or condition, as its model says): `run` is called
    /// with the node's context when the node starts; the node is RUNNING until the future
    /// completes. The future's output is `()`, `bool`, a `NodeStatus` or a `Result` of those.
    pub fn register_async<F, Fut>(
        &mut self,
        model: NodeModel,
        run: F,
    ) -> Result<&mut Self, RegistryError>
    where
        F: Fn(LeafContext) -> Fut + Send + Sync + 'static,
        Fut: Future + Send + 'static,
        Fut::Output: IntoLeafStatus,
    {
        self.insert_leaf(model, Implementation::Async(async_leaf_fn(run)))
    }

    /// Registers an async leaf whose function also takes typed inputs (see [`LeafInputs`]):
    /// they are read before it starts; a port that cannot be read fails the node.
    pub fn register_async_with<I, F, Fut>(
        &mut self,
        model: NodeModel,
        run: F,
    ) -> Result<&mut Self, RegistryError>
    where
        I: LeafInputs,
        F: Fn(I, LeafContext) -> Fut + Send + Sync + 'static,
        Fut: Future + Send + 'static,
        Fut::Output: IntoLeafStatus,
    {
        self.insert_leaf(model, Implementation::Async(async_leaf_with_inputs(run)))
    }

    /// Registers a synchronous leaf: `run` completes within the tick.
    pub fn register_sync<F, R>(
        &mut self,
        model: NodeModel,
        run: F,
    ) -> Result<&mut Self, RegistryError>
    where
        F: Fn(&LeafContext) -> R + Send + Sync + 'static,
        R: IntoLeafStatus,
    {
        self.insert_leaf(model, Implementation::Sync(sync_leaf_fn(run)))
    }

    /// Registers a control or decorator node (as its model says): `make` creates the node's
    /// [`CustomNode`] for each node of a tree that uses it. Loading checks its children (at
    /// least one for a control, exactly one for a decorator) and ports as for the built-ins;
    /// the engine halts and resets its children when it completes or is halted.
    pub fn register_custom<F, N>(
        &mut self,
        model: NodeModel,
        make: F,
    ) -> Result<&mut Self, RegistryError>
    where
        F: Fn() -> N + Send + Sync + 'static,
        N: CustomNode,
    {
        if !matches!(model.kind, NodeKind::Control | NodeKind::Decorator) {
            return Err(RegistryError::NotStructural {
                id: model.id,
                kind: model.kind.as_str(),
            });
        }
        let factory: CustomNodeFactory = Arc::new(move || Box::new(make()) as Box<dyn CustomNode>);
        self.insert(model, Implementation::Custom(factory))
    }

    /// Registers enum names that scripts and integer ports understand (`RED` → 0 …).
    pub fn register_enum(&mut self, values: &[(&str, i64)]) -> &mut Self {
        for (name, v) in values {
            self.enums.insert((*name).to_string(), *v);
        }
        self
    }

    /// The model of `id`.
    pub fn model(&self, id: &str) -> Option<&NodeModel> {
        self.entries.get(id).map(|(m, _)| m)
    }

    /// Every registered ID, sorted.
    pub fn ids(&self) -> impl Iterator<Item = &str> {
        self.entries.keys().map(String::as_str)
    }

    /// Groot2's `<TreeNodesModel>` of the registered nodes (without the built-ins, which
    /// Groot2 knows, unless `with_builtins`).
    pub fn models_xml(&self, with_builtins: bool) -> String {
        let models = self
            .entries
            .values()
            .filter(|(_, imp)| with_builtins || !matches!(imp, Implementation::Builtin(_)))
            .map(|(m, _)| m);
        tree_nodes_model_xml(models)
    }

    /// Loads, validates and builds the tree of a file (with its includes).
    pub fn load_file(&self, path: &Path, options: &TreeOptions) -> Result<Tree, LoadError> {
        let project = crate::xml::document::Project::from_file(path);
        crate::xml::build::build(self, project, options)
    }

    /// Validates every tree of a file (each as a root, so libraries of subtrees pass too).
    pub fn check_file(
        &self,
        path: &Path,
        options: &TreeOptions,
    ) -> Result<crate::CheckSummary, LoadError> {
        let project = crate::xml::document::Project::from_file(path);
        crate::xml::build::check(self, project, options)
    }

    /// Validates every tree of XML text, as [`Registry::check_file`] does for a file.
    pub fn check_str(
        &self,
        xml: &str,
        options: &TreeOptions,
    ) -> Result<crate::CheckSummary, LoadError> {
        let project = crate::xml::document::Project::from_str(xml, "<string>");
        crate::xml::build::check(self, project, options)
    }

    /// Loads a tree from XML text; `<include>` paths are relative to the working directory.
    pub fn load_str(&self, xml: &str, options: &TreeOptions) -> Result<Tree, LoadError> {
        let project = crate::xml::document::Project::from_str(xml, "<string>");
        crate::xml::build::build(self, project, options)
    }
}
