//! The typed service layer between two Zenoh sessions over loopback TCP, and across processes.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::{Duration, Instant};

use interfaces::service::{call, call_raw, is_alive, serve};
use interfaces::zenoh::Session;
use interfaces::zenoh::sample::SampleKind;
use interfaces::{CallError, ZenohOptions};

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// Two sessions, one listening on a loopback port and one connected to it.
async fn session_pair() -> (Session, Session) {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let server = ZenohOptions {
        listen: vec![endpoint.clone()],
        ..Default::default()
    }
    .open()
    .await
    .unwrap();
    let client = ZenohOptions {
        connect: vec![endpoint],
        ..Default::default()
    }
    .open()
    .await
    .unwrap();
    (server, client)
}

/// Waits (bounded) until the client sees the service's liveliness token.
async fn wait_alive(client: &Session, key: &str) {
    let deadline = Instant::now() + Duration::from_secs(10);
    while !is_alive(client, key, Duration::from_millis(200)).await {
        assert!(
            Instant::now() < deadline,
            "service {key} never became visible"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_call_is_served() {
    let (server, client) = session_pair().await;
    let key = "mantis/test/double";
    let _svc = serve(&server, key, |x: Vec<i64>| async move {
        Ok::<_, String>(x.iter().map(|v| v * 2).collect::<Vec<i64>>())
    })
    .await
    .unwrap();
    wait_alive(&client, key).await;
    let reply: Vec<i64> = call(&client, key, &vec![1i64, 2, 3], Duration::from_secs(2))
        .await
        .unwrap();
    assert_eq!(reply, vec![2, 4, 6]);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_missing_service_fails_fast() {
    let (_server, client) = session_pair().await;
    let started = Instant::now();
    let err = call::<_, u32>(&client, "mantis/test/nobody", &1u32, Duration::from_secs(5))
        .await
        .unwrap_err();
    assert!(
        matches!(err, CallError::NoService { ref key } if key == "mantis/test/nobody"),
        "{err:?}"
    );
    assert!(
        started.elapsed() < Duration::from_secs(2),
        "NoService took {:?}, it must not wait for the 5 s timeout",
        started.elapsed()
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_slow_handler_times_out_naming_key_and_duration() {
    let (server, client) = session_pair().await;
    let key = "mantis/test/slow";
    let _svc = serve(&server, key, |_: u32| async move {
        tokio::time::sleep(Duration::from_secs(3)).await;
        Ok::<_, String>(0u32)
    })
    .await
    .unwrap();
    wait_alive(&client, key).await;
    let err = call::<_, u32>(&client, key, &1u32, Duration::from_millis(300))
        .await
        .unwrap_err();
    assert!(matches!(err, CallError::Timeout { .. }), "{err:?}");
    let message = err.to_string();
    assert!(
        message.contains(key) && message.contains("300 ms"),
        "{message}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_handler_error_reaches_the_caller() {
    let (server, client) = session_pair().await;
    let key = "mantis/test/fails";
    let _svc = serve(&server, key, |x: u32| async move {
        if x > 10 {
            Err(format!("value {x} is above the limit 10"))
        } else {
            Ok(x)
        }
    })
    .await
    .unwrap();
    wait_alive(&client, key).await;
    let err = call::<_, u32>(&client, key, &11u32, Duration::from_secs(2))
        .await
        .unwrap_err();
    assert_eq!(
        err,
        CallError::Service {
            key: key.into(),
            message: "value 11 is above the limit 10".into()
        }
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn garbage_gets_a_decode_error_and_the_service_goes_on() {
    let (server, client) = session_pair().await;
    let key = "mantis/test/robust";
    let _svc = serve(&server, key, |p: interfaces::Pose2| async move {
        Ok::<_, String>(p.x_m + p.y_m)
    })
    .await
    .unwrap();
    wait_alive(&client, key).await;
    let err = call_raw(
        &client,
        key,
        vec![0xff, 0x13, 0x00, 0x42],
        Duration::from_secs(2),
    )
    .await
    .unwrap_err();
    assert!(
        matches!(err, CallError::BadRequest { ref message, .. } if message.contains("Pose2")),
        "{err:?}"
    );
    // A well-formed message of the wrong type is a bad request too.
    let err = call::<_, f64>(&client, key, &"not a pose", Duration::from_secs(2))
        .await
        .unwrap_err();
    assert!(matches!(err, CallError::BadRequest { .. }), "{err:?}");
    let sum: f64 = call(
        &client,
        key,
        &interfaces::Pose2::new(1.0, 2.0, 0.0),
        Duration::from_secs(2),
    )
    .await
    .unwrap();
    assert_eq!(sum, 3.0);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_undecodable_reply_is_reported() {
    let (server, client) = session_pair().await;
    let key = "mantis/test/wrong_type";
    let _svc = serve(
        &server,
        key,
        |_: u32| async move { Ok::<_, String>("text") },
    )
    .await
    .unwrap();
    wait_alive(&client, key).await;
    let err = call::<_, interfaces::Pose>(&client, key, &1u32, Duration::from_secs(2))
        .await
        .unwrap_err();
    assert!(matches!(err, CallError::Decode { .. }), "{err:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn liveliness_shows_a_service_appear_and_disappear() {
    let (server, client) = session_pair().await;
    let key = "mantis/test/lively";
    let watcher = client.liveliness().declare_subscriber(key).await.unwrap();
    let svc = serve(&server, key, |x: u32| async move { Ok::<_, String>(x) })
        .await
        .unwrap();
    let sample = tokio::time::timeout(Duration::from_secs(10), watcher.recv_async())
        .await
        .expect("no liveliness sample")
        .unwrap();
    assert_eq!(sample.kind(), SampleKind::Put);
    assert_eq!(sample.key_expr().as_str(), key);
    drop(svc);
    let sample = tokio::time::timeout(Duration::from_secs(10), watcher.recv_async())
        .await
        .expect("no liveliness delete")
        .unwrap();
    assert_eq!(sample.kind(), SampleKind::Delete);
    // And the call now fails fast with NoService.
    tokio::time::sleep(Duration::from_millis(100)).await;
    let err = call::<_, u32>(&client, key, &1u32, Duration::from_secs(5))
        .await
        .unwrap_err();
    assert!(matches!(err, CallError::NoService { .. }), "{err:?}");
}

const CHILD_ENV: &str = "MANTIS_TEST_SERVICE_CHILD_ENDPOINT";

/// Not a test on its own: when re-executed with `CHILD_ENV` set, serves until killed.
#[test]
fn service_child_process() {
    let Ok(endpoint) = std::env::var(CHILD_ENV) else {
        return;
    };
    let rt = tokio::runtime::Runtime::new().unwrap();
    rt.block_on(async move {
        let session = ZenohOptions {
            listen: vec![endpoint],
            ..Default::default()
        }
        .open()
        .await
        .unwrap();
        let _svc = serve(&session, "mantis/test/child", |x: u32| async move {
            Ok::<_, String>(x + 1)
        })
        .await
        .unwrap();
        tokio::time::sleep(Duration::from_secs(60)).await;
    });
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn liveliness_shows_a_killed_process_disappear() {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let mut child = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "service_child_process", "--nocapture"])
        .env(CHILD_ENV, &endpoint)
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let key = "mantis/test/child";
    // The child needs a moment to listen; the client retries its connection.
    let client = {
        let deadline = Instant::now() + Duration::from_secs(15);
        loop {
            let opts = ZenohOptions {
                connect: vec![endpoint.clone()],
                ..Default::default()
            };
            let s = opts.open().await.unwrap();
            if is_alive(&s, key, Duration::from_millis(300)).await {
                break s;
            }
            drop(s);
            if Instant::now() > deadline {
                let _ = child.kill();
                panic!("child service never became visible");
            }
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    };
    let watcher = client
        .liveliness()
        .declare_subscriber(key)
        .history(true)
        .await
        .unwrap();
    let first = tokio::time::timeout(Duration::from_secs(5), watcher.recv_async())
        .await
        .expect("no liveliness history")
        .unwrap();
    assert_eq!(first.kind(), SampleKind::Put);
    let reply: u32 = call(&client, key, &41u32, Duration::from_secs(2))
        .await
        .unwrap();
    assert_eq!(reply, 42);
    child.kill().unwrap(); // SIGKILL: no chance to undeclare anything
    let _ = child.wait();
    let gone = tokio::time::timeout(Duration::from_secs(15), watcher.recv_async())
        .await
        .expect("the killed service's token did not disappear")
        .unwrap();
    assert_eq!(gone.kind(), SampleKind::Delete);
}
