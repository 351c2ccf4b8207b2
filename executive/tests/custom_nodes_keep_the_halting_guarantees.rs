//! Control and decorator nodes registered from Rust keep the built-ins' halting guarantees:
//! a custom control that completes while a child still runs has that child halted (its
//! cleanup runs) and all children reset; a custom decorator that gives up on a running child
//! has it halted too; a custom node halted from above (a Timeout) sees its own halt and its
//! running children are halted; failure reasons come from the node or the failed child; the
//! registry refuses a leaf model as a custom node, and loading checks a custom decorator's
//! children and ports.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use executive::{
    Children, CustomNode, LeafContext, ManualClock, NodeModel, NodeStatus, Registry, RegistryError,
    TreeOptions,
};

/// Ticks every child each tick; the first child to complete decides (the others are left
/// running: the engine must halt them).
struct Race {
    halts: Arc<AtomicUsize>,
}

impl CustomNode for Race {
    fn tick(&mut self, children: &mut Children<'_>) -> NodeStatus {
        for k in 0..children.len() {
            match children.tick(k) {
                NodeStatus::Running => {}
                done => return done,
            }
        }
        NodeStatus::Running
    }

    fn halt(&mut self) {
        self.halts.fetch_add(1, Ordering::SeqCst);
    }
}

/// Fails when its child is still running after `ticks` ticks (it does not halt the child).
struct GiveUpAfter {
    seen: u32,
}

impl CustomNode for GiveUpAfter {
    fn tick(&mut self, children: &mut Children<'_>) -> NodeStatus {
        let limit: u32 = match children.input("ticks") {
            Ok(limit) => limit,
            Err(e) => {
                children.fail(e.to_string());
                return NodeStatus::Failure;
            }
        };
        let status = children.tick(0);
        if status != NodeStatus::Running {
            self.seen = 0;
            return status;
        }
        self.seen += 1;
        if self.seen >= limit {
            self.seen = 0;
            children.fail(format!("its child still ran after {limit} ticks"));
            return NodeStatus::Failure;
        }
        NodeStatus::Running
    }

    fn halt(&mut self) {
        self.seen = 0;
    }
}

struct Fixture {
    registry: Registry,
    clock: ManualClock,
    /// Names of the leaves whose halt cleanup ran, in order.
    cleaned: Arc<Mutex<Vec<String>>>,
    race_halts: Arc<AtomicUsize>,
}

fn fixture() -> Fixture {
    let mut registry = Registry::with_builtins();
    let cleaned = Arc::new(Mutex::new(Vec::new()));
    let race_halts = Arc::new(AtomicUsize::new(0));
    let log = Arc::clone(&cleaned);
    registry
        .register_async(
            NodeModel::action("Wait").input::<u64>("ms", "how long"),
            move |ctx: LeafContext| {
                let log = Arc::clone(&log);
                async move {
                    let ms: u64 = ctx.input("ms")?;
                    let path = ctx.path().to_string();
                    ctx.on_halt(async move { log.lock().unwrap().push(path) });
                    ctx.sleep(Duration::from_millis(ms)).await;
                    Ok::<_, executive::PortError>(())
                }
            },
        )
        .unwrap();
    let halts = Arc::clone(&race_halts);
    registry
        .register_custom(NodeModel::control("Race"), move || Race {
            halts: Arc::clone(&halts),
        })
        .unwrap();
    registry
        .register_custom(
            NodeModel::decorator("GiveUpAfter").input::<u32>("ticks", "ticks to wait"),
            || GiveUpAfter { seen: 0 },
        )
        .unwrap();
    Fixture {
        registry,
        clock: ManualClock::new(),
        cleaned,
        race_halts,
    }
}

fn tree_xml(body: &str) -> String {
    format!(r#"<root BTCPP_format="4"><BehaviorTree ID="T">{body}</BehaviorTree></root>"#)
}

#[test]
fn a_custom_control_that_completes_has_its_running_children_halted() {
    let f = fixture();
    let xml = tree_xml(r#"<Race><Wait name="slow" ms="1000"/><Wait name="fast" ms="100"/></Race>"#);
    let options = TreeOptions::default().with_clock(f.clock.clone());
    let mut tree = f.registry.load_str(&xml, &options).unwrap();
    assert_eq!(tree.tick_once(), NodeStatus::Running);
    f.clock.advance(Duration::from_millis(100));
    assert_eq!(tree.tick_once(), NodeStatus::Success);
    futures::executor::block_on(tree.finish_cleanups());
    assert_eq!(*f.cleaned.lock().unwrap(), vec!["slow".to_string()]);
    for child in tree.nodes().iter().filter(|n| n.parent == Some(0)) {
        assert_eq!(
            tree.node_status(child.uid),
            Some(NodeStatus::Idle),
            "{}",
            child.path
        );
    }
    // The node completed; it was not halted.
    assert_eq!(f.race_halts.load(Ordering::SeqCst), 0);
}

#[test]
fn a_custom_decorator_that_gives_up_has_its_child_halted_and_says_why() {
    let f = fixture();
    let xml = tree_xml(r#"<GiveUpAfter ticks="3"><Wait name="long" ms="5000"/></GiveUpAfter>"#);
    let options = TreeOptions::default().with_clock(f.clock.clone());
    let mut tree = f.registry.load_str(&xml, &options).unwrap();
    assert_eq!(tree.tick_once(), NodeStatus::Running);
    assert_eq!(tree.tick_once(), NodeStatus::Running);
    assert_eq!(tree.tick_once(), NodeStatus::Failure);
    futures::executor::block_on(tree.finish_cleanups());
    assert_eq!(*f.cleaned.lock().unwrap(), vec!["long".to_string()]);
    assert_eq!(
        tree.failure_reason(0).unwrap(),
        "GiveUpAfter failed: its child still ran after 3 ticks"
    );
}

#[test]
fn a_halted_custom_node_sees_its_halt_and_its_children_are_halted() {
    let f = fixture();
    let xml = tree_xml(
        r#"<Timeout msec="200"><Race><Wait name="a" ms="1000"/><Wait name="b" ms="2000"/></Race></Timeout>"#,
    );
    let options = TreeOptions::default().with_clock(f.clock.clone());
    let mut tree = f.registry.load_str(&xml, &options).unwrap();
    assert_eq!(tree.tick_once(), NodeStatus::Running);
    f.clock.advance(Duration::from_millis(200));
    assert_eq!(tree.tick_once(), NodeStatus::Failure);
    futures::executor::block_on(tree.finish_cleanups());
    let mut cleaned = f.cleaned.lock().unwrap().clone();
    cleaned.sort();
    assert_eq!(cleaned, vec!["a".to_string(), "b".to_string()]);
    assert_eq!(f.race_halts.load(Ordering::SeqCst), 1);
    // And the stopped tree: a run halted from outside halts the custom node too.
    let mut tree = f
        .registry
        .load_str(
            &tree_xml(r#"<Race><Wait name="c" ms="1000"/></Race>"#),
            &options,
        )
        .unwrap();
    assert_eq!(tree.tick_once(), NodeStatus::Running);
    futures::executor::block_on(tree.halt());
    assert_eq!(f.race_halts.load(Ordering::SeqCst), 2);
    assert!(f.cleaned.lock().unwrap().contains(&"c".to_string()));
}

#[test]
fn a_failure_without_a_reason_takes_the_failed_childs() {
    let f = fixture();
    let xml = tree_xml(r#"<Race><Wait name="w" ms="1000"/><AlwaysFailure name="nope"/></Race>"#);
    let options = TreeOptions::default().with_clock(f.clock.clone());
    let mut tree = f.registry.load_str(&xml, &options).unwrap();
    assert_eq!(tree.tick_once(), NodeStatus::Failure);
    assert_eq!(tree.failure_reason(0).unwrap(), "nope returned FAILURE");
    futures::executor::block_on(tree.finish_cleanups());
    assert_eq!(*f.cleaned.lock().unwrap(), vec!["w".to_string()]);
}

#[test]
fn registration_and_loading_check_custom_nodes() {
    let mut f = fixture();
    let e = f
        .registry
        .register_custom(NodeModel::action("NotAControl"), || GiveUpAfter { seen: 0 })
        .unwrap_err();
    assert!(matches!(e, RegistryError::NotStructural { .. }), "{e}");
    let e = f
        .registry
        .register_custom(NodeModel::control("Race"), || GiveUpAfter { seen: 0 })
        .unwrap_err();
    assert!(matches!(e, RegistryError::Duplicate(_)), "{e}");
    let xml = tree_xml(
        r#"<Sequence><GiveUpAfter ticks="2"><AlwaysSuccess/><AlwaysSuccess/></GiveUpAfter><GiveUpAfter ticks="soon"><AlwaysSuccess/></GiveUpAfter></Sequence>"#,
    );
    let e = f
        .registry
        .check_str(&xml, &TreeOptions::default())
        .unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("`GiveUpAfter` is a decorator and needs exactly 1 children, found 2"),
        "{text}"
    );
    assert!(text.contains("port `ticks` of `GiveUpAfter`"), "{text}");
    assert!(
        f.registry
            .models_xml(false)
            .contains("<Decorator ID=\"GiveUpAfter\">")
    );
}
