//! What a built-in node's constructor reads from its element: the bound ports as typed
//! arguments, blackboard keys, compiled scripts, registered enum names.

use super::build::{Builder, blackboard_key};
use super::document::{Element, Loc};
use crate::blackboard::{ScopeId, SlotId};
use crate::leaf::PortBinding;
use crate::nodes::{Behavior, Construction, PortArg};
use crate::script::Script;
use crate::value::PortValue;

type Bindings = [(String, PortBinding)];

/// A built-in node being built: its element, its bound ports and its blackboard scope.
pub(crate) struct Construct<'c, 'a> {
    builder: &'c mut Builder<'a>,
    elem: &'c Element,
    bindings: &'c Bindings,
    scope: ScopeId,
}

impl Builder<'_> {
    /// The behaviour of a built-in node.
    pub(crate) fn construct(
        &mut self,
        construction: &Construction,
        elem: &Element,
        bindings: &Bindings,
        scope: ScopeId,
    ) -> Behavior {
        let mut c = Construct {
            builder: self,
            elem,
            bindings,
            scope,
        };
        (construction.construct)(&mut c)
    }
}

impl Construct<'_, '_> {
    /// How many children the element has.
    pub fn children(&self) -> usize {
        self.elem.children.len()
    }

    /// What port `port` is bound to.
    pub fn binding(&self, port: &str) -> Option<&PortBinding> {
        self.bindings
            .iter()
            .find(|(n, _)| n == port)
            .map(|(_, b)| b)
    }

    /// A typed argument; literals were already checked against the port type, so a literal
    /// that still fails (only possible after an earlier diagnostic) falls back to the default.
    pub fn arg<T: PortValue + Default>(&self, port: &str) -> PortArg<T> {
        match self.binding(port) {
            Some(PortBinding::Slot(slot, _)) => PortArg::Slot(*slot),
            Some(PortBinding::Literal(text)) => {
                PortArg::Value(T::parse_port(text).unwrap_or_default())
            }
            _ => PortArg::Value(T::default()),
        }
    }

    /// The value of the registered enum name a literal port holds, if it holds one.
    pub fn enum_value(&self, port: &str) -> Option<i64> {
        match self.binding(port) {
            Some(PortBinding::Literal(t)) => self.builder.registry.enums.get(t.trim()).copied(),
            _ => None,
        }
    }

    /// The text of attribute `name` as written.
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.elem.attr(name).map(|a| a.value.as_str())
    }

    /// The entry an attribute names when it is `{key}` or `{=}` (for port `port`).
    pub fn entry_of(&mut self, name: &str, port: &str) -> Option<SlotId> {
        let a = self.elem.attr(name)?;
        let key = blackboard_key(&a.value, port)?;
        Some(self.builder.layout.resolve(self.scope, key))
    }

    fn attr_loc(&self, port: &str) -> Loc {
        self.elem.attr(port).map_or(self.elem.loc, |a| a.loc)
    }

    /// A port holding a script, compiled now so syntax errors are found before the first tick.
    pub fn script_port(&mut self, port: &str) -> Option<Script> {
        let loc = self.attr_loc(port);
        match self.binding(port) {
            Some(PortBinding::Literal(text)) => {
                let text = text.clone();
                self.builder
                    .compile(&text, loc, self.scope, &format!("`{port}`"))
            }
            Some(PortBinding::Slot(_, key)) => {
                let msg = format!(
                    "port `{port}` must hold a script written in the file, not the blackboard entry `{key}`"
                );
                self.builder.diag(loc, msg);
                None
            }
            _ => None,
        }
    }

    /// A port naming a blackboard key: `key`, `{key}` or `@key` all name the entry.
    pub fn key_port(&mut self, port: &str) -> SlotId {
        let key = match self.binding(port) {
            Some(PortBinding::Literal(text)) => text.trim().to_string(),
            Some(PortBinding::Slot(_, key)) => key.clone(),
            _ => String::new(),
        };
        if key.is_empty() && self.elem.attr(port).is_some() {
            let loc = self.attr_loc(port);
            self.builder
                .diag(loc, format!("port `{port}` must name a blackboard entry"));
        }
        self.builder.layout.resolve(self.scope, &key)
    }
}
