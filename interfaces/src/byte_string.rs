//! Serde adapters for bulk byte fields: written as CBOR byte strings, read back with one
//! exact-size allocation (see `codec::decode`; its fallback hands ciborium a scratch buffer as large
//! as the payload so the byte string arrives in one piece).

use serde::Serializer;
use serde::de::{Deserializer, Error, SeqAccess, Visitor};

struct BytesVisitor;

impl<'de> Visitor<'de> for BytesVisitor {
    type Value = Vec<u8>;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("a byte string")
    }

    fn visit_bytes<E: Error>(self, v: &[u8]) -> Result<Self::Value, E> {
        Ok(v.to_vec())
    }

    fn visit_byte_buf<E: Error>(self, v: Vec<u8>) -> Result<Self::Value, E> {
        Ok(v)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1 << 20));
        while let Some(b) = seq.next_element::<u8>()? {
            out.push(b);
        }
        Ok(out)
    }
}

/// Serialises a `Vec<u8>` field as a byte string.
pub fn serialize<S: Serializer>(bytes: &[u8], serializer: S) -> Result<S::Ok, S::Error> {
    serializer.serialize_bytes(bytes)
}

/// Deserialises a byte string (or, leniently, an array of small integers) into a `Vec<u8>`.
pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Vec<u8>, D::Error> {
    deserializer.deserialize_bytes(BytesVisitor)
}

/// The same for a shared [`Bytes`](bytes::Bytes) field. A byte string of at least
/// [`SPLICE_MIN_BYTES`](crate::codec::SPLICE_MIN_BYTES) is offered to
/// [`codec::encode_zbytes`](crate::codec::encode_zbytes), which puts it into the Zenoh payload
/// without copying it.
pub mod shared {
    use bytes::Bytes;
    use serde::Serializer;
    use serde::de::{Deserializer, Error, SeqAccess, Visitor};

    struct SharedVisitor;

    impl<'de> Visitor<'de> for SharedVisitor {
        type Value = Bytes;

        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("a byte string")
        }

        fn visit_bytes<E: Error>(self, v: &[u8]) -> Result<Self::Value, E> {
            Ok(Bytes::copy_from_slice(v))
        }

        fn visit_byte_buf<E: Error>(self, v: Vec<u8>) -> Result<Self::Value, E> {
            Ok(Bytes::from(v))
        }

        fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
            super::BytesVisitor.visit_seq(seq).map(Bytes::from)
        }
    }

    /// Serialises a `Bytes` field as a byte string, offering it for splicing.
    pub fn serialize<S: Serializer>(bytes: &Bytes, serializer: S) -> Result<S::Ok, S::Error> {
        crate::codec::offer_splice(bytes);
        serializer.serialize_bytes(bytes)
    }

    /// Deserialises a byte string (or, leniently, an array of small integers) into `Bytes`.
    pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Bytes, D::Error> {
        deserializer.deserialize_bytes(SharedVisitor)
    }

    /// The same for an `Option<Bytes>` field.
    pub mod option {
        use bytes::Bytes;
        use serde::de::{Deserializer, Visitor};
        use serde::{Serialize, Serializer};

        /// Serialises `None` as null and `Some` as a byte string, offering it for splicing.
        pub fn serialize<S: Serializer>(
            bytes: &Option<Bytes>,
            serializer: S,
        ) -> Result<S::Ok, S::Error> {
            match bytes {
                Some(b) => super::serialize(b, serializer),
                None => Option::<()>::None.serialize(serializer),
            }
        }

        struct OptionVisitor;

        impl<'de> Visitor<'de> for OptionVisitor {
            type Value = Option<Bytes>;

            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("null or a byte string")
            }

            fn visit_none<E: serde::de::Error>(self) -> Result<Self::Value, E> {
                Ok(None)
            }

            fn visit_unit<E: serde::de::Error>(self) -> Result<Self::Value, E> {
                Ok(None)
            }

            fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
                super::deserialize(d).map(Some)
            }
        }

        /// Deserialises null or a byte string.
        pub fn deserialize<'de, D: Deserializer<'de>>(
            deserializer: D,
        ) -> Result<Option<Bytes>, D::Error> {
            deserializer.deserialize_option(OptionVisitor)
        }
    }
}
