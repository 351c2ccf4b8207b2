//! Fuzzing the scenario loader: the example scenarios with their numbers replaced by hostile
//! values (huge, negative, infinite, NaN, zero) either load and build a world or are refused
//! with an error naming the field; nothing panics (issue 19). `MANTIS_FUZZ_CASES` sets the
//! case count (default 200).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../../tests/support/memory_cap.rs"]
mod memory_cap;

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use sim::{Scenario, Simulation};

fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios")
}

/// The text of every example scenario.
fn examples() -> Vec<String> {
    let mut names: Vec<PathBuf> = std::fs::read_dir(scenarios_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    names.sort();
    names
        .iter()
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect()
}

/// Byte ranges of the numbers in `text` (outside comments and strings, roughly: runs of
/// digits, dots, signs and exponents that follow `=`, `[`, `,` or a space).
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let starts = (bytes[i].is_ascii_digit() || bytes[i] == b'-')
            && i > 0
            && matches!(bytes[i - 1], b'=' | b'[' | b',' | b' ');
        if starts {
            let mut j = i + 1;
            while j < bytes.len()
                && matches!(bytes[j], b'0'..=b'9' | b'.' | b'e' | b'E' | b'-' | b'+')
            {
                j += 1;
            }
            if bytes[i..j].iter().any(u8::is_ascii_digit) {
                spans.push((i, j));
            }
            i = j;
        } else {
            i += 1;
        }
    }
    spans
}

const HOSTILE: [&str; 14] = [
    "1e300",
    "-1e300",
    "inf",
    "-inf",
    "nan",
    "0",
    "-0.0",
    "-1",
    "1e-300",
    "4294967296",
    "18446744073709551615",
    "9223372036854775807",
    "1000",
    "0.000001",
];

/// Loads `text` as a file of `scenarios/` (its meshes are there); when it loads, builds its
/// world (and each trial's) with a seed.
fn load_and_build(text: &str) {
    if let Ok(scenario) = Scenario::parse_as(text, &scenarios_dir().join("fuzzed.toml")) {
        let _ = Simulation::new(&scenario, 1);
        for trial in scenario.trials().into_iter().take(3) {
            let _ = Simulation::new(&trial.scenario, 2);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(interfaces::fuzz::cases(200)))]

    #[test]
    fn fuzz_scenario_numbers_load_or_are_refused(
        which in 0usize..64,
        picks in proptest::collection::vec((0usize..10_000, 0usize..HOSTILE.len()), 1..4),
    ) {
        let texts = examples();
        let mut text = texts[which % texts.len()].clone();
        let spans = number_spans(&text);
        let mut chosen: Vec<(usize, usize, &str)> = picks
            .iter()
            .map(|(at, v)| {
                let (a, b) = spans[at % spans.len()];
                (a, b, HOSTILE[*v])
            })
            .collect();
        chosen.sort_by_key(|c| std::cmp::Reverse(c.0));
        chosen.dedup_by_key(|c| c.0);
        for (a, b, v) in chosen {
            text.replace_range(a..b, v);
        }
        load_and_build(&text);
    }

    #[test]
    fn fuzz_scenario_bytes_load_or_are_refused(
        which in 0usize..64,
        cuts in proptest::collection::vec((0usize..100_000, any::<u8>()), 1..6),
    ) {
        let texts = examples();
        let mut bytes = texts[which % texts.len()].clone().into_bytes();
        for (at, b) in cuts {
            let at = at % bytes.len();
            bytes[at] = b;
        }
        if let Ok(text) = String::from_utf8(bytes) {
            load_and_build(&text);
        }
    }
}

/// Regression: a time limit of 1e300 s passed validation and panicked `mantis run` in
/// `Duration::from_secs_f64`.
#[test]
fn a_time_limit_beyond_a_day_is_refused_with_the_range() {
    let text = examples()
        .into_iter()
        .find(|t| t.contains("time_limit_s = 120"))
        .unwrap();
    for bad in ["1e300", "inf", "nan", "0", "-5", "86401"] {
        let e =
            Scenario::parse(&text.replace("time_limit_s = 120", &format!("time_limit_s = {bad}")))
                .unwrap_err()
                .to_string();
        assert!(
            e.contains("scenario.time_limit_s") && e.contains("at most 86400"),
            "{bad}: {e}"
        );
    }
    assert!(Scenario::parse(&text.replace("time_limit_s = 120", "time_limit_s = 86400")).is_ok());
}

/// Regression: `sim.speed = 1000` passed validation and then failed "time limit passed" in
/// 0.2 s of wall time.
#[test]
fn a_speed_beyond_the_maximum_is_refused_with_the_range() {
    let text = examples()
        .into_iter()
        .find(|t| t.contains("speed = 1.0"))
        .unwrap();
    let e = Scenario::parse(&text.replace("speed = 1.0", "speed = 1000"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("sim.speed") && e.contains(&format!("from 0 to {}", sim::MAX_SPEED)),
        "{e}"
    );
    let at_max = text.replace("speed = 1.0", &format!("speed = {:?}", sim::MAX_SPEED));
    assert!(Scenario::parse(&at_max).is_ok());
}

/// A scenario is read from a regular file only (`/dev/zero` would be read until memory ran
/// out) and `[trials]` may not ask for billions of trials.
#[test]
fn devices_and_trial_bombs_are_refused() {
    let e = Scenario::load(Path::new("/dev/zero"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("not a regular file"), "{e}");
    let text = std::fs::read_to_string(scenarios_dir().join("grasp_robustness.toml")).unwrap();
    let line = text
        .lines()
        .find(|l| l.starts_with("per_object"))
        .unwrap()
        .to_owned();
    let e = Scenario::parse(&text.replace(&line, "per_object = 4000000000"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("trials.per_object") && e.contains("1 to 1000"),
        "{e}"
    );
}
