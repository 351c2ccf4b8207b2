//! CDR payloads as ROS 2 writes them: a 4-byte encapsulation header, then the message in
//! plain CDR (XCDR1, alignment counted from the end of the header).
//!
//! The header's first two bytes name the representation: `00 01` little-endian CDR (what
//! every ROS 2 middleware on x86 and ARM writes), `00 00` big-endian; the other two are
//! options, 0. The body is encoded and decoded by `cdr-encoding`; byte sequences
//! ([`ByteSequence`]) are borrowed from the payload on decoding, not copied.

use std::borrow::Cow;

use byteorder::{BigEndian, LittleEndian};
use serde::{Deserialize, Serialize};

use crate::type_description::{FieldKind, FieldType};

/// Encapsulation header of a little-endian CDR payload.
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];
/// Encapsulation header of a big-endian CDR payload.
pub const CDR_BE_HEADER: [u8; 4] = [0x00, 0x00, 0x00, 0x00];

/// A payload that is not a CDR encoding of the expected message.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CdrError {
    /// Fewer than the four bytes of the encapsulation header.
    #[error(
        "{len} bytes hold no CDR encapsulation header (4 bytes: 00 01 00 00 for little-endian CDR)"
    )]
    NoHeader {
        /// The payload's length.
        len: usize,
    },
    /// The header names a representation other than plain CDR.
    #[error(
        "encapsulation header {header:02x?} is not plain CDR; expected 00 01 (little-endian) or \
         00 00 (big-endian)"
    )]
    Representation {
        /// The header's bytes.
        header: [u8; 4],
    },
    /// The body does not decode as the message type.
    #[error("not a CDR {type_name}: {source}")]
    Body {
        /// The message type expected.
        type_name: &'static str,
        /// What the decoder found.
        source: cdr_encoding::Error,
    },
    /// The message cannot be encoded (a sequence longer than 2³² − 1 elements).
    #[error("cannot encode {type_name} as CDR: {source}")]
    Encode {
        /// The message type.
        type_name: &'static str,
        /// What the encoder reported.
        source: cdr_encoding::Error,
    },
}

/// Encodes `message` as a little-endian CDR payload, header included.
pub fn encode<T: Serialize + crate::Message>(message: &T) -> Result<Vec<u8>, CdrError> {
    let mut out = CDR_LE_HEADER.to_vec();
    cdr_encoding::to_writer::<_, LittleEndian, _>(&mut out, message).map_err(|source| {
        CdrError::Encode {
            type_name: T::TYPE_NAME,
            source,
        }
    })?;
    Ok(out)
}

/// Decodes a CDR payload (header included) as a `T`; byte sequences borrow from `payload`.
/// Bytes after the message (padding some writers add) are ignored.
pub fn decode<'de, T: Deserialize<'de> + crate::Message>(
    payload: &'de [u8],
) -> Result<T, CdrError> {
    let Some((header, body)) = payload.split_first_chunk::<4>() else {
        return Err(CdrError::NoHeader { len: payload.len() });
    };
    let result = match [header[0], header[1]] {
        [0x00, 0x01] => cdr_encoding::from_bytes::<T, LittleEndian>(body),
        [0x00, 0x00] => cdr_encoding::from_bytes::<T, BigEndian>(body),
        _ => return Err(CdrError::Representation { header: *header }),
    };
    result
        .map(|(message, _consumed)| message)
        .map_err(|source| CdrError::Body {
            type_name: T::TYPE_NAME,
            source,
        })
}

/// A `uint8[]` field: borrowed from the payload when decoded, owned when built.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ByteSequence<'a>(pub Cow<'a, [u8]>);

impl<'a> ByteSequence<'a> {
    /// The bytes.
    pub fn as_slice(&self) -> &[u8] {
        &self.0
    }

    /// Borrows `bytes`.
    pub fn borrowed(bytes: &'a [u8]) -> Self {
        ByteSequence(Cow::Borrowed(bytes))
    }
}

impl From<Vec<u8>> for ByteSequence<'_> {
    fn from(bytes: Vec<u8>) -> Self {
        ByteSequence(Cow::Owned(bytes))
    }
}

impl Serialize for ByteSequence<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_bytes(&self.0)
    }
}

impl<'de: 'a, 'a> Deserialize<'de> for ByteSequence<'a> {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        serde_bytes_cow(deserializer).map(ByteSequence)
    }
}

/// Deserializes bytes, borrowing them when the deserializer can.
fn serde_bytes_cow<'de, D: serde::Deserializer<'de>>(
    deserializer: D,
) -> Result<Cow<'de, [u8]>, D::Error> {
    struct Visitor;
    impl<'de> serde::de::Visitor<'de> for Visitor {
        type Value = Cow<'de, [u8]>;
        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("a byte sequence")
        }
        fn visit_borrowed_bytes<E>(self, v: &'de [u8]) -> Result<Self::Value, E> {
            Ok(Cow::Borrowed(v))
        }
        fn visit_bytes<E>(self, v: &[u8]) -> Result<Self::Value, E> {
            Ok(Cow::Owned(v.to_vec()))
        }
        fn visit_byte_buf<E>(self, v: Vec<u8>) -> Result<Self::Value, E> {
            Ok(Cow::Owned(v))
        }
    }
    deserializer.deserialize_bytes(Visitor)
}

impl FieldKind for ByteSequence<'_> {
    fn field_type() -> FieldType {
        <Vec<u8>>::field_type()
    }
}

/// A fixed array longer than serde's 32 elements (`float64[36]` covariances).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LongArray<const N: usize>(pub [f64; N]);

impl<const N: usize> Default for LongArray<N> {
    fn default() -> Self {
        LongArray([0.0; N])
    }
}

impl<const N: usize> Serialize for LongArray<N> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeTuple as _;
        let mut t = serializer.serialize_tuple(N)?;
        for v in &self.0 {
            t.serialize_element(v)?;
        }
        t.end()
    }
}

impl<'de, const N: usize> Deserialize<'de> for LongArray<N> {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor<const N: usize>;
        impl<'de, const N: usize> serde::de::Visitor<'de> for Visitor<N> {
            type Value = LongArray<N>;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "{N} float64 values")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Self::Value, A::Error> {
                let mut out = [0.0; N];
                for (i, slot) in out.iter_mut().enumerate() {
                    *slot = seq
                        .next_element()?
                        .ok_or_else(|| serde::de::Error::invalid_length(i, &self))?;
                }
                Ok(LongArray(out))
            }
        }
        deserializer.deserialize_tuple(N, Visitor::<N>)
    }
}

impl<const N: usize> FieldKind for LongArray<N> {
    fn field_type() -> FieldType {
        <f64>::field_type().array(N as u64)
    }
}
