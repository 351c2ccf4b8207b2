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
