//! Reader for 16-bit PNG depth images with an intrinsics file.
//!
//! The intrinsics file is TOML (or JSON, by the `.json` extension) with the pinhole parameters
//! of the depth image and its depth scale:
//!
//! ```toml
//! fx = 525.0            # focal length along x, pixels
//! fy = 525.0            # focal length along y, pixels
//! cx = 319.5            # principal point x, pixels
//! cy = 239.5            # principal point y, pixels
//! depth_scale = 1000.0  # depth units per metre: 1000 = millimetres, 5000 = TUM RGB-D
//! ```
//!
//! A pixel of value 0 is no reading.
//!
//! The image's declared size is checked against [`ImageLimits`] (65535 per side, a pixel
//! budget of 16,777,216 by default) before its pixels are allocated, so a small file that
//! declares a huge image (a decompression bomb) is refused by its header.

use std::path::{Path, PathBuf};

use interfaces::image_size::{ImageLimits, ImageSizeError};

use crate::cloud::{CloudError, DepthRange, OrganizedCloud};

pub use interfaces::IntrinsicsFile;

/// A depth image or intrinsics file that cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DepthPngError {
    /// A file could not be read.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The PNG is not a single-channel 16-bit image.
    #[error("{path}: {found}; a depth image must be 16-bit greyscale")]
    Format {
        /// The file.
        path: PathBuf,
        /// What it is instead.
        found: String,
    },
    /// The image declares a size beyond the reader's limits; nothing was allocated for it.
    #[error("{path}: {source}")]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Which limit.
        source: ImageSizeError,
    },
    /// The intrinsics file does not parse.
    #[error("{path}: {message}")]
    Intrinsics {
        /// The file.
        path: PathBuf,
        /// The parser's message (with line and column).
        message: String,
    },
    /// No intrinsics file was given or found beside the image.
    #[error(
        "no intrinsics for {image}: give --intrinsics FILE, or put {stem_toml} or intrinsics.toml beside it"
    )]
    NoIntrinsics {
        /// The image.
        image: PathBuf,
        /// The image-named candidate.
        stem_toml: PathBuf,
    },
    /// The cloud could not be built (zero or NaN intrinsics, bad scale).
    #[error("{path}: {source}")]
    Cloud {
        /// The intrinsics file.
        path: PathBuf,
        /// What is wrong.
        source: CloudError,
    },
}

/// Reads an intrinsics file (TOML, or JSON by extension).
pub fn read_intrinsics(path: &Path) -> Result<IntrinsicsFile, DepthPngError> {
    let text = std::fs::read_to_string(path).map_err(|e| DepthPngError::Io {
        path: path.to_owned(),
        message: e.to_string(),
    })?;
    let parsed = if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
    {
        serde_json::from_str(&text).map_err(|e| e.to_string())
    } else {
        toml::from_str(&text).map_err(|e| e.to_string())
    };
    parsed.map_err(|message| DepthPngError::Intrinsics {
        path: path.to_owned(),
        message,
    })
}

/// The intrinsics file for `image`: `explicit` if given, else `<image stem>.toml` or
/// `intrinsics.toml` in the image's directory.
pub fn find_intrinsics(image: &Path, explicit: Option<&Path>) -> Result<PathBuf, DepthPngError> {
    if let Some(p) = explicit {
        return Ok(p.to_owned());
    }
    let stem_toml = image.with_extension("toml");
    let shared = image.with_file_name("intrinsics.toml");
    [stem_toml.clone(), shared]
        .into_iter()
        .find(|p| p.is_file())
        .ok_or(DepthPngError::NoIntrinsics {
            image: image.to_owned(),
            stem_toml,
        })
}

/// Reads a 16-bit PNG depth image and back-projects it with the intrinsics file.
pub fn read_depth_png(
    image: &Path,
    intrinsics_path: &Path,
    range: DepthRange,
) -> Result<OrganizedCloud, DepthPngError> {
    read_depth_png_with_limits(image, intrinsics_path, range, &ImageLimits::default())
}

/// [`read_depth_png`] with other limits on the image's size.
pub fn read_depth_png_with_limits(
    image: &Path,
    intrinsics_path: &Path,
    range: DepthRange,
    limits: &ImageLimits,
) -> Result<OrganizedCloud, DepthPngError> {
    let intrinsics = read_intrinsics(intrinsics_path)?;
    let (width, height, depth) = read_png_u16(image, limits)?;
    for (field, said, actual) in [
        ("width", intrinsics.width, width),
        ("height", intrinsics.height, height),
    ] {
        if let Some(said) = said
            && usize::try_from(said).ok() != Some(actual)
        {
            return Err(DepthPngError::Intrinsics {
                path: intrinsics_path.to_owned(),
                message: format!(
                    "`{field} = {said}` does not match {}, which is {width}x{height}; \
                     fix `{field}` or leave it out",
                    image.display()
                ),
            });
        }
    }
    let pinhole = intrinsics.pinhole();
    OrganizedCloud::from_depth(
        width,
        height,
        &depth,
        intrinsics.depth_scale,
        &pinhole,
        range,
    )
    .map_err(|source| DepthPngError::Cloud {
        path: intrinsics_path.to_owned(),
        source,
    })
}

/// Reads a 16-bit greyscale PNG file: width, height and the samples, row-major.
fn read_png_u16(
    path: &Path,
    limits: &ImageLimits,
) -> Result<(usize, usize, Vec<u16>), DepthPngError> {
    let file = std::fs::File::open(path).map_err(|e| DepthPngError::Io {
        path: path.to_owned(),
        message: e.to_string(),
    })?;
    decode_png_u16(std::io::BufReader::new(file), path, limits)
}

/// Decodes a 16-bit greyscale PNG from `input`; `path` names it in errors.
fn decode_png_u16(
    input: impl std::io::BufRead + std::io::Seek,
    path: &Path,
    limits: &ImageLimits,
) -> Result<(usize, usize, Vec<u16>), DepthPngError> {
    let io = |message: String| DepthPngError::Io {
        path: path.to_owned(),
        message,
    };
    let mut decoder = png::Decoder::new(input);
    decoder.set_transformations(png::Transformations::IDENTITY);
    let mut reader = decoder.read_info().map_err(|e| io(e.to_string()))?;
    let (declared_width, declared_height) = (reader.info().width, reader.info().height);
    let pixels = limits
        .pixels(u64::from(declared_width), u64::from(declared_height))
        .map_err(|source| DepthPngError::TooLarge {
            path: path.to_owned(),
            source,
        })?;
    let (colour, depth) = reader.output_color_type();
    if colour != png::ColorType::Grayscale || depth != png::BitDepth::Sixteen {
        return Err(DepthPngError::Format {
            path: path.to_owned(),
            found: format!("{colour:?} at {depth:?} bits"),
        });
    }
    let size = reader
        .output_buffer_size()
        .filter(|size| *size <= 2 * pixels)
        .ok_or_else(|| {
            io(format!(
                "the decoder's buffer for {pixels} pixels is not 2 bytes each"
            ))
        })?;
    let mut buf = vec![0u8; size];
    let info = reader.next_frame(&mut buf).map_err(|e| io(e.to_string()))?;
    let (width, height) = (info.width as usize, info.height as usize);
    let samples = buf.get(..info.buffer_size()).ok_or_else(|| {
        io(format!(
            "the frame holds more than the {size} bytes declared"
        ))
    })?;
    // PNG stores 16-bit samples big-endian.
    let values = samples
        .chunks_exact(2)
        .map(|c| u16::from_be_bytes([c[0], c[1]]))
        .collect();
    Ok((width, height, values))
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    fn write_png(path: &Path, width: u32, height: u32, depth: &[u16]) {
        let file = std::fs::File::create(path).unwrap();
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), width, height);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Sixteen);
        let mut w = enc.write_header().unwrap();
        let bytes: Vec<u8> = depth.iter().flat_map(|d| d.to_be_bytes()).collect();
        w.write_image_data(&bytes).unwrap();
    }

    fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "perception-depth-png-{name}-{}",
            std::process::id()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn tum_scale_and_millimetres() {
        let dir = temp_dir("scale");
        let image = dir.join("depth.png");
        write_png(
            &image,
            4,
            2,
            &[0, 5000, 10000, 5000, 5000, 5000, 5000, 5000],
        );
        std::fs::write(
            dir.join("depth.toml"),
            "fx = 2.0\nfy = 2.0\ncx = 1.5\ncy = 0.5\ndepth_scale = 5000.0\n",
        )
        .unwrap();
        let found = find_intrinsics(&image, None).unwrap();
        let cloud = read_depth_png(&image, &found, DepthRange::default()).unwrap();
        assert!(cloud.point(0).is_none());
        assert!((cloud.point(1).unwrap()[2] - 1.0).abs() < 1e-6);
        assert!((cloud.point(2).unwrap()[2] - 2.0).abs() < 1e-6);
        let json = dir.join("mm.json");
        std::fs::write(
            &json,
            r#"{"fx": 2, "fy": 2, "cx": 1.5, "cy": 0.5, "depth_scale": 1000}"#,
        )
        .unwrap();
        let cloud = read_depth_png(&image, &json, DepthRange::default()).unwrap();
        assert!((cloud.point(1).unwrap()[2] - 5.0).abs() < 1e-6);
    }

    #[test]
    fn the_image_size_an_intrinsics_file_names_is_checked() {
        let dir = temp_dir("size");
        let image = dir.join("depth.png");
        write_png(&image, 4, 2, &[1000; 8]);
        let intrinsics = dir.join("intrinsics.toml");
        let pinhole = "fx = 2.0\nfy = 2.0\ncx = 1.5\ncy = 0.5\ndepth_scale = 1000.0\n";
        std::fs::write(&intrinsics, format!("width = 4\nheight = 2\n{pinhole}")).unwrap();
        let cloud = read_depth_png(&image, &intrinsics, DepthRange::default()).unwrap();
        assert_eq!((cloud.width(), cloud.height()), (4, 2));
        std::fs::write(&intrinsics, format!("width = 4\nheight = 3\n{pinhole}")).unwrap();
        let e = read_depth_png(&image, &intrinsics, DepthRange::default())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("intrinsics.toml") && e.contains("`height = 3`") && e.contains("4x2"),
            "{e}"
        );
    }

    #[test]
    fn bad_intrinsics_and_images_are_named() {
        let dir = temp_dir("bad");
        let image = dir.join("d.png");
        write_png(&image, 2, 1, &[1000, 1000]);
        let bad = dir.join("bad.toml");
        std::fs::write(
            &bad,
            "fx = 0.0\nfy = 1.0\ncx = 0.0\ncy = 0.0\ndepth_scale = 1000.0\n",
        )
        .unwrap();
        let e = read_depth_png(&image, &bad, DepthRange::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.toml") && e.contains("fx"), "{e}");
        std::fs::write(&bad, "fx = 1.0\nfy = \n").unwrap();
        let e = read_intrinsics(&bad).unwrap_err().to_string();
        assert!(e.contains("bad.toml") && e.contains("line 2"), "{e}");
        let e = find_intrinsics(&dir.join("nothing.png"), None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--intrinsics"), "{e}");
        let rgb = dir.join("rgb.png");
        let file = std::fs::File::create(&rgb).unwrap();
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), 1, 1);
        enc.set_color(png::ColorType::Rgb);
        enc.write_header()
            .unwrap()
            .write_image_data(&[1, 2, 3])
            .unwrap();
        let e = read_depth_png(&rgb, &dir.join("mm.toml"), DepthRange::default()).unwrap_err();
        assert!(matches!(
            e,
            DepthPngError::Io { .. } | DepthPngError::Format { .. }
        ));
        std::fs::write(
            dir.join("ok.toml"),
            "fx = 1.0\nfy = 1.0\ncx = 0.0\ncy = 0.0\ndepth_scale = 1000.0\n",
        )
        .unwrap();
        let e = read_depth_png(&rgb, &dir.join("ok.toml"), DepthRange::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("16-bit"), "{e}");
    }

    /// A small valid 16-bit greyscale PNG, in memory.
    fn png_bytes(width: u32, height: u32) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, width, height);
            enc.set_color(png::ColorType::Grayscale);
            enc.set_depth(png::BitDepth::Sixteen);
            let mut w = enc.write_header().unwrap();
            let data: Vec<u8> = (0..width * height)
                .flat_map(|i| (500 + i as u16).to_be_bytes())
                .collect();
            w.write_image_data(&data).unwrap();
        }
        out
    }

    fn crc32(bytes: &[u8]) -> u32 {
        let mut crc = 0xffff_ffffu32;
        for &b in bytes {
            crc ^= u32::from(b);
            for _ in 0..8 {
                crc = if crc & 1 == 1 {
                    (crc >> 1) ^ 0xedb8_8320
                } else {
                    crc >> 1
                };
            }
        }
        !crc
    }

    fn chunk(kind: &[u8; 4], data: &[u8]) -> Vec<u8> {
        let mut c = (data.len() as u32).to_be_bytes().to_vec();
        c.extend_from_slice(kind);
        c.extend_from_slice(data);
        let mut covered = kind.to_vec();
        covered.extend_from_slice(data);
        c.extend_from_slice(&crc32(&covered).to_be_bytes());
        c
    }

    /// A PNG whose header declares `width × height` 16-bit grey pixels, followed by a few
    /// bytes of image data (a decompression bomb's header, without its 200 KB body).
    fn png_declaring(width: u32, height: u32) -> Vec<u8> {
        let mut ihdr = width.to_be_bytes().to_vec();
        ihdr.extend_from_slice(&height.to_be_bytes());
        ihdr.extend_from_slice(&[16, 0, 0, 0, 0]);
        let mut png = vec![0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];
        png.extend(chunk(b"IHDR", &ihdr));
        png.extend(chunk(
            b"IDAT",
            &[0x78, 0x9c, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01],
        ));
        png.extend(chunk(b"IEND", &[]));
        png
    }

    fn decode(bytes: &[u8]) -> Result<(usize, usize, Vec<u16>), DepthPngError> {
        decode_png_u16(
            std::io::Cursor::new(bytes),
            Path::new("mem.png"),
            &ImageLimits::default(),
        )
    }

    /// Regression: a 220 KB PNG of 10000 × 10000 pixels took 2.4 GB, 20000² passed 7 GB.
    /// The header's size is refused before the pixels are allocated.
    #[test]
    fn a_decompression_bomb_is_refused_by_its_header() {
        let (w, h, values) = decode(&png_bytes(8, 6)).unwrap();
        assert_eq!((w, h, values.len()), (8, 6, 48));
        for (width, height) in [(10_000, 10_000), (20_000, 20_000), (70_000, 1), (1, 70_000)] {
            let e = decode(&png_declaring(width, height)).unwrap_err();
            assert!(
                matches!(e, DepthPngError::TooLarge { .. }),
                "{width}x{height}: {e}"
            );
        }
        // Within the limits the same header gets as far as the (short) image data.
        let e = decode(&png_declaring(64, 64)).unwrap_err();
        assert!(matches!(e, DepthPngError::Io { .. }), "{e}");
        let small = ImageLimits {
            max_pixels: 47,
            ..ImageLimits::default()
        };
        let bytes = png_bytes(8, 6);
        let e =
            decode_png_u16(std::io::Cursor::new(&bytes), Path::new("m.png"), &small).unwrap_err();
        assert!(e.to_string().contains("more than the budget of 47"), "{e}");
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(
            interfaces::fuzz::cases(512)
        ))]

        /// A valid PNG with bytes overwritten or cut, or a header declaring any size: an image
        /// or an error.
        #[test]
        fn fuzz_png_reader(
            edits in proptest::collection::vec((0usize..4096, proptest::prelude::any::<u8>()), 0..6),
            cut in proptest::option::of(0usize..4096),
            width in proptest::prelude::any::<u32>(),
            height in proptest::prelude::any::<u32>(),
        ) {
            let mut bytes = png_bytes(8, 6);
            for (at, b) in edits {
                let n = bytes.len();
                bytes[at % n] = b;
            }
            if let Some(cut) = cut {
                let n = bytes.len();
                bytes.truncate(cut % n);
            }
            let _ = decode(&bytes);
            let _ = decode(&png_declaring(width, height));
        }
    }
}
