//! The score sheet: predicates evaluated on the world, penalties counted from world events.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use interfaces::Arm;

const SHEET: &str = r#"
[[container]]
name = "bowl"
kind = "bowl"
shape = { cylinder = { radius_m = 0.09, height_m = 0.06 } }
colour = [30, 120, 220]
on = "table"
placement = { fixed = { x_m = 0.62, y_m = -0.05 } }

[[object]]
name = "cup"
shape = { cylinder = { radius_m = 0.035, height_m = 0.10 } }
mass_kg = 0.2
colour = [200, 0, 0]
on = "table"
placement = { fixed = { x_m = 0.6, y_m = -0.25 } }

[[score]]
task = "cup in the bowl"
points = 100
predicate = { in_container = { object = "cup", container = "bowl" } }

[[score]]
task = "cup held"
points = 30
predicate = { held_by_robot = { object = "cup", arm = "right" } }

[[score]]
task = "cup on the table near the bowl"
points = 10
predicate = { on_surface = { object = "cup", surface = "table", near = "bowl", within_m = 0.3 } }

[[score]]
task = "stay home"
points = 5
predicate = { robot_in_region = { min_m = [-0.5, -0.5], max_m = [0.5, 0.5] } }

[penalties]
dropped = 25
collision = 7
"#;

#[test]
fn items_follow_the_world_and_penalties_the_events() {
    let mut sim = common::sim(&format!("{}{SHEET}", common::TABLE));
    common::torso_for(&mut sim, 0.805);
    let start = sim.score();
    assert_eq!(start.max, 145);
    assert_eq!(
        start.points, 15,
        "on the table near the bowl, robot at home: {start:?}"
    );
    let (_, closed) = common::side_grasp(&mut sim, Arm::Right, 0.6, -0.25, 0.75);
    assert!(closed.state.right.holding);
    assert_eq!(sim.score().items[1].points, 30);
    // Carry it over the bowl and let go 0.1 m above the rim: it lands in the bowl.
    common::arm_to(
        &mut sim,
        Arm::Right,
        common::level(0.6, -0.25, 0.93, 0.0),
        vec![],
    );
    let over = common::arm_to(
        &mut sim,
        Arm::Right,
        common::level(0.6, -0.05, 0.93, 0.0),
        vec![],
    );
    assert!(over.outcome.is_reached(), "{}", over.outcome);
    common::open(&mut sim, Arm::Right, 0.11);
    assert_eq!(
        common::events(&sim, "placed"),
        vec!["cup into bowl".to_owned()]
    );
    let done = sim.score();
    assert_eq!(done.items[0].points, 100, "{done:?}");
    assert_eq!(done.items[1].points, 0);
    // Press down into the bowl: a collision costs 7.
    let hit = common::arm_to(
        &mut sim,
        Arm::Right,
        common::level(0.55, -0.05, 0.7, 0.0),
        vec![],
    );
    assert!(
        matches!(hit.outcome, interfaces::CommandOutcome::Collided { .. }),
        "{}",
        hit.outcome
    );
    let after = sim.score();
    let collisions = after
        .penalties
        .iter()
        .find(|p| p.kind == "collision")
        .unwrap();
    assert_eq!((collisions.count, collisions.points), (1, 7));
    assert_eq!(after.points, 100 + 5 - 7);
}
