//! Where the shared real depth data lives: `MANTIS_SHARED_DATA` if set, else the first
//! `shared/data` found walking up from this crate's manifest directory.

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

/// The path of one shared data file; panics with a clear message when the data is missing.
pub fn shared_file(name: &str) -> PathBuf {
    let dir = shared_data_dir().unwrap_or_else(|| {
        panic!(
            "shared/data not found above {}; set MANTIS_SHARED_DATA",
            env!("CARGO_MANIFEST_DIR")
        )
    });
    dir.join(name)
}
