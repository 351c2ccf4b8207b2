//! The MCAP file: chunks built in memory and written whole, so that a killed process leaves
//! a file that ends on a complete record.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use foxglove::{Context, McapCompression, McapWriteOptions, McapWriterHandle};
use mcap::write::NoSeek;

use super::{RecordError, RecordOptions};

/// How chunks are compressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RecordCompression {
    /// Zstandard (smaller files).
    #[default]
    Zstd,
    /// LZ4 (faster).
    Lz4,
    /// No compression.
    None,
}

impl std::str::FromStr for RecordCompression {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "zstd" => Ok(Self::Zstd),
            "lz4" => Ok(Self::Lz4),
            "none" => Ok(Self::None),
            _ => Err(format!(
                "unknown compression `{s}`; expected `zstd`, `lz4` or `none`"
            )),
        }
    }
}

type Handle = McapWriterHandle<NoSeek<File>>;

/// An open recording file.
pub(crate) struct RecordFile {
    path: PathBuf,
    handle: Arc<Handle>,
}

/// Writes the current chunk from the writing thread.
pub(crate) struct Flusher {
    handle: Arc<Handle>,
    path: PathBuf,
}

impl Flusher {
    pub fn flush(&self) {
        if let Err(e) = self.handle.flush() {
            tracing::warn!(path = %self.path.display(), error = %e, "cannot write the MCAP chunk");
        }
    }
}

impl RecordFile {
    /// Creates `path` (it must not exist) and starts writing it from `context`'s channels.
    pub fn create(
        context: &Arc<Context>,
        path: &Path,
        options: &RecordOptions,
    ) -> Result<Self, RecordError> {
        let error = |message: String| RecordError::File {
            path: path.to_path_buf(),
            message,
        };
        let compression = match options.compression {
            RecordCompression::Zstd => Some(McapCompression::Zstd),
            RecordCompression::Lz4 => Some(McapCompression::Lz4),
            RecordCompression::None => None,
        };
        // Without seeking, the writer builds each chunk in memory and writes it whole.
        let write_options = McapWriteOptions::new()
            .compression(compression)
            .chunk_size(Some(options.chunk_size_bytes.max(1024)))
            .disable_seeking(true);
        let file = File::create_new(path).map_err(|e| {
            error(format!(
                "cannot create the file ({e}); give a path that does not exist yet"
            ))
        })?;
        let handle = context
            .mcap_writer_with_options(write_options)
            .create(NoSeek::new(file))
            .map_err(|e| error(e.to_string()))?;
        Ok(Self {
            path: path.to_path_buf(),
            handle: Arc::new(handle),
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn flusher(&self) -> Flusher {
        Flusher {
            handle: Arc::clone(&self.handle),
            path: self.path.clone(),
        }
    }

    /// Writes the last chunk and the summary; call after the writing thread stopped.
    pub fn close(self) -> Result<PathBuf, RecordError> {
        let error = |message: String| RecordError::File {
            path: self.path.clone(),
            message,
        };
        let handle = Arc::try_unwrap(self.handle)
            .map_err(|_| error("the writing thread still holds the file".to_owned()))?;
        let file = handle.close().map_err(|e| error(e.to_string()))?;
        file.get_ref()
            .sync_all()
            .map_err(|e| error(format!("cannot sync: {e}")))?;
        Ok(self.path)
    }
}
