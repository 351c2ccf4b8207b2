//! An object's perceived box seen from above: whether a horizontal point lies within it.

use interfaces::PerceivedObject;

/// True when the horizontal point `xy` (base frame, metres) lies within `o`'s box along its
/// axes, each half extent grown by `margin_m`; points on the grown box's edge count as within.
pub(crate) fn box_holds_xy(o: &PerceivedObject, xy: [f64; 2], margin_m: f64) -> bool {
    let (dx, dy) = (xy[0] - o.box_center_m[0], xy[1] - o.box_center_m[1]);
    let [a0, a1] = o.axes;
    (dx * a0[0] + dy * a0[1]).abs() <= 0.5 * o.extents_m[0] + margin_m
        && (dx * a1[0] + dy * a1[1]).abs() <= 0.5 * o.extents_m[1] + margin_m
}
