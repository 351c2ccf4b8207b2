//! Small hostile tree files meet a limit with a clear error instead of exhausting memory or
//! time (issue 19): SubTree expansion bombs, devices and oversized includes, string doubling
//! in scripts, a 5 MB file on one line, a 10,000-deep SubTree chain, non-UTF-8 bytes, and an
//! unused tree that `check` refuses.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../../tests/support/memory_cap.rs"]
mod memory_cap;

mod fixture;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use executive::{NodeStatus, TreeOptions};
use fixture::{main_tree, registry};

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("executive-limits-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `levels` trees, each using the next twice: the first expands to 2^levels leaves.
fn expansion_bomb(levels: usize) -> String {
    let mut xml = String::from(r#"<root BTCPP_format="4" main_tree_to_execute="T0">"#);
    for k in 0..levels {
        xml += &format!(
            r#"<BehaviorTree ID="T{k}"><Sequence><SubTree ID="T{n}"/><SubTree ID="T{n}"/></Sequence></BehaviorTree>"#,
            n = k + 1
        );
    }
    xml += &format!(r#"<BehaviorTree ID="T{levels}"><AlwaysSuccess/></BehaviorTree></root>"#);
    xml
}

/// Regression: a 2.2 KB tree of nested SubTrees reached 6 GB in 32 s (no limit on the
/// expanded node count).
#[test]
fn a_subtree_expansion_bomb_is_refused_by_the_node_limit() {
    let xml = expansion_bomb(30);
    assert!(xml.len() < 4000, "{}", xml.len());
    let started = Instant::now();
    let err = registry()
        .load_str(&xml, &TreeOptions::default())
        .expect_err("over the limit");
    assert!(
        err.to_string()
            .contains("the SubTrees expand to more than 20000 nodes"),
        "{err}"
    );
    let dir = temp_dir("bomb");
    let path = dir.join("bomb.xml");
    std::fs::write(&path, &xml).unwrap();
    let err = registry()
        .check_file(&path, &TreeOptions::default())
        .expect_err("over the limit");
    assert!(err.to_string().contains("expand to more than"), "{err}");
    assert!(
        started.elapsed() < Duration::from_secs(5),
        "{:?}",
        started.elapsed()
    );
    // Below the limit the same shape loads.
    let tree = registry()
        .load_str(&expansion_bomb(10), &TreeOptions::default())
        .unwrap();
    assert!(tree.nodes().len() > 1024);
}

/// Regression: `<include path="/dev/zero"/>` read without bound until memory ran out.
#[test]
fn includes_must_be_regular_files_of_bounded_size() {
    let dir = temp_dir("include");
    let big = dir.join("big.xml");
    let file = std::fs::File::create(&big).unwrap();
    file.set_len(17 * 1024 * 1024).unwrap();
    for (include, expected) in [
        ("/dev/zero".to_owned(), "not a regular file"),
        (dir.display().to_string(), "not a regular file"),
        (
            big.display().to_string(),
            "a tree file may have at most 16777216",
        ),
    ] {
        let main = dir.join("main.xml");
        std::fs::write(
            &main,
            format!(
                "<root BTCPP_format=\"4\">\n  <include path=\"{include}\"/>\n  \
                 <BehaviorTree ID=\"Main\"><AlwaysSuccess/></BehaviorTree>\n</root>\n"
            ),
        )
        .unwrap();
        let err = registry()
            .check_file(&main, &TreeOptions::default())
            .expect_err("refused");
        let text = err.to_string();
        assert!(text.contains(expected), "{text}");
        // Reported at the include's path attribute.
        assert!(text.contains("main.xml:2:18:"), "{text}");
    }
    let err = registry()
        .check_file(std::path::Path::new("/dev/zero"), &TreeOptions::default())
        .expect_err("refused");
    assert!(err.to_string().contains("not a regular file"), "{err}");
}

/// Regression: `s := s .. s` in a loop doubled a string without limit (1.8 GB in 10 s).
#[test]
fn script_strings_stop_at_their_size_limit() {
    let xml = main_tree(
        r#"<Sequence>
             <Script code="s := 'abcdefgh'"/>
             <Repeat num_cycles="64"><Script code="s := s .. s"/></Repeat>
           </Sequence>"#,
    );
    let mut tree = registry().load_str(&xml, &TreeOptions::default()).unwrap();
    let mut status = NodeStatus::Running;
    for _ in 0..1000 {
        status = tree.tick_once();
        if status != NodeStatus::Running {
            break;
        }
    }
    assert_eq!(status, NodeStatus::Failure);
    let reason = tree.failure_reason(0).unwrap_or_default();
    assert!(
        reason.contains("a script's strings may have at most 1048576 bytes"),
        "{reason}"
    );
    let also = main_tree(
        r#"<Sequence><Script code="s := 'ab'"/><Repeat num_cycles="64"><Script code="s += s"/></Repeat></Sequence>"#,
    );
    let mut tree = registry().load_str(&also, &TreeOptions::default()).unwrap();
    for _ in 0..1000 {
        if tree.tick_once() != NodeStatus::Running {
            break;
        }
    }
    let reason = tree.failure_reason(0).unwrap_or_default();
    assert!(reason.contains("at most 1048576 bytes"), "{reason}");
}

/// Regression: a 5 MB tree file on one line took 51 s in `check` (each position's column
/// was counted from the start of the line).
#[test]
fn a_five_megabyte_line_checks_in_well_under_a_second() {
    let leaves = "<AlwaysSuccess/>".repeat(20_000);
    let padding = "x".repeat(4_600_000);
    let xml = format!(
        r#"<root BTCPP_format="4"><BehaviorTree ID="Main" _description="{padding}"><Sequence>{leaves}<Bogus/></Sequence></BehaviorTree></root>"#
    );
    assert!(xml.len() > 4_900_000 && !xml.contains('\n'));
    let path = temp_dir("line").join("one_line.xml");
    std::fs::write(&path, &xml).unwrap();
    let started = Instant::now();
    let err = registry()
        .check_file(&path, &TreeOptions::default())
        .expect_err("unknown node");
    let elapsed = started.elapsed();
    let column = xml.find("<Bogus/>").unwrap() + 1;
    assert!(
        err.to_string()
            .contains(&format!("one_line.xml:1:{column}: unknown node `Bogus`")),
        "{err}"
    );
    assert!(elapsed < Duration::from_millis(900), "{elapsed:?}");
}

/// Regression: the diagnostics of a 10,000-deep SubTree chain took 11 s (each SubTree was
/// looked up by scanning every tree).
#[test]
fn a_ten_thousand_deep_subtree_chain_is_diagnosed_in_linear_time() {
    let n = 10_000;
    let mut xml = String::from("<root BTCPP_format=\"4\" main_tree_to_execute=\"T0\">\n");
    for k in 0..n {
        xml += &format!(
            "<BehaviorTree ID=\"T{k}\"><SubTree ID=\"T{}\"/></BehaviorTree>\n",
            k + 1
        );
    }
    xml += &format!("<BehaviorTree ID=\"T{n}\"><AlwaysSuccess/></BehaviorTree>\n</root>\n");
    let path = temp_dir("chain").join("chain.xml");
    std::fs::write(&path, &xml).unwrap();
    let started = Instant::now();
    let err = registry()
        .check_file(&path, &TreeOptions::default())
        .expect_err("too deep");
    assert!(
        err.to_string()
            .contains("subtrees are nested deeper than 32 levels"),
        "{}",
        err.diagnostics[0]
    );
    let err = registry()
        .load_file(&path, &TreeOptions::default())
        .expect_err("too deep");
    assert!(!err.diagnostics.is_empty());
    assert!(
        started.elapsed() < Duration::from_secs(3),
        "{:?}",
        started.elapsed()
    );
}

/// Regression: a tree file with a byte that is not UTF-8 was reported at 1:1.
#[test]
fn non_utf8_bytes_are_reported_where_they_are() {
    let path = temp_dir("utf8").join("latin1.xml");
    let mut bytes =
        b"<root BTCPP_format=\"4\">\n  <BehaviorTree ID=\"Main\">\n    <AlwaysSuccess name=\"caf"
            .to_vec();
    bytes.push(0xe9);
    bytes.extend_from_slice(b"\"/>\n  </BehaviorTree>\n</root>\n");
    std::fs::write(&path, &bytes).unwrap();
    let err = registry()
        .check_file(&path, &TreeOptions::default())
        .expect_err("not UTF-8");
    let text = err.to_string();
    assert!(
        text.contains("latin1.xml:3:29: not UTF-8: byte 0xe9"),
        "{text}"
    );
}

/// Regression: an unused tree that contains itself failed `mantis check` but ran under
/// `mantis exec` (only the main tree was built).
#[test]
fn a_file_check_refuses_does_not_load() {
    let xml = r#"<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main"><AlwaysSuccess/></BehaviorTree>
  <BehaviorTree ID="Loop"><SubTree ID="Loop"/></BehaviorTree>
</root>"#;
    let path = temp_dir("unused").join("unused.xml");
    std::fs::write(&path, xml).unwrap();
    let checked = registry()
        .check_file(&path, &TreeOptions::default())
        .expect_err("check refuses");
    let loaded = registry()
        .load_file(&path, &TreeOptions::default())
        .expect_err("load refuses too");
    assert!(loaded.to_string().contains("contains itself"), "{loaded}");
    assert_eq!(checked.diagnostics, loaded.diagnostics);
}
