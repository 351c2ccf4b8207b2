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

/// Encodes a value as CBOR.
pub fn encode<T: Serialize + ?Sized>(value: &T) -> Result<Vec<u8>, CodecError> {
    let mut out = Vec::with_capacity(256);
    ciborium::into_writer(value, &mut out).map_err(|e| CodecError::Encode {
        type_name: std::any::type_name::<T>(),
        message: e.to_string(),
    })?;
    Ok(out)
}

/// Decodes a value from CBOR bytes.
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, CodecError> {
    ciborium::from_reader(bytes).map_err(|e| CodecError::Decode {
        type_name: std::any::type_name::<T>(),
        len: bytes.len(),
        message: e.to_string(),
    })
}

/// Decodes a value from a Zenoh payload (contiguous payloads are not copied first).
pub fn decode_zbytes<T: DeserializeOwned>(payload: &zenoh::bytes::ZBytes) -> Result<T, CodecError> {
    decode(&payload.to_bytes())
}
