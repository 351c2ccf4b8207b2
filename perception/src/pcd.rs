//! Reader for PCD files (PCL's point cloud format, v0.6/v0.7): `DATA ascii`, `binary`
//! (point-major) and `binary_compressed` (LZF, field-major). An unorganized cloud (`HEIGHT 1`)
//! is re-projected into an organized image (the `reprojection` module).
//!
//! The fields `x`, `y`, `z` are required; `rgb` / `rgba` (packed `0x00RRGGBB`, as PCL writes
//! them) become the cloud's colour and `label` its ground-truth labels; other fields are
//! skipped. Every malformed header line, short data section and out-of-range value is an
//! error that names the file and line, never a panic.
//!
//! Sizes are checked before anything is allocated for them: WIDTH and HEIGHT against
//! [`ImageLimits`] (65535 per side, a pixel budget of 16,777,216 points by default; give
//! others to [`parse_pcd_with_limits`]), the point stride and the section sizes with checked
//! arithmetic, a compressed section's declared size against what LZF can expand its bytes to,
//! and an ascii section's point count against its length. Only regular files are read.

use std::path::{Path, PathBuf};

use interfaces::image_size::{ImageLimits, ImageSizeError};

use crate::cloud::{CloudError, OrganizedCloud};
use crate::lzf::{self, LzfError};
use crate::reprojection::{UnorganizedPoints, reproject};

/// A PCD file that cannot be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PcdError {
    /// The file could not be opened or read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A header line is missing, malformed or inconsistent.
    #[error("{path}:{line}: {message}")]
    Header {
        /// The file.
        path: PathBuf,
        /// 1-based header line (the line after the header when a key is missing).
        line: usize,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// The data section is shorter than the header promises, or malformed.
    #[error("{path}: data section: {message}")]
    Data {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The compressed data section does not decompress.
    #[error("{path}: binary_compressed data: {source}")]
    Compressed {
        /// The file.
        path: PathBuf,
        /// The decoder's error.
        source: LzfError,
    },
    /// The header declares a cloud beyond the reader's limits; nothing was allocated for it.
    #[error("{path}:{line}: {source}")]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// The header's `DATA` line.
        line: usize,
        /// Which limit.
        source: ImageSizeError,
    },
    /// The cloud is not organized or its buffers are inconsistent.
    #[error("{path}: {source}")]
    Cloud {
        /// The file.
        path: PathBuf,
        /// The cloud's error.
        source: CloudError,
    },
}

/// How the data section is laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Encoding {
    Ascii,
    Binary,
    BinaryCompressed,
}

/// One declared field: name, element size in bytes, type letter (`F`, `U`, `I`) and count.
#[derive(Debug, Clone, PartialEq)]
struct Field {
    name: String,
    size: usize,
    kind: char,
    count: usize,
}

impl Field {
    fn bytes(&self) -> usize {
        self.size * self.count
    }
}

/// The parsed header.
#[derive(Debug, Clone, PartialEq)]
struct Header {
    fields: Vec<Field>,
    width: usize,
    height: usize,
    /// width × height, within the limits.
    points: usize,
    /// Bytes of one point (all fields), within the limits once multiplied by `points`.
    stride: usize,
    encoding: Encoding,
    /// Byte offset of the data section in the file.
    data_start: usize,
    /// Number of lines up to and including `DATA` (ascii data lines are numbered after them).
    lines: usize,
}

/// Reads a PCD file into an organized cloud (camera optical frame, metres, NaN at holes); an
/// unorganized one (`HEIGHT 1`) is re-projected (`reproject`).
///
/// Only a regular file is read (not a device such as `/dev/zero`, nor a pipe).
pub fn read_pcd(path: &Path) -> Result<OrganizedCloud, PcdError> {
    let io = |source| PcdError::Io {
        path: path.to_owned(),
        source,
    };
    let metadata = std::fs::metadata(path).map_err(io)?;
    if !metadata.is_file() {
        return Err(io(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a regular file; a PCD file is read from a regular file only",
        )));
    }
    let bytes = std::fs::read(path).map_err(io)?;
    parse_pcd(&bytes, path)
}

/// Parses PCD bytes within the default [`ImageLimits`]; `path` is used in error messages only.
pub fn parse_pcd(bytes: &[u8], path: &Path) -> Result<OrganizedCloud, PcdError> {
    parse_pcd_with_limits(bytes, path, &ImageLimits::default())
}

/// Parses PCD bytes, refusing a cloud beyond `limits` before allocating for it.
pub fn parse_pcd_with_limits(
    bytes: &[u8],
    path: &Path,
    limits: &ImageLimits,
) -> Result<OrganizedCloud, PcdError> {
    let header = parse_header(bytes, path, limits)?;
    let data = bytes.get(header.data_start..).unwrap_or(&[]);
    let columns = match header.encoding {
        Encoding::Ascii => read_ascii(data, &header, path)?,
        Encoding::Binary => read_binary(data, &header, path, Layout::PointMajor)?,
        Encoding::BinaryCompressed => {
            let raw = decompress_section(data, &header, path)?;
            read_binary(&raw, &header, path, Layout::FieldMajor)?
        }
    };
    columns.into_cloud(&header, path)
}

fn header_error(path: &Path, line: usize, message: impl Into<String>) -> PcdError {
    PcdError::Header {
        path: path.to_owned(),
        line,
        message: message.into(),
    }
}

/// Header values seen so far.
#[derive(Debug, Default)]
struct HeaderLines {
    fields: Vec<String>,
    sizes: Vec<usize>,
    kinds: Vec<char>,
    counts: Option<Vec<usize>>,
    width: Option<usize>,
    height: Option<usize>,
    points: Option<usize>,
}

impl HeaderLines {
    /// Takes one `KEY values…` line; `DATA` returns the encoding.
    fn take(
        &mut self,
        key: &str,
        values: &[&str],
        path: &Path,
        line: usize,
    ) -> Result<Option<Encoding>, PcdError> {
        let parse_usize = |v: &str| -> Result<usize, PcdError> {
            v.parse::<usize>().map_err(|_| {
                header_error(
                    path,
                    line,
                    format!("`{key}` value `{v}` is not a non-negative integer"),
                )
            })
        };
        let first = || parse_usize(values.first().copied().unwrap_or(""));
        match key {
            "VERSION" | "VIEWPOINT" => {}
            "FIELDS" | "COLUMNS" => self.fields = values.iter().map(|s| (*s).to_owned()).collect(),
            "SIZE" => {
                self.sizes = values
                    .iter()
                    .map(|v| parse_usize(v))
                    .collect::<Result<_, _>>()?
            }
            "TYPE" => {
                self.kinds = values
                    .iter()
                    .map(|v| match *v {
                        "F" => Ok('F'),
                        "U" => Ok('U'),
                        "I" => Ok('I'),
                        other => Err(header_error(
                            path,
                            line,
                            format!("TYPE `{other}` is not one of F, U, I"),
                        )),
                    })
                    .collect::<Result<_, _>>()?;
            }
            "COUNT" => {
                self.counts = Some(
                    values
                        .iter()
                        .map(|v| parse_usize(v))
                        .collect::<Result<_, _>>()?,
                )
            }
            "WIDTH" => self.width = Some(first()?),
            "HEIGHT" => self.height = Some(first()?),
            "POINTS" => self.points = Some(first()?),
            "DATA" => {
                return match values.first().copied() {
                    Some("ascii") => Ok(Some(Encoding::Ascii)),
                    Some("binary") => Ok(Some(Encoding::Binary)),
                    Some("binary_compressed") => Ok(Some(Encoding::BinaryCompressed)),
                    other => Err(header_error(
                        path,
                        line,
                        format!(
                            "DATA `{}` is not one of ascii, binary, binary_compressed",
                            other.unwrap_or("")
                        ),
                    )),
                };
            }
            other => {
                return Err(header_error(
                    path,
                    line,
                    format!(
                        "unknown header key `{other}`; expected VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, VIEWPOINT, POINTS or DATA"
                    ),
                ));
            }
        }
        Ok(None)
    }

    /// The header, once `DATA` has been read on line `line`.
    fn finish(
        self,
        encoding: Encoding,
        data_start: usize,
        path: &Path,
        line: usize,
        limits: &ImageLimits,
    ) -> Result<Header, PcdError> {
        let counts = self.counts.unwrap_or_else(|| vec![1; self.fields.len()]);
        let fields = assemble_fields(self.fields, self.sizes, self.kinds, counts, path, line)?;
        let width = self
            .width
            .ok_or_else(|| header_error(path, line, "WIDTH is missing before DATA"))?;
        let height = self
            .height
            .ok_or_else(|| header_error(path, line, "HEIGHT is missing before DATA"))?;
        if let Some(points) = self.points
            && points != width.saturating_mul(height)
        {
            return Err(header_error(
                path,
                line,
                format!(
                    "POINTS {points} differs from WIDTH × HEIGHT = {}",
                    width.saturating_mul(height)
                ),
            ));
        }
        let too_large = |source| PcdError::TooLarge {
            path: path.to_owned(),
            line,
            source,
        };
        let side = |v: usize| u64::try_from(v).unwrap_or(u64::MAX);
        // An unorganized cloud (one row) may be longer than an image's side; it is re-projected
        // into an image within the limits, so only its point count is checked here.
        if height == 1 {
            limits.points(side(width)).map_err(too_large)?;
        } else {
            limits
                .pixels(side(width), side(height))
                .map_err(too_large)?;
        }
        let points = width.saturating_mul(height);
        // At most 4096 elements of 8 bytes per field (`assemble_fields`), so no field
        // overflows; the sum over the fields and the section are checked.
        let stride = fields
            .iter()
            .try_fold(0usize, |acc, f| acc.checked_add(f.bytes()))
            .ok_or_else(|| {
                too_large(ImageSizeError::Bytes {
                    width: side(width),
                    height: side(height),
                    bytes_per_pixel: u64::MAX,
                })
            })?;
        // Within the budget, so the point count is below 2^32 and the product fits (a 64-bit
        // target) unless the stride is absurd.
        points.checked_mul(stride).ok_or_else(|| {
            too_large(ImageSizeError::Bytes {
                width: side(width),
                height: side(height),
                bytes_per_pixel: side(stride),
            })
        })?;
        Ok(Header {
            fields,
            width,
            height,
            points,
            stride,
            encoding,
            data_start,
            lines: line,
        })
    }
}

/// Reads the header lines up to and including `DATA`.
fn parse_header(bytes: &[u8], path: &Path, limits: &ImageLimits) -> Result<Header, PcdError> {
    let mut seen = HeaderLines::default();
    let mut offset = 0usize;
    let mut line_no = 0usize;
    while offset < bytes.len() {
        line_no += 1;
        let end = bytes[offset..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |p| offset + p);
        let raw = &bytes[offset..end];
        offset = (end + 1).min(bytes.len());
        let Ok(text) = std::str::from_utf8(raw) else {
            return Err(header_error(
                path,
                line_no,
                "header line is not text; expected `KEY values…`",
            ));
        };
        let text = text.trim();
        if text.is_empty() || text.starts_with('#') {
            continue;
        }
        let mut words = text.split_whitespace();
        let key = words.next().unwrap_or_default();
        let values: Vec<&str> = words.collect();
        if let Some(encoding) = seen.take(key, &values, path, line_no)? {
            return seen.finish(encoding, offset, path, line_no, limits);
        }
    }
    Err(header_error(
        path,
        line_no + 1,
        "the header ends without a DATA line",
    ))
}

fn assemble_fields(
    names: Vec<String>,
    sizes: Vec<usize>,
    kinds: Vec<char>,
    counts: Vec<usize>,
    path: &Path,
    line: usize,
) -> Result<Vec<Field>, PcdError> {
    if names.is_empty()
        || sizes.len() != names.len()
        || kinds.len() != names.len()
        || counts.len() != names.len()
    {
        return Err(header_error(
            path,
            line,
            format!(
                "FIELDS ({}), SIZE ({}), TYPE ({}) and COUNT ({}) must list the same non-zero number of entries",
                names.len(),
                sizes.len(),
                kinds.len(),
                counts.len()
            ),
        ));
    }
    let mut fields = Vec::with_capacity(names.len());
    for (((name, size), kind), count) in names.into_iter().zip(sizes).zip(kinds).zip(counts) {
        let ok = match kind {
            'F' => size == 4 || size == 8,
            _ => matches!(size, 1 | 2 | 4 | 8),
        };
        if !ok || count == 0 || count > 4096 {
            return Err(header_error(
                path,
                line,
                format!(
                    "field `{name}` has TYPE {kind} SIZE {size} COUNT {count}; valid: F 4|8, U/I 1|2|4|8, COUNT 1..4096"
                ),
            ));
        }
        fields.push(Field {
            name,
            size,
            kind,
            count,
        });
    }
    Ok(fields)
}

/// Where field values sit in a binary data section.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Layout {
    /// Every point's fields together (`DATA binary`).
    PointMajor,
    /// Every field's values together (`DATA binary_compressed`, after decompression).
    FieldMajor,
}

fn decompress_section(data: &[u8], header: &Header, path: &Path) -> Result<Vec<u8>, PcdError> {
    let data_error = |message: String| PcdError::Data {
        path: path.to_owned(),
        message,
    };
    let word = |at: usize| -> Option<usize> {
        let b = data.get(at..at + 4)?;
        usize::try_from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])).ok()
    };
    let (Some(packed), Some(unpacked)) = (word(0), word(4)) else {
        return Err(data_error(
            "missing the two 32-bit size words of binary_compressed data".into(),
        ));
    };
    // Checked against the limits when the header was read.
    let expected = header.points * header.stride;
    if unpacked != expected {
        return Err(data_error(format!(
            "declares {unpacked} uncompressed bytes, the header's fields need {expected}"
        )));
    }
    if unpacked > packed.saturating_mul(lzf::MAX_EXPANSION) {
        return Err(data_error(format!(
            "declares {unpacked} uncompressed bytes from {packed} compressed ones; LZF expands \
             by at most {} times",
            lzf::MAX_EXPANSION
        )));
    }
    let Some(stream) = data.get(8..).and_then(|d| d.get(..packed)) else {
        return Err(data_error(format!(
            "declares {packed} compressed bytes, only {} follow",
            data.len().saturating_sub(8)
        )));
    };
    lzf::decompress(stream, unpacked).map_err(|source| PcdError::Compressed {
        path: path.to_owned(),
        source,
    })
}

/// The fields perception uses, one value per pixel.
#[derive(Debug, Default)]
struct Columns {
    x: Vec<f32>,
    y: Vec<f32>,
    z: Vec<f32>,
    rgb: Option<Vec<[u8; 3]>>,
    labels: Option<Vec<u32>>,
}

impl Columns {
    fn into_cloud(self, header: &Header, path: &Path) -> Result<OrganizedCloud, PcdError> {
        let cloud_error = |source| PcdError::Cloud {
            path: path.to_owned(),
            source,
        };
        if header.height == 1 && header.width > 1 {
            // Unorganized: re-projected into an image.
            return reproject(UnorganizedPoints {
                x: &self.x,
                y: &self.y,
                z: &self.z,
                rgb: self.rgb.as_deref(),
                labels: self.labels.as_deref(),
            })
            .map_err(cloud_error);
        }
        let mut cloud =
            OrganizedCloud::from_xyz(header.width, header.height, self.x, self.y, self.z)
                .map_err(cloud_error)?;
        if let Some(rgb) = self.rgb {
            cloud = cloud.with_rgb(rgb).map_err(cloud_error)?;
        }
        if let Some(labels) = self.labels {
            cloud = cloud.with_labels(labels).map_err(cloud_error)?;
        }
        Ok(cloud)
    }
}

/// Finds a field by name; errors name the fields that exist.
fn find_field<'a>(
    header: &'a Header,
    name: &str,
    path: &Path,
) -> Result<(usize, &'a Field), PcdError> {
    header
        .fields
        .iter()
        .enumerate()
        .find(|(_, f)| f.name == name)
        .ok_or_else(|| {
            let names: Vec<&str> = header.fields.iter().map(|f| f.name.as_str()).collect();
            header_error(
                path,
                1,
                format!("no field `{name}`; the file has {}", names.join(" ")),
            )
        })
}

fn colour_field(header: &Header) -> Option<usize> {
    header
        .fields
        .iter()
        .position(|f| (f.name == "rgb" || f.name == "rgba") && f.size == 4)
}

fn label_field(header: &Header) -> Option<usize> {
    header
        .fields
        .iter()
        .position(|f| f.name == "label" && f.kind != 'F')
}

/// Decodes one little-endian scalar of `field` starting at `bytes[0]` as `f64`.
fn scalar(bytes: &[u8], field: &Field) -> f64 {
    let mut b = [0u8; 8];
    b[..field.size].copy_from_slice(&bytes[..field.size]);
    match (field.kind, field.size) {
        ('F', 4) => f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        ('F', _) => f64::from_le_bytes(b),
        ('U', _) => u64::from_le_bytes(b) as f64,
        (_, size) => {
            let shift = 64 - 8 * size as u32;
            ((i64::from_le_bytes(b) << shift) >> shift) as f64
        }
    }
}

fn unpack_rgb(bits: u32) -> [u8; 3] {
    [(bits >> 16) as u8, (bits >> 8) as u8, bits as u8]
}

fn read_binary(
    data: &[u8],
    header: &Header,
    path: &Path,
    layout: Layout,
) -> Result<Columns, PcdError> {
    // Both checked against the limits when the header was read.
    let (n, stride) = (header.points, header.stride);
    if data.len() < n * stride {
        return Err(PcdError::Data {
            path: path.to_owned(),
            message: format!(
                "{} bytes for {n} points of {stride} bytes each; the file is truncated ({} bytes found)",
                n * stride,
                data.len()
            ),
        });
    }
    // Start of each field: its offset within a point, or within the whole section.
    let mut starts = Vec::with_capacity(header.fields.len());
    let mut acc = 0usize;
    for f in &header.fields {
        starts.push(acc);
        acc += match layout {
            Layout::PointMajor => f.bytes(),
            Layout::FieldMajor => f.bytes() * n,
        };
    }
    let locate = |field: usize, i: usize| -> usize {
        match layout {
            Layout::PointMajor => i * stride + starts[field],
            Layout::FieldMajor => starts[field] + i * header.fields[field].bytes(),
        }
    };
    let column_f32 = |name: &str| -> Result<Vec<f32>, PcdError> {
        let (k, field) = find_field(header, name, path)?;
        Ok((0..n)
            .map(|i| scalar(&data[locate(k, i)..], field) as f32)
            .collect())
    };
    let rgb = colour_field(header).map(|k| {
        (0..n)
            .map(|i| {
                let at = locate(k, i);
                unpack_rgb(u32::from_le_bytes([
                    data[at],
                    data[at + 1],
                    data[at + 2],
                    data[at + 3],
                ]))
            })
            .collect()
    });
    let labels = label_field(header).map(|k| {
        let field = &header.fields[k];
        (0..n)
            .map(|i| scalar(&data[locate(k, i)..], field).clamp(0.0, f64::from(u32::MAX)) as u32)
            .collect()
    });
    Ok(Columns {
        x: column_f32("x")?,
        y: column_f32("y")?,
        z: column_f32("z")?,
        rgb,
        labels,
    })
}

fn read_ascii(data: &[u8], header: &Header, path: &Path) -> Result<Columns, PcdError> {
    let n = header.points;
    let text = std::str::from_utf8(data).map_err(|e| PcdError::Data {
        path: path.to_owned(),
        message: format!("ascii data is not text: {e}"),
    })?;
    // Column of the first element of each field within a line.
    let mut first = Vec::with_capacity(header.fields.len());
    let mut acc = 0usize;
    for f in &header.fields {
        first.push(acc);
        acc += f.count;
    }
    let tokens_per_line = acc;
    // A point takes at least one character and one separator per value.
    if n.saturating_mul(2 * tokens_per_line) > data.len() {
        return Err(PcdError::Data {
            path: path.to_owned(),
            message: format!(
                "{n} points of {tokens_per_line} values declared, but the ascii data has only {} bytes",
                data.len()
            ),
        });
    }
    let (ix, _) = find_field(header, "x", path)?;
    let (iy, _) = find_field(header, "y", path)?;
    let (iz, _) = find_field(header, "z", path)?;
    let colour = colour_field(header);
    let label = label_field(header);
    let mut columns = Columns {
        rgb: colour.map(|_| Vec::with_capacity(n)),
        labels: label.map(|_| Vec::with_capacity(n)),
        ..Columns::default()
    };
    let header_lines = header.lines;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let mut tokens: Vec<&str> = Vec::with_capacity(tokens_per_line);
    for _ in 0..n {
        let Some((k, line)) = lines.next() else {
            return Err(PcdError::Data {
                path: path.to_owned(),
                message: format!(
                    "{n} points declared, only {} lines of data found",
                    columns.x.len()
                ),
            });
        };
        let line_no = header_lines + k + 1;
        tokens.clear();
        tokens.extend(line.split_whitespace());
        if tokens.len() != tokens_per_line {
            return Err(header_error(
                path,
                line_no,
                format!(
                    "{} values on a data line, the header declares {tokens_per_line}",
                    tokens.len()
                ),
            ));
        }
        let number = |field: usize| -> Result<f64, PcdError> {
            let token = tokens[first[field]];
            if token.eq_ignore_ascii_case("nan") {
                return Ok(f64::NAN);
            }
            token.parse::<f64>().map_err(|_| {
                header_error(
                    path,
                    line_no,
                    format!(
                        "value `{token}` of field `{}` is not a number",
                        header.fields[field].name
                    ),
                )
            })
        };
        columns.x.push(number(ix)? as f32);
        columns.y.push(number(iy)? as f32);
        columns.z.push(number(iz)? as f32);
        if let (Some(k), Some(rgb)) = (colour, columns.rgb.as_mut()) {
            let v = number(k)?;
            // PCL writes a float-typed rgb as the float whose bits are the packed colour.
            let bits = if header.fields[k].kind == 'F' {
                (v as f32).to_bits()
            } else {
                v.clamp(0.0, f64::from(u32::MAX)) as u32
            };
            rgb.push(unpack_rgb(bits));
        }
        if let (Some(k), Some(labels)) = (label, columns.labels.as_mut()) {
            labels.push(number(k)?.clamp(0.0, f64::from(u32::MAX)) as u32);
        }
    }
    Ok(columns)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    const FIELDS: &str =
        "FIELDS x y z rgb label\nSIZE 4 4 4 4 4\nTYPE F F F U U\nCOUNT 1 1 1 1 1\n";

    /// Points of a 3x2 cloud: (x, y, z, rgb, label); the third is a hole.
    fn points() -> Vec<(f32, f32, f32, u32, u32)> {
        vec![
            (0.1, 0.2, 1.0, 0x00ff_0000, 1),
            (0.2, 0.2, 1.1, 0x0000_ff00, 2),
            (f32::NAN, f32::NAN, f32::NAN, 0, 0),
            (0.1, 0.3, 1.2, 0x0000_00ff, 21),
            (0.2, 0.3, 1.3, 0x0010_2030, 22),
            (0.3, 0.3, 1.4, 0x00ff_ffff, 30),
        ]
    }

    fn header(data: &str) -> String {
        format!(
            "# .PCD v0.7\nVERSION 0.7\n{FIELDS}WIDTH 3\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 6\nDATA {data}\n"
        )
    }

    fn ascii() -> Vec<u8> {
        let mut s = header("ascii");
        for (x, y, z, c, l) in points() {
            s.push_str(&format!("{x} {y} {z} {c} {l}\n"));
        }
        s.into_bytes()
    }

    fn binary() -> Vec<u8> {
        let mut b = header("binary").into_bytes();
        for (x, y, z, c, l) in points() {
            for v in [x.to_bits(), y.to_bits(), z.to_bits(), c, l] {
                b.extend_from_slice(&v.to_le_bytes());
            }
        }
        b
    }

    /// Field-major data, "compressed" as LZF literal runs only (valid LZF).
    fn compressed() -> Vec<u8> {
        let mut raw = Vec::new();
        let p = points();
        for field in 0..5 {
            for &(x, y, z, c, l) in &p {
                let v = [x.to_bits(), y.to_bits(), z.to_bits(), c, l][field];
                raw.extend_from_slice(&v.to_le_bytes());
            }
        }
        let mut packed = Vec::new();
        for chunk in raw.chunks(32) {
            packed.push((chunk.len() - 1) as u8);
            packed.extend_from_slice(chunk);
        }
        let mut b = header("binary_compressed").into_bytes();
        b.extend_from_slice(&(packed.len() as u32).to_le_bytes());
        b.extend_from_slice(&(raw.len() as u32).to_le_bytes());
        b.extend_from_slice(&packed);
        b
    }

    fn check(cloud: &OrganizedCloud) {
        assert_eq!((cloud.width(), cloud.height()), (3, 2));
        assert_eq!(cloud.valid_count(), 5);
        assert!(cloud.point(2).is_none());
        assert_eq!(cloud.point(4), Some([0.2, 0.3, 1.3]));
        assert_eq!(cloud.rgb().unwrap()[4], [0x10, 0x20, 0x30]);
        assert_eq!(cloud.labels().unwrap(), &[1, 2, 0, 21, 22, 30]);
    }

    #[test]
    fn all_three_encodings_give_the_same_cloud() {
        let path = Path::new("test.pcd");
        for bytes in [ascii(), binary(), compressed()] {
            check(&parse_pcd(&bytes, path).unwrap());
        }
    }

    #[test]
    fn truncated_files_are_errors() {
        let path = Path::new("cut.pcd");
        for bytes in [ascii(), binary(), compressed()] {
            for keep in [10, bytes.len() / 2, bytes.len() - 3] {
                let e = parse_pcd(&bytes[..keep], path).unwrap_err().to_string();
                assert!(e.starts_with("cut.pcd"), "{e}");
            }
        }
    }

    #[test]
    fn malformed_headers_name_the_line() {
        let path = Path::new("bad.pcd");
        let bad_type = String::from_utf8(ascii())
            .unwrap()
            .replace("TYPE F F F U U", "TYPE F F Q U U");
        let e = parse_pcd(bad_type.as_bytes(), path)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("bad.pcd:5:") && e.contains("`Q`"), "{e}");
        let bad_points = String::from_utf8(ascii())
            .unwrap()
            .replace("POINTS 6", "POINTS 7");
        let e = parse_pcd(bad_points.as_bytes(), path)
            .unwrap_err()
            .to_string();
        assert!(e.contains("POINTS 7"), "{e}");
        let no_z = String::from_utf8(ascii())
            .unwrap()
            .replace("FIELDS x y z", "FIELDS x y w");
        let e = parse_pcd(no_z.as_bytes(), path).unwrap_err().to_string();
        assert!(e.contains("no field `z`"), "{e}");
        let bad_value = String::from_utf8(ascii())
            .unwrap()
            .replace("0.3 1.4", "0.3 oops");
        let e = parse_pcd(bad_value.as_bytes(), path)
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.pcd:17:") && e.contains("oops"), "{e}");
    }

    #[test]
    fn corrupt_compressed_sizes_are_errors() {
        let path = Path::new("z.pcd");
        let mut b = compressed();
        let at = header("binary_compressed").len();
        b[at + 4] ^= 0x01; // uncompressed size no longer matches the fields
        assert!(
            parse_pcd(&b, path)
                .unwrap_err()
                .to_string()
                .contains("uncompressed")
        );
        let mut b = compressed();
        b[at] = 0xff; // compressed size beyond the file
        assert!(matches!(parse_pcd(&b, path), Err(PcdError::Data { .. })));
    }

    /// `bytes` with POINTS dropped and WIDTH, HEIGHT replaced.
    fn declaring(bytes: &[u8], width: &str, height: &str) -> Vec<u8> {
        let text = String::from_utf8_lossy(bytes).into_owned();
        let end = text.find("DATA").unwrap();
        let head = text[..end]
            .replace("WIDTH 3", &format!("WIDTH {width}"))
            .replace("HEIGHT 2", &format!("HEIGHT {height}"))
            .replace("POINTS 6\n", "");
        let mut out = head.into_bytes();
        out.extend_from_slice(&bytes[end..]);
        out
    }

    /// Regression: with POINTS absent, WIDTH × HEIGHT × stride wrapped: a "capacity overflow"
    /// panic for binary and binary_compressed data, an abort allocating 3.46e18 bytes for
    /// ascii. Now the declared size is refused before anything is allocated for it.
    #[test]
    fn huge_declared_sizes_are_refused_before_allocation() {
        let path = Path::new("huge.pcd");
        for bytes in [ascii(), binary(), compressed()] {
            for (w, h) in [
                ("4294967296", "4294967296"),
                ("18446744073709551615", "2"),
                // An unorganized cloud (one row) beyond the pixel budget.
                ("16777217", "1"),
                ("65535", "65535"),
                ("1000000000", "3"),
                ("0", "2"),
            ] {
                let e = parse_pcd(&declaring(&bytes, w, h), path).unwrap_err();
                assert!(matches!(e, PcdError::TooLarge { .. }), "{w}x{h}: {e}");
            }
        }
        // The unorganized cloud's error counts its points, not an image shape made up for it.
        let e = parse_pcd(&declaring(&binary(), "30000000", "1"), path).unwrap_err();
        assert!(
            e.to_string()
                .contains("30000000 points (an unorganized cloud) are more than the budget"),
            "{e}"
        );
        // Within the limits but far more than the file holds: refused by the data's length.
        for bytes in [ascii(), binary(), compressed()] {
            for (w, h) in [("4096", "4096"), ("65536", "1")] {
                let e = parse_pcd(&declaring(&bytes, w, h), path).unwrap_err();
                assert!(matches!(e, PcdError::Data { .. }), "{w}x{h}: {e}");
            }
        }
        // A smaller pixel budget is the caller's to give.
        let small = ImageLimits {
            max_pixels: 5,
            ..ImageLimits::default()
        };
        let e = parse_pcd_with_limits(&binary(), path, &small).unwrap_err();
        assert!(e.to_string().contains("more than the budget of 5"), "{e}");
    }

    /// A compressed section may not declare more than LZF can expand its bytes to.
    #[test]
    fn a_compressed_size_beyond_lzf_expansion_is_refused() {
        let mut bytes = declaring(&compressed(), "4096", "4096");
        let at = bytes
            .windows(17)
            .position(|w| w == b"binary_compressed")
            .unwrap()
            + 18;
        bytes.truncate(at);
        bytes.extend_from_slice(&4u32.to_le_bytes());
        bytes.extend_from_slice(&((4096 * 4096 * 20) as u32).to_le_bytes());
        bytes.extend_from_slice(&[0, 0, 0, 0]);
        let e = parse_pcd(&bytes, Path::new("bomb.pcd")).unwrap_err();
        assert!(e.to_string().contains("LZF expands by at most 88"), "{e}");
    }

    #[test]
    fn devices_are_not_read() {
        let e = read_pcd(Path::new("/dev/zero")).unwrap_err();
        assert!(e.to_string().contains("not a regular file"), "{e}");
    }

    /// Header values a hostile or broken file might carry.
    const HOSTILE: [&str; 10] = [
        "0",
        "1",
        "4294967296",
        "18446744073709551615",
        "-1",
        "65535",
        "nan",
        "8",
        "4097",
        "",
    ];

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(
            interfaces::fuzz::cases(512)
        ))]

        /// Header numbers replaced and data bytes overwritten or cut: a cloud or an error.
        #[test]
        fn fuzz_pcd_reader(
            encoding in 0usize..3,
            header_edits in proptest::collection::vec((0usize..64, 0usize..HOSTILE.len()), 0..3),
            byte_edits in proptest::collection::vec((0usize..4096, proptest::prelude::any::<u8>()), 0..6),
            cut in proptest::option::of(0usize..4096),
        ) {
            let bytes = [ascii(), binary(), compressed()][encoding].clone();
            let text = String::from_utf8_lossy(&bytes).into_owned();
            let end = text.find("DATA").unwrap();
            let mut words: Vec<String> = text[..end].split(' ').map(str::to_owned).collect();
            for (at, v) in header_edits {
                let n = words.len();
                let word = &mut words[at % n];
                let tail = if word.ends_with('\n') { "\n" } else { "" };
                *word = format!("{}{tail}", HOSTILE[v]);
            }
            let mut mutated = words.join(" ").into_bytes();
            mutated.extend_from_slice(&bytes[end..]);
            for (at, b) in byte_edits {
                let n = mutated.len();
                mutated[at % n] = b;
            }
            if let Some(cut) = cut {
                let n = mutated.len();
                mutated.truncate(cut % n);
            }
            let _ = parse_pcd(&mutated, Path::new("fuzz.pcd"));
        }
    }
}
