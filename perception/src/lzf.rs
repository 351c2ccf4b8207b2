//! LZF decompression (the format of liblzf, which PCL's `binary_compressed` PCD files use).
//!
//! A stream is a sequence of runs, each opened by a control byte `c`:
//! - `c < 32`: a literal run, the next `c + 1` bytes copied as they are;
//! - otherwise a back reference: length `(c >> 5) + 2` (when `c >> 5 == 7`, one more byte is
//!   added to the length), distance `((c & 0x1f) << 8) + next byte + 1` back from the end of
//!   the output; the copy may overlap its source.
//!
//! Every read and every back reference is bounds-checked: corrupt or truncated input gives an
//! [`LzfError`] naming the input offset, never a panic or an over-long output. (The `lzf`
//! crate is deprecated, hence this small decoder.)

/// Why an LZF stream could not be decoded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum LzfError {
    /// The input ended inside a run.
    #[error("compressed data ends inside a run that starts at byte {at}")]
    Truncated {
        /// Offset of the run's control byte in the compressed input.
        at: usize,
    },
    /// A back reference points before the start of the output.
    #[error(
        "back reference at byte {at} reaches {distance} bytes back, but only {available} are decoded"
    )]
    BadReference {
        /// Offset of the run's control byte.
        at: usize,
        /// Distance of the reference.
        distance: usize,
        /// Bytes decoded so far.
        available: usize,
    },
    /// The output would exceed the declared size.
    #[error("decompressed data exceeds the declared {expected} bytes (run at byte {at})")]
    TooLong {
        /// Declared uncompressed size.
        expected: usize,
        /// Offset of the run's control byte.
        at: usize,
    },
    /// The stream ended before the declared size was reached.
    #[error("decompressed data holds {found} bytes, the header declared {expected}")]
    TooShort {
        /// Declared uncompressed size.
        expected: usize,
        /// Bytes decoded.
        found: usize,
    },
}

/// The most bytes LZF makes of one input byte: a three-byte back reference copies 264.
pub const MAX_EXPANSION: usize = 88;

/// Decompresses `input` into exactly `expected_len` bytes.
pub fn decompress(input: &[u8], expected_len: usize) -> Result<Vec<u8>, LzfError> {
    let mut out: Vec<u8> = Vec::with_capacity(expected_len);
    let mut ip = 0usize;
    while ip < input.len() {
        let at = ip;
        let ctrl = usize::from(input[ip]);
        ip += 1;
        if ctrl < 32 {
            let len = ctrl + 1;
            let literal = input.get(ip..ip + len).ok_or(LzfError::Truncated { at })?;
            if out.len() + len > expected_len {
                return Err(LzfError::TooLong {
                    expected: expected_len,
                    at,
                });
            }
            out.extend_from_slice(literal);
            ip += len;
        } else {
            let mut len = ctrl >> 5;
            if len == 7 {
                len += usize::from(*input.get(ip).ok_or(LzfError::Truncated { at })?);
                ip += 1;
            }
            let low = usize::from(*input.get(ip).ok_or(LzfError::Truncated { at })?);
            ip += 1;
            let distance = ((ctrl & 0x1f) << 8) + low + 1;
            let len = len + 2;
            if distance > out.len() {
                return Err(LzfError::BadReference {
                    at,
                    distance,
                    available: out.len(),
                });
            }
            if out.len() + len > expected_len {
                return Err(LzfError::TooLong {
                    expected: expected_len,
                    at,
                });
            }
            let start = out.len() - distance;
            if distance >= len {
                out.extend_from_within(start..start + len);
            } else {
                // Overlapping copy: each byte may be one just written.
                for k in 0..len {
                    let b = out[start + k];
                    out.push(b);
                }
            }
        }
    }
    if out.len() != expected_len {
        return Err(LzfError::TooShort {
            expected: expected_len,
            found: out.len(),
        });
    }
    Ok(out)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    /// A straightforward LZF compressor (greedy, hash of 3 bytes), to round-trip against.
    fn compress(data: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        let mut literals: Vec<u8> = Vec::new();
        let flush = |out: &mut Vec<u8>, lit: &mut Vec<u8>| {
            for chunk in lit.chunks(32) {
                out.push((chunk.len() - 1) as u8);
                out.extend_from_slice(chunk);
            }
            lit.clear();
        };
        let mut i = 0;
        while i < data.len() {
            let mut best = (0usize, 0usize);
            let lo = i.saturating_sub(8192);
            for s in lo..i {
                let mut l = 0;
                while i + l < data.len() && l < 264 && data[s + l] == data[i + l] {
                    l += 1;
                }
                if l > best.1 {
                    best = (i - s, l);
                }
            }
            if best.1 >= 3 {
                flush(&mut out, &mut literals);
                let (dist, len) = (best.0 - 1, best.1 - 2);
                if len < 7 {
                    out.push(((len << 5) | (dist >> 8)) as u8);
                } else {
                    out.push(((7 << 5) | (dist >> 8)) as u8);
                    out.push((len - 7) as u8);
                }
                out.push((dist & 0xff) as u8);
                i += best.1;
            } else {
                literals.push(data[i]);
                i += 1;
            }
        }
        flush(&mut out, &mut literals);
        out
    }

    #[test]
    fn round_trips_runs_overlaps_and_long_matches() {
        let mut data = b"abcabcabcabcabcabc-xyz-".to_vec();
        data.extend(std::iter::repeat_n(7u8, 600));
        data.extend((0..3000u32).map(|i| (i * 7 % 251) as u8));
        let packed = compress(&data);
        assert!(packed.len() < data.len());
        assert_eq!(decompress(&packed, data.len()).unwrap(), data);
    }

    #[test]
    fn corrupt_streams_are_errors_not_panics() {
        // Back reference with nothing decoded yet.
        assert!(matches!(
            decompress(&[0x20, 0x00], 3),
            Err(LzfError::BadReference { .. })
        ));
        // Literal run cut short.
        assert!(matches!(
            decompress(&[0x05, 1, 2], 6),
            Err(LzfError::Truncated { at: 0 })
        ));
        // Long-match length byte missing.
        assert!(matches!(
            decompress(&[0x00, 1, 0xe0], 20),
            Err(LzfError::Truncated { at: 2 })
        ));
        // Declared size too small and too large.
        assert!(matches!(
            decompress(&[0x02, 1, 2, 3], 2),
            Err(LzfError::TooLong { .. })
        ));
        assert!(matches!(
            decompress(&[0x02, 1, 2, 3], 9),
            Err(LzfError::TooShort { found: 3, .. })
        ));
    }

    #[test]
    fn arbitrary_bytes_never_panic() {
        let mut state = 0x1234_5678u32;
        for len in 0..400 {
            let bytes: Vec<u8> = (0..len)
                .map(|_| {
                    state ^= state << 13;
                    state ^= state >> 17;
                    state ^= state << 5;
                    (state >> 24) as u8
                })
                .collect();
            let _ = decompress(&bytes, 1000);
        }
    }
}
