//! The CBOR codec every payload uses.

use serde::Serialize;
use serde::de::DeserializeOwned;

/// A payload that could not be encoded or decoded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CodecError {
    /// Serialising failed.
    #[error("cannot encode {type_name} as CBOR: {message}")]
    Encode {
        /// The Rust type.
        type_name: &'static str,
        /// The encoder's message.
        message: String,
    },
    /// The bytes are not a CBOR encoding of the expected type.
    #[error("cannot decode {len} bytes as CBOR {type_name}: {message}")]
    Decode {
        /// The Rust type expected.
        type_name: &'static str,
        /// Payload length in bytes.
        len: usize,
        /// The decoder's message.
        message: String,
    },
}

/// Counts the bytes a value encodes to, without storing them.
struct SizeCounter(usize);

impl std::io::Write for SizeCounter {
    fn write(&mut self, data: &[u8]) -> std::io::Result<usize> {
        self.0 += data.len();
        Ok(data.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Encodes a value as CBOR.
///
/// The value is measured first, so the output is allocated once at its exact size instead of
/// being copied as it grows (this matters for depth frames and point sets).
pub fn encode<T: Serialize + ?Sized>(value: &T) -> Result<Vec<u8>, CodecError> {
    let error = |message: String| CodecError::Encode {
        type_name: std::any::type_name::<T>(),
        message,
    };
    let mut counter = SizeCounter(0);
    ciborium::into_writer(value, &mut counter).map_err(|e| error(e.to_string()))?;
    let mut out = Vec::with_capacity(counter.0);
    ciborium::into_writer(value, &mut out).map_err(|e| error(e.to_string()))?;
    Ok(out)
}

thread_local! {
    /// Scratch space for decoding: as large as the largest payload decoded on this thread, so
    /// a bulk byte string is read in one piece (see `byte_string`).
    static SCRATCH: std::cell::RefCell<Vec<u8>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Decodes a value from CBOR bytes.
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, CodecError> {
    SCRATCH
        .with(|scratch| {
            let mut scratch = scratch.borrow_mut();
            let needed = bytes.len().max(4096);
            if scratch.len() < needed {
                scratch.resize(needed, 0);
            }
            ciborium::de::from_reader_with_buffer(bytes, &mut scratch[..needed])
        })
        .map_err(|e| CodecError::Decode {
            type_name: std::any::type_name::<T>(),
            len: bytes.len(),
            message: e.to_string(),
        })
}

/// Decodes a value from a Zenoh payload (contiguous payloads are not copied first).
pub fn decode_zbytes<T: DeserializeOwned>(payload: &zenoh::bytes::ZBytes) -> Result<T, CodecError> {
    decode(&payload.to_bytes())
}
