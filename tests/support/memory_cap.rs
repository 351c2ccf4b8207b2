//! A cap on every allocation of the test binary that includes this module (as `mod
//! memory_cap;`, by `#[path]` from the other crates): a hostile file or message that made a
//! loader allocate gigabytes aborts the binary ("memory allocation of N bytes failed") and so
//! fails the run, instead of exhausting the machine or passing unnoticed. The cap is the whole
//! binary's (tests run in parallel), well above what the normal tests need.

/// The most the test binary may have allocated at once, bytes.
pub const LIMIT: usize = 1 << 30;

#[global_allocator]
static ALLOCATOR: cap::Cap<std::alloc::System> = cap::Cap::new(std::alloc::System, LIMIT);

/// The cap is in force: a reservation beyond it fails.
#[test]
fn the_memory_cap_is_in_force() {
    let mut v: Vec<u8> = Vec::new();
    assert!(v.try_reserve(LIMIT + 1).is_err());
    assert!(ALLOCATOR.allocated() < LIMIT);
}
