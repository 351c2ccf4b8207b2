//! The number of cases the property and fuzz tests of every crate run: their own small
//! default in the normal test run (seconds), or `MANTIS_FUZZ_CASES` for a long run, e.g.
//! `MANTIS_FUZZ_CASES=100000 cargo test --workspace --release fuzz`.

/// The environment variable that sets the case count of every fuzz test.
pub const CASES_VAR: &str = "MANTIS_FUZZ_CASES";

/// `MANTIS_FUZZ_CASES` when it is set to a positive number, `default` otherwise.
pub fn cases(default: u32) -> u32 {
    std::env::var(CASES_VAR)
        .ok()
        .and_then(|v| v.trim().parse::<u32>().ok())
        .filter(|n| *n > 0)
        .unwrap_or(default)
}
