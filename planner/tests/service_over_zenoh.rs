//! The planner service over an in-process Zenoh session: malformed and invalid requests get
//! errors naming what is wrong, and the service keeps answering good requests.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::Duration;

use interfaces::service::call_raw;
use interfaces::{
    Arm, CallError, GraspKind, GraspPlan, GraspRequest, Keys, PointSet, RobotGeometry,
    ZenohOptions, call,
};
use planner::service::{PlannerConfig, serve_planner};

const TIMEOUT: Duration = Duration::from_secs(5);

/// Top and front of a 6 × 6 × 12 cm box in front of the right arm on a 0.75 m table.
fn request() -> GraspRequest {
    let mut pts = Vec::new();
    for i in 0..=12 {
        for j in 0..=12 {
            let (u, v) = (i as f32 / 12.0, j as f32 / 12.0);
            pts.push([0.42 + 0.06 * u, -0.23 + 0.06 * v, 0.87]);
            pts.push([0.42, -0.23 + 0.06 * u, 0.75 + 0.12 * v]);
        }
    }
    GraspRequest {
        object: PointSet::from_points(&pts),
        obstacles: PointSet::from_points(&[[0.7, 0.2, 0.8]]),
        support_height_m: 0.75,
        geometry: None,
        kinds: vec![],
        arms: vec![Arm::Right],
        with_candidates: true,
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn malformed_then_invalid_then_good_requests() {
    let session = ZenohOptions::default().open().await.unwrap();
    let keys = Keys::new("cosero").unwrap();
    let key = keys.planner_grasp();
    let _service = serve_planner(&session, &keys, PlannerConfig::default())
        .await
        .unwrap();

    // Bytes that are not a CBOR GraspRequest.
    let e = call_raw(&session, &key, b"not cbor at all".to_vec(), TIMEOUT)
        .await
        .unwrap_err();
    assert!(matches!(e, CallError::BadRequest { .. }), "{e}");

    // A point list whose byte count is not a multiple of 12.
    let mut bad_points = request();
    bad_points.object.xyz_le_f32.push(0);
    let e = call::<_, GraspPlan>(&session, &key, &bad_points, TIMEOUT)
        .await
        .unwrap_err();
    assert!(
        matches!(&e, CallError::Service { message, .. } if message.contains("`object`")),
        "{e}"
    );

    // A geometry with a negative length.
    let mut bad_geometry = request();
    let mut g = RobotGeometry::cosero();
    g.right.forearm_m = -0.33;
    bad_geometry.geometry = Some(g);
    let e = call::<_, GraspPlan>(&session, &key, &bad_geometry, TIMEOUT)
        .await
        .unwrap_err();
    assert!(e.to_string().contains("right.forearm_m"), "{e}");

    // The service still answers, and honours the request's kinds and arms.
    let plan: GraspPlan = call(&session, &key, &request(), TIMEOUT).await.unwrap();
    let chosen = plan.chosen.unwrap();
    assert_eq!((chosen.kind, chosen.arm), (GraspKind::Side, Arm::Right));
    assert_eq!(plan.candidates.len(), plan.candidate_count as usize);
    let mut top_only = request();
    top_only.kinds = vec![GraspKind::Top];
    top_only.with_candidates = false;
    let plan: GraspPlan = call(&session, &key, &top_only, TIMEOUT).await.unwrap();
    assert_eq!(plan.chosen.unwrap().kind, GraspKind::Top);
    assert!(plan.candidates.is_empty());
    assert_eq!(plan.rejected["excluded"], 16, "the 16 side candidates");
    session.close().await.unwrap();
}
