//! `--remote-wait` waits for remote leaves only while a tree's sole problems are node IDs not
//! known yet: a tree that also has another mistake is refused at once, a tree that only lacks
//! a node waits for it up to `--remote-wait`. Each run listens on its own 127.0.0.1 port, so
//! discovery is on; nobody announces anything.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/child.rs"]
mod child;

use std::time::{Duration, Instant};

use child::{free_port, run_bounded, temp_path};

/// Longer than any run here but far shorter than the `--remote-wait` of the refused trees.
const LIMIT: Duration = Duration::from_secs(40);

fn listening(command: &str, tree: &str, wait: &str) -> (Option<i32>, String, Duration) {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let started = Instant::now();
    let out = run_bounded(
        &[
            command,
            tree,
            "--listen",
            &endpoint,
            "--robot",
            "remotewait",
            "--remote-wait",
            wait,
        ],
        LIMIT,
    );
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.code(), text, started.elapsed())
}

#[test]
fn a_tree_with_more_than_unknown_nodes_is_refused_without_waiting() {
    // `Slep` is unknown, and `Sleep` has no port `msecs`: no announcement mends the second.
    let bad = "tests/trees/executor_bad.xml";
    let (code, text, _) = listening("exec", bad, "600");
    assert_eq!(
        code,
        Some(2),
        "exec did not refuse at once (killed after {LIMIT:?}?): {text}"
    );
    assert!(
        text.contains("unknown node `Slep`") && text.contains("msecs"),
        "{text}"
    );
    let (code, text, _) = listening("check", bad, "600");
    assert_eq!(code, Some(1), "check did not refuse at once: {text}");
    assert!(text.contains("unknown node `Slep`"), "{text}");
}

#[test]
fn a_tree_that_only_lacks_a_node_waits_for_it_up_to_the_remote_wait() {
    let tree = temp_path("only_unknown.xml");
    std::fs::write(
        &tree,
        r#"<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence>
             <Sleep msec="1"/><Slep msec="100"/></Sequence></BehaviorTree></root>"#,
    )
    .unwrap();
    let (code, text, took) = listening("exec", tree.to_str().unwrap(), "3");
    let _ = std::fs::remove_file(&tree);
    assert_eq!(code, Some(2), "{text}");
    assert!(text.contains("unknown node `Slep`"), "{text}");
    assert!(
        took >= Duration::from_millis(2500),
        "gave up after {took:?}, before its 3 s --remote-wait: {text}"
    );
}
