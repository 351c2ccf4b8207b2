//! The blackboard: one scope per subtree instance, remapped to its parent's entries.
//!
//! Every key a tree can touch (`{key}` on a port, `@key` for the root, a script variable) is
//! resolved when the tree is built to a slot: a `(scope, key)` pair after following the
//! subtree remappings and `_autoremap`. Ticking then indexes a flat vector, never hashes.

use std::collections::{BTreeMap, HashMap};

use crate::value::Value;

/// Index of a scope; the root blackboard is scope 0.
pub(crate) type ScopeId = u32;
/// Index of a resolved entry.
pub(crate) type SlotId = u32;

/// The root scope.
pub(crate) const ROOT_SCOPE: ScopeId = 0;

/// How a subtree's port is remapped to its parent.
#[derive(Debug, Clone)]
pub(crate) enum Remap {
    /// `port="{key}"`: the parent's entry `key`.
    Key(String),
    /// `port="literal"`: a value of the subtree's own scope, set when the tree is built.
    Literal,
}

#[derive(Debug)]
pub(crate) struct Scope {
    pub parent: Option<ScopeId>,
    /// `/` for the root, the subtree path otherwise.
    pub path: String,
    pub remaps: HashMap<String, Remap>,
    pub autoremap: bool,
}

#[derive(Debug)]
pub(crate) struct SlotInfo {
    pub scope: ScopeId,
    pub key: String,
}

/// Where every key lives; fixed once the tree is built (the root may grow new keys).
#[derive(Debug)]
pub(crate) struct BlackboardLayout {
    pub scopes: Vec<Scope>,
    pub slots: Vec<SlotInfo>,
    index: HashMap<(ScopeId, String), SlotId>,
}

impl BlackboardLayout {
    pub fn new() -> Self {
        Self {
            scopes: vec![Scope {
                parent: None,
                path: "/".to_string(),
                remaps: HashMap::new(),
                autoremap: false,
            }],
            slots: Vec::new(),
            index: HashMap::new(),
        }
    }

    /// A new scope below `parent`.
    pub fn add_scope(
        &mut self,
        parent: ScopeId,
        path: String,
        remaps: HashMap<String, Remap>,
        autoremap: bool,
    ) -> ScopeId {
        self.scopes.push(Scope {
            parent: Some(parent),
            path,
            remaps,
            autoremap,
        });
        (self.scopes.len() - 1) as ScopeId
    }

    /// The slot of the entry `key` itself in `scope` (no remapping).
    pub fn local_slot(&mut self, scope: ScopeId, key: &str) -> SlotId {
        if let Some(id) = self.index.get(&(scope, key.to_string())) {
            return *id;
        }
        let id = self.slots.len() as SlotId;
        self.slots.push(SlotInfo {
            scope,
            key: key.to_string(),
        });
        self.index.insert((scope, key.to_string()), id);
        id
    }

    /// The slot `key` means inside `scope`: `@key` is the root's, remapped keys are the
    /// parent's, with `_autoremap` every key not starting with `_` is the parent's.
    pub fn resolve(&mut self, scope: ScopeId, key: &str) -> SlotId {
        if let Some(root_key) = key.strip_prefix('@') {
            return self.local_slot(ROOT_SCOPE, root_key);
        }
        let s = &self.scopes[scope as usize];
        let parent = s.parent;
        match (s.remaps.get(key).cloned(), parent) {
            (Some(Remap::Key(parent_key)), Some(p)) => self.resolve(p, &parent_key),
            (None, Some(p)) if s.autoremap && !key.starts_with('_') => self.resolve(p, key),
            _ => self.local_slot(scope, key),
        }
    }

    /// The slot of a root key, if the tree uses it.
    pub fn root_slot(&self, key: &str) -> Option<SlotId> {
        self.index.get(&(ROOT_SCOPE, key.to_string())).copied()
    }

    /// `key` or `scope:key`, for messages.
    pub fn describe(&self, slot: SlotId) -> String {
        match self.slots.get(slot as usize) {
            Some(info) if info.scope == ROOT_SCOPE => info.key.clone(),
            Some(info) => format!("{}:{}", self.scopes[info.scope as usize].path, info.key),
            None => format!("#{slot}"),
        }
    }
}

/// The values, behind the tree's mutex so running leaves can read and write them.
#[derive(Debug, Default)]
pub(crate) struct BlackboardData {
    pub values: Vec<Option<Value>>,
    /// How many times each slot was written or unset (BehaviorTree.CPP's `sequence_id`).
    pub writes: Vec<u64>,
    /// Slots written since the observers last looked, when any observer is attached.
    pub written: Vec<SlotId>,
    pub observed: bool,
}

impl BlackboardData {
    #[cfg(test)]
    pub fn with_slots(count: usize) -> Self {
        Self {
            values: vec![None; count],
            writes: vec![0; count],
            written: Vec::new(),
            observed: false,
        }
    }

    pub fn get(&self, slot: SlotId) -> Option<&Value> {
        self.values.get(slot as usize).and_then(Option::as_ref)
    }

    pub fn set(&mut self, slot: SlotId, value: Value) {
        let i = slot as usize;
        if i >= self.values.len() {
            self.values.resize(i + 1, None);
        }
        if i >= self.writes.len() {
            self.writes.resize(i + 1, 0);
        }
        self.values[i] = Some(value);
        self.writes[i] += 1;
        if self.observed {
            self.written.push(slot);
        }
    }

    pub fn unset(&mut self, slot: SlotId) {
        if let Some(v) = self.values.get_mut(slot as usize) {
            *v = None;
            if let Some(n) = self.writes.get_mut(slot as usize) {
                *n += 1;
            }
            if self.observed {
                self.written.push(slot);
            }
        }
    }

    /// How many times `slot` was written or unset; 0 for a slot never written.
    pub fn write_count(&self, slot: SlotId) -> u64 {
        self.writes.get(slot as usize).copied().unwrap_or(0)
    }

    /// The root scope's entries, sorted by key.
    pub fn root_entries<'a>(
        &'a self,
        layout: &'a BlackboardLayout,
    ) -> BTreeMap<&'a str, &'a Value> {
        layout
            .slots
            .iter()
            .enumerate()
            .filter(|(_, info)| info.scope == ROOT_SCOPE)
            .filter_map(|(i, info)| self.get(i as SlotId).map(|v| (info.key.as_str(), v)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn remapped_and_autoremapped_keys_resolve_to_the_parent() {
        let mut layout = BlackboardLayout::new();
        let mut remaps = HashMap::new();
        remaps.insert("target".to_string(), Remap::Key("goal".to_string()));
        let sub = layout.add_scope(ROOT_SCOPE, "Sub".into(), remaps, false);
        let auto = layout.add_scope(ROOT_SCOPE, "Auto".into(), HashMap::new(), true);
        let goal = layout.resolve(ROOT_SCOPE, "goal");
        assert_eq!(layout.resolve(sub, "target"), goal);
        assert_ne!(
            layout.resolve(sub, "goal"),
            goal,
            "not remapped: private to the subtree"
        );
        assert_eq!(layout.resolve(auto, "goal"), goal);
        assert_ne!(
            layout.resolve(auto, "_private"),
            layout.resolve(ROOT_SCOPE, "_private")
        );
        assert_eq!(layout.resolve(sub, "@goal"), goal);
    }
}
