//! Whatever a file or a script contains, loading reports problems instead of panicking; the
//! fuzz targets of the XML loader and the script parser (`MANTIS_FUZZ_CASES` sets their case
//! count, 300 by default): random script text, random attribute values, and the tree files of
//! `trees/` with bytes overwritten, cut or repeated, loaded and ticked.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../../tests/support/memory_cap.rs"]
mod memory_cap;

mod fixture;

use executive::TreeOptions;
use fixture::{main_tree, registry};
use proptest::prelude::*;

fn load(xml: &str) -> Result<executive::Tree, executive::LoadError> {
    registry().load_str(xml, &TreeOptions::default())
}

#[test]
fn deep_nesting_is_an_error_not_a_stack_overflow() {
    let depth = 20_000;
    let xml = main_tree(&format!(
        "{}<AlwaysSuccess/>{}",
        "<Inverter>".repeat(depth),
        "</Inverter>".repeat(depth)
    ));
    let err = load(&xml).expect_err("too deep");
    assert!(
        err.to_string().contains("nested deeper than 128 levels"),
        "{err}"
    );
    let script = format!("x := {}1{}", "(".repeat(500), ")".repeat(500));
    let err = load(&main_tree(&format!(r#"<Script code="{script}"/>"#))).expect_err("too deep");
    assert!(
        err.to_string().contains("nested deeper than 64 levels"),
        "{err}"
    );
    let err = load(&main_tree(&format!(
        r#"<Script code="x := {}1"/>"#,
        "-".repeat(500)
    )))
    .expect_err("too deep");
    assert!(
        err.to_string().contains("nested deeper than 64 levels"),
        "{err}"
    );
    let err = load(&main_tree(&format!(
        r#"<Script code="x := 1{}"/>"#,
        " + 1".repeat(5000)
    )))
    .expect_err("too long");
    assert!(err.to_string().contains("longer than 2000 tokens"), "{err}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(interfaces::fuzz::cases(300)))]

    #[test]
    fn fuzz_script_text_loads_or_fails_cleanly_and_runs_without_panicking(code in "[a-z0-9 :=+*/.&|^!~?<>()';-]{0,40}") {
        let escaped = code.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('\'', "&apos;");
        if let Ok(mut tree) = load(&main_tree(&format!(r#"<Script code="{escaped}"/>"#))) {
            let _ = tree.tick_once();
        }
    }

    #[test]
    fn fuzz_attribute_values_load_or_fail_cleanly(a in "\\PC{0,12}", b in "\\PC{0,12}") {
        let esc = |s: &str| s.replace('&', "&amp;").replace('<', "&lt;").replace('"', "&quot;");
        let xml = main_tree(&format!(
            r#"<Sequence><Timeout msec="{}"><Work msec="{}"/></Timeout><Switch2 variable="{}" case_1="{}" case_2="x"><Note text="a"/><Note text="b"/><Note text="c"/></Switch2></Sequence>"#,
            esc(&a), esc(&b), esc(&a), esc(&b)
        ));
        let _ = load(&xml);
    }

    #[test]
    fn fuzz_tree_files_with_mutated_bytes(
        which in 0usize..64,
        edits in proptest::collection::vec((any::<usize>(), any::<u8>()), 0..6),
        cut in proptest::option::of(any::<usize>()),
        repeat in proptest::option::of((any::<usize>(), 1usize..64, 1usize..200)),
    ) {
        let files = tree_files();
        let mut bytes = files[which % files.len()].clone();
        for (at, b) in edits {
            let n = bytes.len();
            bytes[at % n] = b;
        }
        if let Some((at, len, times)) = repeat {
            let n = bytes.len();
            let from = at % n;
            let piece = bytes[from..(from + len).min(n)].to_vec();
            for _ in 0..times {
                bytes.splice(from..from, piece.iter().copied());
            }
        }
        if let Some(cut) = cut {
            let n = bytes.len();
            bytes.truncate(cut % n);
        }
        if let Ok(text) = std::str::from_utf8(&bytes)
            && let Ok(mut tree) = load(text)
        {
            for _ in 0..3 {
                let _ = tree.tick_once();
            }
        }
    }
}

/// The bytes of every tree file in `trees/`.
fn tree_files() -> Vec<Vec<u8>> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../trees");
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "xml"))
        .collect();
    paths.sort();
    paths.iter().map(|p| std::fs::read(p).unwrap()).collect()
}
