//! The initial root blackboard of `mantis exec`: `--blackboard-in FILE.json` (an object of
//! key to value), then each `--set KEY=VALUE` over it; the same from the `blackboard` and
//! `set` fields of an execution server's load request.
//!
//! Values are typed as JSON types them: `3` an integer, `0.5` a double, `true` a boolean,
//! `"007"` a string, `[1, 2]` a list, an object its JSON text (for ports of serde types);
//! a `--set` value that is not JSON (`cup`, `0.4;0;0.8`) is the string as written.

use std::path::Path;

use executive::{Tree, Value};

/// Entries to write before the first tick, each with where it came from (for errors).
#[derive(Debug, Default, Clone)]
pub struct InitialBlackboard {
    entries: Vec<(String, Value, String)>,
}

impl InitialBlackboard {
    /// Reads `--blackboard-in` (if any), then the `--set` arguments in order.
    pub fn from_args(sets: &[String], file: Option<&Path>) -> Result<Self, String> {
        let mut board = Self::default();
        if let Some(path) = file {
            board.read_file(path)?;
        }
        for arg in sets {
            let (key, value) = parse_set(arg)?;
            board.entries.push((key, value, format!("--set {arg}")));
        }
        Ok(board)
    }

    /// The entries of an execution server's load request: `entries` (key to JSON value, as
    /// in `--blackboard-in`), then each `KEY=VALUE` of `sets` (as `--set`).
    pub fn from_request<'a>(
        entries: impl IntoIterator<Item = (&'a String, &'a serde_json::Value)>,
        sets: &[String],
    ) -> Result<Self, String> {
        let mut board = Self::default();
        for (key, json) in entries {
            check_key(key).map_err(|e| format!("blackboard: {e}"))?;
            let value =
                Value::from_json(json).map_err(|e| format!("blackboard: key `{key}`: {e}"))?;
            board
                .entries
                .push((key.clone(), value, "blackboard".to_string()));
        }
        for arg in sets {
            let (key, value) = parse_set(arg)?;
            board.entries.push((key, value, format!("set {arg}")));
        }
        Ok(board)
    }

    fn read_file(&mut self, path: &Path) -> Result<(), String> {
        let shown = path.display();
        for (key, json) in &read_json_object(path)? {
            check_key(key).map_err(|e| format!("--blackboard-in {shown}: {e}"))?;
            let value = Value::from_json(json)
                .map_err(|e| format!("--blackboard-in {shown}: key `{key}`: {e}"))?;
            self.entries
                .push((key.clone(), value, format!("--blackboard-in {shown}")));
        }
        Ok(())
    }

    /// Writes the entries into the tree's root blackboard; refuses a key the tree does not use.
    pub fn apply(&self, tree: &mut Tree) -> Result<(), String> {
        for (key, value, origin) in &self.entries {
            tree.set_root_entry(key, value.clone())
                .map_err(|e| format!("{origin}: {e}"))?;
        }
        Ok(())
    }
}

/// The JSON object of key to value in the `--blackboard-in` file `path`.
///
/// # Errors
/// The file cannot be read, is not JSON (with its line and column), or is not an object.
pub fn read_json_object(path: &Path) -> Result<serde_json::Map<String, serde_json::Value>, String> {
    let shown = path.display();
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("--blackboard-in {shown}: cannot read it: {e}"))?;
    let json: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
        format!(
            "--blackboard-in {shown}:{}:{}: not JSON: {e}",
            e.line(),
            e.column()
        )
    })?;
    match json {
        serde_json::Value::Object(map) => Ok(map),
        other => Err(format!(
            "--blackboard-in {shown}: expected a JSON object of key to value, like {{\"count\": 3}}; found {}",
            json_kind(&other)
        )),
    }
}

/// `KEY=VALUE`: the key, and the value typed as JSON when it is JSON, else the text.
fn parse_set(arg: &str) -> Result<(String, Value), String> {
    let Some((key, text)) = arg.split_once('=') else {
        return Err(format!(
            "--set {arg}: expected KEY=VALUE, like `--set count=3` or `--set object=cup`"
        ));
    };
    let key = key.trim();
    check_key(key).map_err(|e| format!("--set {arg}: {e}"))?;
    let value = match serde_json::from_str::<serde_json::Value>(text) {
        Ok(json) => Value::from_json(&json).map_err(|e| format!("--set {arg}: {e}"))?,
        Err(_) => Value::str(text),
    };
    Ok((key.to_string(), value))
}

/// A root entry's key: not empty, no `{}`, no spaces (`count`, not `{count}`).
fn check_key(key: &str) -> Result<(), String> {
    if key.is_empty() {
        return Err("the key is empty".to_string());
    }
    if key.contains(['{', '}']) || key.contains(char::is_whitespace) {
        return Err(format!(
            "`{key}` is not an entry key; write the name alone, like `count` for `{{count}}`"
        ));
    }
    Ok(())
}

fn json_kind(json: &serde_json::Value) -> &'static str {
    match json {
        serde_json::Value::Null => "null",
        serde_json::Value::Bool(_) => "a boolean",
        serde_json::Value::Number(_) => "a number",
        serde_json::Value::String(_) => "a string",
        serde_json::Value::Array(_) => "an array",
        serde_json::Value::Object(_) => "an object",
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn set_values_are_typed_as_json_else_kept_as_text() {
        let cases = [
            ("n=3", "int", "3"),
            ("speed=0.5", "double", "0.500000"),
            ("go=true", "bool", "1"),
            ("id=\"007\"", "string", "007"),
            ("object=cup", "string", "cup"),
            ("pose=0.4;0;0.8", "string", "0.4;0;0.8"),
            ("list=[1,2]", "list", "1;2"),
            ("eq=a=b", "string", "a=b"),
        ];
        for (arg, type_name, text) in cases {
            let (_, v) = parse_set(arg).unwrap();
            assert_eq!(
                (v.type_name(), v.to_bt_string().as_str()),
                (type_name, text),
                "{arg}"
            );
        }
    }

    #[test]
    fn bad_set_arguments_say_what_would_be_valid() {
        let err = parse_set("count").unwrap_err();
        assert!(err.contains("expected KEY=VALUE"), "{err}");
        let err = parse_set("{count}=3").unwrap_err();
        assert!(err.contains("write the name alone"), "{err}");
        let err = parse_set("=3").unwrap_err();
        assert!(err.contains("the key is empty"), "{err}");
        let err = parse_set("x=null").unwrap_err();
        assert!(err.contains("null is no value"), "{err}");
    }
}
