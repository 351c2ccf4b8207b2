//! Where to drop an object into a container: a spot inside its footprint where the object fits
//! beside what already lies in it, nearest the arm, and the height to drop from.

use interfaces::{ConvexHull, PerceivedObject, SceneObjects};

/// Grid steps across the container's footprint when looking for a free spot.
const STEPS: usize = 5;
/// Gap kept from the outside of the container's wall (its thickness plus what perception and
/// localisation may be off by), metres.
const WALL_GAP_M: f64 = 0.025;

/// The spot and the height the dropped object's bottom must clear.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DropSpot {
    /// Where the object's centre goes, base frame, metres.
    pub xy_m: [f64; 2],
    /// Height above the plane the object's bottom must clear: the rim, or the top of the
    /// contents when the spot overlaps them.
    pub clear_height_m: f64,
}

/// The convex hull of a container's points seen from above, base frame: a spot lies inside
/// the container with a margin when it lies that deep inside the hull. Unlike the box along the
/// perceived axes it does not depend on them: a square footprint's area moments are equal, so
/// its perceived axes are any pair, and a box along a pair turned 45° from the walls is √2 as
/// wide as the square, its corners outside it.
fn footprint(container: &PerceivedObject) -> Option<ConvexHull> {
    let points = container.points.to_points().ok()?;
    let hull = ConvexHull::of_xy(points.iter().map(|p| [p[0], p[1]]));
    (hull.vertices().len() >= 3).then_some(hull)
}

/// How far short of the margin a spot may come in the [`footprint`] test, metres: spots on the
/// grid's edge lie at the margin exactly from the box's walls (the box bounds the same
/// points), and the test is to catch spots outside the container, centimetres beyond.
const FOOTPRINT_TOLERANCE_M: f64 = 0.01;

/// Points higher than this above the plane, inside the walls, are contents, metres.
const CONTENT_ABOVE_M: f64 = 0.025;
/// Band inside the outer footprint taken by the walls, metres.
const WALL_BAND_M: f64 = 0.02;

/// What lies inside a container, from the points of every perceived object (contents
/// touching a wall are clustered with the container itself, so objects alone would miss them).
#[derive(Debug, Clone, PartialEq, Default)]
struct Contents {
    /// Horizontal positions of the points, base frame, metres.
    xy_m: Vec<[f64; 2]>,
    /// Height of the highest of them above the plane, metres.
    top_m: f64,
}

fn contents(scene: &SceneObjects, container: &PerceivedObject, plane_z_m: f64) -> Contents {
    let [cx, cy, _] = container.box_center_m;
    let [a0, a1] = container.axes;
    let inner = [
        container.extents_m[0] / 2.0 - WALL_BAND_M,
        container.extents_m[1] / 2.0 - WALL_BAND_M,
    ];
    let mut out = Contents::default();
    for o in &scene.objects {
        let Ok(points) = o.points.to_points() else {
            continue;
        };
        for p in points {
            let (x, y, h) = (
                f64::from(p[0]),
                f64::from(p[1]),
                f64::from(p[2]) - plane_z_m,
            );
            let (dx, dy) = (x - cx, y - cy);
            let inside = (dx * a0[0] + dy * a0[1]).abs() < inner[0]
                && (dx * a1[0] + dy * a1[1]).abs() < inner[1];
            if inside && h > CONTENT_ABOVE_M {
                out.xy_m.push([x, y]);
                out.top_m = out.top_m.max(h);
            }
        }
    }
    out
}

/// The free spot for an object of horizontal radius `held_radius_m` in `container`, standing
/// on a plane at `plane_z_m`: among the spots where it fits beside what is already inside,
/// the one nearest to `reach_from_xy_m` (the arm's shoulder: the container fills from its
/// near side and keeps room) and within `reach_xy_m` of it; where nothing fits, the spot with
/// the most room, cleared from above the contents. Every spot but the box centre lies inside
/// the hull of the container's points by the held object's radius and the wall gap, less
/// [`FOOTPRINT_TOLERANCE_M`] (see [`footprint`]).
pub fn drop_spot(
    scene: &SceneObjects,
    container: &PerceivedObject,
    plane_z_m: f64,
    held_radius_m: f64,
    reach_from_xy_m: [f64; 2],
    reach_xy_m: f64,
) -> DropSpot {
    let inside = contents(scene, container, plane_z_m);
    let [cx, cy, _] = container.box_center_m;
    let [a0, a1] = container.axes;
    let margin = held_radius_m + WALL_GAP_M;
    let span = |extent: f64| (extent / 2.0 - margin).max(0.0);
    let (s0, s1) = (span(container.extents_m[0]), span(container.extents_m[1]));
    let clearance = |p: [f64; 2]| {
        inside
            .xy_m
            .iter()
            .map(|q| (q[0] - p[0]).hypot(q[1] - p[1]))
            .fold(f64::INFINITY, f64::min)
    };
    let footprint = footprint(container);
    let step = |i: usize, s: f64| -s + 2.0 * s * i as f64 / (STEPS - 1) as f64;
    let mut roomiest = ([cx, cy], clearance([cx, cy]));
    let mut packed: Option<([f64; 2], f64)> = None;
    let mut roomiest_reachable = false;
    for i in 0..STEPS {
        for j in 0..STEPS {
            let (u, v) = (step(i, s0), step(j, s1));
            let p = [cx + u * a0[0] + v * a1[0], cy + u * a0[1] + v * a1[1]];
            if footprint
                .as_ref()
                .is_some_and(|f| f.depth_inside(p) < margin - FOOTPRINT_TOLERANCE_M)
            {
                continue;
            }
            let c = clearance(p);
            let from_arm = (p[0] - reach_from_xy_m[0]).hypot(p[1] - reach_from_xy_m[1]);
            // Roomiest among the reachable spots (any spot while none is reachable).
            let reachable = from_arm <= reach_xy_m;
            let roomier = c > roomiest.1 + 1e-9;
            if (reachable && !roomiest_reachable) || (reachable == roomiest_reachable && roomier) {
                roomiest = (p, c);
                roomiest_reachable = reachable;
            }
            let fits = c >= held_radius_m + WALL_GAP_M && from_arm <= reach_xy_m;
            if fits && packed.is_none_or(|(_, d)| from_arm < d - 1e-9) {
                packed = Some((p, from_arm));
            }
        }
    }
    let best = match packed {
        Some((p, _)) => (p, clearance(p)),
        None => roomiest,
    };
    let clear_height_m = if best.1 < held_radius_m {
        inside.top_m.max(container.height_m)
    } else {
        container.height_m
    };
    DropSpot {
        xy_m: best.0,
        clear_height_m,
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use interfaces::{PackedU32, PointSet, Pose2, StageTimings};

    /// A box of points (its top face and sides) standing on the plane at z = 0.75.
    fn object(id: u32, xy: [f64; 2], extents: [f64; 3]) -> PerceivedObject {
        let mut pts = Vec::new();
        let n = 8;
        for i in 0..=n {
            for j in 0..=n {
                let u = -extents[0] / 2.0 + extents[0] * i as f64 / n as f64;
                let v = -extents[1] / 2.0 + extents[1] * j as f64 / n as f64;
                let on_wall = i == 0 || j == 0 || i == n || j == n;
                let z = if on_wall { extents[2] } else { 0.005 };
                pts.push([(xy[0] + u) as f32, (xy[1] + v) as f32, (0.75 + z) as f32]);
            }
        }
        PerceivedObject {
            id,
            centroid_m: [xy[0], xy[1], 0.8],
            box_center_m: [xy[0], xy[1], 0.8],
            extents_m: extents,
            axes: [[1.0, 0.0], [0.0, 1.0]],
            height_m: extents[2],
            point_count: 100,
            mean_rgb: None,
            age_frames: 1,
            points: PointSet::from_points(&pts),
            pixels: PackedU32::default(),
        }
    }

    /// A solid object: points on its top face only.
    fn solid(id: u32, xy: [f64; 2], extents: [f64; 3]) -> PerceivedObject {
        let mut o = object(id, xy, extents);
        let pts: Vec<[f32; 3]> = o
            .points
            .to_points()
            .unwrap()
            .into_iter()
            .map(|p| [p[0], p[1], (0.75 + extents[2]) as f32])
            .collect();
        o.points = PointSet::from_points(&pts);
        o
    }

    fn scene(objects: Vec<PerceivedObject>) -> SceneObjects {
        SceneObjects {
            frame_sequence: 0,
            stamp_s: 0.0,
            t_map_base: Pose2::default(),
            plane: None,
            objects,
            other_points: PointSet::default(),
            note: None,
            timings: StageTimings::default(),
            dropped_frames: 0,
        }
    }

    #[test]
    fn an_empty_container_is_filled_from_a_corner() {
        let basket = object(0, [0.5, 0.3], [0.30, 0.22, 0.09]);
        let s = scene(vec![basket.clone()]);
        let spot = drop_spot(&s, &basket, 0.75, 0.035, [0.0, -0.2], 1.0);
        assert!(
            (spot.xy_m[0] - 0.5).abs() > 0.08 && (spot.xy_m[1] - 0.3).abs() > 0.04,
            "{spot:?}"
        );
        assert!((spot.xy_m[0] - 0.5).abs() <= 0.15 - 0.035);
        // The near corner on the arm's side.
        assert!(spot.xy_m[0] < 0.5 && spot.xy_m[1] < 0.3, "{spot:?}");
        assert_eq!(spot.clear_height_m, 0.09);
        // A bowl the object just fits in takes it in the middle.
        let bowl = object(0, [0.5, 0.3], [0.12, 0.12, 0.06]);
        let spot = drop_spot(
            &scene(vec![bowl.clone()]),
            &bowl,
            0.75,
            0.035,
            [0.0, -0.2],
            1.0,
        );
        assert!((spot.xy_m[0] - 0.5).abs() < 1e-9 && (spot.xy_m[1] - 0.3).abs() < 1e-9);
    }

    #[test]
    fn a_box_inside_moves_the_spot_away_and_keeps_the_rim_height() {
        // A 0.30 x 0.22 basket with a tea box in its middle: the can goes beside it.
        let basket = object(0, [0.5, 0.3], [0.30, 0.22, 0.14]);
        let tea = solid(1, [0.5, 0.3], [0.09, 0.06, 0.14]);
        let s = scene(vec![basket.clone(), tea]);
        let spot = drop_spot(&s, &basket, 0.75, 0.033, [0.0, -0.2], 1.0);
        // Nothing of the tea box (its corners are 0.054 m from its centre) under the can.
        let d = (spot.xy_m[0] - 0.5).hypot(spot.xy_m[1] - 0.3);
        assert!(
            d - 0.054 >= 0.033,
            "spot {:?} is {d} m from the tea box",
            spot.xy_m
        );
        // The spot stays inside the walls.
        assert!((spot.xy_m[0] - 0.5).abs() <= 0.15 - 0.033);
        assert!((spot.xy_m[1] - 0.3).abs() <= 0.11 - 0.033);
        assert_eq!(spot.clear_height_m, 0.14);
    }

    #[test]
    fn spots_out_of_reach_are_not_chosen() {
        let basket = object(0, [0.5, 0.3], [0.30, 0.22, 0.09]);
        let tea = solid(1, [0.42, 0.24], [0.09, 0.06, 0.14]);
        let s = scene(vec![basket.clone(), tea]);
        let shoulder = [0.0, -0.2];
        let spot = drop_spot(&s, &basket, 0.75, 0.033, shoulder, 0.70);
        let d = (spot.xy_m[0] - shoulder[0]).hypot(spot.xy_m[1] - shoulder[1]);
        assert!(d <= 0.70, "{spot:?} is {d} m from the shoulder");
    }

    #[test]
    fn contents_merged_into_the_container_still_count() {
        // A can in a corner, clustered with the basket: its points are the basket's.
        let mut basket = object(0, [0.5, 0.3], [0.30, 0.22, 0.09]);
        let can = solid(9, [0.61, 0.37], [0.066, 0.066, 0.12]);
        let mut pts = basket.points.to_points().unwrap();
        pts.extend(can.points.to_points().unwrap());
        basket.points = PointSet::from_points(&pts);
        let s = scene(vec![basket.clone()]);
        let spot = drop_spot(&s, &basket, 0.75, 0.035, [0.0, -0.2], 1.0);
        let d = (spot.xy_m[0] - 0.61).hypot(spot.xy_m[1] - 0.37);
        assert!(
            d > 0.035 + 0.033,
            "spot {:?} is {d} m from the can",
            spot.xy_m
        );
    }

    /// A square bin turned 20° whose perceived axes lie 45° from its walls (a square's area
    /// moments are equal, so any pair is principal): the box along them is 0.42 m wide. The
    /// spot chosen in a corner of that box was outside the bin, and the object landed on the
    /// floor beside it.
    #[test]
    fn spots_stay_inside_a_square_bin_whatever_its_perceived_axes() {
        let (side, wall_h) = (0.30, 0.40);
        let turn = 20f64.to_radians();
        let (s, c) = turn.sin_cos();
        let centre = [0.6, -0.15];
        let mut pts = Vec::new();
        let n = 30;
        for i in 0..=n {
            for j in 0..=n {
                let (u, v) = (
                    -side / 2.0 + side * f64::from(i) / f64::from(n),
                    -side / 2.0 + side * f64::from(j) / f64::from(n),
                );
                let rim = i == 0 || j == 0 || i == n || j == n;
                let z = if rim { wall_h } else { 0.01 };
                let (x, y) = (centre[0] + c * u - s * v, centre[1] + s * u + c * v);
                pts.push([x as f32, y as f32, z as f32]);
            }
        }
        let diag = std::f64::consts::FRAC_1_SQRT_2;
        let (a, b) = (
            (turn + std::f64::consts::FRAC_PI_4).cos(),
            (turn + std::f64::consts::FRAC_PI_4).sin(),
        );
        let bin = PerceivedObject {
            id: 0,
            centroid_m: [centre[0], centre[1], 0.2],
            box_center_m: [centre[0], centre[1], 0.2],
            extents_m: [side * 2.0 * diag, side * 2.0 * diag, wall_h],
            axes: [[a, b], [-b, a]],
            height_m: wall_h,
            point_count: pts.len() as u32,
            mean_rgb: None,
            age_frames: 1,
            points: PointSet::from_points(&pts),
            pixels: PackedU32::default(),
        };
        let floor = scene(vec![bin.clone()]);
        for (radius, shoulder) in [
            (0.03, [0.0, -0.2]),
            (0.035, [0.0, 0.2]),
            (0.05, [0.3, -0.6]),
        ] {
            let spot = drop_spot(&floor, &bin, 0.0, radius, shoulder, 1.0);
            // In the bin's own frame the spot keeps the radius and the wall gap from each wall.
            let (dx, dy) = (spot.xy_m[0] - centre[0], spot.xy_m[1] - centre[1]);
            let (u, v) = (c * dx + s * dy, -s * dx + c * dy);
            let limit = side / 2.0 - radius - WALL_GAP_M + FOOTPRINT_TOLERANCE_M + 1e-3;
            assert!(
                u.abs() <= limit && v.abs() <= limit,
                "radius {radius}: spot {:?} is at ({u:.3}, {v:.3}) in the bin, beyond {limit:.3}",
                spot.xy_m
            );
        }
    }

    #[test]
    fn a_full_container_is_cleared_from_above() {
        let bowl = object(0, [0.5, 0.3], [0.12, 0.12, 0.06]);
        let apple = solid(1, [0.5, 0.3], [0.08, 0.08, 0.09]);
        let s = scene(vec![bowl.clone(), apple]);
        let spot = drop_spot(&s, &bowl, 0.75, 0.035, [0.0, -0.2], 1.0);
        assert!((spot.clear_height_m - 0.09).abs() < 1e-6);
    }
}
