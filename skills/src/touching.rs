//! What touches an object about to be grasped, and which way to lift it clear.
//!
//! A cup touching a flat box, lifted straight up (or backed off along a grasp that comes in
//! beside the box), rubs the box with the arm's few millimetres of error: a collision that
//! pushes both. The scene's points just outside the object's footprint say where the
//! neighbour is; the lift backs off from them.

use interfaces::{PerceivedObject, SceneObjects};

use crate::footprint::box_holds_xy;
use crate::grasp_plan::obstacles;

/// Horizontal distance outside the object's box within which another point touches it,
/// metres (the perceived box falls short of the object by up to a centimetre each side).
const TOUCH_M: f64 = 0.025;
/// Height above the support below which points are the support itself, metres.
const ABOVE_SUPPORT_M: f64 = 0.012;
/// Fewest touching points that make a neighbour.
const MIN_POINTS: usize = 10;
/// Shortest offset of the touching points' mean from the object's centre that gives a
/// direction, metres (neighbours all around cancel out).
const MIN_OFFSET_M: f64 = 0.01;

/// The horizontal unit vector (base frame) pointing from what touches `object` in `scene`
/// towards it, when something does; the support is at `support_height_m`.
pub(crate) fn away_from_touching(
    scene: &SceneObjects,
    object: &PerceivedObject,
    support_height_m: f64,
) -> Option<[f64; 2]> {
    let points = obstacles(scene, object.id).to_points().ok()?;
    let [cx, cy, _] = object.box_center_m;
    let top_z = support_height_m + object.height_m;
    let (mut sum, mut n) = ([0.0, 0.0], 0usize);
    for p in &points {
        let (x, y, z) = (f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
        if z < support_height_m + ABOVE_SUPPORT_M || z > top_z + TOUCH_M {
            continue;
        }
        if box_holds_xy(object, [x, y], TOUCH_M) {
            sum[0] += x - cx;
            sum[1] += y - cy;
            n += 1;
        }
    }
    if n < MIN_POINTS {
        return None;
    }
    let mean = [sum[0] / n as f64, sum[1] / n as f64];
    let length = mean[0].hypot(mean[1]);
    (length >= MIN_OFFSET_M).then(|| [-mean[0] / length, -mean[1] / length])
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use interfaces::{PackedU32, PointSet, Pose2, StageTimings};

    /// A box's top face of points every 5 mm, standing on the table at 0.75 m.
    fn object(id: u32, center: [f64; 2], size: [f64; 3]) -> PerceivedObject {
        let mut pts = Vec::new();
        let steps = |len: f64| (len / 0.005).round() as usize;
        for i in 0..=steps(size[0]) {
            for j in 0..=steps(size[1]) {
                let x = center[0] - size[0] / 2.0 + 0.005 * i as f64;
                let y = center[1] - size[1] / 2.0 + 0.005 * j as f64;
                pts.push([x as f32, y as f32, (0.75 + size[2]) as f32]);
            }
        }
        PerceivedObject {
            id,
            centroid_m: [center[0], center[1], 0.75 + size[2] / 2.0],
            box_center_m: [center[0], center[1], 0.75 + size[2] / 2.0],
            extents_m: size,
            axes: [[1.0, 0.0], [0.0, 1.0]],
            height_m: size[2],
            point_count: pts.len() as u32,
            mean_rgb: None,
            age_frames: 1,
            points: PointSet::from_points(&pts),
            pixels: PackedU32::default(),
        }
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
    fn a_cup_touching_a_flat_box_is_lifted_away_from_it() {
        // The cup at y = 0.1, the flat box touching it on its right (−y).
        let cup = object(1, [0.8, 0.1], [0.07, 0.07, 0.09]);
        let flat = object(0, [0.8, 0.0], [0.09, 0.12, 0.06]);
        let s = scene(vec![flat, cup.clone()]);
        let away = away_from_touching(&s, &cup, 0.75).unwrap();
        assert!(away[1] > 0.95, "{away:?}");
        // Alone, nothing to lift away from.
        assert_eq!(
            away_from_touching(&scene(vec![cup.clone()]), &cup, 0.75),
            None
        );
        // A neighbour 10 cm away does not touch it.
        let far = object(0, [0.8, -0.05], [0.09, 0.04, 0.06]);
        assert_eq!(
            away_from_touching(&scene(vec![far, cup.clone()]), &cup, 0.75),
            None
        );
    }
}
