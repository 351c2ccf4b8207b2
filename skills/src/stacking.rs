//! What a perceived object stands on: the support plane, or the top of another object.
//!
//! An object standing on another (a small box on a flat box) is perceived as its own segment
//! whose bottom lies at the other's top; the other's points around it are that top face. The
//! grasp planner must then plan from that face, not from the table: grasp heights are measured
//! from the support, and the face under the object, below every pose the hand takes, is no
//! obstacle. A can in a basket differs: its bottom may be seen at the basket's rim, but the
//! basket's points around it are its walls and floor, not a face at that height.

use interfaces::PerceivedObject;

use crate::footprint::box_holds_xy;

/// Horizontal distance from an object's footprint within which the other's points are beside
/// it, metres.
const BESIDE_M: f64 = 0.03;
/// Band around the object's bottom in which the other's points count as the face it stands on,
/// metres (the depth noise at a metre and a half is a few millimetres).
const FACE_BAND_M: f64 = 0.012;
/// Fraction of the other's points beside the object that must lie in the band: a top face,
/// not the floor of a container (its side faces, and a neighbour perceived as one with it,
/// may take the rest).
const MIN_FACE_FRACTION: f64 = 0.3;
/// Fewest points of the face beside the object.
const MIN_FACE_POINTS: usize = 20;
/// Quantile of the object's point heights taken as its bottom (a few stray low points at its
/// edges do not count).
const BOTTOM_QUANTILE: f64 = 0.02;

/// The object `o` stands on and the height of its top face there (base frame, metres), when
/// `o` stands on another object of `objects` rather than on the support plane.
///
/// Needs the objects' points (a perception query with points); without them nothing stands on
/// anything.
pub(crate) fn standing_on<'a>(
    o: &PerceivedObject,
    objects: &'a [PerceivedObject],
) -> Option<(&'a PerceivedObject, f64)> {
    let bottom_z = bottom_m(o)?;
    objects
        .iter()
        .filter(|c| c.id != o.id)
        .filter_map(|c| face_beside(o, c, bottom_z).map(|z| (c, z)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

/// True when `o` stands on `c`'s top face (see [`standing_on`]).
pub(crate) fn stands_on(o: &PerceivedObject, c: &PerceivedObject) -> bool {
    c.id != o.id && bottom_m(o).is_some_and(|z| face_beside(o, c, z).is_some())
}

/// The height of the object's lowest points, the `BOTTOM_QUANTILE` of their heights.
fn bottom_m(o: &PerceivedObject) -> Option<f64> {
    let points = o.points.to_points().ok()?;
    let mut z: Vec<f32> = points.iter().map(|p| p[2]).collect();
    if z.is_empty() {
        return None;
    }
    let k = ((z.len() - 1) as f64 * BOTTOM_QUANTILE) as usize;
    let (_, v, _) = z.select_nth_unstable_by(k, f32::total_cmp);
    Some(f64::from(*v))
}

/// The median height of `c`'s points beside `o` when they form a face at `o`'s bottom.
fn face_beside(o: &PerceivedObject, c: &PerceivedObject, bottom_z: f64) -> Option<f64> {
    let top_z = c.box_center_m[2] + 0.5 * c.height_m;
    if (top_z - bottom_z).abs() > 2.0 * FACE_BAND_M {
        return None;
    }
    // Only over `c`: its centre inside `c`'s footprint. An object hidden behind a lower one
    // shows its lowest points at that one's top edge, and a flat neighbour (a plate, a tray)
    // has its top at the height of another object's bottom, but neither holds it up.
    if !box_holds_xy(c, [o.box_center_m[0], o.box_center_m[1]], 0.0) {
        return None;
    }
    let beside = |p: &[f32; 3]| box_holds_xy(o, [f64::from(p[0]), f64::from(p[1])], BESIDE_M);
    let points = c.points.to_points().ok()?;
    let near: Vec<f64> = points
        .iter()
        .filter(|p| beside(p))
        .map(|p| f64::from(p[2]))
        .collect();
    let mut face: Vec<f64> = near
        .iter()
        .copied()
        .filter(|z| (z - bottom_z).abs() <= FACE_BAND_M)
        .collect();
    if face.len() < MIN_FACE_POINTS || (face.len() as f64) < MIN_FACE_FRACTION * near.len() as f64 {
        return None;
    }
    let mid = face.len() / 2;
    let (_, z, _) = face.select_nth_unstable_by(mid, f64::total_cmp);
    Some(*z)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use interfaces::{PackedU32, PointSet};

    /// An axis-aligned box's visible points: its top face and its front face (towards −x),
    /// every 5 mm, standing at `bottom_z`.
    fn box_object(id: u32, center: [f64; 2], size: [f64; 3], bottom_z: f64) -> PerceivedObject {
        let mut pts = Vec::new();
        let steps = |len: f64| (len / 0.005).round() as usize;
        let (x0, y0) = (center[0] - size[0] / 2.0, center[1] - size[1] / 2.0);
        for i in 0..=steps(size[0]) {
            for j in 0..=steps(size[1]) {
                let (x, y) = (x0 + 0.005 * i as f64, y0 + 0.005 * j as f64);
                pts.push([x as f32, y as f32, (bottom_z + size[2]) as f32]);
            }
        }
        for j in 0..=steps(size[1]) {
            for k in 0..=steps(size[2]) {
                let (y, z) = (y0 + 0.005 * j as f64, bottom_z + 0.005 * k as f64);
                pts.push([x0 as f32, y as f32, z as f32]);
            }
        }
        object(id, center, size, bottom_z, pts)
    }

    fn object(
        id: u32,
        center: [f64; 2],
        size: [f64; 3],
        bottom_z: f64,
        pts: Vec<[f32; 3]>,
    ) -> PerceivedObject {
        let plane_z = 0.75;
        let top = bottom_z + size[2] - plane_z;
        PerceivedObject {
            id,
            centroid_m: [center[0], center[1], bottom_z + size[2] / 2.0],
            box_center_m: [center[0], center[1], plane_z + top / 2.0],
            extents_m: [size[0], size[1], top],
            axes: [[1.0, 0.0], [0.0, 1.0]],
            height_m: top,
            point_count: pts.len() as u32,
            mean_rgb: None,
            age_frames: 1,
            points: PointSet::from_points(&pts),
            pixels: PackedU32::default(),
        }
    }

    #[test]
    fn a_box_on_a_flat_box_stands_on_its_top_face() {
        // The flat box's top face without the part the small box covers.
        let mut flat = box_object(0, [0.8, 0.0], [0.09, 0.12, 0.06], 0.75);
        let covered = |p: &[f32; 3]| (p[0] - 0.8).abs() < 0.025 && p[1].abs() < 0.03;
        let pts: Vec<[f32; 3]> = flat
            .points
            .to_points()
            .unwrap()
            .into_iter()
            .filter(|p| !(covered(p) && p[2] > 0.80))
            .collect();
        flat.points = PointSet::from_points(&pts);
        let small = box_object(1, [0.8, 0.0], [0.05, 0.06, 0.05], 0.81);
        let cup = box_object(2, [0.8, 0.095], [0.07, 0.07, 0.09], 0.75);
        let objects = vec![flat, small, cup];
        let (on, z) = standing_on(&objects[1], &objects).unwrap();
        assert_eq!(on.id, 0);
        assert!((z - 0.81).abs() < 1e-6, "{z}");
        assert!(standing_on(&objects[0], &objects).is_none());
        assert!(
            standing_on(&objects[2], &objects).is_none(),
            "the cup beside the flat box stands on the table"
        );
    }

    /// A box hidden behind a lower box, seen only above that one's top edge, and a box beside
    /// a flat tray whose top is at the box's bottom: neither stands on the lower one.
    #[test]
    fn an_object_behind_or_beside_a_lower_one_does_not_stand_on_it() {
        let flat = box_object(0, [0.8, 0.0], [0.09, 0.12, 0.06], 0.75);
        // Behind the flat box (towards +x), its visible part starting at the flat box's top.
        let behind = box_object(1, [0.88, 0.0], [0.07, 0.07, 0.04], 0.81);
        let objects = vec![flat, behind];
        assert!(standing_on(&objects[1], &objects).is_none());
        let tray = box_object(0, [0.8, 0.0], [0.2, 0.2, 0.015], 0.75);
        let beside = box_object(1, [0.8, 0.135], [0.06, 0.06, 0.1], 0.765);
        let objects = vec![tray, beside];
        assert!(standing_on(&objects[1], &objects).is_none());
        // Moved onto the tray, it stands on it.
        let on = box_object(1, [0.8, 0.05], [0.06, 0.06, 0.1], 0.765);
        let objects = vec![objects[0].clone(), on];
        assert!(standing_on(&objects[1], &objects).is_some());
    }

    #[test]
    fn a_can_seen_over_a_basket_rim_does_not_stand_on_the_basket() {
        // A basket 0.09 m tall: its rim, and its floor 1 cm above the table around the can.
        let mut pts = Vec::new();
        for i in 0..=60 {
            for j in 0..=44 {
                let (x, y) = (0.65 + 0.005 * f64::from(i), -0.11 + 0.005 * f64::from(j));
                let rim = i == 0 || i == 60 || j == 0 || j == 44;
                let z = if rim { 0.84 } else { 0.76 };
                pts.push([x as f32, y as f32, z as f32]);
            }
        }
        let basket = object(0, [0.8, 0.0], [0.30, 0.22, 0.09], 0.75, pts);
        // Only the can's part above the rim is seen.
        let can = box_object(1, [0.8, 0.0], [0.066, 0.066, 0.04], 0.84);
        let objects = vec![basket, can];
        assert!(standing_on(&objects[1], &objects).is_none());
    }
}
