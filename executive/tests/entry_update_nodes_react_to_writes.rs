//! WasEntryUpdated, SkipUnlessUpdated, WaitValueUpdate (BehaviorTree.CPP 4.10): "updated"
//! means the entry was written (or unset) since the node last looked.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fixture;

use executive::NodeStatus::*;
use executive::TreeOptions;
use fixture::{load_error, main_tree, registry, rig};

#[test]
fn was_entry_updated_succeeds_once_per_write() {
    for entry in ["x", "{x}"] {
        let mut r = rig(&format!(r#"<WasEntryUpdated entry="{entry}"/>"#));
        assert_eq!(r.tick(), Failure, "never written ({entry})");
        r.tree.set("x", 1_i64);
        assert_eq!(r.tick(), Success, "written since it last looked ({entry})");
        assert_eq!(r.tick(), Failure, "not written again ({entry})");
        r.tree.set("x", 1_i64);
        assert_eq!(
            r.tick(),
            Success,
            "the same value written again counts ({entry})"
        );
    }
}

#[test]
fn was_entry_updated_names_the_entry_when_it_fails() {
    let mut r = rig(r#"<WasEntryUpdated name="fresh" entry="{pose}"/>"#);
    assert_eq!(r.tick(), Failure);
    let reason = r.tree.failure_reason(0).unwrap();
    assert!(reason.contains("entry `pose` was not written"), "{reason}");
}

#[test]
fn skip_unless_updated_skips_its_child_until_the_entry_is_written() {
    let mut r = rig(r#"<Sequence>
             <SkipUnlessUpdated entry="x"><Note text="a"/></SkipUnlessUpdated><Note text="b"/>
           </Sequence>"#);
    assert_eq!(r.tick(), Success);
    assert_eq!(r.events.take(), ["b"]);
    r.tree.set("x", 2_i64);
    assert_eq!(r.tick(), Success);
    assert_eq!(r.events.take(), ["a", "b"]);
    assert_eq!(r.tick(), Success);
    assert_eq!(r.events.take(), ["b"]);
}

#[test]
fn skip_unless_updated_keeps_ticking_a_running_child_without_new_writes() {
    let mut r =
        rig(r#"<SkipUnlessUpdated entry="x"><Work name="w" msec="10"/></SkipUnlessUpdated>"#);
    r.tree.set("x", true);
    assert_eq!(r.tick(), Running);
    assert_eq!(
        r.tick(),
        Running,
        "the child runs on although x was not written again"
    );
    r.advance_ms(10);
    assert_eq!(r.tick(), Success);
    assert_eq!(r.events.take(), ["start w", "done w"]);
    assert_eq!(r.tick(), Skipped);
}

#[test]
fn wait_value_update_runs_until_the_entry_is_written() {
    let mut r = rig(r#"<WaitValueUpdate entry="{x}"><Note text="a"/></WaitValueUpdate>"#);
    assert_eq!(r.tick(), Running);
    assert_eq!(r.tick(), Running);
    assert!(r.events.take().is_empty());
    r.tree.set("x", "go".to_string());
    assert_eq!(r.tick(), Success);
    assert_eq!(r.events.take(), ["a"]);
}

#[test]
fn wait_value_update_asks_for_a_retick_when_written_later_in_the_same_tick() {
    let mut r = rig(r#"<Parallel>
             <WaitValueUpdate entry="x"><Note text="a"/></WaitValueUpdate>
             <Script code="x := 1"/>
           </Parallel>"#);
    assert_eq!(r.tick(), Running);
    assert!(
        r.tree.wants_retick(),
        "x was written after the wait looked: nothing else would wake the tree"
    );
    assert_eq!(r.tick(), Success);
    assert_eq!(r.events.take(), ["a"]);
}

#[test]
fn halting_the_decorator_halts_its_running_child() {
    let mut r = rig(r#"<ReactiveSequence><Flag value="{go}"/>
             <SkipUnlessUpdated entry="x"><Work name="w" msec="10"/></SkipUnlessUpdated>
           </ReactiveSequence>"#);
    r.tree.set("go", true);
    r.tree.set("x", 1_i64);
    assert_eq!(r.tick(), Running);
    r.tree.set("go", false);
    assert_eq!(r.tick(), Failure);
    r.cleanups();
    assert_eq!(r.events.take(), ["start w", "halted w", "cleaned w"]);
    r.tree.set("go", true);
    assert_eq!(
        r.tick(),
        Success,
        "x not written since: the child is skipped"
    );
    assert!(r.events.take().is_empty());
}

#[test]
fn the_entry_port_is_required_and_the_models_are_known() {
    let got = load_error(&main_tree(
        r#"<WaitValueUpdate><Note text="a"/></WaitValueUpdate>"#,
    ));
    assert_eq!(got.len(), 1, "{got:?}");
    assert!(
        got[0].contains("`WaitValueUpdate` is missing its required port `entry`"),
        "{got:?}"
    );
    let models = registry().models_xml(true);
    for (kind, id) in [
        ("Action", "WasEntryUpdated"),
        ("Decorator", "SkipUnlessUpdated"),
        ("Decorator", "WaitValueUpdate"),
    ] {
        assert!(
            models.contains(&format!("<{kind} ID=\"{id}\"")),
            "{id} in the models: {models}"
        );
    }
    let checked = registry().check_str(
        &main_tree(r#"<Sequence><WasEntryUpdated entry="x"/><SkipUnlessUpdated entry="x"><AlwaysSuccess/></SkipUnlessUpdated></Sequence>"#),
        &TreeOptions::default(),
    );
    assert!(checked.is_ok(), "{checked:?}");
}
