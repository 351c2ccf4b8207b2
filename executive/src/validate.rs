//! Problems found while loading: each with file, line and column, all reported at once.

use std::fmt;

/// One problem in a tree file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    /// The file (as given, or `<string>`).
    pub file: String,
    /// 1-based line.
    pub line: u32,
    /// 1-based column.
    pub column: u32,
    /// What is wrong and what would be valid.
    pub message: String,
    /// The node ID the registry lacks, when that is the problem (a node a remote process
    /// may still announce).
    pub unknown_node: Option<String>,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: {}",
            self.file, self.line, self.column, self.message
        )
    }
}

/// A tree that could not be loaded: every problem found, in file order.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct LoadError {
    /// The problems.
    pub diagnostics: Vec<Diagnostic>,
}

impl LoadError {
    /// Whether every problem is a node ID the registry lacks: the tree would load once those
    /// nodes are registered (by remote leaves announced later, say). Any other problem, a
    /// syntax error or a bad port, does not go away by waiting.
    pub fn awaits_nodes(&self) -> bool {
        !self.diagnostics.is_empty() && self.diagnostics.iter().all(|d| d.unknown_node.is_some())
    }
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.diagnostics.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{d}")?;
        }
        Ok(())
    }
}

/// Edit distance between two names.
fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut row = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let cost = usize::from(!ca.eq_ignore_ascii_case(cb));
            row[j + 1] = (prev[j] + cost).min(prev[j + 1] + 1).min(row[j] + 1);
        }
        prev = row;
    }
    prev[b.len()]
}

/// Up to three known names close to `name`, nearest first.
pub(crate) fn nearest<'a>(name: &str, known: impl IntoIterator<Item = &'a str>) -> Vec<&'a str> {
    // Names longer than any real ID get no hint: the edit distance costs their product.
    const LONGEST: usize = 128;
    if name.len() > LONGEST {
        return Vec::new();
    }
    let limit = (name.chars().count() / 3).max(2);
    let lower = name.to_lowercase();
    let mut scored: Vec<(usize, &str)> = known
        .into_iter()
        .filter(|k| k.len() <= LONGEST)
        .map(|k| (levenshtein(name, k), k))
        .filter(|(d, k)| *d <= limit || k.to_lowercase().contains(&lower))
        .collect();
    scored.sort();
    scored.into_iter().take(3).map(|(_, k)| k).collect()
}

/// ` (did you mean `A`, `B`?)` or nothing.
pub(crate) fn did_you_mean(candidates: &[&str]) -> String {
    if candidates.is_empty() {
        return String::new();
    }
    let list: Vec<String> = candidates.iter().map(|c| format!("`{c}`")).collect();
    format!("; did you mean {}?", list.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_names_are_suggested() {
        let known = ["Sequence", "Fallback", "ReactiveSequence", "Parallel"];
        assert_eq!(nearest("Sequense", known), vec!["Sequence"]);
        assert_eq!(nearest("Paralel", known), vec!["Parallel"]);
        assert!(nearest("Xyzzy", known).is_empty());
    }
}
