//! What `mantis run` says when it is given no scenario: the scenarios it could run, each
//! with its description, from `scenarios/` in the working directory (or, when there is none,
//! the checkout `mantis` was built from).

use std::path::{Path, PathBuf};

/// The `scenarios/` folder to list: the working directory's, else the checkout's.
fn scenarios_dir() -> Option<PathBuf> {
    let here = PathBuf::from("scenarios");
    if here.is_dir() {
        return Some(here);
    }
    let checkout = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    checkout.is_dir().then_some(checkout)
}

/// `(path, description)` of every `.toml` file in `dir`, sorted by path; a file that does
/// not load as a scenario is listed with why.
fn scenarios_in(dir: &Path) -> Vec<(PathBuf, String)> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut paths: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    paths
        .into_iter()
        .map(|p| {
            let about = match sim::Scenario::load(&p) {
                Ok(s) => s.file.scenario.description,
                Err(e) => format!("(does not load: {e})"),
            };
            (p, about)
        })
        .collect()
}

/// The message for `mantis run` without a scenario.
pub fn missing_scenario_message() -> String {
    let mut text =
        String::from("error: `mantis run` needs a scenario file: mantis run SCENARIO.toml");
    let listed = scenarios_dir().map(|d| (scenarios_in(&d), d));
    match listed {
        Some((list, dir)) if !list.is_empty() => {
            text.push_str(&format!("\n\nscenarios in {}/:\n", dir.display()));
            let width = list
                .iter()
                .map(|(p, _)| p.display().to_string().len())
                .max()
                .unwrap_or(0);
            for (path, about) in &list {
                text.push_str(&format!(
                    "  {:<width$}  {about}\n",
                    path.display().to_string()
                ));
            }
            text.push_str("\nfor example: mantis run scenarios/pick_and_place.toml");
        }
        Some((_, dir)) => {
            text.push_str(&format!("\n\n{} holds no .toml scenario", dir.display()));
        }
        None => text.push_str("\n\nno scenarios/ folder here; run it from the checkout"),
    }
    text
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn the_checkouts_scenarios_are_listed_with_their_descriptions() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
        let list = scenarios_in(&dir);
        let names: Vec<String> = list
            .iter()
            .map(|(p, _)| p.file_stem().unwrap().to_string_lossy().into_owned())
            .collect();
        assert!(names.contains(&"pick_and_place".to_owned()), "{names:?}");
        assert!(
            list.iter()
                .all(|(_, about)| !about.is_empty() && !about.starts_with("(does not")),
            "{list:?}"
        );
    }
}
