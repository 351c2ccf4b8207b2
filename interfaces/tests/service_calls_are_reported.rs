//! `call_reported` publishes one `ServiceCall` per call, with its latency and error text.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::Duration;

use interfaces::service::{call_reported, serve};
use interfaces::{CallError, Keys, ServiceCall, ZenohOptions, codec};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_call_is_published_with_its_latency_and_error() {
    let session = ZenohOptions::default().open().await.unwrap();
    let keys = Keys::new("reported").unwrap();
    let calls = session
        .declare_subscriber(keys.executive_calls())
        .await
        .unwrap();
    let key = keys.planner_grasp();
    let _svc = serve(&session, &key, |delay_ms: u64| async move {
        tokio::time::sleep(Duration::from_millis(delay_ms)).await;
        if delay_ms > 100 {
            Err(format!("{delay_ms} ms is too slow"))
        } else {
            Ok(delay_ms * 2)
        }
    })
    .await
    .unwrap();

    let calls_key = keys.executive_calls();
    let ok: u64 = call_reported(&session, &calls_key, &key, &30u64, Duration::from_secs(5))
        .await
        .unwrap();
    assert_eq!(ok, 60);
    let err = call_reported::<_, u64>(&session, &calls_key, &key, &120u64, Duration::from_secs(5))
        .await
        .unwrap_err();
    assert!(matches!(err, CallError::Service { .. }), "{err:?}");

    let mut records = Vec::new();
    for _ in 0..2 {
        let sample = tokio::time::timeout(Duration::from_secs(5), calls.recv_async())
            .await
            .expect("no call record arrived")
            .unwrap();
        records.push(codec::decode_zbytes::<ServiceCall>(sample.payload()).unwrap());
    }
    assert_eq!(records[0].key, key);
    assert!(records[0].ok());
    assert!(records[0].latency_ms >= 30.0, "{:?}", records[0]);
    assert!(records[0].started_unix_s > 1.6e9, "{:?}", records[0]);
    assert!(!records[1].ok());
    assert!(records[1].latency_ms >= 120.0, "{:?}", records[1]);
    assert!(
        records[1]
            .error
            .as_deref()
            .unwrap()
            .contains("120 ms is too slow"),
        "{:?}",
        records[1]
    );
}
