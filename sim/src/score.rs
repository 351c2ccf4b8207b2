//! The score sheet: items whose predicates are evaluated on the world, and penalties counted
//! from world events.

use interfaces::Arm;
// The score's messages travel on `sim/score`, so they are `interfaces`' types.
pub use interfaces::{ItemScore, PenaltyScore, ScoreReport};

use crate::operator::OperatorScript;
use crate::scenario::{PenaltySpec, PredicateSpec, ScenarioFile, ScoreItemSpec};
use crate::world::{BodyState, World};

/// The items and penalties of a scenario.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ScoreSheet {
    /// Items.
    pub items: Vec<ScoreItemSpec>,
    /// Penalties.
    pub penalties: PenaltySpec,
}

impl ScoreSheet {
    /// The sheet of a run whose operator says what `operator` says: the items without
    /// `if_answer` and those whose answer is said.
    pub fn for_answers(f: &ScenarioFile, operator: &OperatorScript) -> Self {
        ScoreSheet {
            items: f
                .score
                .iter()
                .filter(|i| i.if_answer.as_ref().is_none_or(|a| operator.says(a)))
                .cloned()
                .collect(),
            penalties: f.penalties,
        }
    }
}

impl World {
    /// Scores the world now: each item's predicate, minus penalties per event.
    pub fn score(&self, sheet: &ScoreSheet) -> ScoreReport {
        let items: Vec<ItemScore> = sheet
            .items
            .iter()
            .map(|i| ItemScore {
                task: i.task.clone(),
                points: if self.holds(&i.predicate) {
                    i.points
                } else {
                    0
                },
                max: i.points,
            })
            .collect();
        let p = &sheet.penalties;
        let penalties: Vec<PenaltyScore> = [
            ("dropped", p.dropped),
            ("knocked_over", p.knocked_over),
            ("collision", p.collision),
            ("pushed", p.pushed),
        ]
        .into_iter()
        .map(|(kind, per)| {
            let count = self.events.iter().filter(|e| e.kind == kind).count();
            PenaltyScore {
                kind: kind.to_owned(),
                count,
                points: per * count as i64,
            }
        })
        .collect();
        let earned: i64 = items.iter().map(|i| i.points).sum();
        let lost: i64 = penalties.iter().map(|p| p.points).sum();
        ScoreReport {
            points: (earned - lost).max(0),
            max: items.iter().map(|i| i.max).sum(),
            items,
            penalties,
        }
    }

    /// True when the predicate holds now.
    pub fn holds(&self, p: &PredicateSpec) -> bool {
        let id = |n: &str| self.body_id(n);
        match p {
            PredicateSpec::InContainer { object, container } => id(object)
                .and_then(|o| self.container_of(o))
                .is_some_and(|c| Some(c) == id(container)),
            PredicateSpec::OnSurface {
                object,
                surface,
                near,
                within_m,
            } => {
                let Some(o) = id(object) else { return false };
                let upright = self.bodies[o].state == BodyState::Upright;
                let on = self.surface_of(o).as_deref() == Some(surface.as_str());
                let close = match near.as_deref().and_then(id) {
                    None => near.is_none(),
                    Some(n) => {
                        let d = self.bodies[o].aabb().center() - self.bodies[n].aabb().center();
                        f64::from(d.truncate().length()) <= *within_m
                    }
                };
                upright && on && close
            }
            PredicateSpec::HeldByPerson { object, person } => {
                let pi = self.people.iter().position(|x| &x.name == person);
                id(object).is_some_and(|o| {
                    pi.is_some_and(|pi| self.bodies[o].state == BodyState::HeldByPerson(pi))
                })
            }
            PredicateSpec::RobotInRegion { min_m, max_m } => {
                let b = self.robot.base_true;
                b.x_m >= min_m[0] && b.x_m <= max_m[0] && b.y_m >= min_m[1] && b.y_m <= max_m[1]
            }
            PredicateSpec::RobotThroughDoor { door } => self.doors_passed.contains(door),
            PredicateSpec::HeldByRobot { object, arm } => id(object).is_some_and(|o| {
                [Arm::Right, Arm::Left].into_iter().any(|a| {
                    arm.is_none_or(|want| want == a)
                        && self.robot.arm(a).held.as_ref().is_some_and(|h| h.body == o)
                })
            }),
        }
    }
}
