//! Filters for feasible, collision-free grasps (seed paper, Sec. V-B.2, Fig. 4). Each returns
//! whether a candidate passes; [`feasibility_rejection`] and [`CollisionChecker::rejection`]
//! apply them in order and name the first that fails.
//!
//! Collisions are checked against the obstacle points projected into the horizontal plane:
//! no point within the upper-arm length r_u of the shoulder, none inside the cone of opening
//! α and length r_f behind the grasp (extended towards the robot's centre to cover the
//! reaching motion), none in the footprint of the open gripper swept from the pre-grasp to the
//! grasp.

use interfaces::{Arm, ArmGeometry, GraspKind, GripperGeometry, RejectReason, RobotGeometry};

use crate::candidate::Candidate;
use crate::convex_polygon::ConvexPolygon;
use crate::footprint::{Footprint, LOCAL_CELL_M};
use crate::obstacle_grid::ObstacleGrid;
use crate::options::PlannerOptions;

/// True when the object between the fingers fits the gripper's opening.
pub(crate) fn width_fits(width_m: Option<f64>, gripper: &GripperGeometry) -> bool {
    width_m.is_some_and(|w| w <= gripper.max_opening_m)
}

/// How far the jaws close off square to the object's faces, radians in [0, π/4]: the angle
/// between the closing direction and the nearer of the face normal and the face (along it,
/// which the width filter refuses for a long object). A top grasp of a curved footprint (a
/// banana, whose own axis turns along its length) is measured against the main axis of its
/// points within half a finger length of where the finger tips close
/// ([`Candidate::tips_xy`]: the pitched pads meet a low object's sides near their tips, a
/// centimetre ahead of the grasp centre, where a banana's axis has turned 4° further), its
/// footprint's major axis where they do not run along one; any other grasp against the
/// principal axes. `None` for a round footprint (whose hull fills little of its box): it has
/// no faces to be square to. A yaw clamped to the arm's limit can turn the jaws against a
/// box's faces.
pub(crate) fn contact_off_angle(
    c: &Candidate,
    fp: &Footprint,
    gripper: &GripperGeometry,
) -> Option<f64> {
    let (s, co) = c.yaw_rad.sin_cos();
    let closing = [-s, co];
    // Angle between the closing direction and the nearer of `axis` and its normal, folded
    // into [0, π/4].
    let off = |axis: [f64; 2]| {
        let along = (closing[0] * axis[0] + closing[1] * axis[1])
            .abs()
            .clamp(0.0, 1.0)
            .acos();
        along.min(std::f64::consts::FRAC_PI_2 - along)
    };
    if c.kind == GraspKind::Top && fp.is_curved() {
        let axis = fp
            .local_axis(c.tips_xy(gripper), 0.5 * gripper.finger_length_m)
            .unwrap_or(fp.axes[0]);
        return Some(off(axis));
    }
    (!fp.fills_little_of_its_box()).then(|| off(fp.axes[0]))
}

/// How far inside a jaw's outermost point the object's points count as under its pad,
/// metres: the pads' 1.5 mm compliance and the depth noise of the points at a silhouette.
pub(crate) const JAW_CONTACT_DEPTH_M: f64 = 0.004;

/// How far beyond the finger tips (and behind the pads) a jaw may meet the object, metres:
/// the arm ends within ±5 mm of where it is sent, the object's points lie within a few
/// millimetres of its surface.
pub(crate) const JAW_REACH_MARGIN_M: f64 = 0.01;

/// For a side grasp of a round footprint (no faces to be square to: a cup, a bottle), the
/// length along the approach over which the shorter-touching jaw meets the object: of the
/// object's points within the fingers' reach (the grasp centre ± half a finger length along
/// the approach, plus [`JAW_REACH_MARGIN_M`]), those within [`JAW_CONTACT_DEPTH_M`] of the
/// outermost across the closing direction on that jaw's side, their extent along the
/// approach plus one thinning cell. A jaw that closes on a cup's handle instead of its wall
/// meets the handle's 9 mm tube end-on, over less than a centimetre; side grasps reach to the
/// middle of a cup, so a handle just beyond the tips is within the arm's error of them.
/// 0 where no point lies within the reach (nothing measured under the jaws); `None` for any
/// other grasp or footprint.
pub(crate) fn side_jaw_contact_m(
    c: &Candidate,
    fp: &Footprint,
    gripper: &GripperGeometry,
) -> Option<f64> {
    if c.kind != GraspKind::Side || !fp.fills_little_of_its_box() || fp.is_curved() {
        return None;
    }
    let [ax, ay] = c.approach_xy();
    let g = c.grasp_xy();
    let reach = 0.5 * gripper.finger_length_m + JAW_REACH_MARGIN_M;
    // (along the approach, across towards the left finger) of each point within reach.
    let local: Vec<[f64; 2]> = fp
        .points_xy
        .iter()
        .map(|p| {
            let (dx, dy) = (p[0] - g[0], p[1] - g[1]);
            [dx * ax + dy * ay, -dx * ay + dy * ax]
        })
        .filter(|q| q[0].abs() <= reach)
        .collect();
    let (lo, hi) = local
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| {
            (lo.min(q[1]), hi.max(q[1]))
        });
    if !lo.is_finite() {
        return Some(0.0);
    }
    let length = |under: &dyn Fn(f64) -> bool| {
        let (a, b) = local
            .iter()
            .filter(|q| under(q[1]))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
                (a.min(q[0]), b.max(q[0]))
            });
        b - a + LOCAL_CELL_M
    };
    let right = length(&|v| v <= lo + JAW_CONTACT_DEPTH_M);
    let left = length(&|v| v >= hi - JAW_CONTACT_DEPTH_M);
    Some(right.min(left))
}

/// True when the fingers meet the object's faces square enough to hold it: the
/// [`contact_off_angle`] within `max_contact_angle_rad`; a round footprint passes at every
/// yaw.
pub(crate) fn contacts_hold(
    c: &Candidate,
    fp: &Footprint,
    max_contact_angle_rad: f64,
    gripper: &GripperGeometry,
) -> bool {
    contact_off_angle(c, fp, gripper).is_none_or(|a| a <= max_contact_angle_rad)
}

/// True when the object is tall enough for the grasp kind (side grasps need a minimum height).
pub(crate) fn tall_enough(kind: GraspKind, height_m: f64, geometry: &RobotGeometry) -> bool {
    kind == GraspKind::Top || height_m >= geometry.side_grasp_min_height_m
}

fn distance3(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
}

/// True when the two-link arm reaches both the grasp and the pre-grasp from its shoulder:
/// their distances lie within `|r_u − r_f| ..= r_u + r_f`.
pub(crate) fn reachable(arm: &ArmGeometry, c: &Candidate) -> bool {
    let inner = (arm.upper_arm_m - arm.forearm_m).abs();
    let outer = arm.upper_arm_m + arm.forearm_m;
    [c.grasp_m, c.pregrasp_m].iter().all(|p| {
        let d = distance3(*p, arm.shoulder_base_m);
        d >= inner && d <= outer
    })
}

/// True when no obstacle lies within the upper-arm length of the shoulder.
pub(crate) fn shoulder_clear(grid: &ObstacleGrid, arm: &ArmGeometry) -> bool {
    let s = arm.shoulder_base_m;
    !grid.any_in_disk([s[0], s[1]], arm.upper_arm_m)
}

/// The region the forearm sweeps: the cone (a triangle in the plane) with its apex at the
/// grasp, opening α around the backward grasp direction and length r_f along it, and its
/// convex hull with the robot's centre.
pub(crate) fn forearm_region(
    c: &Candidate,
    arm: &ArmGeometry,
    robot_center_m: [f64; 2],
) -> ConvexPolygon {
    let apex = c.grasp_xy();
    let [ax, ay] = c.approach_xy();
    let half_width = arm.forearm_m * (0.5 * arm.cone_opening_rad).tan();
    let base = [apex[0] - arm.forearm_m * ax, apex[1] - arm.forearm_m * ay];
    // The closing direction (−ay, ax) spans the base of the triangle.
    let corner = |side: f64| {
        [
            base[0] - side * half_width * ay,
            base[1] + side * half_width * ax,
        ]
    };
    ConvexPolygon::hull(vec![apex, corner(1.0), corner(-1.0), robot_center_m])
}

/// True when no obstacle lies in the forearm region.
pub(crate) fn forearm_clear(
    grid: &ObstacleGrid,
    c: &Candidate,
    arm: &ArmGeometry,
    robot_center_m: [f64; 2],
) -> bool {
    !grid.any_in_polygon(&forearm_region(c, arm, robot_center_m))
}

/// The footprint of the open gripper swept from the pre-grasp to the grasp, grown by its
/// clearance: at each end the fingers (±half length along the approach, projected with the
/// pitch, plus the palm behind them) and the opening with both fingers across it.
pub(crate) fn gripper_region(c: &Candidate, gripper: &GripperGeometry) -> ConvexPolygon {
    let [ax, ay] = c.approach_xy();
    let (sp, cp) = c.pitch_rad.sin_cos();
    let (half_l, half_h) = (0.5 * gripper.finger_length_m, 0.5 * gripper.height_m);
    let slant = half_h * sp.abs();
    let front = half_l * cp + slant + gripper.clearance_m;
    let back = (half_l + gripper.palm_depth_m) * cp + slant + gripper.clearance_m;
    let across = 0.5 * gripper.max_opening_m + gripper.finger_thickness_m + gripper.clearance_m;
    let mut corners = Vec::with_capacity(8);
    for p in [c.grasp_m, c.pregrasp_m] {
        for (along, side) in [(front, 1.0), (front, -1.0), (-back, 1.0), (-back, -1.0)] {
            corners.push([
                p[0] + along * ax - side * across * ay,
                p[1] + along * ay + side * across * ax,
            ]);
        }
    }
    ConvexPolygon::hull(corners)
}

/// True when no obstacle lies in the swept footprint of the open gripper.
pub(crate) fn gripper_clear(grid: &ObstacleGrid, c: &Candidate, gripper: &GripperGeometry) -> bool {
    !grid.any_in_polygon(&gripper_region(c, gripper))
}

/// The first feasibility filter the candidate fails, in the order excluded kind, grasp
/// width, object height, reachability, contact angle; `None` when it passes them all.
pub(crate) fn feasibility_rejection(
    c: &Candidate,
    fp: &Footprint,
    geometry: &RobotGeometry,
    opts: &PlannerOptions,
) -> Option<RejectReason> {
    if !opts.allows_kind(c.kind) {
        Some(RejectReason::Excluded)
    } else if !width_fits(c.width_m, &geometry.gripper) {
        Some(RejectReason::GraspWidth)
    } else if !tall_enough(c.kind, fp.height_m, geometry) {
        Some(RejectReason::ObjectHeight)
    } else if !reachable(geometry.arm(c.arm), c) {
        Some(RejectReason::Reachability)
    } else if !contacts_hold(c, fp, opts.max_contact_angle_rad, &geometry.gripper) {
        Some(RejectReason::ContactAngle)
    } else {
        None
    }
}

/// The horizontal bounds of every shape the collision checks of `c` query.
pub(crate) fn collision_bounds(
    c: &Candidate,
    geometry: &RobotGeometry,
    robot_center_m: [f64; 2],
) -> ([f64; 2], [f64; 2]) {
    let arm = geometry.arm(c.arm);
    let [sx, sy, _] = arm.shoulder_base_m;
    let r_u = arm.upper_arm_m;
    let mut lo = [sx - r_u, sy - r_u];
    let mut hi = [sx + r_u, sy + r_u];
    let regions = [
        forearm_region(c, arm, robot_center_m),
        gripper_region(c, &geometry.gripper),
    ];
    for (plo, phi) in regions.iter().filter_map(ConvexPolygon::bounds) {
        for k in 0..2 {
            lo[k] = lo[k].min(plo[k]);
            hi[k] = hi[k].max(phi[k]);
        }
    }
    (lo, hi)
}

/// The collision filters against one plan's obstacles.
#[derive(Debug)]
pub(crate) struct CollisionChecker<'a> {
    geometry: &'a RobotGeometry,
    robot_center_m: [f64; 2],
    grid: &'a ObstacleGrid,
    /// Whether each shoulder circle is free, `[right, left]` (checked once per plan).
    shoulder_clear: [bool; 2],
}

impl<'a> CollisionChecker<'a> {
    /// The checker, with both shoulder circles checked once.
    pub(crate) fn new(
        geometry: &'a RobotGeometry,
        robot_center_m: [f64; 2],
        grid: &'a ObstacleGrid,
    ) -> Self {
        Self {
            geometry,
            robot_center_m,
            grid,
            shoulder_clear: [
                shoulder_clear(grid, &geometry.right),
                shoulder_clear(grid, &geometry.left),
            ],
        }
    }

    /// The first collision filter the candidate fails, in the order shoulder, forearm,
    /// gripper; `None` when it is collision-free.
    pub(crate) fn rejection(&self, c: &Candidate) -> Option<RejectReason> {
        let arm = self.geometry.arm(c.arm);
        let shoulder_ok = match c.arm {
            Arm::Right => self.shoulder_clear[0],
            Arm::Left => self.shoulder_clear[1],
        };
        if !shoulder_ok {
            Some(RejectReason::ShoulderCollision)
        } else if !forearm_clear(self.grid, c, arm, self.robot_center_m) {
            Some(RejectReason::ForearmCollision)
        } else if !gripper_clear(self.grid, c, &self.geometry.gripper) {
            Some(RejectReason::GripperCollision)
        } else {
            None
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    /// A right-arm side grasp at (0.45, −0.2, 0.805) approaching along +x.
    fn forward_grasp() -> Candidate {
        Candidate {
            kind: GraspKind::Side,
            arm: Arm::Right,
            grasp_m: [0.45, -0.2, 0.805],
            pregrasp_m: [0.35, -0.2, 0.805],
            yaw_rad: 0.0,
            pitch_rad: 0.0,
            width_m: Some(0.06),
            yaw_clamped: false,
            score: 0.0,
            rejected: None,
        }
    }

    fn grid(points: &[[f32; 3]]) -> ObstacleGrid {
        ObstacleGrid::build(points, [-2.0, -2.0], [2.0, 2.0], 0.025)
    }

    /// A curved band like a banana lying on the table: 19 cm along an arc of 14 cm radius,
    /// 2.5 cm wide, its chord along x and its middle at (0.5, −0.2), bulging towards −y.
    fn curved_band() -> Footprint {
        let radius = 0.14;
        let mut points = Vec::new();
        for i in 0..=95 {
            let phi = (f64::from(i) / 95.0 - 0.5) * 0.19 / radius;
            for j in 0..=5 {
                let r = radius + (f64::from(j) / 5.0 - 0.5) * 0.025;
                points.push([
                    (0.5 + r * phi.sin()) as f32,
                    (-0.2 + radius - r * phi.cos()) as f32,
                    0.78,
                ]);
            }
        }
        Footprint::measure(&points, 0.75).unwrap()
    }

    /// A top grasp pitched 45° down whose finger tips close at `(x, y)` and whose approach
    /// runs along `yaw_rad` (the jaws close across it).
    fn top_grasp_at(x: f64, y: f64, yaw_rad: f64) -> Candidate {
        let g = RobotGeometry::cosero().gripper;
        let pitch = std::f64::consts::FRAC_PI_4;
        let ahead = 0.5 * (g.finger_length_m - g.height_m) * pitch.cos();
        let (s, c) = yaw_rad.sin_cos();
        let (gx, gy) = (x - ahead * c, y - ahead * s);
        let top = Candidate {
            kind: GraspKind::Top,
            grasp_m: [gx, gy, 0.8],
            pregrasp_m: [gx, gy, 0.9],
            yaw_rad,
            pitch_rad: pitch,
            ..forward_grasp()
        };
        let tips = top.tips_xy(&g);
        assert!((tips[0] - x).abs() < 1e-12 && (tips[1] - y).abs() < 1e-12);
        top
    }

    /// A top grasp must close square to a curved object's own axis where its finger tips
    /// close, not to the axes of its whole footprint (a crescent's hull fills too little of
    /// its box, which counted it as round, passing every yaw), nor to its axis under the grasp
    /// centre behind the tips.
    #[test]
    fn a_curved_object_is_held_square_to_its_axis_under_the_fingers() {
        let fp = curved_band();
        assert!(fp.fills_little_of_its_box() && fp.is_curved());
        let (limit, gripper) = (14f64.to_radians(), &RobotGeometry::cosero().gripper);
        // The middle runs along x: jaws closing along y are square, at 20° they are not.
        assert!(contacts_hold(
            &top_grasp_at(0.5, -0.2, 0.0),
            &fp,
            limit,
            gripper
        ));
        assert!(!contacts_hold(
            &top_grasp_at(0.5, -0.2, 20f64.to_radians()),
            &fp,
            limit,
            gripper
        ));
        // 6 cm along the arc from the middle its axis has turned by 0.06 / 0.14 rad (24.6°):
        // the yaw of the middle is off there, that turn is square.
        let phi: f64 = 0.06 / 0.14;
        let (x, y) = (0.5 + 0.14 * phi.sin(), -0.2 + 0.14 - 0.14 * phi.cos());
        assert!(!contacts_hold(
            &top_grasp_at(x, y, 0.0),
            &fp,
            limit,
            gripper
        ));
        assert!(contacts_hold(&top_grasp_at(x, y, phi), &fp, limit, gripper));
        // Approaching along the arc there, the grasp centre is 1.1 cm behind the tips, where
        // the axis runs 4.3° less turned: the tips' spot measures the jaws square (within the
        // 1.4° the band's end 3.5 cm beyond them skews it).
        let along = top_grasp_at(x, y, phi);
        let off = contact_off_angle(&along, &fp, gripper).unwrap();
        assert!(off < 2f64.to_radians(), "{}°", off.to_degrees());
        let [ux, uy] = fp.local_axis(along.grasp_xy(), 0.04).unwrap();
        let behind = (uy.atan2(ux).rem_euclid(std::f64::consts::PI) - phi).abs();
        assert!(behind > 3f64.to_radians(), "{}°", behind.to_degrees());
        // A box's top is not curved: its principal axes decide (its points are not kept).
        let top: Vec<[f32; 3]> = (0..=20)
            .flat_map(|i| {
                (0..=20).map(move |j| [0.4 + 0.01 * i as f32, -0.3 + 0.01 * j as f32, 0.8])
            })
            .collect();
        let square = Footprint::measure(&top, 0.75).unwrap();
        assert_eq!(square.local_axis([0.5, -0.2], 0.04), None);
        assert!(contacts_hold(
            &top_grasp_at(0.5, -0.2, 0.1),
            &square,
            limit,
            gripper
        ));
        assert!(!contacts_hold(
            &top_grasp_at(0.5, -0.2, 0.4),
            &square,
            limit,
            gripper
        ));
        // A side grasp of the curved object: its principal axes, round as its hull is.
        let side = Candidate {
            kind: GraspKind::Side,
            ..top_grasp_at(x, y, 0.0)
        };
        assert!(contacts_hold(&side, &fp, limit, gripper));
    }

    /// A cup seen from above, 8 cm across at (0.5, −0.2), its handle a 9 mm bar reaching
    /// 2.4 cm out of the wall towards +y.
    fn cup_with_handle() -> Footprint {
        let mut points = Vec::new();
        for i in -40..=40 {
            for j in -40..=40 {
                let (x, y) = (f64::from(i) * 0.001, f64::from(j) * 0.001);
                if x.hypot(y) <= 0.04 {
                    points.push([(0.5 + x) as f32, (-0.2 + y) as f32, 0.82]);
                }
            }
        }
        for j in 38..=64 {
            for i in -4..=4 {
                let (x, y) = (f64::from(i) * 0.001, f64::from(j) * 0.001);
                points.push([(0.5 + x) as f32, (-0.2 + y) as f32, 0.82]);
            }
        }
        Footprint::measure(&points, 0.75).unwrap()
    }

    /// A side grasp whose jaws close across the cup and its handle meets the handle's bar
    /// over about a centimetre, one closing across the cup alone its wall over three.
    #[test]
    fn a_jaw_on_a_handle_meets_the_object_over_less_than_one_on_the_wall() {
        let fp = cup_with_handle();
        assert!(fp.fills_little_of_its_box() && !fp.is_curved());
        let g = RobotGeometry::cosero().gripper;
        let side = |grasp: [f64; 2], yaw_rad: f64| Candidate {
            grasp_m: [grasp[0], grasp[1], 0.8],
            yaw_rad,
            ..forward_grasp()
        };
        // Approaching along +x to the cup's middle: the left jaw on the handle's end.
        let across_handle = side_jaw_contact_m(&side([0.46, -0.188], 0.0), &fp, &g).unwrap();
        assert!(across_handle < 0.015, "{across_handle}");
        // Approaching along +y, closing along x: both jaws on the wall.
        let across_cup =
            side_jaw_contact_m(&side([0.5, -0.24], std::f64::consts::FRAC_PI_2), &fp, &g).unwrap();
        assert!(across_cup > 0.025, "{across_cup}");
        // Jaws closing 20 cm short of the cup, no point within their reach, meet nothing.
        let short = side_jaw_contact_m(&side([0.3, -0.2], 0.0), &fp, &g);
        assert_eq!(short, Some(0.0));
        // A top grasp, or a box-like footprint, has faces instead.
        let top = Candidate {
            kind: GraspKind::Top,
            ..side([0.46, -0.188], 0.0)
        };
        assert_eq!(side_jaw_contact_m(&top, &fp, &g), None);
    }

    #[test]
    fn grasp_width_filter_compares_with_the_opening() {
        let g = RobotGeometry::cosero().gripper;
        assert!(width_fits(Some(0.12), &g));
        assert!(!width_fits(Some(0.1201), &g));
        assert!(
            !width_fits(None, &g),
            "fingers that miss the object do not grasp it"
        );
    }

    #[test]
    fn object_height_filter_applies_to_side_grasps_only() {
        let g = RobotGeometry::cosero();
        assert!(!tall_enough(GraspKind::Side, 0.03, &g));
        assert!(tall_enough(GraspKind::Side, 0.06, &g));
        assert!(tall_enough(GraspKind::Top, 0.01, &g));
    }

    #[test]
    fn reachability_uses_the_two_link_annulus_for_grasp_and_pregrasp() {
        let arm = RobotGeometry::cosero().right;
        let mut c = forward_grasp();
        assert!(reachable(&arm, &c));
        // 0.63 m from the shoulder at (0, −0.2, 1.05) is the limit.
        c.grasp_m = [0.60, -0.2, 1.05];
        c.pregrasp_m = [0.50, -0.2, 1.05];
        assert!(reachable(&arm, &c));
        c.grasp_m = [0.64, -0.2, 1.05];
        assert!(!reachable(&arm, &c));
        c.grasp_m = [0.45, -0.2, 0.805];
        c.pregrasp_m = [0.70, -0.2, 1.05];
        assert!(!reachable(&arm, &c), "the pre-grasp must be reachable too");
    }

    #[test]
    fn shoulder_circle_has_the_upper_arm_radius() {
        let arm = RobotGeometry::cosero().right;
        assert!(!shoulder_clear(&grid(&[[0.29, -0.2, 0.8]]), &arm));
        assert!(shoulder_clear(&grid(&[[0.31, -0.2, 0.8]]), &arm));
    }

    #[test]
    fn forearm_cone_lies_behind_the_grasp_and_reaches_to_the_robot_centre() {
        let arm = RobotGeometry::cosero().right;
        let c = forward_grasp();
        let clear = |p: [f32; 3]| forearm_clear(&grid(&[p]), &c, &arm, [0.0, 0.0]);
        assert!(!clear([0.25, -0.2, 0.8]), "0.2 m straight behind the grasp");
        assert!(
            !clear([0.16, -0.35, 0.8]),
            "inside the cone near its edge (32.5° off axis, 0.3 m)"
        );
        assert!(
            clear([0.25, -0.40, 0.8]),
            "45° off the axis is outside the 65° cone"
        );
        assert!(clear([0.60, -0.2, 0.8]), "in front of the grasp");
        assert!(
            !clear([0.05, -0.02, 0.8]),
            "towards the robot centre, beyond r_f"
        );
        assert!(
            clear([0.05, 0.25, 0.8]),
            "past the robot centre on the other side"
        );
    }

    #[test]
    fn gripper_footprint_is_the_open_gripper_swept_from_the_pregrasp() {
        let gripper = RobotGeometry::cosero().gripper;
        let c = forward_grasp();
        let clear = |p: [f32; 3]| gripper_clear(&grid(&[p]), &c, &gripper);
        // Across: 0.06 opening half + 0.015 finger + 0.01 clearance = 0.085 m.
        assert!(!clear([0.45, -0.2 + 0.084, 0.8]), "beside the left finger");
        assert!(clear([0.45, -0.2 + 0.086, 0.8]), "past the left finger");
        assert!(!clear([0.45, -0.2 - 0.084, 0.8]), "beside the right finger");
        // Ahead: 0.04 half finger + 0.01 clearance beyond the grasp centre.
        assert!(!clear([0.499, -0.2, 0.8]), "at the finger tips");
        assert!(clear([0.501, -0.2, 0.8]), "beyond the finger tips");
        // Behind: the palm at the pre-grasp, 0.1 m back, 0.04 + 0.03 + 0.01 behind it.
        assert!(
            !clear([0.35 - 0.079, -0.2, 0.8]),
            "behind the palm at the pre-grasp"
        );
        assert!(clear([0.35 - 0.081, -0.2, 0.8]), "behind the swept palm");
    }
}
