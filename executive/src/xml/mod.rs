//! BehaviorTree.CPP v4 XML: reading files with their includes, and building trees.

pub(crate) mod build;
pub(crate) mod construct;
pub(crate) mod document;
mod entry_types;
pub(crate) mod format;
