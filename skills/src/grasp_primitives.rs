//! The side- and top-grasp primitives of the seed paper (Sec. V-A), as guarded linear moves.
//!
//! Both move the open gripper on a straight line to the pre-grasp with the yaw interpolated
//! (the top grasp establishes its 45° pitch only at the pre-grasp), then approach along the
//! grasp direction as a move guarded by the IR sensors: a finger-tip sensor reading below its
//! threshold means a finger is about to hit something — premature contact — and the primitive
//! stops, retreats and fails instead of pushing the object over. The palm sensor reading below
//! its threshold means the object is already between the fingers: the approach ends there.
//! Then the gripper closes, the primitive checks that it holds the object, lifts it and moves
//! back to the pose it started from — raised above the table if it started below the table
//! top, so the object is never carried into the table's edge.

use interfaces::{CommandOutcome, Grasp, GraspKind, Guard, IrSensor, OrientationChange, Pose};

use crate::error::SkillError;
use crate::motion::{APPROACH_SPEED_MPS, ArmMotion, TRANSFER_SPEED_MPS, distance_m, shifted};

/// Height above the support the gripper rises to before it heads for the pre-grasp, metres.
const READY_ABOVE_SUPPORT_M: f64 = 0.15;
/// How far the object is lifted after closing, metres.
const LIFT_M: f64 = 0.06;
/// Height of a carried object's bottom above the surface it was taken from, metres.
const CARRY_CLEARANCE_M: f64 = 0.10;
/// A finger-tip reading below this is premature contact, metres.
const TIP_CONTACT_M: f64 = 0.015;
/// A palm reading below this means the object is between the fingers, metres.
const PALM_CONTACT_M: f64 = 0.004;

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

/// Runs the grasp's primitive. On failure the arm has retreated to the pre-grasp (or stopped
/// where it could not move) and the error says why.
pub async fn execute(
    motion: &ArmMotion,
    grasp: &Grasp,
    support_height_m: f64,
) -> Result<Grasped, SkillError> {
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
    approach(
        motion,
        grasp,
        support_height_m,
        geometry.gripper.finger_length_m,
    )
    .await?;

    let (width_m, holding) = motion.close().await?;
    if !holding {
        motion.open(geometry.gripper.max_opening_m).await?;
        retreat(motion, grasp).await?;
        return Err(SkillError::Task(format!(
            "the gripper closed to {width_m:.3} m without holding the object"
        )));
    }
    let here = motion.pose().await?;
    let grip_height_m = here.position[2] - support_height_m;
    let lifted = shifted(&here, [0.0, 0.0, LIFT_M]);
    motion
        .line_to(
            lifted,
            APPROACH_SPEED_MPS,
            OrientationChange::AtStart,
            "lift the object",
        )
        .await?;
    if !motion.holding().await? {
        return Err(SkillError::Task(
            "the object slipped out of the gripper while lifting".into(),
        ));
    }
    let back = shifted(&grasp.pregrasp_pose, [0.0, 0.0, LIFT_M]);
    motion
        .line_to(
            back,
            APPROACH_SPEED_MPS,
            OrientationChange::AtStart,
            "back off with the object",
        )
        .await?;
    // Back to the start pose, or above it when it is lower than the table: a held object
    // must not be carried under the table top, and a tall one hangs below the gripper.
    let carry_z = ready.position[2].max(support_height_m + grip_height_m + CARRY_CLEARANCE_M);
    let carry = Pose {
        position: [ready.position[0], ready.position[1], carry_z],
        ..ready
    };
    motion
        .line_to(
            carry,
            TRANSFER_SPEED_MPS,
            OrientationChange::AtEnd,
            "move back with the object",
        )
        .await?;
    Ok(Grasped {
        width_m,
        grip_height_m,
    })
}

/// The guarded approach from the pre-grasp to the grasp.
async fn approach(
    motion: &ArmMotion,
    grasp: &Grasp,
    support_height_m: f64,
    finger_length_m: f64,
) -> Result<(), SkillError> {
    let tip_m = tip_threshold_m(&grasp.grasp_pose, support_height_m, finger_length_m);
    let guards = vec![
        Guard {
            sensor: IrSensor::TipForward,
            below_m: tip_m,
        },
        Guard {
            sensor: IrSensor::Palm,
            below_m: PALM_CONTACT_M,
        },
    ];
    let result = motion
        .line(
            grasp.grasp_pose,
            APPROACH_SPEED_MPS,
            OrientationChange::AtStart,
            guards,
        )
        .await?;
    let left_m = distance_m(&result.state.arm(motion.arm()).ee_pose, &grasp.grasp_pose);
    match result.outcome {
        CommandOutcome::Reached => Ok(()),
        CommandOutcome::Guarded {
            sensor: IrSensor::Palm,
            ..
        } => Ok(()),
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
}
