//! Where the tests find real depth data.
//!
//! Two sources: `testdata/` in the repository (clouds whose licence allows redistribution,
//! always present) and the shared research data (`MANTIS_SHARED_DATA` if set, else the first
//! `shared/data` found walking up from this crate's manifest directory), which a bare clone
//! does not have. A test that needs a missing shared file prints one `skipped: …` line and
//! returns instead of failing.
#![allow(dead_code)]

use std::path::PathBuf;

/// The directory of the shared real clouds, or `None` when it cannot be found.
pub fn shared_data_dir() -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os("MANTIS_SHARED_DATA") {
        return Some(PathBuf::from(dir));
    }
    let mut dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    loop {
        let candidate = dir.join("shared").join("data");
        if candidate.is_dir() {
            return Some(candidate);
        }
        if !dir.pop() {
            return None;
        }
    }
}

/// The path of one shared data file, or `None` after printing a visible skip line naming the
/// running test (libtest names each test's thread after the test). The line goes straight to
/// the process's stderr, past libtest's output capture, so `cargo test` always shows it.
pub fn shared_file(name: &str) -> Option<PathBuf> {
    let found = shared_data_dir()
        .map(|dir| dir.join(name))
        .filter(|path| path.is_file());
    if found.is_none() {
        let test = std::thread::current()
            .name()
            .unwrap_or("this test")
            .to_string();
        let place = match std::env::var_os("MANTIS_SHARED_DATA") {
            Some(dir) => format!("not in MANTIS_SHARED_DATA={}", PathBuf::from(dir).display()),
            None => format!(
                "no shared/data above {} (set MANTIS_SHARED_DATA)",
                env!("CARGO_MANIFEST_DIR")
            ),
        };
        let line =
            format!("skipped: {test}: needs {name} from the shared research data, {place}\n");
        // A lost skip line is no reason to fail the test.
        let _ = std::io::Write::write_all(&mut std::io::stderr(), line.as_bytes());
    }
    found
}

/// The path of a cloud shipped in the repository's `testdata/pcl/` (from the Point Cloud
/// Library's tests, BSD-3-Clause; `testdata/pcl/README.md` names each source).
pub fn repository_file(name: &str) -> PathBuf {
    let mut dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    loop {
        let candidate = dir.join("testdata").join("pcl").join(name);
        if candidate.is_file() {
            return candidate;
        }
        if !dir.pop() {
            panic!(
                "testdata/pcl/{name} not found above {}: the repository ships it",
                env!("CARGO_MANIFEST_DIR")
            );
        }
    }
}
