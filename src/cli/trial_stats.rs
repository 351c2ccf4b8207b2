//! Statistics over repeated runs: the Wilson score interval of a success rate, quantiles of a
//! time distribution, grasp success at the first attempt and after retries, and the root
//! cause a failed run's reason names.

use super::run_report::GraspReport;

/// The Wilson score interval of `successes` out of `n` at 95 % confidence, as fractions
/// `[low, high]`; `[0, 1]` when `n` is 0.
pub fn wilson_95(successes: usize, n: usize) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let z = 1.959_964_f64;
    let n = n as f64;
    let p = successes as f64 / n;
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / (1.0 + z2 / n);
    [(centre - half).max(0.0), (centre + half).min(1.0)]
}

/// Median, 90th percentile and maximum of `values` (nearest rank); zeros when empty.
pub fn median_p90_max(values: &[f64]) -> [f64; 3] {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return [0.0; 3];
    }
    v.sort_by(f64::total_cmp);
    let rank = |q: f64| v[((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1];
    [rank(0.5), rank(0.9), v[v.len() - 1]]
}

/// Grasp success over the objects of some runs: how many objects had a first attempt, how
/// many of those held at once, and how many held after retries.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct GraspCounts {
    /// Objects attempted (attempts the tree halted are not counted).
    pub objects: usize,
    /// Objects whose first attempt held.
    pub first_attempt: usize,
    /// Objects held by some attempt.
    pub after_retry: usize,
}

impl GraspCounts {
    /// Adds the attempts of one run, grouped by the object they aimed at.
    pub fn add_run(&mut self, grasps: &[GraspReport]) {
        let mut seen: Vec<&str> = Vec::new();
        for g in grasps.iter().filter(|g| !g.halted) {
            if seen.contains(&g.object.as_str()) {
                continue;
            }
            seen.push(&g.object);
            let same: Vec<&GraspReport> = grasps
                .iter()
                .filter(|o| !o.halted && o.object == g.object)
                .collect();
            self.objects += 1;
            self.first_attempt += usize::from(g.success);
            self.after_retry += usize::from(same.iter().any(|o| o.success));
        }
    }
}

/// The root cause a failure reason names, without its particulars: the failing leaf and its
/// message up to the first `#`, `(`, `` ` `` or `[`, numbers written `N`
/// (`PlanGrasp: no feasible grasp on object`), so that runs that failed alike count together.
pub fn root_cause(reason: &str) -> String {
    let (leaf, message) = match reason.rfind(" failed: ") {
        Some(at) => {
            let head = &reason[..at];
            let leaf = head.rsplit('/').next().unwrap_or(head);
            (Some(leaf), &reason[at + " failed: ".len()..])
        }
        None => (None, reason),
    };
    let cut = message.find(['#', '(', '`', '[']).unwrap_or(message.len());
    let mut words = String::new();
    let mut in_number = false;
    for c in message[..cut].chars() {
        let digit = c.is_ascii_digit() || (in_number && c == '.');
        if digit && !in_number {
            words.push('N');
        } else if !digit {
            words.push(c);
        }
        in_number = digit;
    }
    let words = words.trim_end_matches(|c: char| c.is_whitespace() || ",:;-".contains(c));
    match leaf {
        Some(leaf) => format!("{leaf}: {words}"),
        None => words.to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use interfaces::GraspKind;

    #[test]
    fn wilson_matches_published_values() {
        // 95 / 100: 0.8882 – 0.9785 (Newcombe 1998, method 3).
        let [lo, hi] = wilson_95(95, 100);
        assert!(
            (lo - 0.8882).abs() < 5e-4 && (hi - 0.9785).abs() < 5e-4,
            "{lo} {hi}"
        );
        let [lo, hi] = wilson_95(0, 10);
        assert!(lo == 0.0 && (hi - 0.2775).abs() < 5e-4, "{hi}");
        assert_eq!(wilson_95(0, 0), [0.0, 1.0]);
    }

    #[test]
    fn quantiles_by_nearest_rank() {
        let v: Vec<f64> = (1..=10).map(f64::from).collect();
        assert_eq!(median_p90_max(&v), [5.0, 9.0, 10.0]);
        assert_eq!(median_p90_max(&[]), [0.0; 3]);
    }

    fn attempt(object: &str, success: bool, halted: bool) -> GraspReport {
        GraspReport {
            object: object.into(),
            kind: GraspKind::Side,
            success,
            reason: None,
            halted,
        }
    }

    #[test]
    fn first_attempts_and_retries_per_object() {
        let mut c = GraspCounts::default();
        c.add_run(&[
            attempt("cup", false, false),
            attempt("cup", true, false),
            attempt("can", true, false),
            attempt("box", false, true),
            attempt("box", false, false),
        ]);
        assert_eq!(
            c,
            GraspCounts {
                objects: 3,
                first_attempt: 1,
                after_retry: 2
            }
        );
    }

    #[test]
    fn root_causes_drop_numbers_and_the_path() {
        assert_eq!(
            root_cause(
                "pick up the nearest object/PlanGrasp failed: no feasible grasp on object #0 at (0.48, -0.13) m: 36 candidates"
            ),
            "PlanGrasp: no feasible grasp on object"
        );
        assert_eq!(
            root_cause("the time limit of 300 s passed before the task was done"),
            "the time limit of N s passed before the task was done"
        );
    }
}
