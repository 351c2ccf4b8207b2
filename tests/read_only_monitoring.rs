//! The read-only monitoring configuration in config/zenoh/: a monitor that authenticates as
//! `monitor` can subscribe to and query the monitoring keys but cannot command the robot; an
//! executive that authenticates as `executive` can.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/child.rs"]
mod child;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use interfaces::service::{call, serve};
use interfaces::zenoh::Session;
use interfaces::{CallError, Keys, ZenohOptions};

fn config(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("config/zenoh")
        .join(name)
}

async fn open(file: &str, listen: Option<&str>, connect: Option<&str>) -> Session {
    ZenohOptions {
        listen: listen.into_iter().map(String::from).collect(),
        connect: connect.into_iter().map(String::from).collect(),
        config_file: Some(config(file)),
        no_shared_memory: false,
        connect_retry: std::time::Duration::ZERO,
    }
    .open()
    .await
    .unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_monitor_watches_but_cannot_command_and_the_executive_can() {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let keys = Keys::new("acl").unwrap();

    let robot = open("robot.json5", Some(&endpoint), None).await;
    let _base = serve(&robot, &keys.robot_cmd("base"), |x: u32| async move {
        Ok::<_, String>(format!("moved {x}"))
    })
    .await
    .unwrap();
    let _structure = serve(&robot, &keys.executive_structure(), |_: ()| async move {
        Ok::<_, String>("the tree".to_owned())
    })
    .await
    .unwrap();
    let commands_seen = robot
        .declare_subscriber(keys.robot_cmd_all())
        .await
        .unwrap();
    let status = robot
        .declare_publisher(keys.executive_status())
        .await
        .unwrap();
    let publishing = tokio::spawn(async move {
        for i in 0u32..600 {
            status
                .put(interfaces::codec::encode(&i).unwrap())
                .await
                .unwrap();
            tokio::time::sleep(Duration::from_millis(25)).await;
        }
    });

    // The executive can command the robot.
    let executive = open("executive.json5", None, Some(&endpoint)).await;
    let deadline = Instant::now() + Duration::from_secs(10);
    let reply: String = loop {
        match call(
            &executive,
            &keys.robot_cmd("base"),
            &7u32,
            Duration::from_secs(2),
        )
        .await
        {
            Ok(r) => break r,
            Err(CallError::NoService { .. }) if Instant::now() < deadline => {
                tokio::time::sleep(Duration::from_millis(50)).await;
            }
            Err(e) => panic!("the executive could not command the robot: {e}"),
        }
    };
    assert_eq!(reply, "moved 7");
    executive
        .put(
            keys.robot_cmd("stop"),
            interfaces::codec::encode(&()).unwrap(),
        )
        .await
        .unwrap();
    let seen = tokio::time::timeout(Duration::from_secs(5), commands_seen.recv_async())
        .await
        .expect("the executive's command publication did not arrive")
        .unwrap();
    assert_eq!(seen.key_expr().as_str(), keys.robot_cmd("stop"));

    // The monitor receives the status stream and can query the structure…
    let monitor = open("monitor.json5", None, Some(&endpoint)).await;
    let watched = monitor
        .declare_subscriber(keys.executive_status())
        .await
        .unwrap();
    let sample = tokio::time::timeout(Duration::from_secs(10), watched.recv_async())
        .await
        .expect("the monitor received no status")
        .unwrap();
    let _: u32 = interfaces::codec::decode_zbytes(sample.payload()).unwrap();
    let deadline = Instant::now() + Duration::from_secs(10);
    let tree: String = loop {
        match call(
            &monitor,
            &keys.executive_structure(),
            &(),
            Duration::from_secs(2),
        )
        .await
        {
            Ok(t) => break t,
            Err(CallError::NoService { .. }) if Instant::now() < deadline => {
                tokio::time::sleep(Duration::from_millis(50)).await;
            }
            Err(e) => panic!("the monitor could not query the structure: {e}"),
        }
    };
    assert_eq!(tree, "the tree");

    // …but cannot command the robot, neither by query nor by publication.
    let err = call::<_, String>(
        &monitor,
        &keys.robot_cmd("base"),
        &8u32,
        Duration::from_secs(2),
    )
    .await
    .unwrap_err();
    assert!(
        matches!(err, CallError::NoService { .. } | CallError::Timeout { .. }),
        "a monitor's command must not be served: {err:?}"
    );
    for _ in 0..5 {
        monitor
            .put(
                keys.robot_cmd("base"),
                interfaces::codec::encode(&9u32).unwrap(),
            )
            .await
            .unwrap();
    }
    let leaked = tokio::time::timeout(Duration::from_millis(800), commands_seen.recv_async()).await;
    assert!(
        leaked.is_err(),
        "a monitor's publication reached the robot's command keys"
    );
    publishing.abort();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_wrong_password_gets_nothing() {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let keys = Keys::new("acl2").unwrap();
    let robot = open("robot.json5", Some(&endpoint), None).await;
    let _structure = serve(&robot, &keys.executive_structure(), |_: ()| async move {
        Ok::<_, String>("the tree".to_owned())
    })
    .await
    .unwrap();
    let mut c = interfaces::zenoh::Config::from_file(config("monitor.json5")).unwrap();
    c.insert_json5("connect/endpoints", &format!("[\"{endpoint}\"]"))
        .unwrap();
    c.insert_json5("transport/auth/usrpwd/password", "\"guess\"")
        .unwrap();
    let intruder = interfaces::zenoh::open(c).await.unwrap();
    tokio::time::sleep(Duration::from_millis(500)).await;
    let err = call::<_, String>(
        &intruder,
        &keys.executive_structure(),
        &(),
        Duration::from_secs(1),
    )
    .await
    .unwrap_err();
    assert!(matches!(err, CallError::NoService { .. }), "{err:?}");
}

/// `mantis monitor --zenoh-config config/zenoh/monitor.json5` watches a `mantis exec` that runs
/// with the robot's configuration (user/password and access control): it gets the structure,
/// every transition and the outcome.
#[test]
fn the_monitor_command_watches_a_run_under_the_read_only_configuration() {
    let endpoint = format!("tcp/127.0.0.1:{}", child::free_port());
    let mut exec = child::Mantis::start(&[
        "exec",
        &child::tree("monitored_run.xml"),
        "--robot",
        "acl3",
        "--zenoh-config",
        "config/zenoh/robot.json5",
        "--listen",
        &endpoint,
        "--wait-for-monitor",
        "20",
    ]);
    let mut monitor = child::Mantis::start(&[
        "monitor",
        "--plain",
        "--until-outcome",
        "--robot",
        "acl3",
        "--zenoh-config",
        "config/zenoh/monitor.json5",
        "--connect",
        &endpoint,
    ]);
    let limit = Duration::from_secs(30);
    assert_eq!(
        monitor.finish(limit),
        Some(0),
        "{}",
        monitor.seen.join("\n")
    );
    assert_eq!(exec.finish(limit), Some(0));
    let lines = &monitor.seen;
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("structure ") && l.ends_with("nodes=10")),
        "{lines:?}"
    );
    let transitions: Vec<&String> = lines
        .iter()
        .filter(|l| l.starts_with("transition "))
        .collect();
    assert_eq!(transitions.len(), 41, "{lines:?}");
    assert!(!lines.iter().any(|l| l.starts_with("gap ")), "{lines:?}");
    assert!(
        lines.last().unwrap().contains("status=SUCCESS dropped=0"),
        "{lines:?}"
    );
}

/// A query that access control refuses fails at once and says so, instead of looking like a key
/// nothing serves (or waiting for the caller's timeout): here the robot lets a monitor see its
/// command services (their declarations and liveliness) but refuses the monitor's queries.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_query_access_control_refuses_fails_at_once_naming_access_control() {
    let endpoint = format!("tcp/127.0.0.1:{}", child::free_port());
    let keys = Keys::new("acl4").unwrap();
    let mut c = interfaces::zenoh::Config::from_file(config("robot.json5")).unwrap();
    c.insert_json5("listen/endpoints", &format!("[\"{endpoint}\"]"))
        .unwrap();
    c.insert_json5(
        "access_control",
        r#"{
          enabled: true,
          default_permission: "allow",
          rules: [{ id: "no_commands", messages: ["query"], flows: ["ingress"],
                    permission: "deny", key_exprs: ["mantis/*/robot/cmd/**"] }],
          subjects: [{ id: "monitor", usernames: ["monitor"] }],
          policies: [{ rules: ["no_commands"], subjects: ["monitor"] }],
        }"#,
    )
    .unwrap();
    let robot = interfaces::zenoh::open(c).await.unwrap();
    let _base = serve(&robot, &keys.robot_cmd("base"), |x: u32| async move {
        Ok::<_, String>(format!("moved {x}"))
    })
    .await
    .unwrap();
    let monitor = open("monitor.json5", None, Some(&endpoint)).await;
    // The monitor sees the service come up…
    let deadline = Instant::now() + Duration::from_secs(10);
    while !interfaces::service::is_alive(&monitor, &keys.robot_cmd("base"), Duration::from_secs(1))
        .await
    {
        assert!(
            Instant::now() < deadline,
            "the monitor never saw the service"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    // …and its query is refused well before its 10 s timeout, with the reason.
    let timeout = Duration::from_secs(10);
    let asked = Instant::now();
    let err = call::<_, String>(&monitor, &keys.robot_cmd("base"), &8u32, timeout)
        .await
        .unwrap_err();
    let waited = asked.elapsed();
    assert!(
        matches!(&err, CallError::Refused { key } if *key == keys.robot_cmd("base")),
        "{err:?}"
    );
    assert!(err.to_string().contains("access-control"), "{err}");
    assert!(
        waited < timeout / 2,
        "the refused query waited {waited:?} of its {timeout:?} timeout"
    );
}
