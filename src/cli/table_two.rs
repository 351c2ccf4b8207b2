//! `mantis run` on a scenario with a `[trials]` table: the seed paper's Table II with the full
//! system. Each object of the table is tried alone on its support, turned evenly through the
//! yaw range, through the simulated robot, perception, the planner and the grasp primitives;
//! a trial succeeds when the robot ends holding the object. Prints, per object, the first
//! attempts' successes per grasp type (the paper counts first attempts) and beside them the
//! trials that ended holding the object after retries.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use interfaces::GraspKind;
use serde::Serialize;

/// The paper's Table II: (object, side successes / trials, top successes / trials).
const PAPER: [(&str, [u32; 4]); 8] = [
    ("filter_box", [10, 10, 0, 0]),
    ("tea_box", [1, 1, 9, 9]),
    ("banana", [0, 0, 10, 10]),
    ("cup", [10, 10, 0, 0]),
    ("chewing_gums", [0, 0, 10, 10]),
    ("tissues", [0, 0, 9, 10]),
    ("cloth", [3, 3, 7, 7]),
    ("pen", [0, 0, 10, 10]),
];

/// One trial's result.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialResult {
    /// The object.
    pub object: String,
    /// Its yaw, degrees.
    pub yaw_deg: f64,
    /// The kind of the last grasp executed, if any.
    pub kind: Option<GraspKind>,
    /// The first grasp attempt (not halted by the tree): its kind, whether it held and why
    /// not.
    pub first_attempt: Option<(GraspKind, bool, Option<String>)>,
    /// The robot holds the object at the end.
    pub success: bool,
    /// Why not.
    pub reason: Option<String>,
}

/// Counts per object: `[side first-attempt ok, side first attempts, top first-attempt ok,
/// top first attempts, no grasp, held after retries]`.
fn table(trials: &[TrialResult]) -> BTreeMap<String, [u32; 6]> {
    let mut t: BTreeMap<String, [u32; 6]> = BTreeMap::new();
    for trial in trials {
        let row = t.entry(trial.object.clone()).or_default();
        match trial.first_attempt {
            Some((GraspKind::Side, ok, _)) => {
                row[0] += u32::from(ok);
                row[1] += 1;
            }
            Some((GraspKind::Top, ok, _)) => {
                row[2] += u32::from(ok);
                row[3] += 1;
            }
            None => row[4] += 1,
        }
        row[5] += u32::from(trial.success);
    }
    t
}

/// Trials whose first grasp attempt held.
fn first_attempt_successes(trials: &[TrialResult]) -> usize {
    trials
        .iter()
        .filter(|t| t.first_attempt.as_ref().is_some_and(|(_, ok, _)| *ok))
        .count()
}

/// The table as text, with the paper's figures beside it.
pub fn to_text(trials: &[TrialResult], order: &[String]) -> String {
    let t = table(trials);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "\n{:<14} {:>10} {:>10} {:>9} {:>8}   paper: side   top",
        "object", "side 1st", "top 1st", "no grasp", "retries"
    );
    for name in order {
        let row = t.get(name).copied().unwrap_or_default();
        let paper = PAPER
            .iter()
            .find(|(n, _)| *n == name.as_str())
            .map(|(_, p)| *p);
        let paper = paper.map_or(String::new(), |p| {
            format!("{:>2} / {:<2} {:>2} / {:<2}", p[0], p[1], p[2], p[3])
        });
        let _ = writeln!(
            out,
            "{name:<14} {:>5} / {:<3} {:>4} / {:<3} {:>9} {:>4} / {:<3}  {paper}",
            row[0],
            row[1],
            row[2],
            row[3],
            row[4],
            row[5],
            row[1] + row[3] + row[4]
        );
    }
    let ok = trials.iter().filter(|t| t.success).count();
    let _ = writeln!(
        out,
        "\n{} of {} first grasp attempts held (the paper: 79 of 80); {ok} of {} trials held after retries",
        first_attempt_successes(trials),
        trials.len(),
        trials.len()
    );
    for t in trials.iter().filter(|t| !t.success) {
        let reason = t.reason.as_deref().unwrap_or("no reason given");
        let _ = writeln!(out, "  failed: {} at {:.0}°: {reason}", t.object, t.yaw_deg);
    }
    out
}

/// `mantis run` on a trials scenario with `--json`: the table and every trial (fields in
/// docs/json-outputs.md).
#[derive(Debug, Serialize)]
pub struct TableTwoOutput<'a> {
    /// The scenario's name.
    pub scenario: &'a str,
    /// The seed of the world.
    pub seed: u64,
    /// At least the scenario's `min_successes` trials succeeded.
    pub success: bool,
    /// Trials that ended holding the object.
    pub successes: usize,
    /// Trials run.
    pub trials: usize,
    /// Trials whose first grasp attempt held.
    pub first_attempt_successes: usize,
    /// One row per object.
    pub table: Vec<TableRow>,
    /// Every trial.
    pub runs: Vec<TrialOutput<'a>>,
}

/// The row of one object.
#[derive(Debug, Serialize)]
pub struct TableRow {
    /// The object.
    pub object: String,
    /// First attempts by side grasp and how many held.
    pub side: SuccessCount,
    /// First attempts by top grasp and how many held.
    pub top: SuccessCount,
    /// Trials without a grasp attempt.
    pub no_grasp: u32,
    /// Trials that ended holding it.
    pub held_after_retry: u32,
}

/// Successes out of trials.
#[derive(Debug, Serialize)]
pub struct SuccessCount {
    /// Trials that succeeded.
    pub success: u32,
    /// Trials.
    pub trials: u32,
}

/// One trial.
#[derive(Debug, Serialize)]
pub struct TrialOutput<'a> {
    /// The object.
    pub object: &'a str,
    /// Its orientation, degrees.
    pub yaw_deg: f64,
    /// The grasp type of the last attempt.
    pub kind: Option<&'static str>,
    /// The first attempt.
    pub first_attempt: Option<FirstAttempt<'a>>,
    /// It ended holding the object.
    pub success: bool,
    /// Why not.
    pub reason: Option<&'a str>,
}

/// The first grasp attempt of a trial.
#[derive(Debug, Serialize)]
pub struct FirstAttempt<'a> {
    /// `side` or `top`.
    pub kind: &'static str,
    /// It held.
    pub success: bool,
    /// Why it did not (the primitive's error), else null.
    pub reason: Option<&'a str>,
}

/// The trials as JSON output.
pub fn output<'a>(
    name: &'a str,
    seed: u64,
    trials: &'a [TrialResult],
    min_successes: u32,
) -> TableTwoOutput<'a> {
    let ok = trials.iter().filter(|t| t.success).count();
    let table = table(trials)
        .into_iter()
        .map(|(object, r)| TableRow {
            object,
            side: SuccessCount {
                success: r[0],
                trials: r[1],
            },
            top: SuccessCount {
                success: r[2],
                trials: r[3],
            },
            no_grasp: r[4],
            held_after_retry: r[5],
        })
        .collect();
    let runs = trials
        .iter()
        .map(|t| TrialOutput {
            object: &t.object,
            yaw_deg: t.yaw_deg,
            kind: t.kind.map(GraspKind::as_str),
            first_attempt: t.first_attempt.as_ref().map(|(k, ok, why)| FirstAttempt {
                kind: k.as_str(),
                success: *ok,
                reason: why.as_deref(),
            }),
            success: t.success,
            reason: t.reason.as_deref(),
        })
        .collect();
    TableTwoOutput {
        scenario: name,
        seed,
        success: ok >= min_successes as usize,
        successes: ok,
        trials: trials.len(),
        first_attempt_successes: first_attempt_successes(trials),
        table,
        runs,
    }
}
