//! Blackboard values and the conversion of port literals to typed values.
//!
//! Values follow BehaviorTree.CPP's `Any`: integers and doubles are kept apart (a script's
//! arithmetic yields doubles, an integer entry stays an integer when a script assigns to it),
//! booleans remember that they are booleans (so JSON export writes `true`), strings convert to
//! the type a port asks for when it is read. Any other serde type travels as an [`Value::Object`].

use std::any::Any;
use std::fmt::Debug;
use std::sync::Arc;

use interfaces::{NodeStatus, Pose, Pose2};
use serde::Serialize;

/// A value on the blackboard.
#[derive(Debug, Clone)]
pub enum Value {
    /// A boolean.
    Bool(bool),
    /// A signed integer.
    Int(i64),
    /// A double.
    Double(f64),
    /// A string.
    Str(Arc<str>),
    /// A list (a loop's queue, a vector written `a;b;c`).
    List(Arc<Vec<Value>>),
    /// Any other typed value (poses, perceived objects, …), kept with its Rust type.
    Object(Arc<dyn ObjectValue>),
}

/// A typed value stored as [`Value::Object`]: any `Serialize + Debug + Send + Sync` type.
pub trait ObjectValue: Any + Send + Sync + Debug {
    /// The value as JSON (for `--blackboard-out` and monitors).
    fn to_json(&self) -> serde_json::Value;
    /// The Rust type name, for error messages.
    fn type_name(&self) -> &'static str;
    /// Upcast for downcasting to the concrete type.
    fn as_any(&self) -> &dyn Any;
}

impl<T: Serialize + Any + Send + Sync + Debug> ObjectValue for T {
    fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self).unwrap_or(serde_json::Value::Null)
    }
    fn type_name(&self) -> &'static str {
        std::any::type_name::<T>()
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}

impl Value {
    /// A string value.
    pub fn str(text: &str) -> Self {
        Value::Str(Arc::from(text))
    }

    /// A JSON value as a blackboard value: booleans, integers (`3`), doubles (`0.5`), strings
    /// and arrays keep their types; an object is kept as its JSON text, which a port of a
    /// serde type ([`port_value_via_serde!`](crate::port_value_via_serde)) reads. `null`
    /// has no value to hold and is refused.
    ///
    /// ```
    /// use executive::Value;
    /// let v = Value::from_json(&serde_json::json!([1, 2.5, "a"])).unwrap();
    /// assert_eq!(v.to_bt_string(), "1;2.500000;a");
    /// assert!(Value::from_json(&serde_json::Value::Null).is_err());
    /// ```
    pub fn from_json(json: &serde_json::Value) -> Result<Self, String> {
        Ok(match json {
            serde_json::Value::Null => {
                return Err("null is no value; leave the key out to leave the entry unset".into());
            }
            serde_json::Value::Bool(b) => Value::Bool(*b),
            serde_json::Value::Number(n) => match (n.as_i64(), n.as_f64()) {
                (Some(i), _) => Value::Int(i),
                (None, Some(d)) => Value::Double(d),
                (None, None) => {
                    return Err(format!("{n} does not fit a 64-bit integer or a double"));
                }
            },
            serde_json::Value::String(s) => Value::str(s),
            serde_json::Value::Array(items) => Value::List(Arc::new(
                items
                    .iter()
                    .enumerate()
                    .map(|(k, item)| {
                        Value::from_json(item).map_err(|e| format!("element {k}: {e}"))
                    })
                    .collect::<Result<_, _>>()?,
            )),
            serde_json::Value::Object(_) => Value::str(&json.to_string()),
        })
    }

    /// True for booleans, integers and doubles (BehaviorTree.CPP's `isNumber`).
    pub fn is_number(&self) -> bool {
        matches!(self, Value::Bool(_) | Value::Int(_) | Value::Double(_))
    }

    /// The value as a double, when it is a number.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Bool(b) => Some(f64::from(u8::from(*b))),
            Value::Int(i) => Some(*i as f64),
            Value::Double(d) => Some(*d),
            _ => None,
        }
    }

    /// The name of the value's type, for messages.
    pub fn type_name(&self) -> &'static str {
        match self {
            Value::Bool(_) => "bool",
            Value::Int(_) => "int",
            Value::Double(_) => "double",
            Value::Str(_) => "string",
            Value::List(_) => "list",
            Value::Object(o) => o.type_name(),
        }
    }

    /// The value printed as BehaviorTree.CPP prints it: integers plainly, doubles with six
    /// decimals (`std::to_string`), booleans as `1`/`0`, lists joined with `;`.
    pub fn to_bt_string(&self) -> String {
        match self {
            Value::Bool(b) => u8::from(*b).to_string(),
            Value::Int(i) => i.to_string(),
            Value::Double(d) => format_double(*d),
            Value::Str(s) => s.to_string(),
            Value::List(items) => items
                .iter()
                .map(Value::to_bt_string)
                .collect::<Vec<_>>()
                .join(";"),
            Value::Object(o) => o.to_json().to_string(),
        }
    }

    /// The value as JSON: numbers as numbers, strings as strings, booleans as booleans.
    pub fn to_json(&self) -> serde_json::Value {
        match self {
            Value::Bool(b) => serde_json::Value::Bool(*b),
            Value::Int(i) => serde_json::Value::from(*i),
            Value::Double(d) => serde_json::Number::from_f64(*d)
                .map(serde_json::Value::Number)
                .unwrap_or(serde_json::Value::Null),
            Value::Str(s) => serde_json::Value::String(s.to_string()),
            Value::List(items) => items.iter().map(Value::to_json).collect(),
            Value::Object(o) => o.to_json(),
        }
    }
}

/// `std::to_string(double)`: six decimals, `inf`, `nan`.
pub fn format_double(d: f64) -> String {
    if d.is_nan() {
        "nan".to_string()
    } else if d.is_infinite() {
        if d > 0.0 { "inf" } else { "-inf" }.to_string()
    } else {
        format!("{d:.6}")
    }
}

/// A type a port can carry: how its literal is written in XML and how it is stored.
///
/// Implemented for `bool`, the integer and float types, `String`, [`NodeStatus`], `Vec<T>`
/// (written `a;b;c`), [`Pose`] (`x;y;z` or `x;y;z;qx;qy;qz;qw`) and [`Pose2`] (`x;y;yaw`).
/// Use [`port_value_via_serde!`](crate::port_value_via_serde) for other serde types.
pub trait PortValue: Sized + Send + 'static {
    /// The type name shown in node models (Groot2's `type` attribute).
    fn type_name() -> String;
    /// Parses a literal written in the XML file.
    fn parse_port(text: &str) -> Result<Self, String>;
    /// Stores the value.
    fn into_value(self) -> Value;
    /// Reads the value from the blackboard; strings are parsed with [`PortValue::parse_port`].
    fn from_value(value: &Value) -> Result<Self, String>;
}

fn mismatch<T>(value: &Value, want: &str) -> Result<T, String> {
    Err(format!(
        "a {} value ({}) cannot be read as {want}",
        value.type_name(),
        value.to_bt_string()
    ))
}

/// Parses a boolean the way BehaviorTree.CPP does (`true`, `TRUE`, `True`, `1`, and the
/// negatives).
pub fn parse_bool(text: &str) -> Result<bool, String> {
    match text.trim() {
        "true" | "TRUE" | "True" | "1" => Ok(true),
        "false" | "FALSE" | "False" | "0" => Ok(false),
        other => Err(format!(
            "`{other}` is not a bool (valid: true, false, 1, 0)"
        )),
    }
}

impl PortValue for bool {
    fn type_name() -> String {
        "bool".into()
    }
    fn parse_port(text: &str) -> Result<Self, String> {
        parse_bool(text)
    }
    fn into_value(self) -> Value {
        Value::Bool(self)
    }
    fn from_value(value: &Value) -> Result<Self, String> {
        match value {
            Value::Bool(b) => Ok(*b),
            Value::Int(0) => Ok(false),
            Value::Int(1) => Ok(true),
            Value::Double(d) if *d == 0.0 || *d == 1.0 => Ok(*d == 1.0),
            Value::Str(s) => parse_bool(s),
            other => mismatch(other, "bool"),
        }
    }
}

fn parse_integer(text: &str) -> Result<i128, String> {
    let t = text.trim();
    let parsed = if let Some(hex) = t.strip_prefix("0x").or_else(|| t.strip_prefix("0X")) {
        i128::from_str_radix(hex, 16).ok()
    } else {
        t.parse::<i128>().ok()
    };
    parsed.ok_or_else(|| format!("`{t}` is not an integer"))
}

fn integer_from_value(value: &Value) -> Result<i128, String> {
    match value {
        Value::Bool(b) => Ok(i128::from(*b)),
        Value::Int(i) => Ok(i128::from(*i)),
        Value::Double(d) if d.fract() == 0.0 && d.abs() < 9.0e15 => Ok(*d as i128),
        Value::Str(s) => parse_integer(s),
        other => mismatch(other, "an integer"),
    }
}

/// Integer ports, named as BehaviorTree.CPP's models name them: the C++ type that
/// `BT::demangle` prints on Linux (GCC's and Clang's demangler), so Groot2 shows the same
/// types as for BehaviorTree.CPP nodes.
macro_rules! integer_port {
    ($($t:ty => $cpp:literal),*) => {$(
        impl PortValue for $t {
            fn type_name() -> String { $cpp.into() }
            fn parse_port(text: &str) -> Result<Self, String> {
                let wide = parse_integer(text)?;
                <$t>::try_from(wide).map_err(|_| format!("{wide} is out of range for {}", stringify!($t)))
            }
            fn into_value(self) -> Value {
                i64::try_from(self).map(Value::Int).unwrap_or(Value::Double(self as f64))
            }
            fn from_value(value: &Value) -> Result<Self, String> {
                let wide = integer_from_value(value)?;
                <$t>::try_from(wide).map_err(|_| format!("{wide} is out of range for {}", stringify!($t)))
            }
        }
    )*};
}
integer_port!(
    i8 => "signed char",
    i16 => "short",
    i32 => "int",
    i64 => "long",
    u8 => "unsigned char",
    u16 => "unsigned short",
    u32 => "unsigned int",
    u64 => "unsigned long",
    usize => "unsigned long"
);

fn parse_f64(text: &str) -> Result<f64, String> {
    let t = text.trim();
    t.parse::<f64>()
        .map_err(|_| format!("`{t}` is not a number"))
}

impl PortValue for f64 {
    fn type_name() -> String {
        "double".into()
    }
    fn parse_port(text: &str) -> Result<Self, String> {
        parse_f64(text)
    }
    fn into_value(self) -> Value {
        Value::Double(self)
    }
    fn from_value(value: &Value) -> Result<Self, String> {
        match value {
            Value::Str(s) => parse_f64(s),
            other => other.as_f64().map_or_else(|| mismatch(other, "double"), Ok),
        }
    }
}

impl PortValue for f32 {
    fn type_name() -> String {
        "float".into()
    }
    fn parse_port(text: &str) -> Result<Self, String> {
        parse_f64(text).map(|d| d as f32)
    }
    fn into_value(self) -> Value {
        Value::Double(f64::from(self))
    }
    fn from_value(value: &Value) -> Result<Self, String> {
        f64::from_value(value).map(|d| d as f32)
    }
}

impl PortValue for String {
    fn type_name() -> String {
        "std::string".into()
    }
    fn parse_port(text: &str) -> Result<Self, String> {
        Ok(text.to_string())
    }
    fn into_value(self) -> Value {
        Value::Str(Arc::from(self))
    }
    fn from_value(value: &Value) -> Result<Self, String> {
        match value {
            Value::Object(_) => mismatch(value, "a string"),
            other => Ok(other.to_bt_string()),
        }
    }
}

/// Parses `SUCCESS`, `FAILURE`, `SKIPPED`, `RUNNING` or `IDLE`.
pub fn parse_status(text: &str) -> Result<NodeStatus, String> {
    match text.trim() {
        "SUCCESS" => Ok(NodeStatus::Success),
        "FAILURE" => Ok(NodeStatus::Failure),
        "SKIPPED" => Ok(NodeStatus::Skipped),
        "RUNNING" => Ok(NodeStatus::Running),
        "IDLE" => Ok(NodeStatus::Idle),
        other => Err(format!(
            "`{other}` is not a status (valid: SUCCESS, FAILURE, SKIPPED, RUNNING, IDLE)"
        )),
    }
}

impl PortValue for NodeStatus {
    fn type_name() -> String {
        "BT::NodeStatus".into()
    }
    fn parse_port(text: &str) -> Result<Self, String> {
        parse_status(text)
    }
    fn into_value(self) -> Value {
        Value::str(self.as_str())
    }
    fn from_value(value: &Value) -> Result<Self, String> {
        match value {
            Value::Str(s) => parse_status(s),
            other => mismatch(other, "NodeStatus"),
        }
    }
}

impl<T: PortValue> PortValue for Vec<T> {
    fn type_name() -> String {
        // As `BT::demangle` prints `std::vector<double>`: with its allocator.
        let item = T::type_name();
        format!("std::vector<{item}, std::allocator<{item}> >")
    }
    fn parse_port(text: &str) -> Result<Self, String> {
        if text.trim().is_empty() {
            return Ok(Vec::new());
        }
        text.split(';').map(T::parse_port).collect()
    }
    fn into_value(self) -> Value {
        Value::List(Arc::new(self.into_iter().map(T::into_value).collect()))
    }
    fn from_value(value: &Value) -> Result<Self, String> {
        match value {
            Value::List(items) => items.iter().map(T::from_value).collect(),
            Value::Str(s) => Self::parse_port(s),
            other => mismatch(other, "a list"),
        }
    }
}

fn parse_numbers(text: &str, counts: &[usize], what: &str) -> Result<Vec<f64>, String> {
    let parts: Result<Vec<f64>, String> = text.split(';').map(parse_f64).collect();
    let parts = parts.map_err(|e| format!("{e} in {what} `{text}`"))?;
    if counts.contains(&parts.len()) {
        Ok(parts)
    } else {
        Err(format!(
            "{what} `{text}` has {} numbers; expected {}",
            parts.len(),
            counts
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(" or ")
        ))
    }
}

fn downcast<T: Clone + 'static>(value: &Value, want: &str) -> Result<T, String> {
    match value {
        Value::Object(o) => o
            .as_any()
            .downcast_ref::<T>()
            .cloned()
            .ok_or_else(|| format!("a {} value cannot be read as {want}", o.type_name())),
        other => mismatch(other, want),
    }
}

impl PortValue for Pose {
    fn type_name() -> String {
        "Pose".into()
    }
    /// `x;y;z` (identity orientation) or `x;y;z;qx;qy;qz;qw`, metres.
    fn parse_port(text: &str) -> Result<Self, String> {
        let n = parse_numbers(text, &[3, 7], "pose")?;
        let orientation = if n.len() == 7 {
            [n[3], n[4], n[5], n[6]]
        } else {
            [0.0, 0.0, 0.0, 1.0]
        };
        Ok(Pose {
            position: [n[0], n[1], n[2]],
            orientation,
        })
    }
    fn into_value(self) -> Value {
        Value::Object(Arc::new(self))
    }
    fn from_value(value: &Value) -> Result<Self, String> {
        match value {
            Value::Str(s) => Self::parse_port(s),
            other => downcast(other, "Pose"),
        }
    }
}

impl PortValue for Pose2 {
    fn type_name() -> String {
        "Pose2".into()
    }
    /// `x;y;yaw`, metres and radians.
    fn parse_port(text: &str) -> Result<Self, String> {
        let n = parse_numbers(text, &[3], "planar pose")?;
        Ok(Pose2::new(n[0], n[1], n[2]))
    }
    fn into_value(self) -> Value {
        Value::Object(Arc::new(self))
    }
    fn from_value(value: &Value) -> Result<Self, String> {
        match value {
            Value::Str(s) => Self::parse_port(s),
            other => downcast(other, "Pose2"),
        }
    }
}

/// Makes a serde type usable on ports: literals are JSON, values are stored typed.
///
/// ```
/// #[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
/// struct Goal { x_m: f64 }
/// executive::port_value_via_serde!(Goal, "Goal");
/// use executive::PortValue;
/// assert_eq!(Goal::parse_port(r#"{"x_m": 1.5}"#).unwrap().x_m, 1.5);
/// ```
#[macro_export]
macro_rules! port_value_via_serde {
    ($t:ty, $name:expr) => {
        impl $crate::PortValue for $t {
            fn type_name() -> String {
                String::from($name)
            }
            fn parse_port(text: &str) -> Result<Self, String> {
                $crate::serde_json::from_str(text)
                    .map_err(|e| format!("`{text}` is not a {}: {e}", $name))
            }
            fn into_value(self) -> $crate::Value {
                $crate::Value::Object(std::sync::Arc::new(self))
            }
            fn from_value(value: &$crate::Value) -> Result<Self, String> {
                match value {
                    $crate::Value::Str(s) => Self::parse_port(s),
                    $crate::Value::Object(o) => {
                        o.as_any().downcast_ref::<$t>().cloned().ok_or_else(|| {
                            format!("a {} value cannot be read as {}", o.type_name(), $name)
                        })
                    }
                    other => Err(format!(
                        "a {} value cannot be read as {}",
                        other.type_name(),
                        $name
                    )),
                }
            }
        }
    };
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn doubles_print_like_std_to_string() {
        assert_eq!(Value::Double(3.0).to_bt_string(), "3.000000");
        assert_eq!(Value::Int(3).to_bt_string(), "3");
        assert_eq!(Value::Double(-0.5).to_bt_string(), "-0.500000");
    }

    #[test]
    fn literals_convert_to_port_types() {
        assert_eq!(u64::parse_port("250").unwrap(), 250);
        assert!(u64::parse_port("-1").is_err());
        assert_eq!(i64::parse_port("0x1F").unwrap(), 31);
        assert_eq!(Vec::<i32>::parse_port("1;2;3").unwrap(), vec![1, 2, 3]);
        let pose = Pose::parse_port("1;2;3").unwrap();
        assert_eq!(pose.position, [1.0, 2.0, 3.0]);
        assert!(
            Pose::parse_port("1;2")
                .unwrap_err()
                .contains("expected 3 or 7")
        );
        assert_eq!(parse_status("SKIPPED").unwrap(), NodeStatus::Skipped);
    }

    #[test]
    fn json_export_keeps_kinds() {
        assert_eq!(Value::Bool(true).to_json(), serde_json::json!(true));
        assert_eq!(Value::Int(4).to_json(), serde_json::json!(4));
        assert_eq!(Value::str("a").to_json(), serde_json::json!("a"));
    }
}
