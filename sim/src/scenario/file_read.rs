//! Reading a user's file with a size bound that holds whatever the path names: the size is
//! taken from the open handle and the read stops one byte past the bound, so a symlink to a
//! special file (`/proc/self/pagemap`, a pipe) cannot make the reader allocate without limit.

use std::io::Read;
use std::path::Path;

/// The bytes of the regular file at `path`, or why it cannot be read: not a regular file,
/// larger than `max_bytes` (`what` names the kind of file in the message), or an
/// operating-system error.
pub(super) fn read_bounded(path: &Path, max_bytes: u64, what: &str) -> Result<Vec<u8>, String> {
    let file = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let metadata = file.metadata().map_err(|e| e.to_string())?;
    if !metadata.is_file() {
        return Err(format!(
            "not a regular file; a {what} is read from a regular file only"
        ));
    }
    let too_large = |bytes: u64| format!("{bytes} bytes; a {what} may have at most {max_bytes}");
    if metadata.len() > max_bytes {
        return Err(too_large(metadata.len()));
    }
    let mut bytes = Vec::new();
    file.take(max_bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > max_bytes {
        return Err(format!(
            "more than {max_bytes} bytes; a {what} may have at most {max_bytes}"
        ));
    }
    Ok(bytes)
}
