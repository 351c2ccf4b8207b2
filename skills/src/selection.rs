//! Choosing one object among the perceived ones: filters by colour and size, then a preference.

use interfaces::PerceivedObject;

use crate::footprint::box_holds_xy;
use crate::stacking::stands_on;
use crate::values::Preference;

/// What `SelectObject` looks for.
#[derive(Debug, Clone, PartialEq)]
pub struct Criteria {
    /// How to rank the candidates.
    pub prefer: Preference,
    /// The colour the object must have (hue within `colour_tolerance_deg`).
    pub colour: Option<[u8; 3]>,
    /// Allowed angle between the colours as RGB directions, degrees.
    pub colour_tolerance_deg: f64,
    /// Lowest height above the plane, metres.
    pub min_height_m: Option<f64>,
    /// Largest height above the plane, metres.
    pub max_height_m: Option<f64>,
    /// Smallest largest horizontal extent, metres.
    pub min_extent_m: Option<f64>,
    /// Largest largest horizontal extent, metres.
    pub max_extent_m: Option<f64>,
    /// Skip objects lying inside a larger object's footprint (what was put into a basket).
    pub skip_contained: bool,
}

/// The angle between two colours seen as directions in RGB space, degrees; brightness (the
/// renderer shades by incidence) does not change it. Near-black colours have no direction
/// and match only each other.
pub fn colour_angle_deg(a: [u8; 3], b: [u8; 3]) -> f64 {
    let v = |c: [u8; 3]| [f64::from(c[0]), f64::from(c[1]), f64::from(c[2])];
    let (a, b) = (v(a), v(b));
    let norm = |c: [f64; 3]| (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
    let (na, nb) = (norm(a), norm(b));
    if na < 40.0 || nb < 40.0 {
        return if na < 40.0 && nb < 40.0 { 0.0 } else { 180.0 };
    }
    let cos = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (na * nb);
    cos.clamp(-1.0, 1.0).acos().to_degrees()
}

/// One line about an object, for messages and logs.
pub(crate) fn describe(o: &PerceivedObject) -> String {
    let colour = o.mean_rgb.map_or("no colour".to_owned(), |c| {
        format!("rgb {};{};{}", c[0], c[1], c[2])
    });
    format!(
        "#{} at ({:.2}, {:.2}) m, {:.2} m tall, {:.2} m long, {colour}",
        o.id, o.centroid_m[0], o.centroid_m[1], o.height_m, o.extents_m[0]
    )
}

/// True when `o`'s centre lies inside the footprint of a larger object of `objects` and `o`
/// does not stand on its top (a box on a flat box is not inside it).
fn contained(o: &PerceivedObject, objects: &[PerceivedObject]) -> bool {
    let size = |x: &PerceivedObject| x.extents_m[0] * x.extents_m[1];
    objects.iter().any(|c| {
        if c.id == o.id || size(c) <= size(o) {
            return false;
        }
        box_holds_xy(c, [o.centroid_m[0], o.centroid_m[1]], 0.0) && !stands_on(o, c)
    })
}

fn passes(o: &PerceivedObject, c: &Criteria) -> bool {
    let extent = o.extents_m[0].max(o.extents_m[1]);
    let colour_ok = match (c.colour, o.mean_rgb) {
        (None, _) => true,
        (Some(want), Some(have)) => colour_angle_deg(want, have) <= c.colour_tolerance_deg,
        (Some(_), None) => false,
    };
    colour_ok
        && c.min_height_m.is_none_or(|h| o.height_m >= h)
        && c.max_height_m.is_none_or(|h| o.height_m <= h)
        && c.min_extent_m.is_none_or(|e| extent >= e)
        && c.max_extent_m.is_none_or(|e| extent <= e)
}

fn rank(o: &PerceivedObject, prefer: Preference) -> f64 {
    let footprint = o.extents_m[0] * o.extents_m[1];
    match prefer {
        Preference::Closest => o.centroid_m[0].hypot(o.centroid_m[1]),
        Preference::Largest => -footprint,
        Preference::Smallest => footprint,
        Preference::Tallest => -o.height_m,
        Preference::Flattest => o.height_m,
    }
}

/// The best object that passes the criteria, or a message that lists what was seen.
pub fn select<'a>(
    objects: &'a [PerceivedObject],
    criteria: &Criteria,
) -> Result<&'a PerceivedObject, String> {
    objects
        .iter()
        .filter(|o| passes(o, criteria))
        .filter(|o| !(criteria.skip_contained && contained(o, objects)))
        .min_by(|a, b| rank(a, criteria.prefer).total_cmp(&rank(b, criteria.prefer)))
        .ok_or_else(|| {
            if objects.is_empty() {
                "no objects perceived".to_owned()
            } else {
                let seen: Vec<String> = objects.iter().map(describe).collect();
                format!(
                    "no object matches {}; perceived {}",
                    describe_criteria(criteria),
                    seen.join("; ")
                )
            }
        })
}

fn describe_criteria(c: &Criteria) -> String {
    let mut parts = Vec::new();
    if let Some(rgb) = c.colour {
        parts.push(format!(
            "colour {};{};{} (±{}°)",
            rgb[0], rgb[1], rgb[2], c.colour_tolerance_deg
        ));
    }
    if let Some(h) = c.min_height_m {
        parts.push(format!("height ≥ {h} m"));
    }
    if let Some(h) = c.max_height_m {
        parts.push(format!("height ≤ {h} m"));
    }
    if let Some(e) = c.min_extent_m {
        parts.push(format!("extent ≥ {e} m"));
    }
    if let Some(e) = c.max_extent_m {
        parts.push(format!("extent ≤ {e} m"));
    }
    if parts.is_empty() {
        "the criteria".to_owned()
    } else {
        parts.join(", ")
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use interfaces::{PackedU32, PointSet};

    fn object(id: u32, xy: [f64; 2], height_m: f64, rgb: [u8; 3]) -> PerceivedObject {
        PerceivedObject {
            id,
            centroid_m: [xy[0], xy[1], 0.8],
            box_center_m: [xy[0], xy[1], 0.8],
            extents_m: [0.07, 0.07, height_m],
            axes: [[1.0, 0.0], [0.0, 1.0]],
            height_m,
            point_count: 100,
            mean_rgb: Some(rgb),
            age_frames: 1,
            points: PointSet::default(),
            pixels: PackedU32::default(),
        }
    }

    fn criteria(prefer: Preference) -> Criteria {
        Criteria {
            prefer,
            colour: None,
            colour_tolerance_deg: 14.0,
            min_height_m: None,
            max_height_m: None,
            min_extent_m: None,
            max_extent_m: None,
            skip_contained: true,
        }
    }

    #[test]
    fn objects_inside_a_basket_are_skipped() {
        let mut basket = object(0, [0.5, 0.4], 0.09, [92, 54, 23]);
        basket.extents_m = [0.30, 0.22, 0.09];
        let can = object(1, [0.52, 0.38], 0.13, [47, 70, 156]);
        let cup = object(2, [0.6, -0.45], 0.10, [165, 23, 23]);
        let mut c = criteria(Preference::Closest);
        c.max_extent_m = Some(0.16);
        let objects = vec![basket, can, cup];
        assert_eq!(select(&objects, &c).unwrap().id, 2);
        c.skip_contained = false;
        assert_eq!(select(&objects, &c).unwrap().id, 1);
    }

    #[test]
    fn closest_and_colour_and_height() {
        let objects = vec![
            object(0, [0.9, 0.1], 0.10, [105, 15, 15]), // dark red: shaded
            object(1, [0.6, -0.2], 0.14, [20, 85, 30]),
            object(2, [0.7, 0.3], 0.05, [30, 40, 150]),
        ];
        assert_eq!(
            select(&objects, &criteria(Preference::Closest)).unwrap().id,
            1
        );
        let mut red = criteria(Preference::Closest);
        red.colour = Some([210, 30, 30]);
        assert_eq!(select(&objects, &red).unwrap().id, 0);
        assert_eq!(
            select(&objects, &criteria(Preference::Flattest))
                .unwrap()
                .id,
            2
        );
        let mut tall = criteria(Preference::Closest);
        tall.min_height_m = Some(0.2);
        let e = select(&objects, &tall).unwrap_err();
        assert!(e.contains("height ≥ 0.2 m") && e.contains("#2"), "{e}");
    }

    #[test]
    fn brightness_does_not_change_the_hue() {
        assert!(colour_angle_deg([210, 30, 30], [100, 14, 14]) < 1.0);
        assert!(colour_angle_deg([210, 30, 30], [40, 170, 60]) > 40.0);
        assert_eq!(colour_angle_deg([10, 10, 10], [200, 200, 200]), 180.0);
    }
}
