//! Load-time port type consistency: the typed ports bound to one blackboard entry must agree
//! (BehaviorTree.CPP checks this when it builds a tree; its issue 489 is the mid-run failure
//! that a mismatch otherwise becomes).

use super::build::Builder;
use super::document::Loc;
use crate::blackboard::SlotId;
use crate::model::PortModel;

/// A typed port bound to a blackboard entry: its type and where it was bound.
pub(crate) struct EntryUse {
    type_name: String,
    port: String,
    node: String,
    loc: Loc,
}

/// Port types that take any entry: strings (read from any value, and the ports that name an
/// entry rather than hold its value) and ports declared without a type.
fn takes_any_entry(type_name: &str) -> bool {
    matches!(
        type_name.trim(),
        "" | "std::string" | "BT::Any" | "AnyTypeAllowed" | "BT::AnyTypeAllowed"
    )
}

impl Builder<'_> {
    /// BehaviorTree.CPP's load-time port type check: every typed port bound to one entry
    /// must have the same type, else the tree would fail when the second one reads it.
    pub(crate) fn check_entry_type(
        &mut self,
        slot: SlotId,
        key: &str,
        port: &PortModel,
        node: &str,
        loc: Loc,
    ) {
        if takes_any_entry(&port.type_name) {
            return;
        }
        let Some(first) = self.entry_types.get(&slot) else {
            self.entry_types.insert(
                slot,
                EntryUse {
                    type_name: port.type_name.clone(),
                    port: port.name.clone(),
                    node: node.to_string(),
                    loc,
                },
            );
            return;
        };
        if first.type_name == port.type_name {
            return;
        }
        let file = self
            .project
            .files
            .get(first.loc.file as usize)
            .map_or("<unknown>", String::as_str);
        let msg = format!(
            "blackboard entry `{}` ({key} here) is `{}` for port `{}` of `{node}` but `{}` for port `{}` of `{}` at {file}:{}:{}; ports sharing an entry need one type",
            self.layout.describe(slot),
            port.type_name,
            port.name,
            first.type_name,
            first.port,
            first.node,
            first.loc.line,
            first.loc.column,
        );
        self.diag(loc, msg);
    }
}
