//! BehaviorTree.CPP's script language: `:=`, `=`, `+= -= *= /=`, arithmetic, `..`,
//! comparisons, `&& || !`, `& | ^ ~`, `?:`, literals, enums, `;` between statements.
//!
//! Scripts are parsed when the tree is built (syntax errors carry their offset), with every
//! variable resolved to a blackboard slot of the node's scope. Evaluation follows
//! BehaviorTree.CPP 4.10: arithmetic is done in doubles, an integer entry stays an integer
//! when assigned an integral double, comparisons and logic yield `1.0`/`0.0`.

mod eval;
mod lexer;
mod parser;

pub(crate) use eval::Env;
pub(crate) use parser::{Expr, NameResolver, parse};

/// A syntax error at a byte offset of the script.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ScriptSyntaxError {
    /// Byte offset in the script text.
    pub offset: usize,
    /// What is wrong.
    pub message: String,
}

/// A parsed script: statements separated by `;`.
#[derive(Debug, Clone)]
pub(crate) struct Script {
    pub statements: Vec<Expr>,
}
