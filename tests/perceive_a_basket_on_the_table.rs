//! The simulated camera's first view of `pick_three_objects` (three objects and a basket cut by
//! the image's left edge), perceived by `mantis perceive` with the default organized
//! segmentation: exactly the three objects, over seeds spread over a range.
//!
//! Regression: the basket's floor and the inner face of its far wall, cut off from its walls by
//! the crease along the floor and the depth jump over the near wall, came out as a fourth
//! "object" (a brown strip 1 cm thick) that the tree then tried to grasp or put things into.
//! What lies inside a segment's footprint without resting on its top now joins it.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::process::Command;

use serde_json::Value;

fn mantis(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mantis"))
        .args(args)
        .output()
        .expect("mantis runs")
}

/// The objects `mantis perceive` finds in the snapshot of `seed`'s start view.
fn objects_in_first_view(seed: u64, dir: &Path) -> usize {
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/pick_three_objects.toml");
    let snapshot = dir.join(format!("seed{seed}"));
    let out = mantis(&[
        "sim",
        scenario.to_str().unwrap(),
        "--seed",
        &seed.to_string(),
        "--snapshot",
        snapshot.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = mantis(&["perceive", snapshot.to_str().unwrap(), "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: Value = serde_json::from_slice(&out.stdout).unwrap();
    json["objects"].as_array().unwrap().len()
}

#[test]
fn a_basket_cut_by_the_view_adds_no_object_to_the_three_on_the_table() {
    let dir = std::env::temp_dir().join(format!("mantis_basket_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let seeds: Vec<u64> = (1000..=1040).step_by(4).collect();
    let counts: Vec<(u64, usize)> = seeds
        .iter()
        .map(|&s| (s, objects_in_first_view(s, &dir)))
        .collect();
    std::fs::remove_dir_all(&dir).ok();
    let right = counts.iter().filter(|(_, n)| *n == 3).count();
    println!("{right} of {} seeds: exactly 3 objects", counts.len());
    assert_eq!(right, counts.len(), "objects per seed: {counts:?}");
}
