//! Evaluation of parsed scripts against the blackboard, with BehaviorTree.CPP 4.10's typing.

use std::borrow::Cow;

use super::Script;
use super::parser::{AssignOp, BinaryOp, CmpOp, Expr, UnaryOp};
use crate::blackboard::{BlackboardData, SlotId};
use crate::value::Value;

/// The longest string a script may make, bytes (1 MiB): `s := s .. s` repeated stops here
/// with an error instead of doubling until memory runs out.
pub const MAX_STRING_BYTES: usize = 1 << 20;

/// `left` followed by `right`, when the result is at most [`MAX_STRING_BYTES`] long.
fn concat(left: &Value, right: &str) -> Result<Value, String> {
    let left = left.to_bt_string();
    let len = left.len().saturating_add(right.len());
    if len > MAX_STRING_BYTES {
        return Err(format!(
            "the string would be {len} bytes long; a script's strings may have at most {MAX_STRING_BYTES} bytes"
        ));
    }
    Ok(Value::str(&(left + right)))
}

/// What a script can touch.
pub(crate) struct Env<'a> {
    pub data: &'a mut BlackboardData,
}

impl Script {
    /// Runs every statement; returns the value of the last one.
    pub(crate) fn run(&self, env: &mut Env<'_>) -> Result<Option<Value>, String> {
        let mut last = None;
        for s in &self.statements {
            last = Some(eval(s, env)?);
        }
        Ok(last)
    }

    /// Runs the script and reads its result as a boolean (pre-conditions, ScriptCondition).
    pub(crate) fn run_bool(&self, env: &mut Env<'_>) -> Result<bool, String> {
        match self.run(env)? {
            Some(v) => truthy(&v),
            None => Err("the script is empty; expected an expression".to_string()),
        }
    }
}

/// BehaviorTree.CPP's `cast<bool>()`: booleans, numbers (non-zero is true), `"true"`/`"false"`.
pub(crate) fn truthy(value: &Value) -> Result<bool, String> {
    match value {
        Value::Bool(b) => Ok(*b),
        Value::Int(i) => Ok(*i != 0),
        Value::Double(d) => Ok(*d != 0.0),
        Value::Str(s) => crate::value::parse_bool(s),
        other => Err(format!(
            "a {} value cannot be used as a boolean",
            other.type_name()
        )),
    }
}

fn eval(expr: &Expr, env: &mut Env<'_>) -> Result<Value, String> {
    match expr {
        Expr::Literal(v) => Ok(v.clone()),
        Expr::Var(slot, name) => env
            .data
            .get(*slot)
            .cloned()
            .ok_or_else(|| format!("Variable not found: {name}")),
        Expr::Unary(op, e) => unary(*op, &eval(e, env)?),
        Expr::Binary(op, l, r) => {
            let lv = eval(l, env)?;
            let rv = eval(r, env)?;
            binary(*op, &lv, &rv)
        }
        Expr::Compare(ops, operands) => compare(ops, operands, env),
        Expr::Ternary(c, t, e) => {
            let cond = eval(c, env)?;
            let valid = match &cond {
                Value::Str(s) => !s.is_empty(),
                other => truthy(other)?,
            };
            if valid { eval(t, env) } else { eval(e, env) }
        }
        Expr::Assign(op, slot, name, rhs) => assign(*op, *slot, name, rhs, env),
    }
}

/// The number a string holds when all of it, apart from surrounding spaces, is a finite
/// decimal number (`"3"`, `" -1.5e3 "`; not `"+5"`, `"0x10"`, `"nan"`, `"3 apples"`). Such a
/// string, as a literal SubTree port value is stored, takes part in arithmetic as its number.
fn numeric_string(v: &Value) -> Option<f64> {
    let Value::Str(s) = v else { return None };
    let t = s.trim();
    let decimal = t.starts_with(|c: char| c.is_ascii_digit() || c == '-' || c == '.')
        && t.bytes().any(|b| b.is_ascii_digit())
        && t.bytes()
            .all(|b| b.is_ascii_digit() || matches!(b, b'.' | b'-' | b'+' | b'e' | b'E'));
    if !decimal {
        return None;
    }
    t.parse::<f64>().ok().filter(|x| x.is_finite())
}

/// An arithmetic operand: a number, or a string that holds one (see [`numeric_string`]).
fn arithmetic_operand(v: &Value) -> Cow<'_, Value> {
    match numeric_string(v) {
        Some(x) => Cow::Owned(Value::Double(x)),
        None => Cow::Borrowed(v),
    }
}

fn unary(op: UnaryOp, v: &Value) -> Result<Value, String> {
    let v = arithmetic_operand(v);
    let v = v.as_ref();
    let Some(x) = v.as_f64() else {
        return Err(match v {
            Value::Str(_) => "Invalid operator for std::string".to_string(),
            other => format!(
                "unary operator not defined for a {} value",
                other.type_name()
            ),
        });
    };
    Ok(Value::Double(match op {
        UnaryOp::Negate => -x,
        UnaryOp::Not => f64::from(u8::from(x == 0.0)),
        UnaryOp::Complement => {
            if x.fract() != 0.0 || x.abs() > 9.2e18 {
                return Err("Number out of range for bitwise operation".to_string());
            }
            !(x as i64) as f64
        }
    }))
}

fn op_str(op: BinaryOp) -> &'static str {
    match op {
        BinaryOp::Plus => "+",
        BinaryOp::Minus => "-",
        BinaryOp::Times => "*",
        BinaryOp::Div => "/",
        BinaryOp::Concat => "..",
        BinaryOp::BitAnd => "&",
        BinaryOp::BitOr => "|",
        BinaryOp::BitXor => "^",
        BinaryOp::And => "&&",
        BinaryOp::Or => "||",
    }
}

fn as_integer(v: &Value) -> Option<i64> {
    match v {
        Value::Bool(b) => Some(i64::from(*b)),
        Value::Int(i) => Some(*i),
        Value::Double(d) if d.fract() == 0.0 && d.abs() < 9.2e18 => Some(*d as i64),
        _ => None,
    }
}

fn binary(op: BinaryOp, l: &Value, r: &Value) -> Result<Value, String> {
    let joins_strings = op == BinaryOp::Concat
        || (op == BinaryOp::Plus && matches!((l, r), (Value::Str(_), Value::Str(_))));
    let (l, r) = if joins_strings {
        (Cow::Borrowed(l), Cow::Borrowed(r))
    } else {
        (arithmetic_operand(l), arithmetic_operand(r))
    };
    let (l, r) = (l.as_ref(), r.as_ref());
    if let (Some(a), Some(b)) = (l.as_f64(), r.as_f64()) {
        return match op {
            BinaryOp::Plus => Ok(Value::Double(a + b)),
            BinaryOp::Minus => Ok(Value::Double(a - b)),
            BinaryOp::Times => Ok(Value::Double(a * b)),
            BinaryOp::Div => Ok(Value::Double(a / b)),
            BinaryOp::BitAnd | BinaryOp::BitOr | BinaryOp::BitXor => {
                let (Some(x), Some(y)) = (as_integer(l), as_integer(r)) else {
                    return Err(
                        "Binary operators are not allowed if one of the operands is not an integer"
                            .to_string(),
                    );
                };
                let v = match op {
                    BinaryOp::BitAnd => x & y,
                    BinaryOp::BitOr => x | y,
                    _ => x ^ y,
                };
                Ok(Value::Double(v as f64))
            }
            BinaryOp::And => Ok(Value::Double(f64::from(u8::from(truthy(l)? && truthy(r)?)))),
            BinaryOp::Or => Ok(Value::Double(f64::from(u8::from(truthy(l)? || truthy(r)?)))),
            BinaryOp::Concat => Err(format!(
                "Operation not permitted: `..` needs a string operand, got {} and {}",
                l.type_name(),
                r.type_name()
            )),
        };
    }
    let both_strings = matches!((l, r), (Value::Str(_), Value::Str(_)));
    let string_and_number = matches!((l, r), (Value::Str(_), _) | (_, Value::Str(_)))
        && (l.is_number() || r.is_number() || both_strings);
    match op {
        BinaryOp::Plus if both_strings => concat(l, &r.to_bt_string()),
        BinaryOp::Concat if string_and_number => concat(l, &r.to_bt_string()),
        _ => Err(format!(
            "Operation not permitted: {} {} {}",
            l.type_name(),
            op_str(op),
            r.type_name()
        )),
    }
}

fn string_to_number(s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .map_err(|_| format!("cannot compare the string `{s}` with a number"))
}

fn compare(ops: &[CmpOp], operands: &[Expr], env: &mut Env<'_>) -> Result<Value, String> {
    let Some(first) = operands.first() else {
        return Ok(Value::Double(1.0));
    };
    let mut lhs = eval(first, env)?;
    for (op, rhs_expr) in ops.iter().zip(&operands[1..]) {
        let rhs = eval(rhs_expr, env)?;
        let holds = match (&lhs, &rhs) {
            (Value::Str(a), Value::Str(b)) => ordered(*op, a.as_ref().cmp(b.as_ref())),
            (Value::Str(a), b) if b.is_number() => {
                numeric(*op, string_to_number(a)?, b.as_f64().unwrap_or(0.0))
            }
            (a, Value::Str(b)) if a.is_number() => {
                numeric(*op, a.as_f64().unwrap_or(0.0), string_to_number(b)?)
            }
            (a, b) => match (a.as_f64(), b.as_f64()) {
                (Some(x), Some(y)) => numeric(*op, x, y),
                _ => {
                    return Err(format!(
                        "Can't mix different types in Comparison. Left operand [{}] right operand [{}]",
                        a.type_name(),
                        b.type_name()
                    ));
                }
            },
        };
        if !holds {
            return Ok(Value::Double(0.0));
        }
        lhs = rhs;
    }
    Ok(Value::Double(1.0))
}

fn numeric(op: CmpOp, a: f64, b: f64) -> bool {
    let same = (a - b).abs() <= f64::from(f32::EPSILON);
    match op {
        CmpOp::Eq => same,
        CmpOp::Ne => !same,
        CmpOp::Lt => a < b,
        CmpOp::Gt => a > b,
        CmpOp::Le => a <= b,
        CmpOp::Ge => a >= b,
    }
}

fn ordered(op: CmpOp, o: std::cmp::Ordering) -> bool {
    use std::cmp::Ordering::*;
    match op {
        CmpOp::Eq => o == Equal,
        CmpOp::Ne => o != Equal,
        CmpOp::Lt => o == Less,
        CmpOp::Gt => o == Greater,
        CmpOp::Le => o != Greater,
        CmpOp::Ge => o != Less,
    }
}

fn assign_str(op: AssignOp) -> &'static str {
    match op {
        AssignOp::Create => ":=",
        AssignOp::Existing => "=",
        AssignOp::Plus => "+=",
        AssignOp::Minus => "-=",
        AssignOp::Times => "*=",
        AssignOp::Div => "/=",
    }
}

fn assign(
    op: AssignOp,
    slot: SlotId,
    key: &str,
    rhs: &Expr,
    env: &mut Env<'_>,
) -> Result<Value, String> {
    let exists = env.data.get(slot).is_some();
    if !exists && op == AssignOp::Existing {
        return Err(format!(
            "The blackboard entry [{key}] doesn't exist, yet. If you want to create a new one, use the operator [:=] instead of [=]"
        ));
    }
    let value = eval(rhs, env)?;
    let stored = match (op, env.data.get(slot)) {
        (AssignOp::Create | AssignOp::Existing, None) => value,
        (AssignOp::Create | AssignOp::Existing, Some(dst)) => convert_into(value, dst, key)?,
        (_, None) => {
            return Err(format!(
                "The left operand of the operator [{}] is not initialized",
                assign_str(op)
            ));
        }
        (_, Some(dst)) => {
            let combined = compound(op, dst, &value)?;
            convert_into(combined, dst, key)?
        }
    };
    env.data.set(slot, stored.clone());
    Ok(stored)
}

fn compound(op: AssignOp, dst: &Value, value: &Value) -> Result<Value, String> {
    if let Some(rv) = value.as_f64() {
        let Some(lv) = dst.as_f64() else {
            return Err(
                "This Assignment operator can't be used with a non-numeric type".to_string(),
            );
        };
        return Ok(Value::Double(match op {
            AssignOp::Plus => lv + rv,
            AssignOp::Minus => lv - rv,
            AssignOp::Times => lv * rv,
            _ => lv / rv,
        }));
    }
    match (op, value) {
        (AssignOp::Plus, Value::Str(s)) => concat(dst, s),
        _ => Err("Operator not supported for strings".to_string()),
    }
}

/// `Any::copyInto`: the destination keeps its type.
fn convert_into(value: Value, dst: &Value, key: &str) -> Result<Value, String> {
    let fail = |value: &Value| {
        Err(format!(
            "Error assigning a value to entry [{key}] with type [{}]. The right operand has type [{}] and can't be converted to [{}]",
            dst.type_name(),
            value.type_name(),
            dst.type_name()
        ))
    };
    match (dst, &value) {
        (Value::Str(_), Value::Str(_)) => Ok(value),
        (Value::Int(_), Value::Int(_))
        | (Value::Double(_), Value::Double(_))
        | (Value::Bool(_), Value::Bool(_)) => Ok(value),
        (d, Value::Str(s)) if d.is_number() => match s.trim().parse::<f64>() {
            Ok(x) => Ok(Value::Double(x)),
            Err(_) => fail(&value),
        },
        (Value::Int(_), v) if v.is_number() => match as_integer(v) {
            Some(i) => Ok(Value::Int(i)),
            None => fail(&value),
        },
        (Value::Double(_), v) if v.is_number() => Ok(Value::Double(v.as_f64().unwrap_or(0.0))),
        (Value::Bool(_), v) if v.is_number() => match as_integer(v) {
            Some(0) => Ok(Value::Bool(false)),
            Some(1) => Ok(Value::Bool(true)),
            _ => fail(&value),
        },
        _ => fail(&value),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use std::collections::HashMap;

    use super::super::{NameResolver, parse};
    use super::*;

    struct Names(HashMap<String, SlotId>);
    impl NameResolver for Names {
        fn enum_value(&self, name: &str) -> Option<i64> {
            (name == "BLUE").then_some(2)
        }
        fn slot(&mut self, name: &str) -> SlotId {
            let n = self.0.len() as SlotId;
            *self.0.entry(name.to_string()).or_insert(n)
        }
    }

    fn run(src: &str) -> (Result<Option<Value>, String>, BlackboardData, Names) {
        let mut names = Names(HashMap::new());
        let script = parse(src, &mut names).unwrap();
        let mut data = BlackboardData::with_slots(16);
        let r = script.run(&mut Env { data: &mut data });
        (r, data, names)
    }

    fn value_of(src: &str, key: &str) -> Value {
        let (r, data, names) = run(src);
        r.unwrap();
        data.get(names.0[key]).cloned().unwrap()
    }

    #[test]
    fn integer_entries_stay_integers_and_arithmetic_is_double() {
        assert!(matches!(value_of("a := 1; a += 2", "a"), Value::Int(3)));
        assert_eq!(value_of("b := 4 / 2", "b").to_bt_string(), "2.000000");
        assert_eq!(value_of("c := 'n=' .. 3", "c").to_bt_string(), "n=3");
        assert_eq!(
            value_of("d := 'x' .. (1 + 1)", "d").to_bt_string(),
            "x2.000000"
        );
        assert!(matches!(value_of("e := BLUE", "e"), Value::Int(2)));
        assert!(matches!(value_of("f := 5 & 3", "f"), Value::Double(1.0)));
        assert!(matches!(
            value_of("g := 2 > 1 && 3 >= 3", "g"),
            Value::Double(1.0)
        ));
        assert!(
            matches!(value_of("h := 1 < 2 ? 'yes' : 'no'", "h"), Value::Str(s) if &*s == "yes")
        );
    }

    #[test]
    fn runtime_errors_name_the_problem() {
        assert!(
            run("x = 1")
                .0
                .unwrap_err()
                .contains("use the operator [:=]")
        );
        assert!(
            run("a := 1; a += 0.5")
                .0
                .unwrap_err()
                .contains("can't be converted to [int]")
        );
        assert!(
            run("y := z + 1")
                .0
                .unwrap_err()
                .contains("Variable not found: z")
        );
        assert!(
            run("s := 'a'; s -= 1")
                .0
                .unwrap_err()
                .contains("non-numeric")
        );
        assert!(
            run("t := 'a' == 1")
                .0
                .unwrap_err()
                .contains("cannot compare")
        );
    }

    #[test]
    fn syntax_errors_carry_the_offset() {
        let mut names = Names(HashMap::new());
        let e = parse("a := 1 +", &mut names).unwrap_err();
        assert_eq!(e.offset, 8);
        assert!(e.message.contains("expected an operand"));
        let e = parse("a := (1", &mut names).unwrap_err();
        assert!(e.message.contains("expected `)`"));
    }
}
