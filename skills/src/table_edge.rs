//! Where the support plane's edge lies in front of the robot, from the plane's convex hull.

/// The near edge of a hull, seen along the robot's x axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    /// Distance from the base origin to the edge along x, metres.
    pub distance_m: f64,
    /// Angle of the edge against the base's y axis, radians: turning the base by this makes the
    /// edge square to the robot's heading.
    pub yaw_rad: f64,
}

/// The hull edge that the ray from the base origin along +x crosses first, if any.
///
/// `hull` is the support plane's convex hull in the base frame (metres, any winding).
pub fn near_edge(hull: &[[f64; 2]]) -> Option<Edge> {
    let n = hull.len();
    if n < 3 {
        return None;
    }
    let mut best: Option<Edge> = None;
    for i in 0..n {
        let a = hull[i];
        let b = hull[(i + 1) % n];
        // Does the segment cross the line y = 0 ahead of the robot?
        if (a[1] > 0.0) == (b[1] > 0.0) || a[1] == b[1] {
            continue;
        }
        let t = a[1] / (a[1] - b[1]);
        let x = a[0] + t * (b[0] - a[0]);
        if x <= 0.0 || best.is_some_and(|e| e.distance_m <= x) {
            continue;
        }
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        // Direction of the edge against +y, folded into (-π/2, π/2].
        let mut yaw = (-dx).atan2(dy);
        if yaw > std::f64::consts::FRAC_PI_2 {
            yaw -= std::f64::consts::PI;
        } else if yaw <= -std::f64::consts::FRAC_PI_2 {
            yaw += std::f64::consts::PI;
        }
        best = Some(Edge {
            distance_m: x,
            yaw_rad: yaw,
        });
    }
    best
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn square_table_ahead() {
        let hull = [[0.7, -0.6], [1.4, -0.6], [1.4, 0.6], [0.7, 0.6]];
        let e = near_edge(&hull).unwrap();
        assert!((e.distance_m - 0.7).abs() < 1e-12);
        assert!(e.yaw_rad.abs() < 1e-12);
    }

    #[test]
    fn rotated_table_gives_the_turn_that_squares_it() {
        // The table is turned by +0.1 rad about the origin: its near edge runs along
        // (sin, cos)·… ; turning the robot by +0.1 rad squares it.
        let (s, c) = 0.1f64.sin_cos();
        let rot = |p: [f64; 2]| [c * p[0] - s * p[1], s * p[0] + c * p[1]];
        let hull: Vec<[f64; 2]> = [[0.7, -0.6], [1.4, -0.6], [1.4, 0.6], [0.7, 0.6]]
            .into_iter()
            .map(rot)
            .collect();
        let e = near_edge(&hull).unwrap();
        assert!((e.yaw_rad - 0.1).abs() < 1e-9, "{e:?}");
        assert!((e.distance_m - 0.7 / c).abs() < 1e-9);
    }

    #[test]
    fn no_edge_ahead() {
        assert!(near_edge(&[[-1.0, -1.0], [-0.5, -1.0], [-0.5, 1.0]]).is_none());
        assert!(near_edge(&[[1.0, 1.0], [2.0, 1.0]]).is_none());
    }
}
