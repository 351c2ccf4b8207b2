//! Bulk arrays as CBOR byte strings: points as little-endian `f32` triples, indices as `u32`.
//!
//! A Python client reads them with `numpy.frombuffer(b, "<f4").reshape(-1, 3)` and
//! `numpy.frombuffer(b, "<u4")`.

use serde::{Deserialize, Serialize};

/// A set of 3-D points in metres, packed as little-endian `f32` `x, y, z` triples.
#[derive(Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PointSet {
    /// `12 × len` bytes: `x, y, z` as little-endian `f32` per point.
    #[serde(with = "crate::byte_string")]
    pub xyz_le_f32: Vec<u8>,
}

impl std::fmt::Debug for PointSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "PointSet({} points)", self.len())
    }
}

impl PointSet {
    /// Packs points.
    pub fn from_points(points: &[[f32; 3]]) -> Self {
        let mut xyz_le_f32 = Vec::with_capacity(points.len() * 12);
        for p in points {
            for c in p {
                xyz_le_f32.extend_from_slice(&c.to_le_bytes());
            }
        }
        Self { xyz_le_f32 }
    }

    /// Number of whole points held (a trailing partial point is ignored).
    pub fn len(&self) -> usize {
        self.xyz_le_f32.len() / 12
    }

    /// True when no point is held.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Unpacks the points; fails when the byte count is not a multiple of 12.
    pub fn to_points(&self) -> Result<Vec<[f32; 3]>, BulkError> {
        if !self.xyz_le_f32.len().is_multiple_of(12) {
            return Err(BulkError::Length {
                what: "xyz_le_f32",
                len: self.xyz_le_f32.len(),
                multiple: 12,
            });
        }
        Ok(self
            .xyz_le_f32
            .chunks_exact(12)
            .map(|c| {
                let f = |i: usize| f32::from_le_bytes([c[i], c[i + 1], c[i + 2], c[i + 3]]);
                [f(0), f(4), f(8)]
            })
            .collect())
    }
}

/// A list of `u32` (pixel indices, ids), packed little-endian.
#[derive(Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PackedU32 {
    /// `4 × len` bytes.
    #[serde(with = "crate::byte_string")]
    pub le_u32: Vec<u8>,
}

impl std::fmt::Debug for PackedU32 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "PackedU32({} values)", self.le_u32.len() / 4)
    }
}

impl PackedU32 {
    /// Packs values.
    pub fn from_values(values: &[u32]) -> Self {
        let mut le_u32 = Vec::with_capacity(values.len() * 4);
        for v in values {
            le_u32.extend_from_slice(&v.to_le_bytes());
        }
        Self { le_u32 }
    }

    /// Number of values held.
    pub fn len(&self) -> usize {
        self.le_u32.len() / 4
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.le_u32.is_empty()
    }

    /// Unpacks the values; fails when the byte count is not a multiple of 4.
    pub fn to_values(&self) -> Result<Vec<u32>, BulkError> {
        if !self.le_u32.len().is_multiple_of(4) {
            return Err(BulkError::Length {
                what: "le_u32",
                len: self.le_u32.len(),
                multiple: 4,
            });
        }
        Ok(self
            .le_u32
            .chunks_exact(4)
            .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect())
    }
}

/// A bulk byte string whose length does not fit its element type.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BulkError {
    /// The byte count is not a multiple of the element size.
    #[error("field `{what}` holds {len} bytes, which is not a multiple of {multiple}")]
    Length {
        /// The field.
        what: &'static str,
        /// Bytes found.
        len: usize,
        /// Element size in bytes.
        multiple: usize,
    },
}
