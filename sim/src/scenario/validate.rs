//! Value checks of a parsed scenario: ranges, references between entries, unique names.

use std::collections::BTreeSet;
use std::path::Path;

use super::schema::{
    ContainerShapeSpec, FurnitureKind, MAX_COMPOUND_PARTS, PartSpec, PlacementSpec, PredicateSpec,
    ScenarioFile, ShapeSpec,
};

/// Lowest and highest table or shelf top the robot's torso lift serves, metres.
pub const SURFACE_HEIGHT_RANGE_M: (f64, f64) = (0.3, 1.0);

/// One bad value.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct FieldError {
    /// The name of the entry it is in, to find its line.
    pub entry: Option<String>,
    pub field: String,
    pub value: String,
    pub valid: String,
}

type Check = Result<(), FieldError>;

fn fail(entry: Option<&str>, field: String, value: impl ToString, valid: &str) -> FieldError {
    FieldError {
        entry: entry.map(str::to_owned),
        field,
        value: value.to_string(),
        valid: valid.to_owned(),
    }
}

/// Valid `mesh.scale` factors (file units to metres).
const MESH_SCALE: [f64; 2] = [1e-4, 100.0];

/// Valid friction coefficients: from ice on steel to rubber on rubber.
const FRICTION: [f64; 2] = [0.05, 1.5];

fn positive(entry: &str, field: String, v: f64) -> Check {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(fail(Some(entry), field, v, "a finite number > 0"))
    }
}

fn finite(entry: Option<&str>, field: String, v: f64) -> Check {
    if v.is_finite() {
        Ok(())
    } else {
        Err(fail(entry, field, v, "a finite number"))
    }
}

fn in_range(entry: Option<&str>, field: String, v: f64, lo: f64, hi: f64) -> Check {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(fail(
            entry,
            field,
            v,
            &format!("a number from {lo} to {hi}"),
        ))
    }
}

/// The most trials a `[trials]` table may ask for (objects × per_object).
pub const MAX_TRIALS: usize = 10_000;

/// The most trials per object: trial k of the i-th object runs with the seed + 1000 i + k, so
/// more would give two trials one seed.
pub const MAX_TRIALS_PER_OBJECT: u32 = 1000;

/// Checks every value and reference of the file: the first bad value of each part (the
/// header, each room, piece of furniture, container and object, the people, the operator, the
/// score, the trials), in that order; empty when the file is good.
pub(super) fn check(f: &ScenarioFile) -> Vec<FieldError> {
    let mut errors = Vec::new();
    let mut note = |check: Check| {
        if let Err(e) = check {
            errors.push(e);
        }
    };
    note(check_header(f));
    // References are checked against the names only when the names themselves are good.
    let names = check_names(f).map_err(|e| note(Err(e))).ok();
    for r in &f.rooms {
        note(check_room(r));
    }
    for fu in &f.furniture {
        note(check_furniture(fu));
    }
    for c in &f.containers {
        note(check_container(c).and_then(|()| {
            names.as_ref().map_or(Ok(()), |names| {
                let field = format!("container[{}].on", c.name);
                check_support(names, &c.name, &field, &c.on, f)?;
                check_next_to(f, &c.name, &format!("container[{}]", c.name), &c.placement)
            })
        }));
    }
    let held: BTreeSet<&str> = f.people.iter().filter_map(|p| p.holds.as_deref()).collect();
    for o in &f.objects {
        note(
            check_object(o, held.contains(o.name.as_str())).and_then(|()| {
                match (names.as_ref(), &o.on) {
                    (Some(names), Some(on)) => {
                        let field = format!("object[{}].on", o.name);
                        check_support(names, &o.name, &field, on, f)?;
                        o.placement.as_ref().map_or(Ok(()), |pl| {
                            check_next_to(f, &o.name, &format!("object[{}]", o.name), pl)
                        })
                    }
                    _ => Ok(()),
                }
            }),
        );
    }
    note(check_people(f));
    note(check_operator(f));
    note(check_score(f));
    note(check_trials(f));
    errors
}

fn check_trials(f: &ScenarioFile) -> Check {
    let Some(t) = &f.trials else {
        return Ok(());
    };
    if t.objects.is_empty() {
        return Err(fail(
            None,
            "trials.objects".into(),
            "[]",
            "at least one [[object]] name",
        ));
    }
    for (i, name) in t.objects.iter().enumerate() {
        if !f.objects.iter().any(|o| &o.name == name) {
            return Err(fail(
                None,
                format!("trials.objects[{i}]"),
                name,
                "the name of an [[object]]",
            ));
        }
    }
    if !(1..=MAX_TRIALS_PER_OBJECT).contains(&t.per_object) {
        return Err(fail(
            None,
            "trials.per_object".into(),
            t.per_object,
            &format!("1 to {MAX_TRIALS_PER_OBJECT} (each trial's seed adds 1000 per object)"),
        ));
    }
    for k in 0..2 {
        finite(None, format!("trials.yaw_deg[{k}]"), t.yaw_deg[k])?;
    }
    let total = (t.per_object as usize).saturating_mul(t.objects.len());
    if total > MAX_TRIALS {
        return Err(fail(
            None,
            "trials.per_object".into(),
            t.per_object,
            &format!(
                "at most {MAX_TRIALS} trials in all ({} objects listed)",
                t.objects.len()
            ),
        ));
    }
    if t.min_successes as usize > total {
        return Err(fail(
            None,
            "trials.min_successes".into(),
            t.min_successes,
            &format!("at most the number of trials ({total})"),
        ));
    }
    Ok(())
}

/// A room's rectangle, walls and doors.
fn check_room(r: &super::RoomSpec) -> Check {
    let e = Some(r.name.as_str());
    let p = format!("room[{}]", r.name);
    for k in 0..2 {
        finite(e, format!("{p}.min_m[{k}]"), r.min_m[k])?;
        if !(r.max_m[k].is_finite() && r.max_m[k] > r.min_m[k] + 0.5) {
            return Err(fail(
                e,
                format!("{p}.max_m[{k}]"),
                r.max_m[k],
                "a number at least 0.5 above min_m",
            ));
        }
    }
    positive(&r.name, format!("{p}.wall_height_m"), r.wall_height_m)?;
    in_range(
        e,
        format!("{p}.wall_thickness_m"),
        r.wall_thickness_m,
        0.01,
        0.5,
    )?;
    for d in &r.doors {
        let dp = format!("room[{}].door[{}]", r.name, d.name);
        in_range(Some(&d.name), format!("{dp}.width_m"), d.width_m, 0.5, 3.0)?;
        let (lo, hi) = match d.wall {
            super::WallSide::North | super::WallSide::South => (r.min_m[0], r.max_m[0]),
            super::WallSide::East | super::WallSide::West => (r.min_m[1], r.max_m[1]),
        };
        let half = d.width_m / 2.0;
        in_range(
            Some(&d.name),
            format!("{dp}.center_m"),
            d.center_m,
            lo + half,
            hi - half,
        )?;
    }
    Ok(())
}

fn check_header(f: &ScenarioFile) -> Check {
    let s = &f.scenario;
    if s.name.trim().is_empty() {
        return Err(fail(
            None,
            "scenario.name".into(),
            "\"\"",
            "a non-empty name",
        ));
    }
    if interfaces::Keys::new(&s.robot).is_err() {
        return Err(fail(
            None,
            "scenario.robot".into(),
            &s.robot,
            "letters, digits, `_` and `-`",
        ));
    }
    if !(s.time_limit_s > 0.0 && s.time_limit_s <= crate::MAX_TIME_LIMIT_S) {
        return Err(fail(
            None,
            "scenario.time_limit_s".into(),
            s.time_limit_s,
            &format!(
                "a number of seconds > 0 and at most {}",
                crate::MAX_TIME_LIMIT_S
            ),
        ));
    }
    finite(None, "scenario.start.x_m".into(), s.start.x_m)?;
    finite(None, "scenario.start.y_m".into(), s.start.y_m)?;
    finite(None, "scenario.start.yaw_deg".into(), s.start.yaw_deg)?;
    check_settings(f)
}

/// The `[sim]` table and the penalties.
fn check_settings(f: &ScenarioFile) -> Check {
    let sim = &f.sim;
    let [width, height] = sim.camera;
    if crate::render::resolution_error(width, height).is_some() {
        let ((lw, lh), (hw, hh)) = (crate::render::MIN_RESOLUTION, crate::render::MAX_RESOLUTION);
        return Err(fail(
            None,
            "sim.camera".into(),
            format!("{:?}", sim.camera),
            &format!("[width, height] from [{lw}, {lh}] to [{hw}, {hh}]"),
        ));
    }
    if let Some(hfov_deg) = sim.camera_hfov_deg {
        let (lo, hi) = crate::render::HFOV_RANGE_DEG;
        in_range(None, "sim.camera_hfov_deg".into(), hfov_deg, lo, hi)?;
    }
    in_range(
        None,
        "sim.camera_rate_hz".into(),
        sim.camera_rate_hz,
        1.0,
        60.0,
    )?;
    in_range(
        None,
        "sim.localisation_error_m".into(),
        sim.localisation_error_m,
        0.0,
        0.5,
    )?;
    in_range(
        None,
        "sim.localisation_error_deg".into(),
        sim.localisation_error_deg,
        0.0,
        20.0,
    )?;
    in_range(None, "sim.speed".into(), sim.speed, 0.0, crate::MAX_SPEED)?;
    check_depth_noise(&sim.depth_noise)?;
    let e = sim.execution_error();
    for (field, v, hi) in [
        ("sim.execution_error.arm_position_m", e.arm_position_m, 0.05),
        ("sim.execution_error.arm_angle_deg", e.arm_angle_deg, 10.0),
        ("sim.execution_error.odometry_ratio", e.odometry_ratio, 0.2),
        ("sim.execution_error.head_angle_deg", e.head_angle_deg, 5.0),
        ("sim.execution_error.ir_sigma_m", e.ir_sigma_m, 0.05),
    ] {
        in_range(None, field.into(), v, 0.0, hi)?;
    }
    let p = &f.penalties;
    for (field, v) in [
        ("penalties.dropped", p.dropped),
        ("penalties.knocked_over", p.knocked_over),
        ("penalties.collision", p.collision),
    ] {
        if v < 0 {
            return Err(fail(
                None,
                field.into(),
                v,
                "points >= 0 (they are subtracted)",
            ));
        }
    }
    Ok(())
}

/// Every body, door and person name is unique and none is `floor`.
/// The ranges of `[sim.depth_noise]`: those of structured-light and stereo depth cameras.
fn check_depth_noise(n: &crate::noise::NoiseModel) -> Check {
    let p = "sim.depth_noise";
    for (field, v, lo, hi) in [
        ("focal_px", n.focal_px, 50.0, 5000.0),
        ("baseline_m", n.baseline_m, 0.01, 0.5),
        ("disparity_sigma_px", n.disparity_sigma_px, 0.0, 2.0),
        ("disparity_step_px", n.disparity_step_px, 0.0, 1.0),
        ("min_range_m", n.min_range_m, 0.05, 10.0),
        ("max_range_m", n.max_range_m, 0.1, 20.0),
        ("grazing_deg", n.grazing_deg, 30.0, 90.0),
        ("edge_jump_ratio", n.edge_jump_ratio, 0.0, 1.0),
        ("shadow_dropout", n.shadow_dropout, 0.0, 1.0),
        ("edge_dropout", n.edge_dropout, 0.0, 1.0),
        ("correlated_sigma_px", n.correlated_sigma_px, 0.0, 1.0),
        ("correlated_cell_px", n.correlated_cell_px, 2.0, 640.0),
    ] {
        in_range(None, format!("{p}.{field}"), f64::from(v), lo, hi)?;
    }
    if n.min_range_m >= n.max_range_m {
        return Err(fail(
            None,
            format!("{p}.max_range_m"),
            n.max_range_m,
            &format!("more than min_range_m ({})", n.min_range_m),
        ));
    }
    Ok(())
}

fn check_names(f: &ScenarioFile) -> Result<BTreeSet<String>, FieldError> {
    let mut names = BTreeSet::new();
    let all = f
        .rooms
        .iter()
        .map(|r| ("room", &r.name))
        .chain(
            f.rooms
                .iter()
                .flat_map(|r| r.doors.iter().map(|d| ("door", &d.name))),
        )
        .chain(f.furniture.iter().map(|x| ("furniture", &x.name)))
        .chain(f.containers.iter().map(|x| ("container", &x.name)))
        .chain(f.objects.iter().map(|x| ("object", &x.name)))
        .chain(f.people.iter().map(|x| ("person", &x.name)));
    for (table, name) in all {
        let ok = !name.is_empty()
            && name != "floor"
            && !name.contains(':')
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
        if !ok {
            return Err(fail(
                Some(name),
                format!("{table}.name"),
                format!("\"{name}\""),
                "letters, digits, `_` and `-`, not `floor`",
            ));
        }
        if !names.insert(name.clone()) {
            return Err(fail(
                Some(name),
                format!("{table}[{name}].name"),
                format!("\"{name}\""),
                "a name no other entry uses",
            ));
        }
    }
    Ok(names)
}

fn check_furniture(fu: &super::FurnitureSpec) -> Check {
    let p = format!("furniture[{}]", fu.name);
    let e = Some(fu.name.as_str());
    finite(e, format!("{p}.center_m[0]"), fu.center_m[0])?;
    finite(e, format!("{p}.center_m[1]"), fu.center_m[1])?;
    finite(e, format!("{p}.yaw_deg"), fu.yaw_deg)?;
    in_range(e, format!("{p}.size_m[0]"), fu.size_m[0], 0.2, 5.0)?;
    in_range(e, format!("{p}.size_m[1]"), fu.size_m[1], 0.2, 3.0)?;
    let (lo, hi) = SURFACE_HEIGHT_RANGE_M;
    in_range(e, format!("{p}.height_m"), fu.height_m, lo, hi)?;
    in_range(e, format!("{p}.thickness_m"), fu.thickness_m, 0.005, 0.1)?;
    if fu.kind == FurnitureKind::Table && !fu.levels_m.is_empty() {
        return Err(fail(
            e,
            format!("{p}.levels_m"),
            format!("{:?}", fu.levels_m),
            "no levels for a table (only shelves have them)",
        ));
    }
    let mut below = 0.0;
    for (i, l) in fu.levels_m.iter().enumerate() {
        if !(l.is_finite() && *l >= below + fu.thickness_m + 0.1 && *l <= fu.height_m - 0.15) {
            return Err(fail(
                e,
                format!("{p}.levels_m[{i}]"),
                l,
                "ascending heights at least 0.1 m apart and 0.15 m below height_m",
            ));
        }
        below = *l;
    }
    Ok(())
}

fn check_shape(entry: &str, p: &str, s: &ShapeSpec) -> Check {
    let e = Some(entry);
    let ranges: Vec<(String, f64, f64, f64)> = match s {
        ShapeSpec::Box { size_m } => (0..3)
            .map(|i| (format!("box.size_m[{i}]"), size_m[i], 0.005, 2.0))
            .collect(),
        ShapeSpec::Cylinder { radius_m, height_m } => {
            vec![
                ("cylinder.radius_m".into(), *radius_m, 0.003, 1.0),
                ("cylinder.height_m".into(), *height_m, 0.005, 2.0),
            ]
        }
        ShapeSpec::Sphere { radius_m } => vec![("sphere.radius_m".into(), *radius_m, 0.003, 1.0)],
        ShapeSpec::Capsule { radius_m, length_m } => {
            vec![
                ("capsule.radius_m".into(), *radius_m, 0.003, 0.5),
                ("capsule.length_m".into(), *length_m, 0.0, 2.0),
            ]
        }
        ShapeSpec::Compound { parts } => return check_compound(entry, p, parts),
        ShapeSpec::Mesh { file, scale } => {
            let is_obj = Path::new(file)
                .extension()
                .is_some_and(|x| x.eq_ignore_ascii_case("obj"));
            if !is_obj {
                return Err(fail(
                    e,
                    format!("{p}.shape.mesh.file"),
                    format!("{file:?}"),
                    "a Wavefront OBJ file (`.obj`), relative to the scenario file",
                ));
            }
            vec![("mesh.scale".into(), *scale, MESH_SCALE[0], MESH_SCALE[1])]
        }
        ShapeSpec::ConvexHull { points_m } => {
            if points_m.len() < 4 {
                let n = format!("{} points", points_m.len());
                return Err(fail(
                    e,
                    format!("{p}.shape.convex_hull.points_m"),
                    n,
                    "at least 4 points not in one plane",
                ));
            }
            let mut out = Vec::new();
            for (i, q) in points_m.iter().enumerate() {
                out.extend(
                    (0..3).map(|k| (format!("convex_hull.points_m[{i}][{k}]"), q[k], -1.0, 1.0)),
                );
            }
            out
        }
    };
    for (field, v, lo, hi) in ranges {
        in_range(e, format!("{p}.shape.{field}"), v, lo, hi)?;
    }
    Ok(())
}

/// A compound's parts: one to [`MAX_COMPOUND_PARTS`], none a compound, each a valid shape
/// within a metre of the origin.
fn check_compound(entry: &str, p: &str, parts: &[PartSpec]) -> Check {
    let e = Some(entry);
    let field = format!("{p}.shape.compound.parts");
    if parts.is_empty() || parts.len() > MAX_COMPOUND_PARTS {
        return Err(fail(
            e,
            field,
            format!("{} parts", parts.len()),
            &format!("1 to {MAX_COMPOUND_PARTS} parts"),
        ));
    }
    for (i, part) in parts.iter().enumerate() {
        let at = format!("{field}[{i}]");
        let nested = match part.shape {
            ShapeSpec::Compound { .. } => Some("a compound"),
            ShapeSpec::Mesh { .. } => Some("a mesh"),
            _ => None,
        };
        if let Some(nested) = nested {
            return Err(fail(
                e,
                format!("{at}.shape"),
                nested,
                "a box, cylinder, sphere, capsule or convex hull (compounds do not nest; a mesh \
                 is a whole object's shape)",
            ));
        }
        check_shape(entry, &at, &part.shape)?;
        for k in 0..3 {
            in_range(e, format!("{at}.at_m[{k}]"), part.at_m[k], -1.0, 1.0)?;
            in_range(
                e,
                format!("{at}.rpy_deg[{k}]"),
                part.rpy_deg[k],
                -360.0,
                360.0,
            )?;
        }
    }
    Ok(())
}

fn check_placement(entry: &str, p: &str, pl: &PlacementSpec) -> Check {
    let e = Some(entry);
    match pl {
        PlacementSpec::Fixed { x_m, y_m, yaw_deg } => {
            let (m, deg) = (PLACEMENT_LIMIT_M, PLACEMENT_LIMIT_DEG);
            in_range(e, format!("{p}.placement.fixed.x_m"), *x_m, -m, m)?;
            in_range(e, format!("{p}.placement.fixed.y_m"), *y_m, -m, m)?;
            in_range(
                e,
                format!("{p}.placement.fixed.yaw_deg"),
                *yaw_deg,
                -deg,
                deg,
            )?;
        }
        PlacementSpec::Random { x_m, y_m, yaw_deg } => {
            for (name, r, limit) in [
                ("x_m", x_m, PLACEMENT_LIMIT_M),
                ("y_m", y_m, PLACEMENT_LIMIT_M),
                ("yaw_deg", yaw_deg, PLACEMENT_LIMIT_DEG),
            ] {
                ordered_range(e, format!("{p}.placement.random.{name}"), *r, limit)?;
            }
        }
        PlacementSpec::Anywhere {
            margin_m,
            gap_m,
            yaw_deg,
        } => {
            in_range(
                e,
                format!("{p}.placement.anywhere.margin_m"),
                *margin_m,
                0.0,
                1.0,
            )?;
            in_range(e, format!("{p}.placement.anywhere.gap_m"), *gap_m, 0.0, 1.0)?;
            ordered_range(
                e,
                format!("{p}.placement.anywhere.yaw_deg"),
                *yaw_deg,
                PLACEMENT_LIMIT_DEG,
            )?;
        }
        PlacementSpec::NextTo {
            object: _,
            gap_m,
            direction_deg,
            yaw_deg,
        } => {
            in_range(e, format!("{p}.placement.next_to.gap_m"), *gap_m, 0.0, 1.0)?;
            ordered_range(
                e,
                format!("{p}.placement.next_to.direction_deg"),
                *direction_deg,
                PLACEMENT_LIMIT_DEG,
            )?;
            ordered_range(
                e,
                format!("{p}.placement.next_to.yaw_deg"),
                *yaw_deg,
                PLACEMENT_LIMIT_DEG,
            )?;
        }
    }
    Ok(())
}

/// Placement coordinates (metres) and angles (degrees) lie within these, so that a range's
/// width stays finite (a draw from `[-1e308, 1e308]` has none) and every value fits an `f32`.
const PLACEMENT_LIMIT_M: f64 = 100.0;
const PLACEMENT_LIMIT_DEG: f64 = 720.0;

/// A `[min, max]` pair with `-limit <= min <= max <= limit`.
fn ordered_range(e: Option<&str>, field: String, r: [f64; 2], limit: f64) -> Check {
    in_range(e, format!("{field}[0]"), r[0], -limit, limit)?;
    if !(r[1] >= r[0] && r[1] <= limit) {
        return Err(fail(
            e,
            format!("{field}[1]"),
            r[1],
            &format!("a number from the range's first value to {limit}"),
        ));
    }
    Ok(())
}

fn check_container(c: &super::ContainerSpec) -> Check {
    let p = format!("container[{}]", c.name);
    let e = Some(c.name.as_str());
    let (min_half, height) = match &c.shape {
        ContainerShapeSpec::Box { size_m } => {
            for (i, v) in size_m.iter().enumerate() {
                in_range(e, format!("{p}.shape.box.size_m[{i}]"), *v, 0.03, 1.5)?;
            }
            (size_m[0].min(size_m[1]) / 2.0, size_m[2])
        }
        ContainerShapeSpec::Cylinder { radius_m, height_m } => {
            in_range(
                e,
                format!("{p}.shape.cylinder.radius_m"),
                *radius_m,
                0.015,
                0.75,
            )?;
            in_range(
                e,
                format!("{p}.shape.cylinder.height_m"),
                *height_m,
                0.03,
                1.5,
            )?;
            (*radius_m, *height_m)
        }
    };
    in_range(
        e,
        format!("{p}.wall_m"),
        c.wall_m,
        0.001,
        (min_half / 3.0).min(height / 3.0),
    )?;
    positive(&c.name, format!("{p}.mass_kg"), c.mass_kg)?;
    in_range(
        e,
        format!("{p}.friction"),
        c.friction,
        FRICTION[0],
        FRICTION[1],
    )?;
    in_range(
        e,
        format!("{p}.spill_angle_deg"),
        c.spill_angle_deg,
        5.0,
        175.0,
    )?;
    check_placement(&c.name, &p, &c.placement)
}

fn check_object(o: &super::ObjectSpec, held_by_person: bool) -> Check {
    let p = format!("object[{}]", o.name);
    let e = Some(o.name.as_str());
    check_shape(&o.name, &p, &o.shape)?;
    positive(&o.name, format!("{p}.mass_kg"), o.mass_kg)?;
    in_range(
        e,
        format!("{p}.friction"),
        o.friction,
        FRICTION[0],
        FRICTION[1],
    )?;
    match (&o.on, &o.placement, held_by_person) {
        (Some(_), Some(pl), false) => check_placement(&o.name, &p, pl),
        (None, None, true) => Ok(()),
        (_, _, true) => Err(fail(
            e,
            format!("{p}.on"),
            "given",
            "no `on` or `placement` for an object a person holds",
        )),
        (None, _, false) => Err(fail(
            e,
            format!("{p}.on"),
            "missing",
            "a furniture or container name, or `floor`",
        )),
        (Some(_), None, false) => Err(fail(
            e,
            format!("{p}.placement"),
            "missing",
            "`placement = { fixed = {…} }` or `{ random = {…} }`",
        )),
    }
}

/// `on` names `floor`, a furniture (shelves: `name:N`, N a level index), a container, or a
/// rigid object listed before the entry (a box standing on another).
fn check_support(
    names: &BTreeSet<String>,
    entry: &str,
    field: &str,
    on: &str,
    f: &ScenarioFile,
) -> Check {
    if on == "floor" {
        return Ok(());
    }
    let (base, level) = match on.split_once(':') {
        Some((b, l)) => (b, Some(l)),
        None => (on, None),
    };
    let furniture = f.furniture.iter().find(|x| x.name == base);
    let container = f.containers.iter().any(|x| x.name == base);
    let position = |name: &str| f.objects.iter().position(|o| o.name == name);
    let object_below = match (position(base), position(entry)) {
        (Some(below), Some(this)) => {
            let o = &f.objects[below];
            below < this && !o.deformable && o.placement.is_some()
        }
        _ => false,
    };
    let ok = match (furniture, level) {
        (Some(_), None) => true,
        (Some(fu), Some(l)) => l.parse::<usize>().is_ok_and(|i| i < fu.levels_m.len()),
        (None, None) => (container || object_below) && base != entry,
        (None, Some(_)) => false,
    };
    if ok {
        Ok(())
    } else {
        let known = names
            .iter()
            .filter(|n| {
                f.furniture.iter().any(|x| &x.name == *n)
                    || f.containers.iter().any(|x| &x.name == *n)
            })
            .cloned()
            .collect::<Vec<_>>()
            .join(", ");
        Err(fail(
            Some(entry),
            field.to_owned(),
            format!("\"{on}\""),
            &format!(
                "`floor`, a furniture or container name ({known}), `shelf:N` for a shelf level, or a rigid [[object]] listed before this one"
            ),
        ))
    }
}

/// A `next_to` placement names a container, or an object listed before the entry.
fn check_next_to(f: &ScenarioFile, entry: &str, p: &str, pl: &PlacementSpec) -> Check {
    let PlacementSpec::NextTo { object, .. } = pl else {
        return Ok(());
    };
    let position = |name: &str| f.objects.iter().position(|o| o.name == name);
    let container = |name: &str| f.containers.iter().position(|c| c.name == name);
    let earlier = match (position(object), position(entry)) {
        (Some(other), Some(this)) => other < this && f.objects[other].placement.is_some(),
        _ => match (container(object), container(entry)) {
            (Some(other), Some(this)) => other < this,
            (Some(_), None) => true,
            _ => false,
        },
    };
    if earlier {
        Ok(())
    } else {
        Err(fail(
            Some(entry),
            format!("{p}.placement.next_to.object"),
            format!("\"{object}\""),
            "a [[container]], or an [[object]] on a support listed before this one (containers are placed before objects)",
        ))
    }
}

fn check_people(f: &ScenarioFile) -> Check {
    for pe in &f.people {
        let p = format!("person[{}]", pe.name);
        let e = Some(pe.name.as_str());
        finite(e, format!("{p}.pose.x_m"), pe.pose.x_m)?;
        finite(e, format!("{p}.pose.y_m"), pe.pose.y_m)?;
        finite(e, format!("{p}.pose.yaw_deg"), pe.pose.yaw_deg)?;
        in_range(e, format!("{p}.height_m"), pe.height_m, 1.0, 2.2)?;
        in_range(e, format!("{p}.reach_m"), pe.reach_m, 0.05, 1.0)?;
        if let Some(h) = &pe.holds
            && !f.objects.iter().any(|o| &o.name == h)
        {
            return Err(fail(
                e,
                format!("{p}.holds"),
                format!("\"{h}\""),
                "the name of an [[object]] without `on` and `placement`",
            ));
        }
    }
    Ok(())
}

fn check_operator(f: &ScenarioFile) -> Check {
    for (i, o) in f.operator.iter().enumerate() {
        let ok = !o.topic.is_empty()
            && o.topic.split('/').all(|c| {
                !c.is_empty()
                    && c.chars()
                        .all(|ch| ch.is_ascii_alphanumeric() || ch == '_' || ch == '-')
            });
        if !ok {
            return Err(fail(
                None,
                format!("operator[{i}].topic"),
                format!("\"{}\"", o.topic),
                "`/`-separated words of letters, digits, `_` and `-`",
            ));
        }
        if o.text.is_empty() == o.one_of.is_empty() {
            return Err(fail(
                None,
                format!("operator[{i}]"),
                format!("text \"{}\" and one_of {:?}", o.text, o.one_of),
                "either `text = \"…\"` or `one_of = [\"…\", …]` (one or more answers)",
            ));
        }
        if let Some(k) = o.one_of.iter().position(String::is_empty) {
            return Err(fail(
                None,
                format!("operator[{i}].one_of[{k}]"),
                "\"\"",
                "a non-empty answer",
            ));
        }
        if let super::OperatorWhen::At { time_s } = o.when {
            in_range(
                None,
                format!("operator[{i}].when.at.time_s"),
                time_s,
                0.0,
                1e6,
            )?;
        }
    }
    Ok(())
}

fn check_score(f: &ScenarioFile) -> Check {
    for (i, s) in f.score.iter().enumerate() {
        let p = format!("score[{i}]");
        if s.points <= 0 {
            return Err(fail(None, format!("{p}.points"), s.points, "points > 0"));
        }
        check_predicate(f, &p, &s.predicate)?;
        if let Some(a) = &s.if_answer {
            let said = f
                .operator
                .iter()
                .any(|o| o.topic == a.topic && (o.text == a.text || o.one_of.contains(&a.text)));
            if !said {
                return Err(fail(
                    None,
                    format!("{p}.if_answer"),
                    format!("{{ topic = \"{}\", text = \"{}\" }}", a.topic, a.text),
                    "the topic of an [[operator]] entry and one of its answers (`text` or `one_of`)",
                ));
            }
        }
    }
    Ok(())
}

/// What kind of entry a predicate's name must refer to.
#[derive(Debug, Clone, Copy)]
enum Ref {
    Object,
    Container,
    Surface,
    Person,
    Door,
}

impl Ref {
    fn exists(self, f: &ScenarioFile, n: &str) -> bool {
        match self {
            Ref::Object => {
                f.objects.iter().any(|o| o.name == n) || f.containers.iter().any(|c| c.name == n)
            }
            Ref::Container => f.containers.iter().any(|c| c.name == n),
            Ref::Surface => {
                n == "floor"
                    || f.furniture
                        .iter()
                        .any(|x| Some(x.name.as_str()) == n.split(':').next())
            }
            Ref::Person => f.people.iter().any(|x| x.name == n),
            Ref::Door => f.rooms.iter().any(|r| r.doors.iter().any(|d| d.name == n)),
        }
    }

    fn valid(self) -> &'static str {
        match self {
            Ref::Object => "the name of an object or container",
            Ref::Container => "the name of a container",
            Ref::Surface => "a furniture name (`shelf:N` for a level) or `floor`",
            Ref::Person => "the name of a [[person]]",
            Ref::Door => "the name of a [[room.door]]",
        }
    }
}

/// The names a predicate refers to: `(field, name, kind)`.
fn references(predicate: &PredicateSpec) -> Vec<(&'static str, &str, Ref)> {
    match predicate {
        PredicateSpec::InContainer { object, container } => {
            vec![
                ("in_container.object", object, Ref::Object),
                ("in_container.container", container, Ref::Container),
            ]
        }
        PredicateSpec::OnSurface {
            object,
            surface,
            near,
            ..
        } => {
            let mut refs = vec![
                ("on_surface.object", object.as_str(), Ref::Object),
                ("on_surface.surface", surface.as_str(), Ref::Surface),
            ];
            refs.extend(near.as_deref().map(|n| ("on_surface.near", n, Ref::Object)));
            refs
        }
        PredicateSpec::HeldByPerson { object, person } => {
            vec![
                ("held_by_person.object", object, Ref::Object),
                ("held_by_person.person", person, Ref::Person),
            ]
        }
        PredicateSpec::RobotInRegion { .. } => Vec::new(),
        PredicateSpec::RobotThroughDoor { door } => {
            vec![("robot_through_door.door", door, Ref::Door)]
        }
        PredicateSpec::HeldByRobot { object, .. } => {
            vec![("held_by_robot.object", object, Ref::Object)]
        }
    }
}

/// Every name a predicate refers to exists, and its numbers are valid.
fn check_predicate(f: &ScenarioFile, p: &str, predicate: &PredicateSpec) -> Check {
    match predicate {
        PredicateSpec::OnSurface { within_m, .. } if !(within_m.is_finite() && *within_m > 0.0) => {
            return Err(fail(
                None,
                format!("{p}.predicate.on_surface.within_m"),
                within_m,
                "a finite number > 0",
            ));
        }
        PredicateSpec::RobotInRegion { min_m, max_m } => {
            for k in 0..2 {
                if !(min_m[k].is_finite() && max_m[k].is_finite() && max_m[k] > min_m[k]) {
                    return Err(fail(
                        None,
                        format!("{p}.predicate.robot_in_region.max_m[{k}]"),
                        max_m[k],
                        "a finite number above min_m",
                    ));
                }
            }
        }
        _ => {}
    }
    match references(predicate)
        .into_iter()
        .find(|(_, name, kind)| !kind.exists(f, name))
    {
        Some((field, name, kind)) => Err(fail(
            None,
            format!("{p}.predicate.{field}"),
            format!("\"{name}\""),
            kind.valid(),
        )),
        None => Ok(()),
    }
}
