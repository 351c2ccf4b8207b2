//! Every plan the planner service answers with is also published on `planner/plans`, so
//! monitors and recorders see it.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::Duration;

use interfaces::{Arm, GraspPlan, GraspRequest, Keys, PointSet, ZenohOptions, call, codec};
use planner::service::{PlannerConfig, serve_planner};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_answered_plan_is_published() {
    let session = ZenohOptions::default().open().await.unwrap();
    let keys = Keys::new("plans").unwrap();
    let _service = serve_planner(&session, &keys, PlannerConfig::default())
        .await
        .unwrap();
    let plans = session
        .declare_subscriber(keys.planner_plans())
        .await
        .unwrap();
    // Top and front of a 6 × 6 × 12 cm box in front of the right arm on a 0.75 m table.
    let mut pts = Vec::new();
    for i in 0..=12 {
        for j in 0..=12 {
            let (u, v) = (i as f32 / 12.0, j as f32 / 12.0);
            pts.push([0.42 + 0.06 * u, -0.23 + 0.06 * v, 0.87]);
            pts.push([0.42, -0.23 + 0.06 * u, 0.75 + 0.12 * v]);
        }
    }
    let request = GraspRequest {
        object: PointSet::from_points(&pts),
        obstacles: PointSet::default(),
        support_height_m: 0.75,
        geometry: None,
        kinds: vec![],
        arms: vec![Arm::Right],
        with_candidates: true,
    };
    let reply: GraspPlan = call(
        &session,
        &keys.planner_grasp(),
        &request,
        Duration::from_secs(5),
    )
    .await
    .unwrap();
    let sample = tokio::time::timeout(Duration::from_secs(5), plans.recv_async())
        .await
        .expect("no plan was published")
        .unwrap();
    let published: GraspPlan = codec::decode_zbytes(sample.payload()).unwrap();
    assert_eq!(published, reply);
    assert!(published.chosen.is_some());
}
