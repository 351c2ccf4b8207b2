//! The side- and top-grasp primitives of the seed paper (Sec. V-A), as guarded linear moves.
//!
//! Both move the open gripper on a straight line to the pre-grasp with the yaw interpolated
//! (the top grasp establishes its 45° pitch only at the pre-grasp), then approach along the
//! grasp direction as a move guarded by the IR sensors: a finger-tip sensor reading below its
//! threshold means a finger is about to hit something — premature contact — and the primitive
//! stops, retreats and fails instead of pushing the object over. The palm sensor reading below
//! its threshold means the object is already between the fingers: the approach ends there.
//! A top grasp whose finger tips come within the arm's accuracy of the table descends past the
//! planned pose, slowly, until the `tip_down` sensors, averaged over sixteen readings, see the
//! table about 2 mm below the tips, and closes there: the arm's end-pose error (a hand a few millimetres
//! low or high) changes where the descent stops, not whether the tips touch the table. A
//! `tip_down` stop higher than the arm's accuracy allows means something is under a finger:
//! premature contact, as above.
//! Then the gripper closes, the primitive checks that it holds the object, lifts it (backing
//! off from whatever the object hides behind it) and moves back to the pose it started from — raised above the table if it started below the table
//! top, so the object is never carried into the table's edge.

use interfaces::{CommandOutcome, Grasp, GraspKind, Guard, IrSensor, OrientationChange, Pose};

use crate::error::SkillError;
use crate::motion::{APPROACH_SPEED_MPS, ArmMotion, TRANSFER_SPEED_MPS, distance_m, shifted};

/// Height above the support the gripper rises to before it heads for the pre-grasp, metres.
const READY_ABOVE_SUPPORT_M: f64 = 0.15;
/// How far the object is lifted after closing, metres.
const LIFT_M: f64 = 0.06;
/// How far the lift backs off against the grasp direction while it rises, metres: twice the
/// arm's ±5 mm, so the lift moves away from what stands behind the object wherever the arm's
/// error takes it.
const LIFT_BACK_M: f64 = 0.02;
/// Height of a carried object's bottom above the surface it was taken from, metres.
const CARRY_CLEARANCE_M: f64 = 0.10;
/// A finger-tip reading below this is premature contact, metres.
const TIP_CONTACT_M: f64 = 0.015;
/// A palm reading below this means the object is between the fingers, metres.
const PALM_CONTACT_M: f64 = 0.004;
/// The arm's end-pose accuracy at the finger tips that a top grasp's descent allows for,
/// metres: ±5 mm of position and ±2° over the 5 cm from the grasp frame to the tips.
const ARM_ACCURACY_M: f64 = 0.007;
/// Height of the finger tips' lowest corner above the support at which the table guard of a
/// top grasp aims, metres. The guard averages its readings, so it fires about 3 mm lower
/// (the mean of sixteen readings, 0.3 mm apart at the descent speed and an IR rate of 100 Hz,
/// lags behind): the tips stop 1–4 mm above the table, 2.3 mm in the median with the arm's
/// ±5 mm and ±2° (`sim/tests/top_grasp_descent_stops_at_the_table.rs`).
const TABLE_GUARD_AIM_M: f64 = 0.0053;
/// Readings the table guard averages: the `tip_down` sensor's noise (σ 2 mm on a real IR
/// sensor) is as large as the clearance it guards; the mean of sixteen has σ 0.5 mm.
const TABLE_GUARD_SAMPLES: u32 = 16;
/// Speed of a top grasp's descent to the table, m/s: slow enough that the guard's sixteen
/// readings span 5 mm of travel.
const DESCENT_SPEED_MPS: f64 = 0.03;
/// How far below the support the descent of a top grasp is commanded to go, metres: the arm
/// may stand up to its accuracy high, and the table guard, not the plan, ends the descent.
const DESCENT_BELOW_SUPPORT_M: f64 = ARM_ACCURACY_M - 0.002;
/// How far inside the arm's reach a descent past the planned pose ends, metres.
const REACH_MARGIN_M: f64 = 0.005;
/// How much higher than the arm's accuracy allows the tips may stand when the table guard
/// fires before something other than the table counts as under a finger, metres (the guard's
/// noise and lag).
const OBJECT_UNDER_TIP_MARGIN_M: f64 = 0.003;

/// A failed grasp: why, and what the gripper still holds.
#[derive(Debug)]
pub struct GraspFailure {
    /// What went wrong (and what the recovery could not do).
    pub error: SkillError,
    /// The object's grip when the gripper still holds it after the failure (backing off or
    /// moving back with it failed, or the recovery could not let go): what a tree throws away
    /// next needs it.
    pub holding: Option<Grasped>,
}

impl From<SkillError> for GraspFailure {
    fn from(error: SkillError) -> Self {
        GraspFailure {
            error,
            holding: None,
        }
    }
}

/// What the gripper holds after a grasp, also after a failure that left the object in it
/// (backing off or moving back with it), and whether the grasp failed: a leaf outputs the
/// first either way, since a tree that throws the object away next needs its grip.
pub fn holding_after(
    outcome: Result<Grasped, GraspFailure>,
) -> (Option<Grasped>, Result<(), SkillError>) {
    match outcome {
        Ok(done) => (Some(done), Ok(())),
        Err(f) => (f.holding, Err(f.error)),
    }
}

/// What a completed grasp leaves behind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grasped {
    /// Opening of the closed gripper, metres.
    pub width_m: f64,
    /// Height of the final grasp pose above the support, metres.
    pub grip_height_m: f64,
}

/// The finger-tip threshold for a grasp: below the reading the tips should see of the support
/// at the grasp pose, so a correct approach never triggers it.
fn tip_threshold_m(grasp_pose: &Pose, support_height_m: f64, finger_length_m: f64) -> f64 {
    let iso = grasp_pose.to_isometry();
    let dir = iso.rotation * nalgebra::Vector3::x();
    let tip = iso * nalgebra::Point3::new(finger_length_m / 2.0, 0.0, 0.0);
    if dir.z < -1e-3 {
        let to_support = (tip.z - support_height_m) / -dir.z;
        TIP_CONTACT_M.min(0.6 * to_support).max(0.002)
    } else {
        TIP_CONTACT_M
    }
}

/// Runs the grasp's primitive. On failure the arm has let go of the object, retreated to the
/// pre-grasp and moved back to where it started (raised above the table), or stopped where
/// it could not move; the failure says why and, when the gripper still holds the object,
/// its grip. The lift backs off horizontally along `lift_away` (a unit vector in the base
/// frame: away from what touches the object) when given, else against the grasp direction.
pub async fn execute(
    motion: &ArmMotion,
    grasp: &Grasp,
    support_height_m: f64,
    lift_away: Option<[f64; 2]>,
) -> Result<Grasped, GraspFailure> {
    let geometry = *motion.link().geometry();
    let start = motion.pose().await?;
    motion.open(geometry.gripper.max_opening_m).await?;
    // Rise above the table first so the line to the pre-grasp clears its edge.
    let ready_z = support_height_m + READY_ABOVE_SUPPORT_M;
    let ready = if start.position[2] < ready_z {
        let ready = Pose {
            position: [start.position[0], start.position[1], ready_z],
            ..start
        };
        motion
            .line_to(
                ready,
                TRANSFER_SPEED_MPS,
                OrientationChange::AtStart,
                "rise above the table",
            )
            .await?;
        ready
    } else {
        start
    };
    let pitch = match grasp.kind {
        GraspKind::Side => OrientationChange::AtStart,
        GraspKind::Top => OrientationChange::AtEnd,
    };
    motion
        .line_to(
            grasp.pregrasp_pose,
            TRANSFER_SPEED_MPS,
            pitch,
            "move to the pre-grasp",
        )
        .await?;
    let tips = Tips {
        finger_length_m: geometry.gripper.finger_length_m,
        height_m: geometry.gripper.height_m,
    };
    let open_m = geometry.gripper.max_opening_m;
    if let Err(e) = approach(motion, grasp, support_height_m, tips).await {
        return Err(recover(motion, ready, e, &[]).await.into());
    }

    let (width_m, holding) = motion.close().await?;
    if !holding {
        let e = SkillError::Task(format!(
            "the gripper closed to {width_m:.3} m without holding the object"
        ));
        let steps = [
            Recovery::Open(open_m),
            Recovery::LineTo(grasp.pregrasp_pose),
        ];
        return Err(recover(motion, ready, e, &steps).await.into());
    }
    let here = motion.pose().await?;
    let grip_height_m = here.position[2] - support_height_m;
    let grasped = Grasped {
        width_m,
        grip_height_m,
    };
    let lifted = lift_pose(&here, lift_away);
    if let Err(e) = motion
        .line_to(
            lifted,
            APPROACH_SPEED_MPS,
            OrientationChange::AtStart,
            "lift the object",
        )
        .await
    {
        // Put it back down where it was grasped and leave it.
        let steps = [
            Recovery::LineTo(here),
            Recovery::Open(open_m),
            Recovery::LineTo(grasp.pregrasp_pose),
        ];
        let error = recover(motion, ready, e, &steps).await;
        return Err(failure_after_closing(motion, error, grasped).await);
    }
    let back = shifted(&grasp.pregrasp_pose, [0.0, 0.0, LIFT_M]);
    if !motion.holding().await? {
        // Open, and back out at the lifted height, above where the object fell.
        let e = SkillError::Task("the object slipped out of the gripper while lifting".into());
        let steps = [Recovery::Open(open_m), Recovery::LineTo(back)];
        return Err(recover(motion, ready, e, &steps).await.into());
    }
    if let Err(error) = motion
        .line_to(
            back,
            APPROACH_SPEED_MPS,
            OrientationChange::AtStart,
            "back off with the object",
        )
        .await
    {
        return Err(failure_after_closing(motion, error, grasped).await);
    }
    // Back to the start pose, or above it when it is lower than the table: a held object
    // must not be carried under the table top, and a tall one hangs below the gripper.
    let carry_z = ready.position[2].max(support_height_m + grip_height_m + CARRY_CLEARANCE_M);
    let carry = Pose {
        position: [ready.position[0], ready.position[1], carry_z],
        ..ready
    };
    if let Err(error) = motion
        .line_to(
            carry,
            TRANSFER_SPEED_MPS,
            OrientationChange::AtEnd,
            "move back with the object",
        )
        .await
    {
        return Err(failure_after_closing(motion, error, grasped).await);
    }
    Ok(grasped)
}

/// The failure `error` of a grasp whose gripper had closed on the object as `grasped`:
/// holding it when the gripper still does (a state that cannot be read counts as not holding,
/// and the error says so).
async fn failure_after_closing(
    motion: &ArmMotion,
    error: SkillError,
    grasped: Grasped,
) -> GraspFailure {
    match motion.holding().await {
        Ok(true) => GraspFailure {
            error,
            holding: Some(grasped),
        },
        Ok(false) => error.into(),
        Err(e) => {
            SkillError::Task(format!("{error}; then: read whether it still holds: {e}")).into()
        }
    }
}

/// The finger tips of a gripper: their length and height, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Tips {
    finger_length_m: f64,
    height_m: f64,
}

impl Tips {
    /// Height of the finger tips' lowest corner above the support for the gripper at `pose`
    /// (base frame), metres.
    fn corner_height_m(&self, pose: &Pose, support_height_m: f64) -> f64 {
        let iso = pose.to_isometry();
        let (hl, hz) = (self.finger_length_m / 2.0, self.height_m / 2.0);
        let corner = iso * nalgebra::Point3::new(hl, 0.0, -hz);
        corner.z - support_height_m
    }

    /// The `tip_down` reading of a level support when the tips' lowest corner is `height_m`
    /// above it, for the orientation of `pose`, metres; `None` when the sensor does not look
    /// down at it.
    fn tip_down_reading_m(&self, pose: &Pose, height_m: f64) -> Option<f64> {
        let rot = pose.to_isometry().rotation;
        let (x, z) = (rot * nalgebra::Vector3::x(), rot * nalgebra::Vector3::z());
        // The sensor sits `TIP_DOWN_IR_INSET_M` behind the corner along x and looks along −z.
        let above_corner_m = -interfaces::TIP_DOWN_IR_INSET_M * x.z;
        (z.z > 0.1).then(|| (height_m + above_corner_m) / z.z)
    }
}

/// The sphere an arm reaches: its shoulder in the base frame and the farthest distance from
/// it, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Reach {
    shoulder_m: [f64; 3],
    radius_m: f64,
}

impl Reach {
    /// How far from `pose` along the unit vector `dir` the grasp frame stays within reach,
    /// metres (0 when `pose` is not).
    fn along_m(&self, pose: &Pose, dir: nalgebra::Vector3<f64>) -> f64 {
        let d = nalgebra::Vector3::from(pose.position) - nalgebra::Vector3::from(self.shoulder_m);
        let b = d.dot(&dir);
        let disc = b * b - d.norm_squared() + self.radius_m * self.radius_m;
        if disc < 0.0 {
            return 0.0;
        }
        (-b + disc.sqrt()).max(0.0)
    }
}

/// How a grasp's approach ends: the pose the arm is sent to and the guards it carries.
#[derive(Debug, Clone, PartialEq)]
struct ApproachPlan {
    target: Pose,
    guards: Vec<Guard>,
    /// Whether a `tip_down` guard watches for the support (a top grasp's descent).
    descent: bool,
}

/// The approach of `grasp`: to the grasp pose, guarded by the finger-tip and palm sensors. A
/// top grasp whose finger tips come within the arm's accuracy of the support descends instead
/// along its approach line, slowly, until the averaged `tip_down` reading says the tips are
/// about 2 mm above it, commanded up to `DESCENT_BELOW_SUPPORT_M` below the support: wherever the arm
/// truly stands, the tips neither touch the table nor stay high above it.
fn approach_plan(grasp: &Grasp, support_height_m: f64, tips: Tips, reach: Reach) -> ApproachPlan {
    let tip_m = tip_threshold_m(&grasp.grasp_pose, support_height_m, tips.finger_length_m);
    let mut guards = vec![
        Guard::below(IrSensor::TipForward, tip_m),
        Guard::below(IrSensor::Palm, PALM_CONTACT_M),
    ];
    let planned_m = tips.corner_height_m(&grasp.grasp_pose, support_height_m);
    let approach = grasp.grasp_pose.to_isometry().rotation * nalgebra::Vector3::x();
    let reading = tips.tip_down_reading_m(&grasp.grasp_pose, TABLE_GUARD_AIM_M);
    let near_support = planned_m < TABLE_GUARD_AIM_M + ARM_ACCURACY_M;
    match reading {
        Some(below_m) if grasp.kind == GraspKind::Top && near_support && approach.z < -0.1 => {
            guards.push(Guard {
                sensor: IrSensor::TipDown,
                below_m,
                samples: TABLE_GUARD_SAMPLES,
            });
            // Along the approach the corner drops by −approach.z per metre; the arm's reach
            // ends the line.
            let further_m = ((planned_m + DESCENT_BELOW_SUPPORT_M).max(0.0) / -approach.z)
                .min(reach.along_m(&grasp.grasp_pose, approach));
            let target = shifted(
                &grasp.grasp_pose,
                [
                    further_m * approach.x,
                    further_m * approach.y,
                    further_m * approach.z,
                ],
            );
            ApproachPlan {
                target,
                guards,
                descent: true,
            }
        }
        _ => ApproachPlan {
            target: grasp.grasp_pose,
            guards,
            descent: false,
        },
    }
}

/// The guarded approach from the pre-grasp to the grasp.
async fn approach(
    motion: &ArmMotion,
    grasp: &Grasp,
    support_height_m: f64,
    tips: Tips,
) -> Result<(), SkillError> {
    let arm = motion.link().geometry().arm(motion.arm());
    let reach = Reach {
        shoulder_m: motion
            .link()
            .state()
            .await?
            .arm(motion.arm())
            .shoulder_base_m,
        radius_m: arm.upper_arm_m + arm.forearm_m - REACH_MARGIN_M,
    };
    let plan = approach_plan(grasp, support_height_m, tips, reach);
    tracing::debug!(
        kind = %grasp.kind,
        planned_corner_m = tips.corner_height_m(&grasp.grasp_pose, support_height_m),
        descent = plan.descent,
        guards = ?plan.guards,
        "approach"
    );
    let speed_mps = if plan.descent {
        DESCENT_SPEED_MPS
    } else {
        APPROACH_SPEED_MPS
    };
    let result = motion
        .line(
            plan.target,
            speed_mps,
            OrientationChange::AtStart,
            plan.guards,
        )
        .await?;
    let stopped_at = result.state.arm(motion.arm()).ee_pose;
    tracing::debug!(
        outcome = %result.outcome,
        corner_m = tips.corner_height_m(&stopped_at, support_height_m),
        "approach ended"
    );
    let left_m = distance_m(&stopped_at, &grasp.grasp_pose);
    match result.outcome {
        CommandOutcome::Reached => Ok(()),
        CommandOutcome::Guarded {
            sensor: IrSensor::Palm,
            ..
        } => Ok(()),
        CommandOutcome::Guarded {
            sensor: IrSensor::TipDown,
            reading_m,
        } if plan.descent => {
            // The table is under the tips only if the arm, within its accuracy, can stand
            // where the reading puts them; anything higher is something under a finger.
            let commanded_m = tips.corner_height_m(&stopped_at, support_height_m);
            if commanded_m <= TABLE_GUARD_AIM_M + ARM_ACCURACY_M + OBJECT_UNDER_TIP_MARGIN_M {
                return Ok(());
            }
            retreat(motion, grasp).await?;
            Err(SkillError::Task(format!(
                "premature contact: the tip_down IR sensor read {reading_m:.3} m with the finger \
                 tips commanded {commanded_m:.3} m above the support, {left_m:.3} m before the \
                 top grasp pose: something is under a finger; retreated"
            )))
        }
        CommandOutcome::Guarded { sensor, reading_m } => {
            retreat(motion, grasp).await?;
            Err(SkillError::Task(format!(
                "premature contact: the {sensor} IR sensor read {reading_m:.3} m, {left_m:.3} m \
                 before the {} grasp pose; retreated",
                grasp.kind
            )))
        }
        CommandOutcome::Collided { with } => {
            retreat(motion, grasp).await?;
            Err(SkillError::Task(format!(
                "the approach collided with {with} {left_m:.3} m before the grasp pose; retreated"
            )))
        }
        outcome => Err(SkillError::Robot {
            step: "approach the object".into(),
            outcome,
        }),
    }
}

/// The pose the gripper lifts a grasped object to from `here`: `LIFT_M` up and `LIFT_BACK_M`
/// along `away` (a horizontal unit vector away from the neighbours seen touching the object),
/// or, when none is seen, back against the grasp direction. A straight lift with the arm's
/// error drifting into a touching neighbour by a few millimetres would rub it (a collision).
/// A neighbour not seen lies behind the object, which hides its points (nearer to the robot,
/// in the open gripper's path, they would have refused the grasp): backing off along the
/// path the gripper came in moves away from it.
fn lift_pose(here: &Pose, away: Option<[f64; 2]>) -> Pose {
    let x = here.to_isometry().rotation * nalgebra::Vector3::x();
    let horizontal = x.x.hypot(x.y);
    let (bx, by) = if let Some([ux, uy]) = away {
        (LIFT_BACK_M * ux, LIFT_BACK_M * uy)
    } else if horizontal > 1e-6 {
        (
            -LIFT_BACK_M * x.x / horizontal,
            -LIFT_BACK_M * x.y / horizontal,
        )
    } else {
        (0.0, 0.0)
    };
    shifted(here, [bx, by, LIFT_M])
}

/// Back along the grasp direction to the pre-grasp.
async fn retreat(motion: &ArmMotion, grasp: &Grasp) -> Result<(), SkillError> {
    motion
        .line_to(
            grasp.pregrasp_pose,
            APPROACH_SPEED_MPS,
            OrientationChange::AtStart,
            "retreat to the pre-grasp",
        )
        .await
        .map(|_| ())
}

/// One step of the way out of a failed grasp.
#[derive(Debug, Clone, Copy)]
enum Recovery {
    /// Open the gripper this wide, metres.
    Open(f64),
    /// A straight line at the approach speed to this pose.
    LineTo(Pose),
}

/// After a failed grasp `error`: the `steps` (let go, back out), then the arm back to where the
/// grasp started (raised above the table): the next step may drive the base, and an arm left
/// out over the table would sweep the objects on it. Nothing moves when the robot stopped the
/// failed motion itself (`cmd/stop`, a newer command, its watchdog): what stopped it wants the
/// arm still. Returns `error`, with a step that failed added (the steps after it are not
/// tried).
async fn recover(
    motion: &ArmMotion,
    start: Pose,
    error: SkillError,
    steps: &[Recovery],
) -> SkillError {
    if matches!(
        error,
        SkillError::Robot {
            outcome: interfaces::CommandOutcome::Stopped { .. },
            ..
        }
    ) {
        return error;
    }
    for step in steps {
        let done = match *step {
            Recovery::Open(width_m) => motion.open(width_m).await,
            Recovery::LineTo(pose) => motion
                .line_to(
                    pose,
                    APPROACH_SPEED_MPS,
                    OrientationChange::AtStart,
                    "back out of the failed grasp",
                )
                .await
                .map(|_| ()),
        };
        if let Err(e) = done {
            return SkillError::Task(format!("{error}; then: {e}"));
        }
    }
    match motion
        .line_to(
            start,
            TRANSFER_SPEED_MPS,
            OrientationChange::AtEnd,
            "move back after the failed grasp",
        )
        .await
    {
        Ok(_) => error,
        Err(e) => SkillError::Task(format!("{error}; then: {e}")),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn tip_threshold_stays_below_the_final_reading() {
        // A top grasp pitched 45° with the tips 0.02 m above the table.
        let pitch = std::f64::consts::FRAC_PI_4;
        let tip_z = 0.75 + 0.02;
        let centre_z = tip_z + 0.04 * pitch.sin();
        let pose = Pose::from_xyz_rpy([0.5, 0.0, centre_z], 0.0, pitch, 0.0);
        let t = tip_threshold_m(&pose, 0.75, 0.08);
        let final_reading = 0.02 / pitch.sin();
        assert!(t < final_reading, "{t} vs {final_reading}");
        // A level side grasp keeps the fixed threshold.
        let side = Pose::from_xyz_rpy([0.5, 0.0, 0.8], 0.0, 0.0, 0.3);
        assert_eq!(tip_threshold_m(&side, 0.75, 0.08), TIP_CONTACT_M);
    }

    #[test]
    fn the_lift_rises_and_backs_off_against_the_grasp_direction() {
        for (pitch, yaw) in [(0.0, 0.5), (std::f64::consts::FRAC_PI_4, -1.2)] {
            let here = Pose::from_xyz_rpy([0.5, -0.1, 0.8], 0.0, pitch, yaw);
            let lifted = lift_pose(&here, None);
            let d: Vec<f64> = (0..3)
                .map(|k| lifted.position[k] - here.position[k])
                .collect();
            assert!((d[2] - LIFT_M).abs() < 1e-12, "{d:?}");
            let (s, c) = f64::sin_cos(yaw);
            assert!((d[0] + LIFT_BACK_M * c).abs() < 1e-9, "{d:?}");
            assert!((d[1] + LIFT_BACK_M * s).abs() < 1e-9, "{d:?}");
            assert_eq!(lifted.orientation, here.orientation);
            // Away from a neighbour seen touching the object instead, when there is one.
            let away = lift_pose(&here, Some([0.0, 1.0]));
            assert!((away.position[1] - here.position[1] - LIFT_BACK_M).abs() < 1e-9);
            assert!((away.position[0] - here.position[0]).abs() < 1e-9);
        }
    }

    /// A reach that never ends a descent.
    const FAR: Reach = Reach {
        shoulder_m: [0.0, -0.2, 1.0],
        radius_m: 10.0,
    };

    const TIPS: Tips = Tips {
        finger_length_m: 0.08,
        height_m: 0.05,
    };

    /// A grasp whose pose is pitched by `pitch` with the tips' lowest corner `corner_m` above a
    /// support at 0.75 m.
    fn grasp(kind: GraspKind, pitch: f64, corner_m: f64) -> Grasp {
        let (sp, cp) = pitch.sin_cos();
        let z = 0.75 + corner_m + 0.04 * sp + 0.025 * cp;
        let pose = Pose::from_xyz_rpy([0.5, -0.2, z], 0.0, pitch, 0.0);
        Grasp {
            kind,
            arm: interfaces::Arm::Right,
            grasp_pose: pose,
            pregrasp_pose: shifted(&pose, [-0.07, 0.0, 0.07]),
            width_m: 0.012,
            score: 1.0,
            yaw_clamped: false,
        }
    }

    #[test]
    fn a_top_grasp_near_the_table_descends_until_the_averaged_tip_down_guard() {
        let pitch = std::f64::consts::FRAC_PI_4;
        let g = grasp(GraspKind::Top, pitch, 0.002);
        assert!((TIPS.corner_height_m(&g.grasp_pose, 0.75) - 0.002).abs() < 1e-9);
        let plan = approach_plan(&g, 0.75, TIPS, FAR);
        assert!(plan.descent);
        // Commanded past the plan, the corner 5 mm below the support on the approach line.
        let end_m = TIPS.corner_height_m(&plan.target, 0.75);
        assert!((end_m + DESCENT_BELOW_SUPPORT_M).abs() < 1e-9, "{end_m}");
        let (dx, dz) = (
            plan.target.position[0] - g.grasp_pose.position[0],
            plan.target.position[2] - g.grasp_pose.position[2],
        );
        assert!(
            (dx + dz).abs() < 1e-9 && dx > 0.0,
            "along the 45° line: {dx} {dz}"
        );
        let guard = plan
            .guards
            .iter()
            .find(|g| g.sensor == IrSensor::TipDown)
            .unwrap();
        assert_eq!(guard.samples, TABLE_GUARD_SAMPLES);
        // At 45° the sensor, 10 mm behind the corner, is 7.07 mm above it, looking 45° down.
        let expected = (TABLE_GUARD_AIM_M + 0.01 * pitch.sin()) / pitch.cos();
        assert!((guard.below_m - expected).abs() < 1e-9, "{}", guard.below_m);
        // The finger-tip and palm guards stay, on one reading each.
        assert!(
            plan.guards
                .iter()
                .any(|g| g.sensor == IrSensor::TipForward && g.samples == 1)
        );
        assert!(
            plan.guards
                .iter()
                .any(|g| g.sensor == IrSensor::Palm && g.samples == 1)
        );
    }

    #[test]
    fn the_descent_ends_within_the_arms_reach() {
        let pitch = std::f64::consts::FRAC_PI_4;
        let g = grasp(GraspKind::Top, pitch, 0.002);
        let shoulder_m = [0.0, -0.2, 1.0];
        let to_grasp = (0..3)
            .map(|k| (g.grasp_pose.position[k] - shoulder_m[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        // The grasp pose 3 mm inside the reach: the descent stops there, 3 mm further.
        let reach = Reach {
            shoulder_m,
            radius_m: to_grasp + 0.003,
        };
        let plan = approach_plan(&g, 0.75, TIPS, reach);
        let end = (0..3)
            .map(|k| (plan.target.position[k] - shoulder_m[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(
            (end - reach.radius_m).abs() < 1e-9,
            "{end} vs {}",
            reach.radius_m
        );
        // A grasp pose out of reach is not extended at all.
        let short = Reach {
            shoulder_m,
            radius_m: to_grasp - 0.01,
        };
        assert_eq!(approach_plan(&g, 0.75, TIPS, short).target, g.grasp_pose);
    }

    #[test]
    fn high_top_grasps_and_side_grasps_approach_the_planned_pose() {
        let pitch = std::f64::consts::FRAC_PI_4;
        for g in [
            grasp(GraspKind::Top, pitch, 0.035),
            grasp(GraspKind::Side, 0.0, 0.002),
        ] {
            let plan = approach_plan(&g, 0.75, TIPS, FAR);
            assert!(!plan.descent, "{:?}", g.kind);
            assert_eq!(plan.target, g.grasp_pose);
            assert!(plan.guards.iter().all(|g| g.sensor != IrSensor::TipDown));
        }
    }
}
