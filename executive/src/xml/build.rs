//! Builds the node arena from the read files: resolves IDs, subtrees, ports, remappings and
//! scripts, and collects every problem with its position before anything ticks.

use std::collections::{HashMap, HashSet};
use std::sync::{Arc, Mutex};

use super::document::{Element, Loc, Project, TreeDef};
use crate::blackboard::{BlackboardLayout, ROOT_SCOPE, Remap, ScopeId, SlotId};
use crate::leaf::{AsyncLeaf, LeafContext, LeafShared, PortBinding, SyncLeaf};
use crate::mock::Substitution;
use crate::model::{NodeKind, NodeModel, PortDirection};
use crate::nodes::Behavior;
use crate::nodes::ChildRule;
use crate::registry::{Implementation, Registry, TreeOptions};
use crate::run::WakeSignal;
use crate::script::{NameResolver, Script, parse};
use crate::tree::{Board, NO_NODE, Node, NodeInfo, NodeScripts, NodeStats, SharedBoard, Tree};
use crate::validate::{Diagnostic, LoadError, did_you_mean, nearest};
use crate::value::{Value, parse_bool};

/// Attributes that configure a node rather than naming a port.
pub(crate) const SCRIPT_ATTRS: [&str; 8] = [
    "_failureIf",
    "_successIf",
    "_skipIf",
    "_while",
    "_onSuccess",
    "_onFailure",
    "_onHalted",
    "_post",
];
/// Deepest chain of subtrees (with the element depth limit, bounds the tick's recursion).
const MAX_SUBTREE_DEPTH: usize = 32;
/// Most nodes a tree may expand to, SubTrees included (the largest tree in `trees/`,
/// `Breakfast`, expands to 84): a small file whose SubTrees each use the next twice stops here.
pub const MAX_NODES: usize = 20_000;
/// Most bytes of node names, paths and attribute text a tree may expand to.
pub const MAX_NODE_TEXT_BYTES: usize = 64 * 1024 * 1024;
/// Most nodes `check` builds for all the trees of a file together (each tree as a root).
pub const MAX_CHECKED_NODES: usize = 100_000;
const IGNORED_ATTRS: [&str; 4] = ["_description", "_uid", "_fullpath", "_autoremap"];

/// A problem found while building, before its place gets the file's name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Problem {
    pub loc: Loc,
    pub message: String,
    /// The node ID the registry lacks, when that is the problem.
    pub unknown_node: Option<String>,
}

impl Problem {
    pub fn new(loc: Loc, message: String) -> Self {
        Problem {
            loc,
            message,
            unknown_node: None,
        }
    }
}

pub(crate) struct Builder<'a> {
    pub registry: &'a Registry,
    pub project: &'a Project,
    pub options: &'a TreeOptions,
    pub diags: Vec<Problem>,
    /// What loads but is probably a mistake (an unknown `_` attribute).
    pub warnings: Vec<Problem>,
    pub nodes: Vec<Node>,
    pub info: Vec<NodeInfo>,
    pub child_ids: Vec<u32>,
    pub layout: BlackboardLayout,
    pub board: Arc<SharedBoard>,
    pub inits: Vec<(SlotId, Value)>,
    pub stack: Vec<String>,
    /// The trees expanded so far.
    pub expanded: HashSet<&'a str>,
    /// Nodes this builder may build before it stops expanding SubTrees.
    pub node_limit: usize,
    /// Bytes of names, paths and attribute text built so far.
    pub text_bytes: usize,
    /// The expansion limit was reported.
    pub limit_reported: bool,
    /// The first typed port bound to each blackboard entry, to check the others against.
    pub entry_types: HashMap<SlotId, super::entry_types::EntryUse>,
}

/// Resolves script names in one scope.
struct ScopeNames<'l> {
    layout: &'l mut BlackboardLayout,
    scope: ScopeId,
    enums: &'l HashMap<String, i64>,
}

impl NameResolver for ScopeNames<'_> {
    fn enum_value(&self, name: &str) -> Option<i64> {
        self.enums.get(name).copied()
    }
    fn slot(&mut self, name: &str) -> SlotId {
        self.layout.resolve(self.scope, name)
    }
}

/// `{key}` → `key`, `{=}` → the port's own name; `None` for a literal.
pub(crate) fn blackboard_key<'v>(value: &'v str, port: &'v str) -> Option<&'v str> {
    let v = value.trim();
    if v == "{=}" || v == "=" {
        return Some(port);
    }
    let inner = v.strip_prefix('{')?.strip_suffix('}')?.trim();
    (!inner.is_empty()).then_some(inner)
}

/// The location `offset` bytes into an attribute value that starts at `loc`.
fn offset_loc(loc: Loc, text: &str, offset: usize) -> Loc {
    let before = text.get(..offset).unwrap_or(text);
    match before.rfind('\n') {
        Some(nl) => Loc {
            line: loc.line + before.matches('\n').count() as u32,
            column: before[nl + 1..].chars().count() as u32 + 1,
            ..loc
        },
        None => Loc {
            column: loc.column + before.chars().count() as u32,
            ..loc
        },
    }
}

impl<'a> Builder<'a> {
    fn new(registry: &'a Registry, project: &'a Project, options: &'a TreeOptions) -> Self {
        Self {
            registry,
            project,
            options,
            diags: Vec::new(),
            warnings: Vec::new(),
            nodes: Vec::new(),
            info: Vec::new(),
            child_ids: Vec::new(),
            layout: BlackboardLayout::new(),
            board: Arc::new(SharedBoard::default()),
            inits: Vec::new(),
            stack: Vec::new(),
            expanded: HashSet::new(),
            node_limit: MAX_NODES,
            text_bytes: 0,
            limit_reported: false,
            entry_types: HashMap::new(),
        }
    }

    /// Whether another SubTree may be expanded; reports the limit at `loc` the first time not.
    fn may_expand(&mut self, loc: Loc) -> bool {
        let over_nodes = self.nodes.len() >= self.node_limit;
        let over_text = self.text_bytes >= MAX_NODE_TEXT_BYTES;
        if !(over_nodes || over_text) {
            return true;
        }
        if !self.limit_reported {
            self.limit_reported = true;
            let what = if over_nodes && self.node_limit < MAX_NODES {
                format!(
                    "more than the {} nodes left of the {MAX_CHECKED_NODES} that checking builds \
                     for all trees of a file",
                    self.node_limit
                )
            } else if over_nodes {
                format!("more than {MAX_NODES} nodes, the limit per tree")
            } else {
                format!("more than {MAX_NODE_TEXT_BYTES} bytes of names, paths and attributes")
            };
            self.diag(
                loc,
                format!(
                    "the SubTrees expand to {what}; this SubTree and any after it are not expanded"
                ),
            );
        }
        false
    }

    /// An unknown attribute starting with `_` (a `_comment`, a mis-cased `_skipif`) is
    /// ignored, as BehaviorTree.CPP ignores it, with a warning naming the nearest known one.
    fn warn_unknown_underscore_attribute(&mut self, loc: Loc, name: &str) {
        let known = SCRIPT_ATTRS.iter().chain(&IGNORED_ATTRS).copied();
        let hint = did_you_mean(&nearest(name, known));
        self.warnings.push(Problem::new(
            loc,
            format!("unknown attribute `{name}` ignored{hint}"),
        ));
    }

    pub fn diag(&mut self, loc: Loc, message: String) {
        self.diags.push(Problem::new(loc, message));
    }

    /// Compiles a script attribute; a syntax error is reported at its exact position.
    pub fn compile(&mut self, text: &str, loc: Loc, scope: ScopeId, what: &str) -> Option<Script> {
        let registry = self.registry;
        let mut names = ScopeNames {
            layout: &mut self.layout,
            scope,
            enums: &registry.enums,
        };
        match parse(text, &mut names) {
            Ok(s) => Some(s),
            Err(e) => {
                self.diag(
                    offset_loc(loc, text, e.offset),
                    format!("script error in {what}: {}", e.message),
                );
                None
            }
        }
    }

    fn node_id(&mut self, elem: &Element) -> (String, Option<NodeKind>) {
        let explicit = match elem.tag.as_str() {
            "Action" => Some(NodeKind::Action),
            "Condition" => Some(NodeKind::Condition),
            "Control" => Some(NodeKind::Control),
            "Decorator" => Some(NodeKind::Decorator),
            "SubTree" => Some(NodeKind::SubTree),
            _ => None,
        };
        if explicit.is_none() {
            return (elem.tag.clone(), None);
        }
        match elem.attr("ID") {
            Some(a) => (a.value.clone(), explicit),
            None => {
                self.diag(
                    elem.loc,
                    format!("<{}> needs an ID attribute naming the node", elem.tag),
                );
                (elem.tag.clone(), explicit)
            }
        }
    }

    fn push(
        &mut self,
        behavior: Behavior,
        scripts: Option<Box<NodeScripts>>,
        info: NodeInfo,
    ) -> u32 {
        self.nodes.push(Node {
            behavior,
            status: interfaces::NodeStatus::Idle,
            first_child: 0,
            child_count: 0,
            scripts,
            reason: None,
            failed_child: NO_NODE,
            stats: NodeStats::default(),
        });
        self.text_bytes = self.text_bytes.saturating_add(
            info.name.len()
                + info.id.len()
                + info.path.len()
                + info
                    .ports
                    .iter()
                    .map(|(k, v)| k.len() + v.len())
                    .sum::<usize>(),
        );
        self.info.push(info);
        (self.nodes.len() - 1) as u32
    }

    fn finish_children(&mut self, uid: u32, children: &[u32]) {
        let first = self.child_ids.len() as u32;
        self.child_ids.extend_from_slice(children);
        let node = &mut self.nodes[uid as usize];
        node.first_child = first;
        node.child_count = children.len() as u32;
    }

    fn info(
        elem: &Element,
        id: &str,
        name: &str,
        kind: NodeKind,
        path: &Arc<str>,
        parent: Option<u32>,
    ) -> NodeInfo {
        NodeInfo {
            parent,
            name: name.to_string(),
            id: id.to_string(),
            kind,
            path: Arc::clone(path),
            ports: elem
                .attrs
                .iter()
                .filter(|a| a.name != "ID" && a.name != "name")
                .map(|a| (a.name.clone(), a.value.clone()))
                .collect(),
        }
    }

    /// Builds `elem` and its descendants; returns its uid.
    pub fn build_node(
        &mut self,
        elem: &Element,
        scope: ScopeId,
        prefix: &str,
        parent: Option<u32>,
    ) -> u32 {
        let (mut id, explicit) = self.node_id(elem);
        let mut substituted = false;
        let name = elem
            .attr("name")
            .map_or_else(|| id.clone(), |a| a.value.clone());
        let path: Arc<str> = Arc::from(format!("{prefix}{name}"));
        let structural = self
            .registry
            .model(&id)
            .is_some_and(|m| matches!(m.kind, NodeKind::Control | NodeKind::Decorator));
        let rules = self.options.substitutions.as_ref();
        match rules.and_then(|r| r.lookup(&path)).filter(|_| !structural) {
            Some(Substitution::Test(config)) => {
                let config = config.clone();
                return self.build_test_leaf(elem, &id, &config, scope, &path, parent);
            }
            Some(Substitution::Id(other)) => {
                id = other.clone();
                substituted = true;
            }
            None => {}
        }
        if elem.tag == "SubTree" {
            return self.build_subtree(elem, &id, scope, &path, parent);
        }
        let registry = self.registry;
        let Some((model, implementation)) = registry.entries.get(&id) else {
            let hint = did_you_mean(&nearest(&id, registry.ids()));
            // Another process can announce a leaf (an action or a condition), never a node
            // with children.
            let leaf = elem.children.is_empty()
                && !matches!(explicit, Some(NodeKind::Control | NodeKind::Decorator));
            self.diags.push(Problem {
                unknown_node: leaf.then(|| id.clone()),
                ..Problem::new(elem.loc, format!("unknown node `{id}`{hint}"))
            });
            return self.build_placeholder(elem, &id, &name, scope, &path, parent);
        };
        if let Some(kind) = explicit.filter(|k| *k != model.kind) {
            let msg = format!(
                "`{id}` is registered as {} but written as <{}>",
                model.kind.as_str(),
                kind.xml_tag()
            );
            self.diag(elem.loc, msg);
        }
        let rule = match implementation {
            Implementation::Builtin(b) => b.children.as_ref(),
            _ => None,
        };
        self.check_children(elem, &id, model.kind, rule);
        let bindings = self.bind_ports(elem, model, scope, substituted);
        let scripts = self.node_scripts(elem, scope);
        let inputs: Vec<String> = model
            .ports
            .iter()
            .filter(|p| p.direction != PortDirection::Output)
            .map(|p| p.name.clone())
            .collect();
        let behavior = self.behavior_of(implementation, elem, (bindings, inputs), scope, &path);
        let info = Self::info(elem, &id, &name, model.kind, &path, parent);
        let uid = self.push(behavior, scripts, info);
        self.build_children(uid, elem, scope, prefix);
        uid
    }

    fn behavior_of(
        &mut self,
        implementation: &Implementation,
        elem: &Element,
        (bindings, inputs): (Vec<(String, PortBinding)>, Vec<String>),
        scope: ScopeId,
        path: &Arc<str>,
    ) -> Behavior {
        match implementation {
            Implementation::Builtin(b) => self.construct(b, elem, &bindings, scope),
            Implementation::Async(run) => Behavior::Async(Box::new(AsyncLeaf {
                run: Arc::clone(run),
                ctx: self.leaf_context(path, bindings, inputs),
                future: None,
            })),
            Implementation::Sync(run) => Behavior::Sync(Box::new(SyncLeaf {
                run: Arc::clone(run),
                ctx: self.leaf_context(path, bindings, inputs),
            })),
            Implementation::Custom(make) => {
                Behavior::Custom(Box::new(crate::custom_node::CustomState {
                    node: make(),
                    ctx: self.leaf_context(path, bindings, inputs),
                }))
            }
        }
    }

    fn build_children(&mut self, uid: u32, elem: &Element, scope: ScopeId, prefix: &str) {
        let children: Vec<u32> = elem
            .children
            .iter()
            .map(|c| self.build_node(c, scope, prefix, Some(uid)))
            .collect();
        self.finish_children(uid, &children);
    }

    /// Keeps validating below an unknown node.
    fn build_placeholder(
        &mut self,
        elem: &Element,
        id: &str,
        name: &str,
        scope: ScopeId,
        path: &Arc<str>,
        parent: Option<u32>,
    ) -> u32 {
        let uid = self.push(
            Behavior::unbuilt(),
            None,
            Self::info(elem, id, name, NodeKind::Action, path, parent),
        );
        // Its scripts need no model: their mistakes are reported too.
        let _ = self.node_scripts(elem, scope);
        let prefix = path
            .rsplit_once('/')
            .map_or(String::new(), |(p, _)| format!("{p}/"));
        let children: Vec<u32> = elem
            .children
            .iter()
            .map(|c| self.build_node(c, scope, &prefix, Some(uid)))
            .collect();
        self.finish_children(uid, &children);
        uid
    }

    fn leaf_context(
        &self,
        path: &Arc<str>,
        ports: Vec<(String, PortBinding)>,
        inputs: Vec<String>,
    ) -> LeafContext {
        LeafContext {
            shared: Arc::new(LeafShared {
                path: Arc::clone(path),
                ports,
                inputs,
                board: Arc::clone(&self.board),
                clock: Arc::clone(&self.options.clock),
                resources: Arc::clone(&self.options.resources),
                run: Mutex::default(),
            }),
        }
    }

    fn check_children(
        &mut self,
        elem: &Element,
        id: &str,
        kind: NodeKind,
        rule: Option<&ChildRule>,
    ) {
        let n = elem.children.len();
        let (ok, expected) = match (kind, rule) {
            (_, Some(rule)) => ((rule.min..=rule.max).contains(&n), rule.expected.clone()),
            (NodeKind::Control, _) => (n >= 1, "at least 1".to_string()),
            (NodeKind::Decorator, _) => (n == 1, "exactly 1".to_string()),
            _ => (n == 0, "no".to_string()),
        };
        if !ok {
            let msg = format!(
                "`{id}` is {} {} and needs {expected} children, found {n}",
                if kind == NodeKind::Action { "an" } else { "a" },
                kind.as_str()
            );
            self.diag(elem.loc, msg);
        }
    }

    fn check_attribute_names(&mut self, elem: &Element, model: &NodeModel, substituted: bool) {
        for a in &elem.attrs {
            let n = a.name.as_str();
            if n == "name" || n == "ID" || SCRIPT_ATTRS.contains(&n) || IGNORED_ATTRS.contains(&n) {
                continue;
            }
            if n.starts_with('_') {
                self.warn_unknown_underscore_attribute(a.name_loc, n);
                continue;
            }
            if model.port_named(n).is_none() && !substituted {
                let hint = did_you_mean(&nearest(n, model.ports.iter().map(|p| p.name.as_str())));
                let ports: Vec<&str> = model.ports.iter().map(|p| p.name.as_str()).collect();
                let declared = if ports.is_empty() {
                    "none".to_string()
                } else {
                    ports.join(", ")
                };
                self.diag(
                    a.name_loc,
                    format!(
                        "`{}` has no port `{n}`{hint} (its ports: {declared})",
                        model.id
                    ),
                );
            }
        }
    }

    /// Binds every port of the model: `{key}` to a slot, literals checked against the
    /// port's type, defaults applied, missing required inputs reported.
    fn bind_ports(
        &mut self,
        elem: &Element,
        model: &NodeModel,
        scope: ScopeId,
        substituted: bool,
    ) -> Vec<(String, PortBinding)> {
        // A node substituted by another ID keeps its attributes; those the substitute does
        // not declare are ignored.
        self.check_attribute_names(elem, model, substituted);
        let mut out = Vec::with_capacity(model.ports.len());
        for p in &model.ports {
            let (text, loc) = match (elem.attr(&p.name), &p.default) {
                (Some(a), _) => (a.value.clone(), a.loc),
                (None, Some(d)) => (d.clone(), elem.loc),
                (None, None) => {
                    if p.required {
                        let what = if p.description.is_empty() {
                            String::new()
                        } else {
                            format!(": {}", p.description)
                        };
                        let msg = format!(
                            "`{}` is missing its required port `{}` ({}{what})",
                            model.id, p.name, p.type_name
                        );
                        self.diag(elem.loc, msg);
                    }
                    out.push((p.name.clone(), PortBinding::Unbound));
                    continue;
                }
            };
            if let Some(key) = blackboard_key(&text, &p.name) {
                let slot = self.layout.resolve(scope, key);
                self.check_entry_type(slot, key, p, &model.id, loc);
                out.push((p.name.clone(), PortBinding::Slot(slot, key.to_string())));
                continue;
            }
            // An enum name stands for its number where the port's type wants a number.
            let rejected = p.check.is_some_and(|check| check(&text).is_err());
            let text = match self.registry.enums.get(text.trim()) {
                Some(v) if rejected && p.direction != PortDirection::Output => v.to_string(),
                _ => text,
            };
            if p.direction == PortDirection::Output {
                let msg = format!(
                    "output port `{}` of `{}` must name a blackboard entry, like `{{{}}}`; found `{text}`",
                    p.name, model.id, p.name
                );
                self.diag(loc, msg);
            } else if let Some(Err(e)) = p.check.map(|check| check(&text)) {
                self.diag(
                    loc,
                    format!("port `{}` of `{}` ({}): {e}", p.name, model.id, p.type_name),
                );
            }
            out.push((p.name.clone(), PortBinding::Literal(text)));
        }
        out
    }

    fn node_scripts(&mut self, elem: &Element, scope: ScopeId) -> Option<Box<NodeScripts>> {
        if !elem
            .attrs
            .iter()
            .any(|a| SCRIPT_ATTRS.contains(&a.name.as_str()))
        {
            return None;
        }
        let mut s = NodeScripts::default();
        for a in &elem.attrs {
            let slot = match a.name.as_str() {
                "_failureIf" => &mut s.failure_if,
                "_successIf" => &mut s.success_if,
                "_skipIf" => &mut s.skip_if,
                "_while" => &mut s.while_true,
                "_onSuccess" => &mut s.on_success,
                "_onFailure" => &mut s.on_failure,
                "_onHalted" => &mut s.on_halted,
                "_post" => &mut s.post,
                _ => continue,
            };
            *slot = self.compile(&a.value, a.loc, scope, &format!("`{}`", a.name));
        }
        Some(Box::new(s))
    }

    fn build_subtree(
        &mut self,
        elem: &Element,
        id: &str,
        scope: ScopeId,
        path: &Arc<str>,
        parent: Option<u32>,
    ) -> u32 {
        let name = elem
            .attr("name")
            .map_or(id, |a| a.value.as_str())
            .to_string();
        let project = self.project;
        let Some(def) = project.tree(id) else {
            let hint = if project.take_hint() {
                did_you_mean(&nearest(id, project.trees.iter().map(|t| t.id.as_str())))
            } else {
                String::new()
            };
            self.diag(elem.loc, format!("unknown subtree `{id}`{hint}"));
            return self.build_placeholder(elem, id, &name, scope, path, parent);
        };
        if !self.may_expand(elem.loc) {
            return self.build_placeholder(elem, id, &name, scope, path, parent);
        }
        self.expanded.insert(def.id.as_str());
        if self.stack.len() >= MAX_SUBTREE_DEPTH {
            let msg = format!(
                "subtrees are nested deeper than {MAX_SUBTREE_DEPTH} levels: {}",
                self.stack.join(" -> ")
            );
            self.diag(elem.loc, msg);
            return self.build_placeholder(elem, id, &name, scope, path, parent);
        }
        if self.stack.iter().any(|s| s == id) {
            let chain = format!("{} -> {id}", self.stack.join(" -> "));
            self.diag(elem.loc, format!("subtree `{id}` contains itself: {chain}"));
            return self.build_placeholder(elem, id, &name, scope, path, parent);
        }
        if !elem.children.is_empty() {
            self.diag(elem.loc, format!("<SubTree ID=\"{id}\"> must not have child elements; its content is <BehaviorTree ID=\"{id}\">"));
        }
        let (remaps, literals) = self.subtree_remaps(elem, id);
        let autoremap = match elem.attr("_autoremap") {
            Some(a) => parse_bool(&a.value).unwrap_or_else(|e| {
                self.diag(a.loc, format!("_autoremap: {e}"));
                false
            }),
            None => false,
        };
        let scripts = self.node_scripts(elem, scope);
        let info = Self::info(elem, id, &name, NodeKind::SubTree, path, parent);
        let uid = self.push(Behavior::SubTree(()), scripts, info);
        let child_scope = self
            .layout
            .add_scope(scope, path.to_string(), remaps, autoremap);
        for (port, value) in literals {
            let slot = self.layout.local_slot(child_scope, &port);
            let declared = self.subtree_port_type(id, &port);
            self.inits
                .push((slot, typed_literal(&value, declared.as_deref())));
        }
        self.stack.push(id.to_string());
        let child = self.build_tree_root(def, child_scope, &format!("{path}/"), Some(uid));
        self.stack.pop();
        self.finish_children(uid, &child.into_iter().collect::<Vec<_>>());
        uid
    }

    /// The remappings of a `<SubTree>`, checked against its `<TreeNodesModel>` declaration.
    fn subtree_remaps(
        &mut self,
        elem: &Element,
        id: &str,
    ) -> (HashMap<String, Remap>, Vec<(String, String)>) {
        let project = self.project;
        let model = project
            .models
            .iter()
            .find(|(m, _)| m.kind == NodeKind::SubTree && m.id == id)
            .map(|(m, _)| m);
        let mut remaps = HashMap::new();
        let mut literals = Vec::new();
        let mut add =
            |port: &str, value: &str, remaps: &mut HashMap<String, Remap>| match blackboard_key(
                value, port,
            ) {
                Some(key) => {
                    remaps.insert(port.to_string(), Remap::Key(key.to_string()));
                }
                None => {
                    remaps.insert(port.to_string(), Remap::Literal);
                    literals.push((port.to_string(), value.to_string()));
                }
            };
        for a in &elem.attrs {
            let n = a.name.as_str();
            if n == "ID" || n == "name" || n.starts_with('_') {
                if n.starts_with('_') && !SCRIPT_ATTRS.contains(&n) && !IGNORED_ATTRS.contains(&n) {
                    self.warn_unknown_underscore_attribute(a.name_loc, n);
                }
                continue;
            }
            if let Some(m) = model.filter(|m| m.port_named(n).is_none()) {
                let declared: Vec<&str> = m.ports.iter().map(|p| p.name.as_str()).collect();
                let hint = did_you_mean(&nearest(n, declared.iter().copied()));
                let msg = format!(
                    "subtree `{id}` declares no port `{n}`{hint} (declared in <TreeNodesModel>: {})",
                    declared.join(", ")
                );
                self.diag(a.name_loc, msg);
            }
            add(n, &a.value, &mut remaps);
        }
        for p in model.map_or(&[][..], |m| &m.ports[..]) {
            if let (false, Some(d)) = (remaps.contains_key(&p.name), &p.default) {
                add(&p.name, d, &mut remaps);
            }
        }
        (remaps, literals)
    }

    fn subtree_port_type(&self, id: &str, port: &str) -> Option<String> {
        self.project
            .models
            .iter()
            .find(|(m, _)| m.kind == NodeKind::SubTree && m.id == id)
            .and_then(|(m, _)| m.port_named(port))
            .map(|p| p.type_name.clone())
    }

    fn build_tree_root(
        &mut self,
        def: &TreeDef,
        scope: ScopeId,
        prefix: &str,
        parent: Option<u32>,
    ) -> Option<u32> {
        def.root
            .as_ref()
            .map(|root| self.build_node(root, scope, prefix, parent))
    }

    fn into_tree(self, tree_id: String) -> Tree {
        let Builder {
            nodes,
            info,
            child_ids,
            layout,
            board,
            inits,
            options,
            ..
        } = self;
        board.with(|d| {
            d.values.resize(layout.slots.len(), None);
            d.writes.resize(layout.slots.len(), 0);
            for (slot, value) in inits {
                d.set(slot, value);
            }
        });
        let wake = Arc::new(WakeSignal::default());
        let waker = futures::task::waker(Arc::clone(&wake));
        Tree {
            nodes,
            info,
            child_ids,
            board: Board {
                layout,
                shared: board,
            },
            clock: Arc::clone(&options.clock),
            observers: Vec::new(),
            journal_observers: Vec::new(),
            journal: Default::default(),
            observed: false,
            wake,
            waker,
            now: std::time::Duration::ZERO,
            next_deadline: None,
            retick: false,
            watches: Vec::new(),
            cleanups: Vec::new(),
            guards: Vec::new(),
            tree_id,
            ticks: 0,
            warnings: Vec::new(),
        }
    }
}

/// A literal remapped into a subtree: typed when `<TreeNodesModel>` declares a number or
/// bool type for the port, a string otherwise (as BehaviorTree.CPP stores it).
fn typed_literal(text: &str, declared: Option<&str>) -> Value {
    let t = declared.unwrap_or("").to_ascii_lowercase();
    let parsed = if t == "bool" {
        parse_bool(text).ok().map(Value::Bool)
    } else if t.contains("double") || t.contains("float") {
        text.trim().parse::<f64>().ok().map(Value::Double)
    } else if t.contains("int")
        || t.contains("long")
        || t.contains("unsigned")
        || t.contains("size_t")
    {
        text.trim().parse::<i64>().ok().map(Value::Int)
    } else {
        None
    };
    parsed.unwrap_or_else(|| Value::str(text))
}

/// The project's own problems (reading, includes) and `diags`, sorted by place.
fn diagnostics(project: &Project, diags: &[Problem]) -> Vec<Diagnostic> {
    let mut out = project.diagnostics.clone();
    out.append(&mut diagnostics_only(project, diags));
    out
}

/// `diags` with their file names, sorted by place, duplicates removed.
fn diagnostics_only(project: &Project, diags: &[Problem]) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    let mut sorted: Vec<&Problem> = diags.iter().collect();
    sorted.sort_by_key(|p| (p.loc.file, p.loc.line, p.loc.column));
    sorted.dedup();
    for p in sorted {
        out.push(Diagnostic {
            file: project
                .files
                .get(p.loc.file as usize)
                .cloned()
                .unwrap_or_default(),
            line: p.loc.line,
            column: p.loc.column,
            message: p.message.clone(),
            unknown_node: p.unknown_node.clone(),
        });
    }
    out
}

fn main_tree<'p>(project: &'p Project, diags: &mut Vec<Problem>) -> Option<&'p TreeDef> {
    let top = Loc {
        file: 0,
        line: 1,
        column: 1,
    };
    let ids: Vec<&str> = project.trees.iter().map(|t| t.id.as_str()).collect();
    match &project.main {
        Some((id, loc)) => {
            let found = project.trees.iter().find(|t| &t.id == id);
            if found.is_none() {
                let hint = did_you_mean(&nearest(id, ids.iter().copied()));
                diags.push(Problem::new(
                    *loc,
                    format!(
                        "main_tree_to_execute=\"{id}\" names no <BehaviorTree>{hint} (trees: {})",
                        ids.join(", ")
                    ),
                ));
            }
            found
        }
        None if project.trees.len() == 1 => project.trees.first(),
        None if project.trees.is_empty() => {
            if project.diagnostics.is_empty() {
                diags.push(Problem::new(
                    top,
                    "the file defines no <BehaviorTree>".to_string(),
                ));
            }
            None
        }
        None => {
            diags.push(Problem::new(
                top,
                format!(
                    "several trees ({}) and no main_tree_to_execute on <root>",
                    ids.join(", ")
                ),
            ));
            None
        }
    }
}

/// Builds the main tree of `project`.
pub(crate) fn build(
    registry: &Registry,
    project: Project,
    options: &TreeOptions,
) -> Result<Tree, LoadError> {
    let mut early = Vec::new();
    let main = main_tree(&project, &mut early);
    let mut b = Builder::new(registry, &project, options);
    b.diags = early;
    let mut tree_id = String::new();
    if let Some(def) = main {
        tree_id = def.id.clone();
        b.stack.push(def.id.clone());
        b.build_tree_root(def, ROOT_SCOPE, "", None);
    }
    // The trees the main tree does not use are validated as `check` validates them, so a
    // file `check` refuses does not run. (The ones it uses were validated in place, with
    // their remappings and the substitution rules' paths.)
    let left = MAX_CHECKED_NODES.saturating_sub(b.nodes.len());
    let mut used = b.expanded.clone();
    used.extend(main.map(|d| d.id.as_str()));
    let mut found = Found {
        diags: std::mem::take(&mut b.diags),
        warnings: std::mem::take(&mut b.warnings),
    };
    validate_trees(registry, &project, options, &used, left, &mut found);
    let all = diagnostics(&project, &found.diags);
    if !all.is_empty() || b.nodes.is_empty() {
        return Err(LoadError { diagnostics: all });
    }
    let warnings = diagnostics_only(&project, &found.warnings);
    let mut tree = b.into_tree(tree_id);
    tree.warnings = warnings;
    Ok(tree)
}

/// What building found: problems that refuse the file, and warnings.
#[derive(Default)]
struct Found {
    diags: Vec<Problem>,
    warnings: Vec<Problem>,
}

/// Builds each tree of `project` not in `except` as a root, within `budget` nodes for all
/// of them; appends their problems and warnings to `found`; the node count of each tree built.
fn validate_trees<'p>(
    registry: &Registry,
    project: &'p Project,
    options: &TreeOptions,
    except: &HashSet<&str>,
    budget: usize,
    found: &mut Found,
) -> HashMap<&'p str, usize> {
    let diags = &mut found.diags;
    let mut left = budget;
    let mut counts = HashMap::new();
    for def in project
        .trees
        .iter()
        .filter(|d| !except.contains(d.id.as_str()))
    {
        if left == 0 {
            diags.push(Problem::new(
                def.loc,
                format!(
                    "tree `{}` and the trees after it were not checked: the trees before \
                     expand to {MAX_CHECKED_NODES} nodes, the most checked for one file",
                    def.id
                ),
            ));
            break;
        }
        let mut b = Builder::new(registry, project, options);
        b.node_limit = left.min(MAX_NODES);
        b.stack.push(def.id.clone());
        b.build_tree_root(def, ROOT_SCOPE, "", None);
        left = left.saturating_sub(b.nodes.len());
        counts.insert(def.id.as_str(), b.nodes.len());
        diags.append(&mut b.diags);
        found.warnings.append(&mut b.warnings);
    }
    counts
}

/// What `check` reports for a valid file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CheckSummary {
    /// Files read (the file and its includes).
    pub files: usize,
    /// Tree IDs defined.
    pub trees: Vec<String>,
    /// The main tree, if one is chosen.
    pub main: Option<String>,
    /// Nodes of the main tree once built (0 without a main tree).
    pub nodes: usize,
    /// What loads but is probably a mistake, with file:line:column.
    pub warnings: Vec<Diagnostic>,
}

/// Validates every tree of `project`, each built as a root; returns all problems.
pub(crate) fn check(
    registry: &Registry,
    project: Project,
    options: &TreeOptions,
) -> Result<CheckSummary, LoadError> {
    let mut found = Found::default();
    let diags = &mut found.diags;
    let mut main_nodes = 0;
    let main_id = match (&project.main, project.trees.len()) {
        (Some((id, _)), _) => Some(id.clone()),
        (None, 1) => project.trees.first().map(|t| t.id.clone()),
        _ => None,
    };
    if project.main.is_some() {
        main_tree(&project, diags);
    } else if project.trees.is_empty() && project.diagnostics.is_empty() {
        diags.push(Problem::new(
            Loc {
                file: 0,
                line: 1,
                column: 1,
            },
            "the file defines no <BehaviorTree>".to_string(),
        ));
    }
    let counts = validate_trees(
        registry,
        &project,
        options,
        &HashSet::new(),
        MAX_CHECKED_NODES,
        &mut found,
    );
    if let Some(id) = &main_id {
        main_nodes = counts.get(id.as_str()).copied().unwrap_or(0);
    }
    let all = diagnostics(&project, &found.diags);
    if !all.is_empty() {
        return Err(LoadError { diagnostics: all });
    }
    Ok(CheckSummary {
        warnings: diagnostics_only(&project, &found.warnings),
        files: project.files.len(),
        trees: project.trees.iter().map(|t| t.id.clone()).collect(),
        main: main_id,
        nodes: main_nodes,
    })
}
