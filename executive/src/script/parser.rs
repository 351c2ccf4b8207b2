//! Recursive-descent parser producing an expression tree with resolved variables.

use super::lexer::{Tok, Token, tokenize};
use super::{Script, ScriptSyntaxError};
use crate::blackboard::SlotId;
use crate::value::Value;

/// Resolves names while parsing: enums to numbers, everything else to blackboard slots.
pub(crate) trait NameResolver {
    /// The value of an enum name registered in the factory.
    fn enum_value(&self, name: &str) -> Option<i64>;
    /// The slot of a variable in the node's scope.
    fn slot(&mut self, name: &str) -> SlotId;
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum UnaryOp {
    Negate,
    Not,
    Complement,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum BinaryOp {
    Plus,
    Minus,
    Times,
    Div,
    Concat,
    BitAnd,
    BitOr,
    BitXor,
    And,
    Or,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum CmpOp {
    Eq,
    Ne,
    Lt,
    Gt,
    Le,
    Ge,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum AssignOp {
    Create,
    Existing,
    Plus,
    Minus,
    Times,
    Div,
}

#[derive(Debug, Clone)]
pub(crate) enum Expr {
    Literal(Value),
    Var(SlotId, Box<str>),
    Unary(UnaryOp, Box<Expr>),
    Binary(BinaryOp, Box<Expr>, Box<Expr>),
    Compare(Vec<CmpOp>, Vec<Expr>),
    Ternary(Box<Expr>, Box<Expr>, Box<Expr>),
    Assign(AssignOp, SlotId, Box<str>, Box<Expr>),
}

/// Parses `src`; names are resolved through `names`.
pub(crate) fn parse(src: &str, names: &mut dyn NameResolver) -> Result<Script, ScriptSyntaxError> {
    let tokens = tokenize(src)?;
    if let Some(t) = tokens.get(MAX_TOKENS) {
        return Err(ScriptSyntaxError {
            offset: t.offset,
            message: format!("the script is longer than {MAX_TOKENS} tokens; split it"),
        });
    }
    let mut p = Parser {
        tokens,
        pos: 0,
        depth: 0,
        names,
    };
    let mut statements = Vec::new();
    loop {
        while p.peek() == &Tok::Semi {
            p.pos += 1;
        }
        if p.peek() == &Tok::End {
            break;
        }
        statements.push(p.statement()?);
        match p.peek() {
            Tok::Semi | Tok::End => {}
            _ => return Err(p.error("expected `;` or the end of the script")),
        }
    }
    Ok(Script { statements })
}

/// Longest script (bounds the depth of operator chains, which evaluation recurses into).
const MAX_TOKENS: usize = 2000;

/// Deepest nesting of parentheses, unary operators and assignments.
const MAX_NESTING: usize = 64;

struct Parser<'a> {
    tokens: Vec<Token>,
    pos: usize,
    depth: usize,
    names: &'a mut dyn NameResolver,
}

impl Parser<'_> {
    fn peek(&self) -> &Tok {
        self.tokens.get(self.pos).map_or(&Tok::End, |t| &t.tok)
    }

    fn peek_at(&self, ahead: usize) -> &Tok {
        self.tokens
            .get(self.pos + ahead)
            .map_or(&Tok::End, |t| &t.tok)
    }

    fn offset(&self) -> usize {
        self.tokens.get(self.pos).map_or(0, |t| t.offset)
    }

    fn error(&self, message: &str) -> ScriptSyntaxError {
        let found = match self.peek() {
            Tok::End => "the end of the script".to_string(),
            Tok::Op(op) => format!("`{op}`"),
            Tok::Name(n) => format!("`{n}`"),
            Tok::Semi => "`;`".to_string(),
            Tok::RParen => "`)`".to_string(),
            Tok::LParen => "`(`".to_string(),
            other => format!("{other:?}"),
        };
        ScriptSyntaxError {
            offset: self.offset(),
            message: format!("{message}, found {found}"),
        }
    }

    fn eat_op(&mut self, ops: &[&'static str]) -> Option<&'static str> {
        let Tok::Op(op) = self.peek() else {
            return None;
        };
        let found = ops.iter().find(|o| **o == *op).copied();
        if found.is_some() {
            self.pos += 1;
        }
        found
    }

    fn statement(&mut self) -> Result<Expr, ScriptSyntaxError> {
        self.depth += 1;
        let result = if self.depth > MAX_NESTING {
            Err(self.error(&format!(
                "expression nested deeper than {MAX_NESTING} levels"
            )))
        } else {
            self.statement_inner()
        };
        self.depth -= 1;
        result
    }

    fn statement_inner(&mut self) -> Result<Expr, ScriptSyntaxError> {
        let assign = match (self.peek(), self.peek_at(1)) {
            (Tok::Name(name), Tok::Op(op)) => assign_op(op).map(|a| (name.clone(), a)),
            _ => None,
        };
        if let Some((name, op)) = assign {
            self.pos += 2;
            let slot = self.names.slot(&name);
            let rhs = self.statement()?;
            return Ok(Expr::Assign(op, slot, name.into_boxed_str(), Box::new(rhs)));
        }
        self.ternary()
    }

    fn ternary(&mut self) -> Result<Expr, ScriptSyntaxError> {
        let cond = self.logic_or()?;
        if self.eat_op(&["?"]).is_none() {
            return Ok(cond);
        }
        let then = self.ternary()?;
        if self.eat_op(&[":"]).is_none() {
            return Err(self.error("expected `:` of `?:`"));
        }
        let otherwise = self.ternary()?;
        Ok(Expr::Ternary(
            Box::new(cond),
            Box::new(then),
            Box::new(otherwise),
        ))
    }

    fn logic_or(&mut self) -> Result<Expr, ScriptSyntaxError> {
        let mut lhs = self.logic_and()?;
        while self.eat_op(&["||"]).is_some() {
            let rhs = self.logic_and()?;
            lhs = Expr::Binary(BinaryOp::Or, Box::new(lhs), Box::new(rhs));
        }
        Ok(lhs)
    }

    fn logic_and(&mut self) -> Result<Expr, ScriptSyntaxError> {
        let mut lhs = self.comparison()?;
        while self.eat_op(&["&&"]).is_some() {
            let rhs = self.comparison()?;
            lhs = Expr::Binary(BinaryOp::And, Box::new(lhs), Box::new(rhs));
        }
        Ok(lhs)
    }

    fn comparison(&mut self) -> Result<Expr, ScriptSyntaxError> {
        let first = self.concat()?;
        let mut ops = Vec::new();
        let mut operands = vec![first];
        while let Some(op) = self.eat_op(&["==", "!=", "<=", ">=", "<", ">"]) {
            ops.push(match op {
                "==" => CmpOp::Eq,
                "!=" => CmpOp::Ne,
                "<=" => CmpOp::Le,
                ">=" => CmpOp::Ge,
                "<" => CmpOp::Lt,
                _ => CmpOp::Gt,
            });
            operands.push(self.concat()?);
        }
        if ops.is_empty() {
            return Ok(operands.remove(0));
        }
        Ok(Expr::Compare(ops, operands))
    }

    fn binary_level(
        &mut self,
        ops: &[(&'static str, BinaryOp)],
        next: fn(&mut Self) -> Result<Expr, ScriptSyntaxError>,
    ) -> Result<Expr, ScriptSyntaxError> {
        let mut lhs = next(self)?;
        let symbols: Vec<&'static str> = ops.iter().map(|(s, _)| *s).collect();
        while let Some(sym) = self.eat_op(&symbols) {
            let op = ops.iter().find(|(s, _)| *s == sym).map(|(_, o)| *o);
            let rhs = next(self)?;
            if let Some(op) = op {
                lhs = Expr::Binary(op, Box::new(lhs), Box::new(rhs));
            }
        }
        Ok(lhs)
    }

    fn concat(&mut self) -> Result<Expr, ScriptSyntaxError> {
        self.binary_level(&[("..", BinaryOp::Concat)], Self::bit_or)
    }

    fn bit_or(&mut self) -> Result<Expr, ScriptSyntaxError> {
        self.binary_level(
            &[("|", BinaryOp::BitOr), ("^", BinaryOp::BitXor)],
            Self::bit_and,
        )
    }

    fn bit_and(&mut self) -> Result<Expr, ScriptSyntaxError> {
        self.binary_level(&[("&", BinaryOp::BitAnd)], Self::sum)
    }

    fn sum(&mut self) -> Result<Expr, ScriptSyntaxError> {
        self.binary_level(
            &[("+", BinaryOp::Plus), ("-", BinaryOp::Minus)],
            Self::product,
        )
    }

    fn product(&mut self) -> Result<Expr, ScriptSyntaxError> {
        self.binary_level(&[("*", BinaryOp::Times), ("/", BinaryOp::Div)], Self::unary)
    }

    fn unary(&mut self) -> Result<Expr, ScriptSyntaxError> {
        if self.depth > MAX_NESTING {
            return Err(self.error(&format!(
                "expression nested deeper than {MAX_NESTING} levels"
            )));
        }
        let op = match self.eat_op(&["-", "!", "~"]) {
            Some("-") => UnaryOp::Negate,
            Some("!") => UnaryOp::Not,
            Some(_) => UnaryOp::Complement,
            None => return self.atom(),
        };
        self.depth += 1;
        let operand = self.unary();
        self.depth -= 1;
        Ok(Expr::Unary(op, Box::new(operand?)))
    }

    fn atom(&mut self) -> Result<Expr, ScriptSyntaxError> {
        let expr = match self.peek().clone() {
            Tok::Int(i) => Expr::Literal(Value::Int(i)),
            Tok::Real(r) => Expr::Literal(Value::Double(r)),
            Tok::Str(s) => Expr::Literal(Value::str(&s)),
            Tok::Bool(b) => Expr::Literal(Value::Bool(b)),
            Tok::Name(name) => match self.names.enum_value(&name) {
                Some(v) => Expr::Literal(Value::Int(v)),
                None => Expr::Var(self.names.slot(&name), name.into_boxed_str()),
            },
            Tok::LParen => {
                self.pos += 1;
                let inner = self.statement()?;
                if self.peek() != &Tok::RParen {
                    return Err(self.error("expected `)`"));
                }
                inner
            }
            _ => return Err(self.error("expected an operand")),
        };
        self.pos += 1;
        Ok(expr)
    }
}

fn assign_op(op: &str) -> Option<AssignOp> {
    Some(match op {
        ":=" => AssignOp::Create,
        "=" => AssignOp::Existing,
        "+=" => AssignOp::Plus,
        "-=" => AssignOp::Minus,
        "*=" => AssignOp::Times,
        "/=" => AssignOp::Div,
        _ => return None,
    })
}
