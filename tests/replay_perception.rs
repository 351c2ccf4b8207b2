//! `mantis replay`: `--perception` on a recording of `mantis run` perceives every recorded
//! frame again and agrees with the recorded objects; input that is not MCAP is exit 2.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/child.rs"]
mod child;

use std::process::Command;

fn mantis(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mantis"))
        .args(args)
        .current_dir(child::root())
        .output()
        .unwrap()
}

#[test]
fn replay_perception_of_a_recorded_run_agrees_with_the_recorded_objects() {
    let file = child::temp_path("replay-perception.mcap");
    let file_arg = file.display().to_string();
    let run = mantis(&[
        "run",
        "scenarios/pick_and_place.toml",
        "--record",
        &file_arg,
    ]);
    assert_eq!(
        run.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let replay = mantis(&["replay", &file_arg, "--perception"]);
    let text = String::from_utf8_lossy(&replay.stdout);
    assert_eq!(replay.status.code(), Some(0), "{text}");
    // `mantis run` perceives only the frames its skills trigger: each is recorded with its
    // query's settings and perceived again by the same pipeline and tracker.
    let frames: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("perception frame "))
        .collect();
    assert!(frames.len() >= 3, "{text}");
    for line in &frames {
        assert!(line.contains("(fresh query)"), "{line}");
        assert!(!line.contains("DIFFERS"), "{line}");
        let (recorded, now) = line
            .split_once("recorded ")
            .and_then(|(_, rest)| rest.split_once(" objects, now "))
            .unwrap();
        let now = now.split(';').next().unwrap();
        assert_eq!(recorded, now, "{line}");
        assert!(recorded.parse::<usize>().unwrap() >= 1, "{line}");
    }
    let summary = text.lines().last().unwrap();
    assert!(
        summary.starts_with(&format!(
            "perception: {} frames compared, 0 differ",
            frames.len()
        )),
        "{summary}"
    );
    let _ = std::fs::remove_file(file);
}

/// `mantis replay README.md` exited 0 saying the recording process was probably killed.
#[test]
fn replay_of_a_file_that_is_not_mcap_is_exit_2() {
    let empty = child::temp_path("empty.mcap");
    std::fs::write(&empty, b"").unwrap();
    for file in ["README.md".to_owned(), empty.display().to_string()] {
        for extra in [None, Some("--perception")] {
            let mut args = vec!["replay", file.as_str()];
            args.extend(extra);
            let out = mantis(&args);
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
            assert!(stderr.contains("is not an MCAP file"), "{stderr}");
            assert!(out.stdout.is_empty(), "{args:?}");
        }
    }
    let _ = std::fs::remove_file(empty);
}
