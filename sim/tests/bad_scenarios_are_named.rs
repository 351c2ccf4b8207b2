//! Bad scenario files: unknown fields, bad values, overlapping objects and objects resting on
//! nothing are errors that name the field, the line and what would be valid; the example
//! scenarios load.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::Path;

use sim::{Scenario, ScenarioError, Simulation, WorldError};

fn parse(body: &str) -> Result<Scenario, ScenarioError> {
    Scenario::parse(&format!("{}{body}", common::HEADER))
}

#[test]
fn unknown_field_names_the_field_and_its_line() {
    let e = parse("[[furniture]]\nname = \"table\"\nkind = \"table\"\ncentre_m = [1.0, 0.0]\n")
        .unwrap_err();
    let ScenarioError::Parse {
        line,
        column,
        message,
        ..
    } = &e
    else {
        panic!("{e}");
    };
    assert_eq!((*line, *column), (13, 1), "{e}");
    assert!(
        message.contains("centre_m") && message.contains("center_m"),
        "{message}"
    );
}

#[test]
fn wrong_type_and_unknown_variant_are_parse_errors_with_position() {
    let e = parse("[[object]]\nname = \"cup\"\nshape = { cone = { radius_m = 0.1 } }\nmass_kg = 1\ncolour = [1, 2, 3]\n").unwrap_err();
    assert!(
        matches!(
            e,
            ScenarioError::Parse {
                line: 12,
                column: 11,
                ..
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string().contains("cone") && e.to_string().contains("cylinder"),
        "{e}"
    );
    let e = parse("[[object]]\nname = \"cup\"\nshape = { sphere = { radius_m = 0.1 } }\nmass_kg = 1\ncolour = [1, 2, 300]\n").unwrap_err();
    assert!(matches!(e, ScenarioError::Parse { line: 14, .. }), "{e}");
}

#[test]
fn bad_values_name_the_field_the_line_and_the_valid_range() {
    let table = "[[furniture]]\nname = \"table\"\nkind = \"table\"\ncenter_m = [1.0, 0.0]\nsize_m = [0.8, 1.2]\nheight_m = 1.4\n";
    let e = parse(table).unwrap_err();
    let ScenarioError::Values { values, .. } = &e else {
        panic!("{e}");
    };
    let [
        sim::BadValue {
            line, field, valid, ..
        },
    ] = values.as_slice()
    else {
        panic!("{e}");
    };
    assert_eq!(*line, Some(11), "{e}");
    assert_eq!(field, "furniture[table].height_m");
    assert!(valid.contains("0.3") && valid.contains('1'), "{valid}");
    let cup = format!(
        "{}{}",
        common::TABLE,
        "[[object]]\nname = \"cup\"\nshape = { sphere = { radius_m = 0.04 } }\nmass_kg = -1\ncolour = [1, 2, 3]\non = \"table\"\nplacement = { fixed = { x_m = 0.6, y_m = 0.0 } }\n"
    );
    let e = parse(&cup).unwrap_err().to_string();
    assert!(
        e.contains("object[cup].mass_kg") && e.contains("> 0"),
        "{e}"
    );
    let e = parse(
        &cup.replace("mass_kg = -1", "mass_kg = 1")
            .replace("on = \"table\"", "on = \"tabel\""),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("object[cup].on") && e.contains("table"), "{e}");
    let e = parse(&format!("{}[[score]]\ntask = \"x\"\npoints = 10\npredicate = {{ in_container = {{ object = \"cup\", container = \"table\" }} }}\n", cup.replace("mass_kg = -1", "mass_kg = 1"))).unwrap_err().to_string();
    assert!(
        e.contains("score[0].predicate.in_container.container"),
        "{e}"
    );
    let e = Scenario::parse(&common::HEADER.replace("speed = 0.0", "speed = -2"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("sim.speed"), "{e}");
    let camera = |line: &str| {
        Scenario::parse(&common::HEADER.replace("speed = 0.0", &format!("speed = 0.0\n{line}")))
    };
    let e = camera("camera = [8, 480]").unwrap_err().to_string();
    assert!(
        e.contains("sim.camera") && e.contains("[16, 12] to [1280, 960]"),
        "{e}"
    );
    let e = camera("camera_hfov_deg = 170").unwrap_err().to_string();
    assert!(
        e.contains("sim.camera_hfov_deg") && e.contains("20 to 120"),
        "{e}"
    );
    assert!(camera("camera = [848, 480]\ncamera_hfov_deg = 87").is_ok());
    // Ranges whose width is not finite (a draw from them would panic) or whose values leave
    // an f32 are refused, naming the field and the valid range.
    let cup = cup.replace("mass_kg = -1", "mass_kg = 1");
    for (placement, field, valid) in [
        (
            "{ random = { x_m = [0.5, 0.7], y_m = [0, 0.1], yaw_deg = [-1e308, 1e308] } }",
            "object[cup].placement.random.yaw_deg[0]",
            "-720 to 720",
        ),
        (
            "{ anywhere = { yaw_deg = [0, 1e300] } }",
            "object[cup].placement.anywhere.yaw_deg[1]",
            "first value to 720",
        ),
        (
            "{ random = { x_m = [0.5, 1e39], y_m = [0, 0.1] } }",
            "object[cup].placement.random.x_m[1]",
            "first value to 100",
        ),
        (
            "{ fixed = { x_m = 1e39, y_m = 0.0 } }",
            "object[cup].placement.fixed.x_m",
            "-100 to 100",
        ),
    ] {
        let text = cup.replace("{ fixed = { x_m = 0.6, y_m = 0.0 } }", placement);
        let e = parse(&text).unwrap_err().to_string();
        assert!(e.contains(field) && e.contains(valid), "{placement}: {e}");
    }
}

/// Regression: validation stopped at the first bad value; a file with bad values in several
/// entries named only the first. Now each bad entry is named, in file order, one per line.
#[test]
fn every_bad_entry_is_named_at_once() {
    let body = format!(
        "{}{}{}",
        common::TABLE.replace("height_m = 0.75", "height_m = 1.4"),
        "[[object]]\nname = \"cup\"\nshape = { sphere = { radius_m = 0.04 } }\nmass_kg = -1\ncolour = [1, 2, 3]\non = \"table\"\nplacement = { fixed = { x_m = 0.6, y_m = 0.0 } }\n",
        "[[object]]\nname = \"box\"\nshape = { sphere = { radius_m = 0.04 } }\nmass_kg = 1\ncolour = [1, 2, 3]\non = \"tabel\"\nplacement = { fixed = { x_m = 0.4, y_m = 0.0 } }\n",
    );
    let e = parse(&body).unwrap_err();
    let ScenarioError::Values { values, .. } = &e else {
        panic!("{e}");
    };
    let fields: Vec<&str> = values.iter().map(|v| v.field.as_str()).collect();
    assert_eq!(
        fields,
        [
            "furniture[table].height_m",
            "object[cup].mass_kg",
            "object[box].on"
        ],
        "{e}"
    );
    assert!(values.iter().all(|v| v.line.is_some()), "{e}");
    let text = e.to_string();
    assert_eq!(text.lines().count(), 3, "{text}");
    assert!(text.lines().all(|l| l.starts_with("<string>:")), "{text}");
}

fn world(body: &str) -> Result<Simulation, WorldError> {
    let scenario = parse(&format!("{}{body}", common::TABLE)).unwrap();
    Simulation::new(&scenario, 1)
}

fn obj(name: &str, x: f64, y: f64) -> String {
    format!(
        "[[object]]\nname = \"{name}\"\nshape = {{ box = {{ size_m = [0.1, 0.1, 0.1] }} }}\nmass_kg = 0.2\ncolour = [1, 2, 3]\non = \"table\"\nplacement = {{ fixed = {{ x_m = {x}, y_m = {y} }} }}\n"
    )
}

#[test]
fn overlapping_objects_are_refused_by_name() {
    let e = world(&format!("{}{}", obj("a", 0.7, 0.0), obj("b", 0.75, 0.02))).unwrap_err();
    assert_eq!(
        e,
        WorldError::Overlap {
            a: "b".into(),
            b: "a".into()
        }
    );
    assert!(world(&format!("{}{}", obj("a", 0.7, 0.0), obj("b", 0.85, 0.0))).is_ok());
}

#[test]
fn object_resting_on_nothing_is_refused() {
    let e = world(&obj("a", 1.5, 0.0)).unwrap_err();
    assert!(
        matches!(&e, WorldError::RestsOnNothing { body, support, .. } if body == "a" && support == "table"),
        "{e}"
    );
    assert!(e.to_string().contains("rests on nothing"));
}

#[test]
fn random_placement_without_room_is_refused() {
    let crowded = (0..40)
        .map(|i| format!("[[object]]\nname = \"o{i}\"\nshape = {{ box = {{ size_m = [0.2, 0.2, 0.1] }} }}\nmass_kg = 0.2\ncolour = [1, 2, 3]\non = \"table\"\nplacement = {{ random = {{ x_m = [0.5, 1.1], y_m = [-0.5, 0.5] }} }}\n"))
        .collect::<String>();
    let e = world(&crowded).unwrap_err();
    assert!(matches!(e, WorldError::NoFreeSpot { .. }), "{e}");
}

#[test]
fn example_scenarios_load_and_build() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    names.sort();
    assert!(names.len() >= 3, "{names:?}");
    for path in names {
        let mut scenario = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
        if let Some(first) = scenario.trials().into_iter().next() {
            // A trials scenario builds one trial at a time: its objects share one spot.
            scenario = first.scenario;
        }
        let sim = Simulation::new(&scenario, scenario.file.scenario.seed)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let report = sim.score();
        assert!(
            report.max > 0 && report.points < report.max,
            "{}: {report:?}",
            path.display()
        );
        assert!(scenario.tree_path().starts_with(&dir));
    }
    let e = Scenario::load(&dir.join("missing.toml")).unwrap_err();
    assert!(e.to_string().contains("missing.toml"), "{e}");
}

/// A compound shape's parts are checked like shapes, and a compound inside a compound is
/// refused by the part's field.
#[test]
fn bad_compound_parts_are_named() {
    let mug = |parts: &str| {
        format!(
            "{}[[object]]\nname = \"mug\"\nshape = {{ compound = {{ parts = [{parts}] }} }}\nmass_kg = 0.3\ncolour = [1, 2, 3]\non = \"table\"\nplacement = {{ fixed = {{ x_m = 0.6, y_m = 0.0 }} }}\n",
            common::TABLE
        )
    };
    let body =
        "{ shape = { cylinder = { radius_m = 0.04, height_m = 0.1 } }, at_m = [0, 0, 0.05] }";
    assert!(parse(&mug(body)).is_ok());
    let e = parse(&mug("")).unwrap_err().to_string();
    assert!(
        e.contains("object[mug].shape.compound.parts") && e.contains("1 to 16 parts"),
        "{e}"
    );
    let thin = "{ shape = { box = { size_m = [0.025, 0.001, 0.06] } }, at_m = [0.05, 0, 0.05] }";
    let e = parse(&mug(&format!("{body}, {thin}")))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("object[mug].shape.compound.parts[1].shape.box.size_m[1]"),
        "{e}"
    );
    let nested = format!("{{ shape = {{ compound = {{ parts = [{body}] }} }}, at_m = [0, 0, 0] }}");
    let e = parse(&mug(&nested)).unwrap_err().to_string();
    assert!(
        e.contains("object[mug].shape.compound.parts[0].shape") && e.contains("do not nest"),
        "{e}"
    );
    let far = body.replace("at_m = [0, 0, 0.05]", "at_m = [0, 2, 0.05]");
    let e = parse(&mug(&far)).unwrap_err().to_string();
    assert!(
        e.contains("object[mug].shape.compound.parts[0].at_m[1]") && e.contains("-1 to 1"),
        "{e}"
    );
}

/// `anywhere` draws over the whole table top: every body's footprint on the table `margin_m`
/// inside its edges, `gap_m` from every other body, and over the seeds the draws cover the top.
#[test]
fn anywhere_placement_covers_the_table_and_keeps_its_gap() {
    let boxes = (0..6)
        .map(|i| format!("[[object]]\nname = \"o{i}\"\nshape = {{ box = {{ size_m = [0.08, 0.06, 0.1] }} }}\nmass_kg = 0.2\ncolour = [1, 2, 3]\non = \"table\"\nplacement = {{ anywhere = {{ margin_m = 0.02, gap_m = 0.03 }} }}\n"))
        .collect::<String>();
    let scenario = parse(&format!("{}{boxes}", common::TABLE)).unwrap();
    let (mut lo, mut hi) = ([f32::MAX; 2], [f32::MIN; 2]);
    for seed in (0..400).step_by(8) {
        let sim = Simulation::new(&scenario, seed).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        let placed: Vec<_> = sim
            .world
            .bodies
            .iter()
            .filter(|b| b.name.starts_with('o'))
            .map(|b| b.aabb())
            .collect();
        assert_eq!(placed.len(), 6);
        for (i, a) in placed.iter().enumerate() {
            // The table spans x 0.45–1.15, y −0.6–0.6; its top is at 0.75.
            assert!(
                a.mins.x >= 0.47 - 1e-4
                    && a.maxs.x <= 1.13 + 1e-4
                    && a.mins.y >= -0.58 - 1e-4
                    && a.maxs.y <= 0.58 + 1e-4,
                "seed {seed}: o{i} {a:?} leaves the table's margin"
            );
            assert!(
                (a.mins.z - 0.75).abs() < 1e-3,
                "seed {seed}: o{i} on the top"
            );
            let c = a.center();
            for k in 0..2 {
                lo[k] = lo[k].min(c[k]);
                hi[k] = hi[k].max(c[k]);
            }
            for (j, b) in placed.iter().enumerate().skip(i + 1) {
                // Axis-aligned boxes: the gap between the boxes is that of their bounds.
                let dx = (a.mins.x - b.maxs.x).max(b.mins.x - a.maxs.x);
                let dy = (a.mins.y - b.maxs.y).max(b.mins.y - a.maxs.y);
                let d = dx.max(0.0).hypot(dy.max(0.0));
                assert!(
                    d >= 0.03 - 1e-4,
                    "seed {seed}: o{i} and o{j} closer than the gap ({dx}, {dy})"
                );
            }
        }
    }
    assert!(
        lo[0] < 0.55 && hi[0] > 1.05 && lo[1] < -0.45 && hi[1] > 0.45,
        "the draws cover the top: x {}–{}, y {}–{}",
        lo[0],
        hi[0],
        lo[1],
        hi[1]
    );
}

/// An operator entry says either `text` or one of `one_of`; a score item's `if_answer` must
/// name an answer the operator can give.
#[test]
fn operator_answers_and_score_conditions_are_checked() {
    let door_text = |said: &str, cond: &str| {
        format!(
            "[[room]]\nname = \"r\"\nmin_m = [-1, -1]\nmax_m = [2, 2]\n[[room.door]]\nname = \"east\"\nwall = \"east\"\ncenter_m = 0.0\nwidth_m = 1.0\n[[operator]]\ntopic = \"door\"\n{said}when = \"asked\"\n[[score]]\ntask = \"out\"\npoints = 10\npredicate = {{ robot_through_door = {{ door = \"east\" }} }}\n{cond}"
        )
    };
    let door = |said: &str, cond: &str| parse(&door_text(said, cond));
    assert!(
        door(
            "one_of = [\"east\", \"north\"]\n",
            "if_answer = { topic = \"door\", text = \"north\" }\n"
        )
        .is_ok()
    );
    assert!(
        door(
            "text = \"east\"\n",
            "if_answer = { topic = \"door\", text = \"east\" }\n"
        )
        .is_ok()
    );
    let e = door("", "").unwrap_err().to_string();
    assert!(e.contains("operator[0]") && e.contains("one_of"), "{e}");
    let e = door("text = \"east\"\none_of = [\"east\"]\n", "")
        .unwrap_err()
        .to_string();
    assert!(e.contains("operator[0]") && e.contains("either"), "{e}");
    let e = door("one_of = [\"east\", \"\"]\n", "")
        .unwrap_err()
        .to_string();
    assert!(e.contains("operator[0].one_of[1]"), "{e}");
    let e = door(
        "one_of = [\"east\", \"north\"]\n",
        "if_answer = { topic = \"door\", text = \"west\" }\n",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("score[0].if_answer") && e.contains("west"),
        "{e}"
    );
    // The entries have no name: the line is that of the key in the entry's table, or of the
    // table's header.
    let line_of = |needle: &str, body: &str| {
        format!("{}{body}", common::HEADER)
            .lines()
            .position(|l| l.starts_with(needle))
            .unwrap()
            + 1
    };
    let west = door_text(
        "one_of = [\"east\", \"north\"]\n",
        "if_answer = { topic = \"door\", text = \"west\" }\n",
    );
    assert!(
        e.contains(&format!(":{}:", line_of("if_answer", &west))),
        "the if_answer's line: {e}"
    );
    let e = door("", "").unwrap_err().to_string();
    assert!(
        e.contains(&format!(
            ":{}:",
            line_of("[[operator]]", &door_text("", ""))
        )),
        "the operator's header line: {e}"
    );
}

/// `scenarios/breakfast.toml` draws its layout and the referee's door per seed: over seeds
/// 1000–1099 every world builds, the objects stand in different places, both doors are named
/// and the sheet scores the named door only.
#[test]
fn breakfast_draws_its_layout_and_the_referees_door_per_seed() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/breakfast.toml");
    let scenario = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut doors = std::collections::BTreeMap::<String, usize>::new();
    let mut spots: Vec<[f32; 2]> = Vec::new();
    for seed in 1000..1100 {
        let mut sim =
            Simulation::new(&scenario, seed).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        let answer = sim.operator.answer("door").unwrap().text;
        *doors.entry(answer.clone()).or_default() += 1;
        let door_items: Vec<_> = sim
            .score_sheet
            .items
            .iter()
            .filter_map(|i| i.if_answer.as_ref())
            .collect();
        assert_eq!(door_items.len(), 1, "seed {seed}: one door item");
        assert_eq!(door_items[0].text, answer, "seed {seed}");
        assert_eq!(sim.score().max, 400, "seed {seed}");
        for name in ["milk", "bowl", "spoon", "trash"] {
            let b = &sim.world.bodies[sim.world.body_id(name).unwrap()];
            spots.push([b.pose.translation.x, b.pose.translation.y]);
        }
        let milk = sim.world.body_id("milk").unwrap();
        let content = sim.world.body_id("milk_1").unwrap();
        assert_eq!(
            sim.world.container_of(content),
            Some(milk),
            "seed {seed}: the milk is in its carton"
        );
    }
    assert!(
        doors.len() == 2 && doors.values().all(|&n| n >= 30),
        "{doors:?}"
    );
    for (k, name) in ["milk", "bowl", "spoon", "trash"].iter().enumerate() {
        let xy: Vec<_> = spots.iter().skip(k).step_by(4).collect();
        let spread = |i: usize| {
            let v = xy.iter().map(|p| p[i]);
            v.clone().fold(f32::MIN, f32::max) - v.fold(f32::MAX, f32::min)
        };
        assert!(
            spread(0) > 0.04 && spread(1) > 0.06,
            "{name} moves with the seed: {} × {} m",
            spread(0),
            spread(1)
        );
    }
}

/// `next_to` sets a body beside another at the gap (0: touching, 1 mm apart) in the drawn
/// direction; an object can stand on a rigid object listed before it; both must name bodies
/// placed before them.
#[test]
fn next_to_touches_and_objects_stand_on_objects() {
    let body = |name: &str, size: [f64; 3], on: &str, placement: &str| {
        format!(
            "[[object]]\nname = \"{name}\"\nshape = {{ box = {{ size_m = [{}, {}, {}] }} }}\nmass_kg = 0.2\ncolour = [1, 2, 3]\non = \"{on}\"\nplacement = {placement}\n",
            size[0], size[1], size[2]
        )
    };
    let scene = format!(
        "{}{}{}{}",
        common::TABLE,
        body(
            "a",
            [0.1, 0.1, 0.06],
            "table",
            "{ fixed = { x_m = 0.8, y_m = 0.0 } }"
        ),
        body(
            "b",
            [0.06, 0.06, 0.1],
            "table",
            "{ next_to = { object = \"a\", direction_deg = [80, 100] } }"
        ),
        body(
            "c",
            [0.04, 0.04, 0.04],
            "a",
            "{ anywhere = { margin_m = 0.01 } }"
        ),
    );
    let scenario = parse(&scene).unwrap();
    for seed in 0..20 {
        let sim = Simulation::new(&scenario, seed).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        let aabb = |n: &str| sim.world.bodies[sim.world.body_id(n).unwrap()].aabb();
        let (a, b, c) = (aabb("a"), aabb("b"), aabb("c"));
        let gap = b.mins.y - a.maxs.y;
        assert!(
            (0.0..0.0025).contains(&gap),
            "seed {seed}: b touches a's +y side: {gap}"
        );
        assert!(
            (c.mins.z - a.maxs.z).abs() < 1e-4,
            "seed {seed}: c on a's top"
        );
        assert!(
            c.mins.x >= a.mins.x + 0.01 - 1e-4 && c.maxs.x <= a.maxs.x - 0.01 + 1e-4,
            "seed {seed}: c within a's top"
        );
    }
    let e = parse(&format!(
        "{}{}{}",
        common::TABLE,
        body(
            "b",
            [0.06, 0.06, 0.1],
            "table",
            "{ next_to = { object = \"a\" } }"
        ),
        body(
            "a",
            [0.1, 0.1, 0.06],
            "table",
            "{ fixed = { x_m = 0.8, y_m = 0.0 } }"
        ),
    ))
    .unwrap_err()
    .to_string();
    assert!(e.contains("object[b].placement.next_to.object"), "{e}");
    let e = parse(&format!(
        "{}{}{}",
        common::TABLE,
        body("c", [0.04, 0.04, 0.04], "a", "{ anywhere = {} }"),
        body(
            "a",
            [0.1, 0.1, 0.06],
            "table",
            "{ fixed = { x_m = 0.8, y_m = 0.0 } }"
        ),
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("object[c].on") && e.contains("listed before"),
        "{e}"
    );
}
