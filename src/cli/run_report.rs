//! The result of `mantis run`: the score sheet, the times and the grasp attempts, as text and
//! as JSON (`--json`).

use std::fmt::Write as _;

use interfaces::GraspKind;
use serde::Serialize;
use skills::GraspAttempt;

use super::rounding::round;

/// One grasp attempt, with the object the simulator says it was aimed at.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspReport {
    /// The object's name in the scenario.
    pub object: String,
    /// Side or top.
    pub kind: GraspKind,
    /// Whether it held the object.
    pub success: bool,
    /// Why it failed, or where the robot stopped when the tree halted it.
    pub reason: Option<String>,
    /// The tree halted it while it ran (the robot was stopped); not a failure of the grasp.
    pub halted: bool,
}

/// Where each movable body stood in the map, metres.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StartPositions(Vec<(String, [f64; 2])>);

impl StartPositions {
    /// The movable bodies of `world` where they stand now (taken before a run: its start).
    pub fn of(world: &sim::World) -> Self {
        StartPositions(
            world
                .bodies
                .iter()
                .filter(|b| b.is_movable())
                .map(|b| {
                    let c = b.pose.translation;
                    (b.name.clone(), [f64::from(c.x), f64::from(c.y)])
                })
                .collect(),
        )
    }
}

impl GraspReport {
    /// Names the objects of every attempt: a successful one by the simulator's `grasped`
    /// events in order, a failed one by the movable body nearest to the object it was aimed
    /// at (its perceived box centre, not its grasp position), each body where it stood then
    /// as far as the run tells: where it ended if a successful attempt before took it, else
    /// where it stood at the `start`.
    pub fn from_attempts(
        attempts: &[GraspAttempt],
        start: &StartPositions,
        world: &sim::World,
    ) -> Vec<Self> {
        let mut grasped = world
            .events
            .iter()
            .filter(|e| e.kind == "grasped")
            .map(|e| e.subject.clone());
        let end = StartPositions::of(world);
        let mut moved: Vec<String> = Vec::new();
        attempts
            .iter()
            .map(|a| {
                let object = if a.success {
                    let name = grasped
                        .next()
                        .unwrap_or_else(|| nearest_body(start, &moved, &end, a.target_map_m));
                    moved.push(name.clone());
                    name
                } else {
                    nearest_body(start, &moved, &end, a.target_map_m)
                };
                GraspReport {
                    object,
                    kind: a.kind,
                    success: a.success,
                    reason: a.reason.clone(),
                    halted: a.halted,
                }
            })
            .collect()
    }
}

/// The movable body whose centre is nearest to `p` in the horizontal plane: a body in `moved`
/// where it stands at the `end`, any other where it stood at the `start`.
fn nearest_body(
    start: &StartPositions,
    moved: &[String],
    end: &StartPositions,
    p: [f64; 3],
) -> String {
    start
        .0
        .iter()
        .map(|(name, c)| {
            let c = match end
                .0
                .iter()
                .find(|(n, _)| moved.contains(name) && n == name)
            {
                Some((_, at_end)) => *at_end,
                None => *c,
            };
            ((c[0] - p[0]).hypot(c[1] - p[1]), name)
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map_or_else(|| "nothing".to_owned(), |(_, name)| name.clone())
}

/// `mantis run SCENARIO --json`: the run (fields in docs/json-outputs.md).
#[derive(Debug, Serialize)]
pub struct RunOutput<'a> {
    /// The scenario's name.
    pub scenario: &'a str,
    /// The seed of the world.
    pub seed: u64,
    /// The task was achieved.
    pub success: bool,
    /// Why not.
    pub reason: Option<&'a str>,
    /// The score sheet.
    pub score: ScoreOutput<'a>,
    /// Simulated time at the end, seconds.
    pub sim_time_s: f64,
    /// Wall time of the run, seconds.
    pub wall_time_s: f64,
    /// Every grasp attempt.
    pub grasps: Vec<GraspOutput<'a>>,
    /// What happened in the world, in order.
    pub events: Vec<EventOutput<'a>>,
}

/// The score sheet.
#[derive(Debug, Serialize)]
pub struct ScoreOutput<'a> {
    /// Points scored (penalties deducted).
    pub points: i64,
    /// Points possible.
    pub max: i64,
    /// One per task of the sheet.
    pub items: Vec<ScoreItemOutput<'a>>,
    /// One per kind of penalty.
    pub penalties: Vec<PenaltyOutput<'a>>,
}

/// A task of the score sheet.
#[derive(Debug, Serialize)]
pub struct ScoreItemOutput<'a> {
    /// The task.
    pub task: &'a str,
    /// Points scored.
    pub points: i64,
    /// Points possible.
    pub max: i64,
}

/// A kind of penalty.
#[derive(Debug, Serialize)]
pub struct PenaltyOutput<'a> {
    /// What was penalised.
    pub kind: &'a str,
    /// How often.
    pub count: usize,
    /// Points deducted.
    pub points: i64,
}

/// A grasp attempt of `mantis run`.
#[derive(Debug, Serialize)]
pub struct GraspOutput<'a> {
    /// The perceived object's nearest body.
    pub object: &'a str,
    /// `side` or `top`.
    pub kind: &'static str,
    /// It held the object.
    pub success: bool,
    /// The tree halted it while it ran.
    pub halted: bool,
    /// Why it failed or where it was halted.
    pub reason: Option<&'a str>,
}

/// Something that happened in the world.
#[derive(Debug, Serialize)]
pub struct EventOutput<'a> {
    /// Simulated time, seconds.
    pub stamp_s: f64,
    /// `grasped`, `placed`, `dropped`, `collision`, …
    pub kind: &'a str,
    /// The body.
    pub subject: &'a str,
    /// What else is known.
    pub detail: &'a str,
}

/// Everything `mantis run` reports.
#[derive(Debug, Clone, PartialEq)]
pub struct RunReport {
    /// Scenario name.
    pub scenario: String,
    /// The seed used.
    pub seed: u64,
    /// The tree ended in SUCCESS.
    pub success: bool,
    /// Why not.
    pub reason: Option<String>,
    /// The score sheet.
    pub score: sim::ScoreReport,
    /// Simulated time at the end, seconds.
    pub sim_time_s: f64,
    /// Wall time of the run, seconds.
    pub wall_time_s: f64,
    /// Every grasp attempt.
    pub grasps: Vec<GraspReport>,
    /// What happened in the world (grasped, placed, dropped, collisions …), in order.
    pub events: Vec<interfaces::WorldEvent>,
}

impl RunReport {
    /// The JSON output of `mantis run SCENARIO --json`, with penalties and the failed grasps'
    /// reasons.
    pub fn output(&self) -> RunOutput<'_> {
        RunOutput {
            scenario: &self.scenario,
            seed: self.seed,
            success: self.success,
            reason: self.reason.as_deref(),
            score: ScoreOutput {
                points: self.score.points,
                max: self.score.max,
                items: self
                    .score
                    .items
                    .iter()
                    .map(|i| ScoreItemOutput {
                        task: &i.task,
                        points: i.points,
                        max: i.max,
                    })
                    .collect(),
                penalties: self
                    .score
                    .penalties
                    .iter()
                    .map(|p| PenaltyOutput {
                        kind: &p.kind,
                        count: p.count,
                        points: p.points,
                    })
                    .collect(),
            },
            sim_time_s: round(self.sim_time_s, 3),
            wall_time_s: round(self.wall_time_s, 3),
            grasps: self
                .grasps
                .iter()
                .map(|g| GraspOutput {
                    object: &g.object,
                    kind: g.kind.as_str(),
                    success: g.success,
                    halted: g.halted,
                    reason: g.reason.as_deref(),
                })
                .collect(),
            events: self
                .events
                .iter()
                .map(|e| EventOutput {
                    stamp_s: round(e.stamp_s, 3),
                    kind: &e.kind,
                    subject: &e.subject,
                    detail: &e.detail,
                })
                .collect(),
        }
    }

    /// The score sheet as text.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        let verdict = if self.success { "SUCCESS" } else { "FAILURE" };
        let _ = writeln!(out, "\n{} (seed {}): {verdict}", self.scenario, self.seed);
        if let Some(r) = &self.reason {
            let _ = writeln!(out, "  reason: {r}");
        }
        let _ = writeln!(out, "\nscore sheet");
        for i in &self.score.items {
            let _ = writeln!(out, "  {:>4} / {:<4} {}", i.points, i.max, i.task);
        }
        for p in self.score.penalties.iter().filter(|p| p.count > 0) {
            let _ = writeln!(out, "  {:>4}        {} × {}", -p.points, p.count, p.kind);
        }
        let _ = writeln!(
            out,
            "  {:>4} / {:<4} total",
            self.score.points, self.score.max
        );
        if !self.grasps.is_empty() {
            let _ = writeln!(out, "\ngrasps");
            for g in &self.grasps {
                let result = match (g.success, g.halted) {
                    (true, _) => "held",
                    (false, true) => "halted",
                    (false, false) => "failed",
                };
                let _ = write!(out, "  {:<5} {:<14} {result}", g.kind.as_str(), g.object);
                match &g.reason {
                    Some(r) => {
                        let _ = writeln!(out, ": {r}");
                    }
                    None => out.push('\n'),
                }
            }
        }
        if !self.events.is_empty() {
            let _ = writeln!(out, "\nworld events");
            for e in &self.events {
                let _ = writeln!(
                    out,
                    "  {:7.1} s  {:<13} {} {}",
                    e.stamp_s, e.kind, e.subject, e.detail
                );
            }
        }
        let _ = writeln!(
            out,
            "\nsimulated time {:.1} s, wall time {:.2} s",
            self.sim_time_s, self.wall_time_s
        );
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The failed side grasp of `ir_abort` was reported as `side glass failed`: by the time of
    /// the report the cup it was aimed at stood in the bowl, so the glass was nearest.
    #[test]
    fn a_failed_grasp_is_named_after_its_target_where_it_stood_then() {
        let start = StartPositions(vec![
            ("cup".to_owned(), [0.90, -0.25]),
            ("glass".to_owned(), [0.83, -0.19]),
        ]);
        let end = StartPositions(vec![
            ("cup".to_owned(), [0.87, 0.30]),
            ("glass".to_owned(), [0.83, -0.19]),
        ]);
        let target = [0.903, -0.268, 0.8];
        assert_eq!(nearest_body(&start, &[], &end, target), "cup");
        // Once a successful attempt took it, a body is where it ended.
        let moved = ["cup".to_owned()];
        assert_eq!(nearest_body(&start, &moved, &end, target), "glass");
        assert_eq!(nearest_body(&start, &moved, &end, [0.88, 0.29, 0.8]), "cup");
    }
}
