//! The result of `mantis run`: the score sheet, the times and the grasp attempts, as text and
//! as the JSON of DESIGN.md's "Machine-readable output".

use std::fmt::Write as _;

use interfaces::GraspKind;
use serde_json::json;
use skills::GraspAttempt;

/// One grasp attempt, with the object the simulator says it was aimed at.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspReport {
    /// The object's name in the scenario.
    pub object: String,
    /// Side or top.
    pub kind: GraspKind,
    /// Whether it held the object.
    pub success: bool,
    /// Why it failed.
    pub reason: Option<String>,
}

impl GraspReport {
    /// Names the objects of every attempt: a successful one by the simulator's `grasped`
    /// events in order, a failed one by the movable body nearest to the object it was aimed
    /// at (not to its grasp position, which for a side grasp lies beside the object).
    pub fn from_attempts(attempts: &[GraspAttempt], world: &sim::World) -> Vec<Self> {
        let mut grasped = world
            .events
            .iter()
            .filter(|e| e.kind == "grasped")
            .map(|e| e.subject.clone());
        attempts
            .iter()
            .map(|a| {
                let object = if a.success {
                    grasped
                        .next()
                        .unwrap_or_else(|| nearest_body(world, a.target_map_m))
                } else {
                    nearest_body(world, a.target_map_m)
                };
                GraspReport {
                    object,
                    kind: a.kind,
                    success: a.success,
                    reason: a.reason.clone(),
                }
            })
            .collect()
    }
}

/// The movable body whose centre is nearest to `p` in the horizontal plane.
fn nearest_body(world: &sim::World, p: [f64; 3]) -> String {
    world
        .bodies
        .iter()
        .filter(|b| b.is_movable())
        .map(|b| {
            let c = b.pose.translation;
            (
                (f64::from(c.x) - p[0]).hypot(f64::from(c.y) - p[1]),
                &b.name,
            )
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map_or_else(|| "nothing".to_owned(), |(_, name)| name.clone())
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
    /// The JSON object of DESIGN.md ("`mantis run SCENARIO --json`"), plus penalties and the
    /// failed grasps' reasons.
    pub fn to_json(&self) -> serde_json::Value {
        let items: Vec<serde_json::Value> = self
            .score
            .items
            .iter()
            .map(|i| json!({"task": i.task, "points": i.points, "max": i.max}))
            .collect();
        let penalties: Vec<serde_json::Value> = self
            .score
            .penalties
            .iter()
            .map(|p| json!({"kind": p.kind, "count": p.count, "points": p.points}))
            .collect();
        let grasps: Vec<serde_json::Value> = self
            .grasps
            .iter()
            .map(|g| {
                json!({"object": g.object, "kind": g.kind.as_str(), "success": g.success,
                       "reason": g.reason})
            })
            .collect();
        json!({
            "scenario": self.scenario,
            "seed": self.seed,
            "success": self.success,
            "reason": self.reason,
            "score": {"points": self.score.points, "max": self.score.max, "items": items,
                      "penalties": penalties},
            "sim_time_s": round3(self.sim_time_s),
            "wall_time_s": round3(self.wall_time_s),
            "grasps": grasps,
            "events": self.events.iter().map(|e| json!({"stamp_s": round3(e.stamp_s),
                "kind": e.kind, "subject": e.subject, "detail": e.detail})).collect::<Vec<_>>(),
        })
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
                let result = if g.success { "held" } else { "failed" };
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

fn round3(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}
