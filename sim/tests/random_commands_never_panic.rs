//! Any command, however far outside the limits or malformed its numbers, gets a typed reply:
//! no panic, and a refused command moves nothing and takes no time.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use interfaces::{
    Arm, ArmCommand, BaseCommand, BaseTarget, CommandOutcome, GripperAction, GripperCommand, Guard,
    HeadCommand, IrSensor, OrientationChange, Pose, Pose2, PourCommand, TorsoCommand,
};
use proptest::prelude::*;

fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        -3.0..3.0f64,
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(-1e9),
        Just(0.0)
    ]
}

fn check(r: &interfaces::CommandResult) {
    assert!(r.duration_s.is_finite() && r.duration_s >= 0.0, "{r:?}");
    if matches!(r.outcome, CommandOutcome::Refused { .. }) {
        assert_eq!(r.duration_s, 0.0);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn commands_with_any_numbers_get_typed_replies(
        x in number(), y in number(), z in number(), a in number(), b in number(), c in number(), d in number(),
        left in any::<bool>(), pitch_mode in 0..3usize,
    ) {
        let mut sim = common::sim(common::TABLE);
        let arm = if left { Arm::Left } else { Arm::Right };
        let mode = [OrientationChange::AtStart, OrientationChange::AlongLine, OrientationChange::AtEnd][pitch_mode];
        let target = Pose { position: [x, y, z], orientation: [a, b, c, d] };
        let guards = vec![Guard::below(IrSensor::Palm, d)];
        check(&sim.arm(&ArmCommand { arm, target, speed_mps: a, yaw: mode, pitch: mode, guards }));
        check(&sim.base(&BaseCommand { target: BaseTarget::Relative(Pose2::new(x, y, a)), max_speed_mps: Some(b) }));
        check(&sim.base(&BaseCommand { target: BaseTarget::Absolute(Pose2::new(z, c, d)), max_speed_mps: None }));
        check(&sim.torso(&TorsoCommand { lift_m: Some(x), yaw_rad: Some(y) }));
        check(&sim.head(&HeadCommand { pan_rad: a, tilt_rad: b }));
        check(&sim.gripper(&GripperCommand { arm, action: GripperAction::Open { width_m: c } }));
        check(&sim.gripper(&GripperCommand { arm, action: GripperAction::Close }));
        check(&sim.pour(&PourCommand { arm, tilt_rad: d }));
        let state = sim.state();
        prop_assert!(state.stamp_s.is_finite());
        prop_assert!(state.t_map_base.is_finite());
    }
}
