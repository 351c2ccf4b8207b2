//! Scenario files: parsing (TOML, unknown fields rejected) and value checks.
//!
//! [`Scenario::load`] reads a file, [`Scenario::parse`] a string. A syntax or type error
//! names the file, line and column as the TOML parser reports them; a bad value names the
//! field path (`object[2].mass_kg`, or the entry's name) and its line where it can be found.

mod file_read;
mod meshes;
mod schema;
mod validate;

use std::path::{Path, PathBuf};

/// The largest scenario file read, bytes.
pub const MAX_FILE_BYTES: u64 = 4 * 1024 * 1024;

pub(crate) use meshes::convex_part;
pub use meshes::{
    MAX_CONVEX_PARTS, MAX_HULL_POINTS, MAX_MESH_FILE_BYTES, MAX_MESH_VERTICES, MeshError, Meshes,
    ObjectMesh,
};
pub use schema::{
    AnswerSpec, ContainerKind, ContainerShapeSpec, ContainerSpec, DEFAULT_FRICTION, DoorSpec,
    FurnitureKind, FurnitureSpec, ObjectSpec, OperatorSpec, OperatorWhen, PenaltySpec,
    PlacementSpec, Pose2Spec, PredicateSpec, RoomSpec, ScenarioFile, ScoreItemSpec, ShapeSpec,
    SimSettings, TrialsSpec, WallSide,
};

/// A scenario that could not be loaded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario {}: {message}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's message.
        message: String,
    },
    /// The TOML is malformed, a field is unknown or has the wrong type.
    #[error("{}:{line}:{column}: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        column: usize,
        /// The parser's message.
        message: String,
    },
    /// Fields have values that cannot be used: every part of the file with a bad value, each
    /// on a line of its own.
    #[error("{}", values.iter().map(|v| format!("{}{v}", path.display())).collect::<Vec<_>>().join("\n"))]
    Values {
        /// The file.
        path: PathBuf,
        /// The bad values, at least one: the first of each part of the file (the header, each
        /// room, piece of furniture, container and object, the people, the operator, the
        /// score, the trials), in that order.
        values: Vec<BadValue>,
    },
    /// An object's mesh file is missing, malformed or out of bounds.
    #[error("{}{}: `{field}` = {file:?}: {error}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    Mesh {
        /// The scenario file.
        path: PathBuf,
        /// Line of the object's `shape` (or its entry), when it could be found.
        line: Option<usize>,
        /// The field, e.g. `object[cup].shape.mesh.file`.
        field: String,
        /// The file as the scenario names it.
        file: String,
        /// What is wrong with the mesh (its file, the line in it, what would be valid).
        error: Box<MeshError>,
    },
}

/// One field with a value that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: `{field}` is {value}; expected {valid}", line.map(|l| format!(":{l}")).unwrap_or_default())]
pub struct BadValue {
    /// Line of the entry, when it could be found.
    pub line: Option<usize>,
    /// Field path, e.g. `object[cup].mass_kg`.
    pub field: String,
    /// The value found.
    pub value: String,
    /// What would be valid.
    pub valid: String,
}

/// A parsed and checked scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The file's contents.
    pub file: ScenarioFile,
    /// Where it came from (`<string>` when parsed from text).
    pub path: PathBuf,
    /// The meshes of its objects with `mesh` shapes, read relative to `path`'s directory (the
    /// current directory for text).
    pub meshes: Meshes,
}

impl Scenario {
    /// Reads and checks a scenario file: a regular file of at most 4 MiB (`MAX_FILE_BYTES`).
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let read_error = |message: String| ScenarioError::Read {
            path: path.to_owned(),
            message,
        };
        let bytes =
            file_read::read_bounded(path, MAX_FILE_BYTES, "scenario file").map_err(read_error)?;
        let text = String::from_utf8(bytes)
            .map_err(|e| read_error(format!("not UTF-8 text ({e}); a scenario is TOML")))?;
        Self::parse_named(&text, path)
    }

    /// Parses and checks scenario text; mesh files resolve against the current directory.
    pub fn parse(text: &str) -> Result<Scenario, ScenarioError> {
        Self::parse_named(text, Path::new("<string>"))
    }

    /// Parses and checks scenario text as if it had been read from `path`: errors name it,
    /// and the tree and mesh files resolve against its directory.
    pub fn parse_as(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
        Self::parse_named(text, path)
    }

    fn parse_named(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
        let file: ScenarioFile = toml::from_str(text).map_err(|e| {
            let (line, column) = e
                .span()
                .map(|s| line_column(text, s.start))
                .unwrap_or((0, 0));
            ScenarioError::Parse {
                path: path.to_owned(),
                line,
                column,
                message: e.message().trim().to_owned(),
            }
        })?;
        let values: Vec<BadValue> = validate::check(&file)
            .into_iter()
            .map(|e| BadValue {
                line: e
                    .entry
                    .as_deref()
                    .and_then(|name| line_of_name(text, name))
                    .or_else(|| line_of_indexed_field(text, &e.field)),
                field: e.field,
                value: e.value,
                valid: e.valid,
            })
            .collect();
        if !values.is_empty() {
            return Err(ScenarioError::Values {
                path: path.to_owned(),
                values,
            });
        }
        let dir = path.parent().unwrap_or(Path::new("."));
        let meshes = meshes::load_all(&file, dir).map_err(|e| ScenarioError::Mesh {
            path: path.to_owned(),
            line: line_of_key(text, &e.object, "shape").or_else(|| line_of_name(text, &e.object)),
            field: e.field,
            file: e.file,
            error: Box::new(e.error),
        })?;
        Ok(Scenario {
            file,
            path: path.to_owned(),
            meshes,
        })
    }

    /// The behavior tree's path, resolved against the scenario file's directory.
    pub fn tree_path(&self) -> PathBuf {
        let dir = self.path.parent().unwrap_or(Path::new("."));
        dir.join(&self.file.scenario.tree)
    }

    /// The trials of a scenario with a `[trials]` table, in order: for each listed object,
    /// `per_object` scenarios with only that object, turned evenly through the yaw range, and
    /// scored on whether the robot holds it (with the table's `arm`, when it names one). Empty for a scenario without trials.
    pub fn trials(&self) -> Vec<Trial> {
        let Some(t) = &self.file.trials else {
            return Vec::new();
        };
        let n = t.per_object.max(1);
        let mut trials = Vec::new();
        for (i, object) in t.objects.iter().enumerate() {
            for k in 0..n {
                let yaw_deg = if n == 1 {
                    t.yaw_deg[0]
                } else {
                    t.yaw_deg[0] + (t.yaw_deg[1] - t.yaw_deg[0]) * f64::from(k) / f64::from(n - 1)
                };
                trials.push(Trial {
                    object: object.clone(),
                    index: k,
                    yaw_deg,
                    seed_offset: (1000 * i as u64).wrapping_add(u64::from(k)),
                    scenario: self.alone(object, yaw_deg, t.arm),
                });
            }
        }
        trials
    }

    /// This scenario with only `object`, at `yaw_deg`, scored on whether the robot holds it;
    /// the objects it stands on or is placed next to (and theirs, in turn) stay where they are.
    fn alone(&self, object: &str, yaw_deg: f64, arm: Option<interfaces::Arm>) -> Scenario {
        let mut s = self.clone();
        s.file.trials = None;
        let mut kept = vec![object.to_owned()];
        let mut next = 0;
        while let Some(name) = kept.get(next).cloned() {
            next += 1;
            let Some(o) = s.file.objects.iter().find(|o| o.name == name) else {
                continue;
            };
            let beside = match &o.placement {
                Some(PlacementSpec::NextTo { object, .. }) => Some(object.clone()),
                _ => None,
            };
            for other in o.on.iter().cloned().chain(beside) {
                if !kept.contains(&other) {
                    kept.push(other);
                }
            }
        }
        s.file.objects.retain(|o| kept.contains(&o.name));
        for o in s.file.objects.iter_mut().filter(|o| o.name == object) {
            o.placement = match o.placement.take() {
                Some(PlacementSpec::Fixed { x_m, y_m, .. }) => {
                    Some(PlacementSpec::Fixed { x_m, y_m, yaw_deg })
                }
                Some(PlacementSpec::Random { x_m, y_m, .. }) => Some(PlacementSpec::Random {
                    x_m,
                    y_m,
                    yaw_deg: [yaw_deg, yaw_deg],
                }),
                Some(PlacementSpec::Anywhere {
                    margin_m, gap_m, ..
                }) => Some(PlacementSpec::Anywhere {
                    margin_m,
                    gap_m,
                    yaw_deg: [yaw_deg, yaw_deg],
                }),
                Some(PlacementSpec::NextTo {
                    object: beside,
                    gap_m,
                    direction_deg,
                    ..
                }) => Some(PlacementSpec::NextTo {
                    object: beside,
                    gap_m,
                    direction_deg,
                    yaw_deg: [yaw_deg, yaw_deg],
                }),
                None => None,
            };
        }
        s.file.score = vec![ScoreItemSpec {
            task: format!("hold the {object}"),
            points: 1,
            predicate: PredicateSpec::HeldByRobot {
                object: object.to_owned(),
                arm,
            },
            if_answer: None,
        }];
        s
    }
}

/// One trial of a scenario's `[trials]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    /// The object tried.
    pub object: String,
    /// The trial's index among the object's trials, from 0.
    pub index: u32,
    /// The object's yaw, degrees.
    pub yaw_deg: f64,
    /// What the trial adds to the run's seed: 1000 × the object's place in the list plus the
    /// trial's index, both from 0 (at most 1000 trials per object), so each trial draws its
    /// own noise and every run of it the same.
    pub seed_offset: u64,
    /// The world of the trial: that object alone (with what it stands on or beside).
    pub scenario: Scenario,
}

/// Line and column (from 1) of a byte offset.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// The line of the entry whose `name = "…"` is `name`.
fn line_of_name(text: &str, name: &str) -> Option<usize> {
    text.lines()
        .position(|l| {
            let t = l.trim();
            t.starts_with("name")
                && t.split_once('=')
                    .is_some_and(|(k, v)| k.trim() == "name" && v.trim().trim_matches('"') == name)
        })
        .map(|i| i + 1)
}

/// The 1-based line of a field of an unnamed entry of an array of tables, `score[4].if_answer`:
/// the line of its key in the fifth `[[score]]` table, else of that table's header; `None`
/// when the field has no index or the file writes the array inline.
fn line_of_indexed_field(text: &str, field: &str) -> Option<usize> {
    let (table, rest) = field.split_once('[')?;
    let (index, rest) = rest.split_once(']')?;
    let index: usize = index.parse().ok()?;
    let header = format!("[[{table}]]");
    let lines: Vec<&str> = text.lines().collect();
    // A header may carry a comment and spaces inside its brackets (`[[ score ]]  # …`).
    let is_header = |l: &str| {
        let code = l.split('#').next().unwrap_or("");
        code.chars()
            .filter(|c| !c.is_whitespace())
            .collect::<String>()
            == header
    };
    let at = lines
        .iter()
        .enumerate()
        .filter(|(_, l)| is_header(l))
        .nth(index)?
        .0;
    let key = rest
        .strip_prefix('.')
        .and_then(|r| r.split(['.', '[']).next())
        .filter(|k| !k.is_empty());
    let end = lines[at + 1..]
        .iter()
        .position(|l| l.trim_start().starts_with('['))
        .map_or(lines.len(), |i| at + 1 + i);
    Some(
        key.and_then(|key| key_in(&lines, at + 1..end, key))
            .unwrap_or(at + 1),
    )
}

/// The 1-based line of `key = …` among `lines[range]`, or of a dotted key under it
/// (`key.box.size_m = …`).
fn key_in(lines: &[&str], range: std::ops::Range<usize>, key: &str) -> Option<usize> {
    range
        .into_iter()
        .find(|&i| {
            lines[i].split_once('=').is_some_and(|(k, _)| {
                k.split('.')
                    .next()
                    .map(|first| first.trim().trim_matches('"'))
                    == Some(key)
            })
        })
        .map(|i| i + 1)
}

/// The 1-based line of `key = …` in the table whose `name` is `name` (after the name or
/// before it, up to the table's header or the next one).
fn line_of_key(text: &str, name: &str, key: &str) -> Option<usize> {
    let lines: Vec<&str> = text.lines().collect();
    let at = line_of_name(text, name)? - 1;
    let is_header = |l: &str| l.trim_start().starts_with('[');
    let start = lines[..at]
        .iter()
        .rposition(|l| is_header(l))
        .map_or(0, |i| i + 1);
    let end = lines[at..]
        .iter()
        .position(|l| is_header(l))
        .map_or(lines.len(), |i| at + i);
    key_in(&lines, start..end, key)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn line_column_counts_from_one() {
        assert_eq!(line_column("ab\ncd", 4), (2, 2));
        assert_eq!(line_of_name("x\n name = \"cup\"\n", "cup"), Some(2));
        let text = "[[object]]\nname = \"a\"\nshape = 1\n[[object]]\nshape = 2\nname = \"b\"\n";
        assert_eq!(line_of_key(text, "a", "shape"), Some(3));
        assert_eq!(line_of_key(text, "b", "shape"), Some(5));
        assert_eq!(line_of_key(text, "b", "mass_kg"), None);
        let text =
            "[[score]]\ntask = \"a\"\n[[score]]\ntask = \"b\"\nif_answer = 1\n[[operator]]\n";
        assert_eq!(line_of_indexed_field(text, "score[1].if_answer"), Some(5));
        assert_eq!(line_of_indexed_field(text, "score[1].points"), Some(3));
        assert_eq!(line_of_indexed_field(text, "score[0]"), Some(1));
        assert_eq!(
            line_of_indexed_field(text, "operator[0].one_of[2]"),
            Some(6)
        );
        assert_eq!(line_of_indexed_field(text, "score[2]"), None);
        assert_eq!(line_of_indexed_field(text, "sim.camera"), None);
        let text = "[[ score ]]  # first\ntask = \"a\"\n[[score]] # second\nif_answer = 1\n";
        assert_eq!(line_of_indexed_field(text, "score[1].if_answer"), Some(4));
        assert_eq!(line_of_indexed_field(text, "score[0].task"), Some(2));
        // Dotted keys name the line of their first part.
        let text = "[[object]]\nname = \"a\"\nshape.box.size_m = [0.1, 0.1]\n";
        assert_eq!(line_of_key(text, "a", "shape"), Some(3));
        assert_eq!(line_of_indexed_field(text, "object[0].shape.box"), Some(3));
    }

    /// A trial keeps what its object stands on or is placed beside, and nothing else.
    #[test]
    fn a_trial_keeps_what_its_object_stands_on_or_beside() {
        let text = r#"
[scenario]
name = "t"
tree = "t.xml"
robot = "cosero"
time_limit_s = 60
start = { x_m = 0.0, y_m = 0.0, yaw_deg = 0 }

[trials]
objects = ["top", "beside", "alone"]
per_object = 2
yaw_deg = [0, 90]
min_successes = 1

[[furniture]]
name = "table"
kind = "table"
center_m = [1.0, 0.0]
size_m = [0.6, 1.2]
height_m = 0.75
colour = [150, 110, 70]

[[object]]
name = "base"
label = "box"
mass_kg = 0.1
colour = [200, 40, 40]
shape = { box = { size_m = [0.12, 0.12, 0.05] } }
on = "table"
placement = { fixed = { x_m = 0.9, y_m = 0.3 } }

[[object]]
name = "top"
label = "box"
mass_kg = 0.1
colour = [200, 40, 40]
shape = { box = { size_m = [0.05, 0.05, 0.05] } }
on = "base"
placement = { anywhere = { margin_m = 0.005 } }

[[object]]
name = "beside"
label = "box"
mass_kg = 0.1
colour = [200, 40, 40]
shape = { box = { size_m = [0.05, 0.05, 0.1] } }
on = "table"
placement = { next_to = { object = "base", gap_m = 0.02 } }

[[object]]
name = "alone"
label = "box"
mass_kg = 0.1
colour = [200, 40, 40]
shape = { box = { size_m = [0.05, 0.05, 0.1] } }
on = "table"
placement = { fixed = { x_m = 0.9, y_m = -0.3 } }
"#;
        let scenario = Scenario::parse(text).unwrap();
        let trials = scenario.trials();
        assert_eq!(trials.len(), 6);
        let names = |t: &Trial| -> Vec<String> {
            t.scenario
                .file
                .objects
                .iter()
                .map(|o| o.name.clone())
                .collect()
        };
        for (t, want) in trials.iter().step_by(2).zip([
            vec!["base", "top"],
            vec!["base", "beside"],
            vec!["alone"],
        ]) {
            assert_eq!(names(t), want, "trial of {}", t.object);
            crate::Simulation::new(&t.scenario, 1).unwrap();
        }
        // Each trial its own seed offset: 1000 per object, 1 per trial.
        let offsets: Vec<u64> = trials.iter().map(|t| t.seed_offset).collect();
        assert_eq!(offsets, [0, 1, 1000, 1001, 2000, 2001]);
    }
}
