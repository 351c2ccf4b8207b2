//! A picture of a segmentation, as in the seed paper's Fig. 2: the depth image in grey, the
//! plane's inliers tinted, each object in its own colour, the plane's convex hull and each
//! object's box axes drawn in the image (projected with the cloud's intrinsics).

use std::io::BufWriter;
use std::path::Path;

use crate::cloud::OrganizedCloud;
use crate::pipeline::Scene;

/// A picture that could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RenderError {
    /// The file could not be created or written.
    #[error("cannot write {path}: {message}")]
    Write {
        /// The file.
        path: std::path::PathBuf,
        /// What went wrong.
        message: String,
    },
}

/// Distinct object colours (Tableau 10).
const PALETTE: [[u8; 3]; 10] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [188, 189, 34],
    [23, 190, 207],
    [127, 127, 127],
];

/// An RGB image being drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct Picture {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `3 × width × height` bytes, RGB, row-major.
    pub rgb: Vec<u8>,
}

impl Picture {
    fn set(&mut self, col: i64, row: i64, colour: [u8; 3]) {
        if col < 0 || row < 0 || col as usize >= self.width || row as usize >= self.height {
            return;
        }
        let at = 3 * (row as usize * self.width + col as usize);
        self.rgb[at..at + 3].copy_from_slice(&colour);
    }

    /// A line from `a` to `b` (pixel coordinates), clipped to the image, two pixels wide.
    fn line(&mut self, a: [f64; 2], b: [f64; 2], colour: [u8; 3]) {
        let steps = (b[0] - a[0])
            .abs()
            .max((b[1] - a[1]).abs())
            .ceil()
            .min(10_000.0) as usize;
        for k in 0..=steps.max(1) {
            let t = k as f64 / steps.max(1) as f64;
            let (c, r) = (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]));
            if c.is_finite() && r.is_finite() {
                let (c, r) = (c.round() as i64, r.round() as i64);
                self.set(c, r, colour);
                self.set(c + 1, r, colour);
                self.set(c, r + 1, colour);
            }
        }
    }
}

/// Draws `scene` over the depth image of `cloud`.
pub fn render(cloud: &OrganizedCloud, scene: &Scene) -> Picture {
    let (width, height) = (cloud.width(), cloud.height());
    let mut picture = Picture {
        width,
        height,
        rgb: vec![0; 3 * width * height],
    };
    let zs = cloud.z();
    let (near, far) = zs
        .iter()
        .filter(|z| !z.is_nan())
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &z| {
            (lo.min(z), hi.max(z))
        });
    let span = (far - near).max(1e-3);
    for (i, &z) in zs.iter().enumerate() {
        let grey = if z.is_nan() {
            0
        } else {
            (230.0 - 180.0 * (z - near) / span) as u8
        };
        picture.rgb[3 * i..3 * i + 3].copy_from_slice(&[grey, grey, grey]);
    }
    let tint = |picture: &mut Picture, i: usize, colour: [u8; 3], keep: f32| {
        for (v, c) in picture.rgb[3 * i..3 * i + 3].iter_mut().zip(colour) {
            *v = (keep * f32::from(*v) + (1.0 - keep) * f32::from(c)) as u8;
        }
    };
    if let Some(support) = &scene.support {
        for &p in &support.fit.inlier_pixels {
            tint(&mut picture, p as usize, [60, 200, 90], 0.6);
        }
    }
    for (k, object) in scene.objects.iter().enumerate() {
        for &p in &object.pixels {
            tint(&mut picture, p as usize, PALETTE[k % PALETTE.len()], 0.15);
        }
    }
    if let (Some(base), Some(intrinsics)) = (&scene.base, cloud.intrinsics()) {
        let project = |p: [f64; 3]| -> Option<[f64; 2]> {
            let c = base.point_to_camera(p.map(|v| v as f32));
            (c[2] > 1e-3).then(|| {
                [
                    intrinsics.fx * f64::from(c[0] / c[2]) + intrinsics.cx,
                    intrinsics.fy * f64::from(c[1] / c[2]) + intrinsics.cy,
                ]
            })
        };
        draw_overlays(&mut picture, scene, &project);
    }
    picture
}

/// The hull (yellow) and each object's axes from the centre of its box top (red: major,
/// cyan: minor), drawn with `project` from the base frame into pixels.
fn draw_overlays(
    picture: &mut Picture,
    scene: &Scene,
    project: &dyn Fn([f64; 3]) -> Option<[f64; 2]>,
) {
    if let Some(support) = &scene.support {
        let v = support.hull.vertices();
        for i in 0..v.len() {
            let (a, b) = (v[i], v[(i + 1) % v.len()]);
            let za = support.fit.z_at(a[0], a[1]);
            let zb = support.fit.z_at(b[0], b[1]);
            if let (Some(pa), Some(pb)) = (project([a[0], a[1], za]), project([b[0], b[1], zb])) {
                picture.line(pa, pb, [255, 255, 0]);
            }
        }
    }
    for object in &scene.objects {
        let c = object.box_center_m;
        let top = c[2] + object.height_m / 2.0;
        let centre = [c[0], c[1], top];
        for (axis, half, colour) in [
            (object.axes[0], object.extents_m[0] / 2.0, [255, 0, 0]),
            (object.axes[1], object.extents_m[1] / 2.0, [0, 255, 255]),
        ] {
            let end = [c[0] + axis[0] * half, c[1] + axis[1] * half, top];
            if let (Some(a), Some(b)) = (project(centre), project(end)) {
                picture.line(a, b, colour);
            }
        }
    }
}

/// Writes a picture as an 8-bit RGB PNG.
pub fn write_png(picture: &Picture, path: &Path) -> Result<(), RenderError> {
    let fail = |message: String| RenderError::Write {
        path: path.to_owned(),
        message,
    };
    let file = std::fs::File::create(path).map_err(|e| fail(e.to_string()))?;
    let (w, h) = (
        u32::try_from(picture.width).map_err(|e| fail(e.to_string()))?,
        u32::try_from(picture.height).map_err(|e| fail(e.to_string()))?,
    );
    let mut encoder = png::Encoder::new(BufWriter::new(file), w, h);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(|e| fail(e.to_string()))?;
    writer
        .write_image_data(&picture.rgb)
        .map_err(|e| fail(e.to_string()))
}
