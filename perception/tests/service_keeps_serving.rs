//! The perception service on an in-process Zenoh session: tracked scenes from published
//! frames, fresh frames through the camera trigger, dropped stale frames, and bad input that
//! gets a note while the service keeps serving.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/table_scene.rs"]
mod table_scene;

use std::time::{Duration, Instant};

use interfaces::{
    CameraTrigger, DepthFrame, Intrinsics, Keys, PerceptionQuery, Pose, SceneObjects, ZenohOptions,
    codec,
};
use perception::service::{ServiceConfig, start};
use table_scene::{Solid, TableScene};

fn table() -> TableScene {
    TableScene::dining_table(vec![
        Solid::Box {
            x: 0.75,
            y: 0.2,
            yaw_rad: 0.3,
            length: 0.16,
            width: 0.08,
            height: 0.12,
        },
        Solid::Cylinder {
            x: 0.8,
            y: -0.15,
            radius: 0.04,
            height: 0.15,
        },
    ])
}

async fn query(
    session: &interfaces::zenoh::Session,
    keys: &Keys,
    q: PerceptionQuery,
) -> SceneObjects {
    interfaces::call(
        session,
        &keys.perception_query(),
        &q,
        Duration::from_secs(5),
    )
    .await
    .unwrap()
}

/// Publishes `frame` and waits (bounded) until the latest scene is the one of its sequence.
async fn publish_and_wait(
    session: &interfaces::zenoh::Session,
    keys: &Keys,
    frame: &DepthFrame,
) -> SceneObjects {
    session
        .put(keys.camera_depth(), codec::encode(frame).unwrap())
        .await
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(5);
    loop {
        let scene = query(
            session,
            keys,
            PerceptionQuery {
                with_points: true,
                fresh: false,
                ..Default::default()
            },
        )
        .await;
        if scene.frame_sequence == frame.sequence && scene.note.as_deref() != Some("") {
            return scene;
        }
        assert!(
            Instant::now() < deadline,
            "no scene for frame {}",
            frame.sequence
        );
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn service_tracks_answers_fresh_queries_and_survives_bad_frames() {
    let session = ZenohOptions::default().open().await.unwrap();
    let keys = Keys::new("svctest").unwrap();
    let service = start(&session, ServiceConfig::new(keys.clone()))
        .await
        .unwrap();
    let objects_sub = session
        .declare_subscriber(keys.perception_objects())
        .await
        .unwrap();

    // Before any frame: an empty scene that says why.
    let scene = query(&session, &keys, PerceptionQuery::default()).await;
    assert!(scene.note.unwrap().contains("no depth frame"));

    // Two frames of the same table: the tracker is born on the second.
    let mut frame = table().render(160, 120, 1);
    frame.sequence = 1;
    publish_and_wait(&session, &keys, &frame).await;
    frame.sequence = 2;
    let scene = publish_and_wait(&session, &keys, &frame).await;
    assert_eq!(scene.objects.len(), 2, "{:?}", scene.note);
    assert!(
        scene
            .objects
            .iter()
            .all(|o| !o.points.is_empty() && o.pixels.len() == o.points.len())
    );
    let ids: Vec<u32> = scene.objects.iter().map(|o| o.id).collect();
    let plane = scene.plane.unwrap();
    assert!((plane.height_m - 0.74).abs() < 0.005);
    // Published scenes come without points.
    let sample = tokio::time::timeout(Duration::from_secs(5), objects_sub.recv_async())
        .await
        .unwrap()
        .unwrap();
    let published: SceneObjects = codec::decode_zbytes(sample.payload()).unwrap();
    assert!(published.objects.iter().all(|o| o.points.is_empty()));

    // Wrong size, all-invalid depth and no plane: notes, and the service goes on.
    let mut bad = frame.clone();
    bad.sequence = 3;
    bad.depth_mm_le.truncate(bad.depth_mm_le.len() - 1);
    let scene = publish_and_wait(&session, &keys, &bad).await;
    assert!(scene.note.unwrap().contains("bytes"));
    let mut empty = DepthFrame::from_depth_mm(
        160,
        120,
        &vec![0; 160 * 120],
        Intrinsics::kinect(160, 120),
        frame.t_base_camera,
    );
    empty.sequence = 4;
    let scene = publish_and_wait(&session, &keys, &empty).await;
    assert!(scene.note.unwrap().contains("all depth invalid"));
    let mut wall = DepthFrame::from_depth_mm(
        160,
        120,
        &vec![1500; 160 * 120],
        Intrinsics::kinect(160, 120),
        Pose::IDENTITY,
    );
    wall.sequence = 5;
    let scene = publish_and_wait(&session, &keys, &wall).await;
    assert!(
        scene.note.unwrap().contains("no plane"),
        "a wall seen by an unposed camera"
    );
    let mut nan = frame.clone();
    nan.sequence = 6;
    nan.intrinsics.fx = f64::NAN;
    let scene = publish_and_wait(&session, &keys, &nan).await;
    assert!(scene.note.unwrap().contains("fx"));
    session
        .put(keys.camera_depth(), vec![1u8, 2, 3])
        .await
        .unwrap();

    // A fresh query triggers the camera.
    let camera_frame = {
        let mut f = table().render(160, 120, 2);
        f.sequence = 100;
        f
    };
    let camera = interfaces::serve(&session, &keys.camera_trigger(), move |_: CameraTrigger| {
        let f = camera_frame.clone();
        async move { Ok::<_, String>(f) }
    })
    .await
    .unwrap();
    let scene = query(
        &session,
        &keys,
        PerceptionQuery {
            with_points: false,
            fresh: true,
            ..Default::default()
        },
    )
    .await;
    assert_eq!(scene.frame_sequence, 100);
    assert_eq!(scene.objects.len(), 2, "{:?}", scene.note);
    assert!(scene.objects.iter().all(|o| o.points.is_empty()));
    // The objects kept their ids through the bad frames (fewer misses than a death).
    let mut fresh_ids: Vec<u32> = scene.objects.iter().map(|o| o.id).collect();
    fresh_ids.sort_unstable();
    let mut old = ids.clone();
    old.sort_unstable();
    assert_eq!(fresh_ids, old);
    drop(camera);

    // Without a camera, a fresh query says so instead of hanging.
    let scene = query(
        &session,
        &keys,
        PerceptionQuery {
            with_points: false,
            fresh: true,
            ..Default::default()
        },
    )
    .await;
    assert!(scene.note.unwrap().contains("no fresh frame"));

    // A burst of full-size frames: the stale ones are dropped, not queued.
    let big = table().render(640, 480, 3);
    for k in 0..30u64 {
        let mut f = big.clone();
        f.sequence = 1000 + k;
        session
            .put(keys.camera_depth(), codec::encode(&f).unwrap())
            .await
            .unwrap();
    }
    let mut last = big.clone();
    last.sequence = 2000;
    let scene = publish_and_wait(&session, &keys, &last).await;
    assert!(
        service.dropped_frames() > 0 && scene.dropped_frames > 0,
        "{}",
        service.dropped_frames()
    );
    drop(service);
    session.close().await.unwrap();
}
