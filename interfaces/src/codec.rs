//! The CBOR codec every payload uses.

use serde::Serialize;
use serde::de::DeserializeOwned;
use zenoh::bytes::ZBytes;

use crate::Bytes;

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
/// being copied as it grows (this matters for depth frames and point sets). Floats are written
/// at their own width (an `f64` as 8 bytes), which is what lets [`decode`] take the fast path.
pub fn encode<T: Serialize + ?Sized>(value: &T) -> Result<Vec<u8>, CodecError> {
    let error = |message: String| CodecError::Encode {
        type_name: std::any::type_name::<T>(),
        message,
    };
    let mut counter = SizeCounter(0);
    cbor4ii::serde::to_writer(&mut counter, &value).map_err(|e| error(encode_message(e)))?;
    cbor4ii::serde::to_vec(Vec::with_capacity(counter.0), &value)
        .map_err(|e| error(encode_message(e)))
}

/// The message of an encoder error (a serializer's own message without its wrapping).
fn encode_message<E: std::fmt::Debug>(e: cbor4ii::serde::EncodeError<E>) -> String {
    match e {
        cbor4ii::serde::EncodeError::Custom(message) => message.into_string(),
        other => format!("{other:?}"),
    }
}

thread_local! {
    /// Scratch space for decoding: as large as the largest payload decoded on this thread, so
    /// a bulk byte string is read in one piece (see `byte_string`).
    static SCRATCH: std::cell::RefCell<Vec<u8>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Decodes a value from CBOR bytes.
///
/// The bytes are decoded by `cbor4ii`, which hands byte strings over straight from the input
/// (a depth frame is copied once, into the frame); `ciborium`, which copies them through a
/// scratch buffer, decodes again only what `cbor4ii` refused, so errors carry its messages
/// (serde's "invalid type: …, expected …", "missing field …") and what other encoders write
/// is read too (`cbor4ii` refuses a half-width float for an `f64`; `cbor2` and `ciborium`
/// shorten floats that way).
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, CodecError> {
    match cbor4ii::serde::from_slice(bytes) {
        Ok(value) => Ok(value),
        Err(_) => decode_with_ciborium(bytes),
    }
}

/// Decodes with `ciborium`, reading bulk byte strings through a scratch buffer.
fn decode_with_ciborium<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, CodecError> {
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

/// Decodes a value from a Zenoh payload; one that arrived in fragments (over TCP) is gathered
/// into one buffer first.
pub fn decode_zbytes<T: DeserializeOwned>(payload: &ZBytes) -> Result<T, CodecError> {
    decode(&payload.to_bytes())
}

/// Byte strings at least this long are spliced into a payload by [`encode_zbytes`] instead of
/// being copied (shorter ones cost less to copy than to keep as a separate slice).
pub const SPLICE_MIN_BYTES: usize = 16 * 1024;

thread_local! {
    /// While [`encode_zbytes`] runs on this thread: the shared byte strings its value offered
    /// (see `byte_string::shared`), in the order they were serialised.
    static SPLICES: std::cell::RefCell<Option<Vec<Bytes>>> =
        const { std::cell::RefCell::new(None) };
}

/// Called by a shared byte-string field as it is serialised: while an [`encode_zbytes`] runs on
/// this thread, a long enough string is remembered so the writer can splice it in.
pub(crate) fn offer_splice(bytes: &Bytes) {
    if bytes.len() >= SPLICE_MIN_BYTES {
        SPLICES.with(|s| {
            if let Some(offered) = s.borrow_mut().as_mut() {
                offered.push(bytes.clone());
            }
        });
    }
}

/// The offered string whose memory `data` is, if any: CBOR writes a byte string's contents in
/// one piece right after its header, so the writer recognises it by address and length.
fn take_splice(data: &[u8]) -> Option<Bytes> {
    if data.len() < SPLICE_MIN_BYTES {
        return None;
    }
    SPLICES.with(|s| {
        let mut s = s.borrow_mut();
        let offered = s.as_mut()?;
        let at = offered
            .iter()
            .position(|b| b.as_ptr() == data.as_ptr() && b.len() == data.len())?;
        Some(offered.remove(at))
    })
}

/// Collects an encoding as copied bytes and spliced shared strings.
#[derive(Default)]
struct SplicingWriter {
    /// Copied bytes since the last splice.
    pending: Vec<u8>,
    /// The payload so far.
    parts: Vec<ZBytes>,
    /// When only measuring: bytes that would be copied.
    copied: usize,
    measuring: bool,
}

impl std::io::Write for SplicingWriter {
    fn write(&mut self, data: &[u8]) -> std::io::Result<usize> {
        self.write_all(data)?;
        Ok(data.len())
    }

    fn write_all(&mut self, data: &[u8]) -> std::io::Result<()> {
        match take_splice(data) {
            Some(shared) if !self.measuring => {
                if !self.pending.is_empty() {
                    self.parts.push(std::mem::take(&mut self.pending).into());
                }
                self.parts.push(shared.into());
            }
            Some(_) => {}
            None if self.measuring => self.copied += data.len(),
            None => self.pending.extend_from_slice(data),
        }
        Ok(())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Encodes a value as CBOR into a Zenoh payload. Shared byte strings of at least
/// [`SPLICE_MIN_BYTES`] (a depth frame's depth and colour) are not copied: the payload points
/// at them. The bytes are the same as [`encode`]'s.
pub fn encode_zbytes<T: Serialize + ?Sized>(value: &T) -> Result<ZBytes, CodecError> {
    let error = |message: String| CodecError::Encode {
        type_name: std::any::type_name::<T>(),
        message,
    };
    let outer = SPLICES.with(|s| s.borrow_mut().replace(Vec::new()));
    let encoded = (|| {
        // Measure what will be copied, so the copied parts are allocated once.
        let mut measure = SplicingWriter {
            measuring: true,
            ..Default::default()
        };
        cbor4ii::serde::to_writer(&mut measure, &value).map_err(|e| error(encode_message(e)))?;
        SPLICES.with(|s| s.borrow_mut().as_mut().map(Vec::clear));
        let mut writer = SplicingWriter {
            pending: Vec::with_capacity(measure.copied),
            ..Default::default()
        };
        cbor4ii::serde::to_writer(&mut writer, &value).map_err(|e| error(encode_message(e)))?;
        Ok(writer)
    })();
    SPLICES.with(|s| *s.borrow_mut() = outer);
    let mut writer = encoded?;
    if writer.parts.is_empty() {
        return Ok(writer.pending.into());
    }
    if !writer.pending.is_empty() {
        writer.parts.push(writer.pending.into());
    }
    let mut payload = ZBytes::writer();
    for part in writer.parts {
        payload.append(part);
    }
    Ok(payload.finish())
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::{DepthFrame, Intrinsics, Pose};

    fn frame(width: u32, height: u32) -> DepthFrame {
        let depth: Vec<u16> = (0..width * height)
            .map(|i| 500 + (i % 4000) as u16)
            .collect();
        let mut f = DepthFrame::from_depth_mm(
            width,
            height,
            &depth,
            Intrinsics::kinect(width, height),
            Pose::IDENTITY,
        );
        f.rgb = Some(vec![7u8; 3 * (width * height) as usize].into());
        f.sequence = 42;
        f
    }

    #[test]
    fn a_spliced_payload_has_the_same_bytes_and_shares_the_frame() {
        let f = frame(160, 120);
        let payload = encode_zbytes(&f).unwrap();
        assert_eq!(payload.to_bytes().as_ref(), encode(&f).unwrap().as_slice());
        // The depth and colour slices are the frame's own memory, not copies.
        let shared: Vec<*const u8> = payload.slices().map(<[u8]>::as_ptr).collect();
        assert!(shared.contains(&f.depth_mm_le.as_ptr()), "depth was copied");
        assert!(
            shared.contains(&f.rgb.as_ref().unwrap().as_ptr()),
            "colour was copied"
        );
        let back: DepthFrame = decode_zbytes(&payload).unwrap();
        assert_eq!(back, f);
    }

    #[test]
    fn short_byte_strings_are_copied_into_one_slice() {
        let f = frame(16, 12);
        let payload = encode_zbytes(&f).unwrap();
        assert_eq!(payload.slices().count(), 1);
        assert_eq!(payload.to_bytes().as_ref(), encode(&f).unwrap().as_slice());
    }

    #[test]
    fn a_fragmented_payload_decodes_and_a_truncated_one_fails_with_its_length() {
        let bytes = encode(&frame(160, 120)).unwrap();
        let mut writer = ZBytes::writer();
        for piece in bytes.chunks(1000) {
            writer.append(piece.to_vec().into());
        }
        let payload = writer.finish();
        assert!(payload.slices().count() > 1);
        let back: DepthFrame = decode_zbytes(&payload).unwrap();
        assert_eq!(back, frame(160, 120));

        let cut: ZBytes = bytes[..bytes.len() - 10].to_vec().into();
        let err = decode_zbytes::<DepthFrame>(&cut).unwrap_err();
        assert!(
            err.to_string()
                .contains(&format!("cannot decode {} bytes", bytes.len() - 10)),
            "{err}"
        );
    }

    #[test]
    fn nested_encodes_do_not_steal_each_others_splices() {
        // A value whose serialisation encodes another value (as a recorder might) keeps its
        // own splices.
        struct Nested(DepthFrame);
        impl Serialize for Nested {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                let inner = encode_zbytes(&self.0).map_err(serde::ser::Error::custom)?;
                assert!(inner.slices().count() > 1);
                self.0.serialize(s)
            }
        }
        let f = frame(160, 120);
        let payload = encode_zbytes(&Nested(f.clone())).unwrap();
        assert_eq!(payload.to_bytes().as_ref(), encode(&f).unwrap().as_slice());
    }
}
