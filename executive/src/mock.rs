//! Substitution rules for testing trees without a robot, in BehaviorTree.CPP's JSON format:
//!
//! ```json
//! { "TestNodeConfigs": { "NavOk": { "return_status": "SUCCESS", "async_delay": 500,
//!                                   "post_script": "arrived := true" } },
//!   "SubstitutionRules": { "Approach*": "NavOk", "PickObject": "AlwaysSuccess" } }
//! ```
//!
//! A rule maps a node path pattern (`*` any text, `?` one character) to a test node
//! configuration or to another registered ID. Exact paths win over patterns; patterns are
//! tried in sorted order. Control and decorator nodes are never substituted.

use std::path::Path;
use std::sync::Arc;
use std::time::Duration;

use interfaces::NodeStatus;
use serde::Deserialize;

use crate::blackboard::ScopeId;
use crate::model::NodeKind;
use crate::nodes::Behavior;
use crate::script::Script;
use crate::tree::Tree;
use crate::value::parse_status;
use crate::xml::build::Builder;
use crate::xml::document::Element;

/// A test node's behaviour (`TestNodeConfigs` entry).
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TestNodeConfig {
    /// `SUCCESS`, `FAILURE` or `SKIPPED` (default `SUCCESS`).
    #[serde(default = "default_status")]
    pub return_status: String,
    /// RUNNING for this long on the tree's clock before completing, ms.
    #[serde(default)]
    pub async_delay: u64,
    /// Script run when it returns SUCCESS.
    #[serde(default)]
    pub success_script: Option<String>,
    /// Script run when it returns FAILURE.
    #[serde(default)]
    pub failure_script: Option<String>,
    /// Script run whenever it completes.
    #[serde(default)]
    pub post_script: Option<String>,
}

fn default_status() -> String {
    "SUCCESS".to_string()
}

/// What a rule substitutes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Substitution {
    /// A test node.
    Test(Arc<TestNodeConfig>),
    /// Another registered node ID, with the same attributes.
    Id(String),
}

/// Parsed substitution rules.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SubstitutionRules {
    rules: Vec<(String, Substitution)>,
}

/// Rules that cannot be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MockError {
    /// Not readable.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// Not valid JSON or not of the expected shape.
    #[error("{origin}:{line}:{column}: {message}")]
    Json {
        /// The file.
        origin: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// A field that is not valid.
    #[error("{origin}: {field}: {message}")]
    Field {
        /// The file.
        origin: String,
        /// The JSON path of the field.
        field: String,
        /// What would be valid.
        message: String,
    },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RulesFile {
    #[serde(rename = "TestNodeConfigs", default)]
    configs: std::collections::BTreeMap<String, TestNodeConfig>,
    #[serde(rename = "SubstitutionRules", default)]
    rules: std::collections::BTreeMap<String, RuleValue>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum RuleValue {
    Name(String),
    Inline(TestNodeConfig),
}

impl SubstitutionRules {
    /// Reads rules from a JSON file.
    pub fn from_file(path: &Path) -> Result<Self, MockError> {
        let text = std::fs::read_to_string(path).map_err(|source| MockError::Read {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_json(&text, &path.display().to_string())
    }

    /// Reads rules from JSON text; `origin` names it in errors.
    pub fn from_json(text: &str, origin: &str) -> Result<Self, MockError> {
        let file: RulesFile = serde_json::from_str(text).map_err(|e| MockError::Json {
            origin: origin.to_string(),
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        })?;
        let field_err = |field: String, message: String| MockError::Field {
            origin: origin.to_string(),
            field,
            message,
        };
        for (name, c) in &file.configs {
            check_status(&c.return_status)
                .map_err(|m| field_err(format!("TestNodeConfigs.{name}.return_status"), m))?;
        }
        let mut rules = Vec::new();
        for (pattern, value) in file.rules {
            let sub = match value {
                RuleValue::Name(n) => match file.configs.get(&n) {
                    Some(c) => Substitution::Test(Arc::new(c.clone())),
                    None => Substitution::Id(n),
                },
                RuleValue::Inline(c) => {
                    check_status(&c.return_status).map_err(|m| {
                        field_err(format!("SubstitutionRules.{pattern}.return_status"), m)
                    })?;
                    Substitution::Test(Arc::new(c))
                }
            };
            rules.push((pattern, sub));
        }
        Ok(Self { rules })
    }

    /// The substitution for the node at `path`.
    pub fn lookup(&self, path: &str) -> Option<&Substitution> {
        let exact = self.rules.iter().find(|(p, _)| p == path);
        exact
            .or_else(|| {
                self.rules
                    .iter()
                    .find(|(p, _)| glob_match(p.as_bytes(), path.as_bytes()))
            })
            .map(|(_, s)| s)
    }
}

fn check_status(s: &str) -> Result<NodeStatus, String> {
    match parse_status(s)? {
        NodeStatus::Running | NodeStatus::Idle => Err(format!(
            "`{s}` is not a final status (valid: SUCCESS, FAILURE, SKIPPED)"
        )),
        ok => Ok(ok),
    }
}

/// `*` matches any text, `?` one character.
///
/// One pass with a single backtracking point (the latest `*`): at most
/// `pattern.len() × text.len()` steps, where trying every split of every `*` grows
/// exponentially with the number of stars.
fn glob_match(pattern: &[u8], text: &[u8]) -> bool {
    let (mut p, mut t) = (0, 0);
    // The latest `*` seen and the text position it is currently matched up to.
    let mut star: Option<(usize, usize)> = None;
    while t < text.len() {
        match pattern.get(p) {
            Some(b'*') => {
                star = Some((p, t));
                p += 1;
            }
            Some(&c) if c == b'?' || c == text[t] => {
                p += 1;
                t += 1;
            }
            _ => match star {
                // Let the latest `*` take one more character and retry after it.
                Some((star_p, star_t)) => {
                    p = star_p + 1;
                    t = star_t + 1;
                    star = Some((star_p, star_t + 1));
                }
                None => return false,
            },
        }
    }
    pattern[p..].iter().all(|&c| c == b'*')
}

/// A test node in the tree.
#[derive(Debug)]
pub(crate) struct TestLeaf {
    pub status: NodeStatus,
    pub delay: Duration,
    pub success_script: Option<Script>,
    pub failure_script: Option<Script>,
    pub post_script: Option<Script>,
    pub deadline: Option<Duration>,
}

impl Builder<'_> {
    /// Builds the test node substituted for `elem`.
    pub(crate) fn build_test_leaf(
        &mut self,
        elem: &Element,
        id: &str,
        config: &TestNodeConfig,
        scope: ScopeId,
        path: &Arc<str>,
        parent: Option<u32>,
    ) -> u32 {
        let what = format!("the substitution script for `{path}`");
        let mut compile = |s: &Option<String>| {
            s.as_ref()
                .and_then(|t| self.compile(t, elem.loc, scope, &what))
        };
        let leaf = TestLeaf {
            status: check_status(&config.return_status).unwrap_or(NodeStatus::Success),
            delay: Duration::from_millis(config.async_delay),
            success_script: compile(&config.success_script),
            failure_script: compile(&config.failure_script),
            post_script: compile(&config.post_script),
            deadline: None,
        };
        let name = elem
            .attr("name")
            .map_or(id, |a| a.value.as_str())
            .to_string();
        let info = crate::tree::NodeInfo {
            parent,
            name,
            id: id.to_string(),
            kind: NodeKind::Action,
            path: Arc::clone(path),
            ports: elem
                .attrs
                .iter()
                .map(|a| (a.name.clone(), a.value.clone()))
                .collect(),
        };
        self.nodes.push(crate::tree::Node {
            behavior: Behavior::Test(Box::new(leaf)),
            status: NodeStatus::Idle,
            first_child: 0,
            child_count: 0,
            scripts: None,
            reason: None,
            failed_child: crate::tree::NO_NODE,
            stats: crate::tree::NodeStats::default(),
        });
        self.info.push(info);
        (self.nodes.len() - 1) as u32
    }
}

impl Tree {
    /// A test node: RUNNING for `async_delay`, then its scripts and its status.
    pub(crate) fn tick_test_leaf(&mut self, id: u32) -> NodeStatus {
        let now = self.now;
        let Behavior::Test(t) = &mut self.nodes[id as usize].behavior else {
            unreachable!("node is not a test node")
        };
        if t.deadline.is_none() && !t.delay.is_zero() {
            self.fire_guards();
            if !self.cleanups.is_empty() {
                return NodeStatus::Running;
            }
        }
        let Behavior::Test(t) = &mut self.nodes[id as usize].behavior else {
            unreachable!("node is not a test node")
        };
        let deadline = *t.deadline.get_or_insert(now.saturating_add(t.delay));
        if now < deadline {
            self.wake_at(deadline);
            return NodeStatus::Running;
        }
        t.deadline = None;
        let status = t.status;
        let scripts = [
            if status == NodeStatus::Success {
                t.success_script.as_ref()
            } else {
                None
            },
            if status == NodeStatus::Failure {
                t.failure_script.as_ref()
            } else {
                None
            },
            t.post_script.as_ref(),
        ];
        let mut error = None;
        for s in scripts.into_iter().flatten() {
            if let Err(e) = self.board.run_script(s) {
                error = Some(e);
                break;
            }
        }
        if let Some(e) = error {
            self.fail_with(id, &format!("substitution script error: {e}"));
            return NodeStatus::Failure;
        }
        if status == NodeStatus::Failure {
            self.fail_with(id, "substituted test node returned FAILURE");
        }
        status
    }

    /// Halting a test node: its delay starts again on its next tick.
    pub(crate) fn halt_test_leaf(&mut self, id: u32) {
        if let Behavior::Test(t) = &mut self.nodes[id as usize].behavior {
            t.deadline = None;
        }
        self.reset_children(id);
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn rules_map_patterns_to_configs_or_ids() {
        let rules = SubstitutionRules::from_json(
            r#"{"TestNodeConfigs": {"Ok": {"return_status": "SUCCESS", "async_delay": 100}},
                "SubstitutionRules": {"Pick*": "Ok", "Sub/Place": "AlwaysFailure"}}"#,
            "rules.json",
        )
        .unwrap();
        assert!(
            matches!(rules.lookup("PickObject"), Some(Substitution::Test(c)) if c.async_delay == 100)
        );
        assert_eq!(
            rules.lookup("Sub/Place"),
            Some(&Substitution::Id("AlwaysFailure".into()))
        );
        assert_eq!(rules.lookup("Other"), None);
    }

    #[test]
    fn bad_rules_name_the_field() {
        let e = SubstitutionRules::from_json(
            r#"{"TestNodeConfigs": {"X": {"return_status": "DONE"}}}"#,
            "r.json",
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("TestNodeConfigs.X.return_status"),
            "{e}"
        );
        let e = SubstitutionRules::from_json("{\n  \"Bogus\": 1\n}", "r.json").unwrap_err();
        assert!(e.to_string().starts_with("r.json:2:"), "{e}");
    }

    /// The recursive matcher `glob_match` replaced: every split of every `*` is tried.
    fn glob_reference(pattern: &[u8], text: &[u8]) -> bool {
        match (pattern.first(), text.first()) {
            (None, None) => true,
            (Some(b'*'), _) => {
                glob_reference(&pattern[1..], text)
                    || (!text.is_empty() && glob_reference(pattern, &text[1..]))
            }
            (Some(b'?'), Some(_)) => glob_reference(&pattern[1..], &text[1..]),
            (Some(p), Some(t)) if p == t => glob_reference(&pattern[1..], &text[1..]),
            _ => false,
        }
    }

    #[test]
    fn globs_match_as_before() {
        let cases = [
            ("*", ""),
            ("*", "abc"),
            ("a*c", "abbbc"),
            ("a*c", "abbb"),
            ("?b*", "ab"),
            ("?b*", "b"),
            ("*/Pick*", "Main/Sub/PickUp"),
            ("**a", "bba"),
            ("a*b*c", "aXbYbc"),
            ("a*b*c", "acb"),
            ("", ""),
            ("", "a"),
        ];
        for (p, t) in cases {
            assert_eq!(
                glob_match(p.as_bytes(), t.as_bytes()),
                glob_reference(p.as_bytes(), t.as_bytes()),
                "{p} on {t}"
            );
        }
    }

    /// Regression: 8 rules like `*a*a*a*a*a*a*a*a*b` against a long path took over 20 s (the
    /// recursive matcher tries every split of every star).
    #[test]
    fn many_stars_match_in_linear_time() {
        let pattern = "*a".repeat(12) + "*b";
        let text = "a".repeat(200);
        let started = std::time::Instant::now();
        for _ in 0..8 {
            assert!(!glob_match(pattern.as_bytes(), text.as_bytes()));
        }
        assert!(
            started.elapsed() < std::time::Duration::from_millis(500),
            "{:?}",
            started.elapsed()
        );
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(
            interfaces::fuzz::cases(256)
        ))]
        #[test]
        fn fuzz_globs_agree_with_the_reference(p in "[ab?*]{0,8}", t in "[ab]{0,10}") {
            proptest::prop_assert_eq!(
                glob_match(p.as_bytes(), t.as_bytes()),
                glob_reference(p.as_bytes(), t.as_bytes())
            );
        }
    }
}
