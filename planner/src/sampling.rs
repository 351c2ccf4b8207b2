//! Sampling of grasp candidates (seed paper, Sec. V-B.1): side grasps from pre-grasp poses on
//! an ellipse around the bounding box, top grasps along both principal axes; each sample is
//! given to an arm, its yaw clamped to that arm's limits where needed.

use interfaces::{Arm, ArmGeometry, GraspKind, RobotGeometry, wrap_angle};

use crate::candidate::Candidate;
use crate::filters::reachable;
use crate::footprint::Footprint;
use crate::options::PlannerOptions;
use interfaces::XY_HULL_TOLERANCE_M as HULL_TOLERANCE_M;

/// A sampled grasp before it is given to an arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Sample {
    /// A side grasp approaching the box centre with this yaw.
    Side {
        /// Direction of the grasp x axis about z, radians.
        yaw_rad: f64,
    },
    /// A top grasp whose finger tips close on `anchor_xy_m`, approaching with this yaw.
    Top {
        /// Point on a principal axis through the box centre, metres.
        anchor_xy_m: [f64; 2],
        /// Direction of the grasp x axis about z, radians.
        yaw_rad: f64,
    },
}

impl Sample {
    fn yaw_rad(&self) -> f64 {
        match *self {
            Sample::Side { yaw_rad } | Sample::Top { yaw_rad, .. } => yaw_rad,
        }
    }
}

/// Side samples in equal angle steps on the ellipse, then top samples: per principal axis,
/// `top_candidates_per_axis` positions at the centres of equal intervals of the extent, each
/// approached along the axis in both directions.
pub(crate) fn samples(
    fp: &Footprint,
    geometry: &RobotGeometry,
    opts: &PlannerOptions,
) -> Vec<Sample> {
    let [a0, a1] = fp.axes;
    let semi = [
        0.5 * fp.extents_m[0] + geometry.pregrasp_distance_m,
        0.5 * fp.extents_m[1] + geometry.pregrasp_distance_m,
    ];
    let n_side = opts.side_candidates;
    let n_top = opts.top_candidates_per_axis;
    let mut out = Vec::with_capacity(n_side + 4 * n_top);
    for k in 0..n_side {
        let theta = std::f64::consts::TAU * k as f64 / n_side as f64;
        let (u, v) = (semi[0] * theta.cos(), semi[1] * theta.sin());
        // The pre-grasp at centre + u·a0 + v·a1 looks back towards the centre.
        let to_center = [-(u * a0[0] + v * a1[0]), -(u * a0[1] + v * a1[1])];
        out.push(Sample::Side {
            yaw_rad: to_center[1].atan2(to_center[0]),
        });
    }
    for (axis, extent) in [(a0, fp.extents_m[0]), (a1, fp.extents_m[1])] {
        for j in 0..n_top {
            let t = extent * ((j as f64 + 0.5) / n_top as f64 - 0.5);
            let anchor_xy_m = [
                fp.center_xy_m[0] + t * axis[0],
                fp.center_xy_m[1] + t * axis[1],
            ];
            for sign in [1.0, -1.0] {
                let yaw_rad = (sign * axis[1]).atan2(sign * axis[0]);
                out.push(Sample::Top {
                    anchor_xy_m,
                    yaw_rad,
                });
            }
        }
    }
    out
}

/// The yaw the arm can take: `yaw_rad` itself when within its limits, else the nearer limit;
/// the flag says whether it was clamped.
pub(crate) fn clamp_yaw(yaw_rad: f64, arm: &ArmGeometry) -> (f64, bool) {
    let yaw = wrap_angle(yaw_rad);
    if yaw >= arm.yaw_min_rad && yaw <= arm.yaw_max_rad {
        return (yaw, false);
    }
    let to_min = wrap_angle(yaw - arm.yaw_min_rad).abs();
    let to_max = wrap_angle(yaw - arm.yaw_max_rad).abs();
    if to_min <= to_max {
        (arm.yaw_min_rad, true)
    } else {
        (arm.yaw_max_rad, true)
    }
}

/// Builds candidate poses from samples for the object, the robot and the options.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Realizer<'a> {
    /// The object.
    pub fp: &'a Footprint,
    /// The robot.
    pub geometry: &'a RobotGeometry,
    /// The options.
    pub opts: &'a PlannerOptions,
}

impl Realizer<'_> {
    /// The sample as a candidate for `arm` with the grasp yaw `yaw_rad`.
    ///
    /// Side grasps: the pre-grasp lies where the ray from the box centre against the grasp
    /// direction meets the ellipse (semi-axes: half extents plus the pre-grasp distance), the
    /// grasp the pre-grasp distance further in, half the gripper height plus the clearance
    /// above the support. Top grasps: pitched down, the lowest corner of the finger tips on the
    /// anchor, `top_grasp_depth_m` below the object's top but `top_tip_clearance_m` above the
    /// support (`thin_top_tip_clearance_m` for a thin object); the pre-grasp on the approach line, the pre-grasp distance above the object
    /// and at least that above the support. Both are then moved across the closing direction
    /// to the middle of the object between the fingers.
    pub(crate) fn realize(
        &self,
        sample: &Sample,
        arm: Arm,
        yaw_rad: f64,
        clamped: bool,
    ) -> Candidate {
        let (fp, g) = (self.fp, self.geometry);
        let (s, c) = yaw_rad.sin_cos();
        let (x, y) = ([c, s], [-s, c]);
        let d = g.pregrasp_distance_m;
        let (mut grasp, mut pre, pitch, half_depth) = match *sample {
            Sample::Side { .. } => {
                let [a0, a1] = fp.axes;
                let semi = [0.5 * fp.extents_m[0] + d, 0.5 * fp.extents_m[1] + d];
                let (u0, u1) = (
                    -(x[0] * a0[0] + x[1] * a0[1]),
                    -(x[0] * a1[0] + x[1] * a1[1]),
                );
                let rho = 1.0 / ((u0 / semi[0]).powi(2) + (u1 / semi[1]).powi(2)).sqrt();
                let z = fp.support_z_m + 0.5 * g.gripper.height_m + g.side_grasp_clearance_m;
                let pre = [
                    fp.center_xy_m[0] - rho * x[0],
                    fp.center_xy_m[1] - rho * x[1],
                    z,
                ];
                let grasp = [pre[0] + d * x[0], pre[1] + d * x[1], z];
                (grasp, pre, 0.0, f64::INFINITY)
            }
            Sample::Top { anchor_xy_m, .. } => self.top_poses(anchor_xy_m, x),
        };
        let width_m = fp
            .hull
            .slab_extent([grasp[0], grasp[1]], x, y, half_depth)
            .map(|(lo, hi)| {
                // The hull may lie up to its tolerance inside the object's outline.
                let (lo, hi) = (lo - HULL_TOLERANCE_M, hi + HULL_TOLERANCE_M);
                let mid = 0.5 * (lo + hi);
                for p in [&mut grasp, &mut pre] {
                    p[0] += mid * y[0];
                    p[1] += mid * y[1];
                }
                hi - lo
            });
        Candidate {
            kind: match sample {
                Sample::Side { .. } => GraspKind::Side,
                Sample::Top { .. } => GraspKind::Top,
            },
            arm,
            grasp_m: grasp,
            pregrasp_m: pre,
            yaw_rad,
            pitch_rad: pitch,
            width_m,
            yaw_clamped: clamped,
            score: 0.0,
            rejected: None,
        }
    }

    /// Grasp and pre-grasp positions, pitch and the half depth of the fingers' footprint along
    /// the approach, for a top grasp closing on `anchor` while approaching along `x`.
    fn top_poses(&self, anchor: [f64; 2], x: [f64; 2]) -> ([f64; 3], [f64; 3], f64, f64) {
        let (fp, g) = (self.fp, self.geometry);
        let pitch = g.top_grasp_pitch_rad;
        let tip_clearance_m = if fp.height_m <= self.opts.thin_object_height_m {
            self.opts.thin_top_tip_clearance_m
        } else {
            self.opts.top_tip_clearance_m
        };
        let (sp, cp) = pitch.sin_cos();
        let (half_l, half_h) = (0.5 * g.gripper.finger_length_m, 0.5 * g.gripper.height_m);
        let corner_z =
            (fp.top_z_m() - self.opts.top_grasp_depth_m).max(fp.support_z_m + tip_clearance_m);
        // corner = grasp + half_l·x3 − half_h·z3, x3 = (cp·x, −sp), z3 = (sp·x, cp).
        let back = -half_l * cp + half_h * sp;
        let grasp = [
            anchor[0] + back * x[0],
            anchor[1] + back * x[1],
            corner_z + half_l * sp + half_h * cp,
        ];
        let pre_z =
            (fp.top_z_m() + g.pregrasp_distance_m).max(fp.support_z_m + g.pregrasp_distance_m);
        let along = if sp > 1e-6 && pre_z > grasp[2] {
            (pre_z - grasp[2]) / sp
        } else {
            g.pregrasp_distance_m
        };
        let pre = [
            grasp[0] - along * cp * x[0],
            grasp[1] - along * cp * x[1],
            grasp[2] + along * sp,
        ];
        (grasp, pre, pitch, half_l * cp + half_h * sp)
    }

    /// The sample given to one of `arms`: the arm that takes its yaw unclamped and reaches it,
    /// else the one that clamps least, else the nearer shoulder.
    pub(crate) fn assign(&self, sample: &Sample, arms: &[Arm]) -> Candidate {
        let mut best: Option<((bool, bool, f64, f64), Candidate)> = None;
        for &arm in arms {
            let geom = self.geometry.arm(arm);
            let (yaw, clamped) = clamp_yaw(sample.yaw_rad(), geom);
            let cand = self.realize(sample, arm, yaw, clamped);
            let s = geom.shoulder_base_m;
            let shoulder_m = (0..3)
                .map(|k| (cand.grasp_m[k] - s[k]).powi(2))
                .sum::<f64>()
                .sqrt();
            let clamp_rad = wrap_angle(sample.yaw_rad() - yaw).abs();
            let key = (clamped, !reachable(geom, &cand), clamp_rad, shoulder_m);
            let better = best
                .as_ref()
                .is_none_or(|(k, _)| key.partial_cmp(k) == Some(std::cmp::Ordering::Less));
            if better {
                best = Some((key, cand));
            }
        }
        match best {
            Some((_, cand)) => cand,
            None => self.realize(sample, Arm::Right, sample.yaw_rad(), false),
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::convex_polygon::ConvexPolygon;

    /// A 0.2 × 0.06 m box, 0.1 m tall, its long side along x, centred at (0.5, −0.2) on a
    /// support at 0.75 m.
    pub(crate) fn long_box() -> Footprint {
        let (cx, cy) = (0.5, -0.2);
        Footprint {
            center_xy_m: [cx, cy],
            axes: [[1.0, 0.0], [0.0, 1.0]],
            extents_m: [0.2, 0.06],
            height_m: 0.1,
            support_z_m: 0.75,
            hull: ConvexPolygon::hull(vec![
                [cx - 0.1, cy - 0.03],
                [cx + 0.1, cy - 0.03],
                [cx + 0.1, cy + 0.03],
                [cx - 0.1, cy + 0.03],
            ]),
            points_xy: Vec::new(),
        }
    }

    #[test]
    fn side_pregrasps_lie_on_the_ellipse_and_grasps_the_distance_further_in() {
        let fp = long_box();
        let geometry = RobotGeometry::cosero();
        let opts = PlannerOptions::default();
        let r = Realizer {
            fp: &fp,
            geometry: &geometry,
            opts: &opts,
        };
        let sides: Vec<Sample> = samples(&fp, &geometry, &opts)
            .into_iter()
            .filter(|s| matches!(s, Sample::Side { .. }))
            .collect();
        assert_eq!(sides.len(), 16);
        for s in &sides {
            let c = r.realize(s, Arm::Right, s.yaw_rad(), false);
            let (u, v) = (c.pregrasp_m[0] - 0.5, c.pregrasp_m[1] + 0.2);
            let on_ellipse = (u / 0.2).powi(2) + (v / 0.13).powi(2);
            assert!((on_ellipse - 1.0).abs() < 1e-6, "{on_ellipse}");
            let step = (c.grasp_m[0] - c.pregrasp_m[0]).hypot(c.grasp_m[1] - c.pregrasp_m[1]);
            assert!((step - 0.1).abs() < 1e-9);
            assert!((c.grasp_m[2] - (0.75 + 0.025 + 0.03)).abs() < 1e-12);
        }
        // Approaching along x (yaw 0) the fingers close across the 0.06 m side (plus the hull
        // tolerance either side).
        let front = r.realize(&Sample::Side { yaw_rad: 0.0 }, Arm::Right, 0.0, false);
        assert!((front.width_m.unwrap() - 0.062).abs() < 1e-9);
        assert!((front.grasp_m[0] - 0.4).abs() < 1e-9 && (front.grasp_m[1] + 0.2).abs() < 1e-9);
    }

    #[test]
    fn top_grasps_pitch_down_with_the_pregrasp_above_the_object() {
        let fp = long_box();
        let geometry = RobotGeometry::cosero();
        let opts = PlannerOptions::default();
        let r = Realizer {
            fp: &fp,
            geometry: &geometry,
            opts: &opts,
        };
        let tops: Vec<Sample> = samples(&fp, &geometry, &opts)
            .into_iter()
            .filter(|s| matches!(s, Sample::Top { .. }))
            .collect();
        assert_eq!(tops.len(), 20);
        let c = r.realize(&tops[0], Arm::Right, tops[0].yaw_rad(), false);
        assert!((c.pitch_rad - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
        assert!(
            (c.pregrasp_m[2] - (0.85 + 0.1)).abs() < 1e-9,
            "{:?}",
            c.pregrasp_m
        );
        // Along the major axis the fingers close across the minor extent.
        assert!((c.width_m.unwrap() - 0.062).abs() < 1e-9);
        // The pre-grasp is behind the grasp along the 45° approach line.
        let dz = c.pregrasp_m[2] - c.grasp_m[2];
        let dxy = (c.pregrasp_m[0] - c.grasp_m[0]).hypot(c.pregrasp_m[1] - c.grasp_m[1]);
        assert!((dz - dxy).abs() < 1e-9 && dz > 0.0);
    }

    /// The lowest corner of a top grasp's finger tips above the support, metres.
    fn tip_corner_above_support_m(fp: &Footprint) -> f64 {
        let geometry = RobotGeometry::cosero();
        let opts = PlannerOptions::default();
        let r = Realizer {
            fp,
            geometry: &geometry,
            opts: &opts,
        };
        let top = samples(fp, &geometry, &opts)
            .into_iter()
            .find(|s| matches!(s, Sample::Top { .. }))
            .unwrap();
        let c = r.realize(&top, Arm::Right, top.yaw_rad(), false);
        let (sp, cp) = c.pitch_rad.sin_cos();
        let g = geometry.gripper;
        // corner = grasp + L/2 · x (pitched down) − h/2 · z.
        c.grasp_m[2] - 0.5 * g.finger_length_m * sp - 0.5 * g.height_m * cp - fp.support_z_m
    }

    #[test]
    fn thin_objects_get_their_top_grasp_tips_lower() {
        let mut pen = long_box();
        pen.height_m = 0.012;
        let thin = tip_corner_above_support_m(&pen);
        assert!((thin - 0.002).abs() < 1e-9, "{thin}");
        let mut low_box = long_box();
        low_box.height_m = 0.031;
        let not_thin = tip_corner_above_support_m(&low_box);
        assert!((not_thin - 0.005).abs() < 1e-9, "{not_thin}");
    }

    #[test]
    fn yaw_outside_the_limits_clamps_to_the_nearer_limit() {
        let g = RobotGeometry::cosero();
        assert_eq!(clamp_yaw(0.5, &g.right), (0.5, false));
        assert_eq!(clamp_yaw(-0.3, &g.right), (0.0, true));
        assert_eq!(
            clamp_yaw(2.0, &g.right),
            (std::f64::consts::FRAC_PI_2, true)
        );
        assert_eq!(clamp_yaw(-0.3, &g.left), (-0.3, false));
    }

    #[test]
    fn a_yaw_the_right_arm_cannot_take_goes_to_the_left_arm() {
        let fp = long_box();
        let geometry = RobotGeometry::cosero();
        let opts = PlannerOptions::default();
        let r = Realizer {
            fp: &fp,
            geometry: &geometry,
            opts: &opts,
        };
        let sample = Sample::Side { yaw_rad: -0.4 };
        let both = r.assign(&sample, &[Arm::Right, Arm::Left]);
        assert_eq!((both.arm, both.yaw_clamped), (Arm::Left, false));
        let right = r.assign(&sample, &[Arm::Right]);
        assert_eq!(
            (right.arm, right.yaw_clamped, right.yaw_rad),
            (Arm::Right, true, 0.0)
        );
    }
}
