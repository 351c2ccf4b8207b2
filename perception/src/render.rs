//! A picture of a segmentation, as in the seed paper's Fig. 2: the depth image in grey, the
//! plane's inliers tinted, each object in its own colour, the plane's convex hull and each
//! object's box axes drawn in the image (projected with the cloud's intrinsics); each object's
//! number (its index, as `mantis perceive` prints it) beside it, a legend at the top left and
//! a scale bar at the bottom left (the length of a line across the image at the distance of
//! the support plane's centre, or of the median depth without a plane). Text is drawn with
//! the built-in [`bitmap_font`](crate::bitmap_font).

use std::io::BufWriter;
use std::path::Path;

use crate::bitmap_font::{GLYPH_HEIGHT, draw_text, text_size};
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

/// The plane's inlier tint.
const PLANE: [u8; 3] = [60, 200, 90];
/// The hull's colour.
const HULL: [u8; 3] = [255, 255, 0];
/// A box's major axis.
const MAJOR_AXIS: [u8; 3] = [255, 0, 0];
/// A box's minor axis.
const MINOR_AXIS: [u8; 3] = [0, 255, 255];
/// Text on the shaded legend and scale bar.
const TEXT: [u8; 3] = [255, 255, 255];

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

/// What a legend row shows before its text.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Swatch {
    /// A square of this colour.
    Square([u8; 3]),
    /// A short line of this colour.
    Line([u8; 3]),
    /// Two short lines, one above the other.
    TwoLines([u8; 3], [u8; 3]),
    /// A dot of this colour.
    Dot([u8; 3]),
    /// Numbered squares, one per colour (the objects).
    Numbered(Vec<[u8; 3]>),
}

/// Width of a legend swatch, pixels.
fn swatch_width(s: &Swatch, scale: usize) -> usize {
    match s {
        Swatch::Numbered(colours) => (0..colours.len())
            .map(|k| text_size(&k.to_string(), scale).0 + 2 * (scale + 1) + scale)
            .sum::<usize>(),
        _ => 6 * scale + 4,
    }
}

/// Where a legend's rows go.
struct LegendLayout {
    line_h: usize,
    pad: usize,
    width: usize,
    height: usize,
}

impl LegendLayout {
    fn of(entries: &[(Swatch, String)], scale: usize) -> Self {
        let line_h = (GLYPH_HEIGHT + 4) * scale + 2;
        let pad = 2 * scale + 1;
        let width = entries
            .iter()
            .map(|(s, t)| swatch_width(s, scale) + 2 * scale + text_size(t, scale).0)
            .max()
            .unwrap_or(0)
            + 2 * pad;
        let height = entries.len() * line_h + 2 * pad;
        LegendLayout {
            line_h,
            pad,
            width,
            height,
        }
    }
}

/// The `(width, height)` of the legend of `entries` at `scale`, pixels.
pub fn legend_size(entries: &[(Swatch, String)], scale: usize) -> (usize, usize) {
    let l = LegendLayout::of(entries, scale);
    (l.width, l.height)
}

/// The text scale (screen pixels per font pixel) for a picture `width` pixels wide: 1 up to
/// 400 pixels, 2 for a 640-pixel image.
pub fn text_scale(width: usize) -> usize {
    (width / 320).clamp(1, 4)
}

/// The colour of object `k` in the segmentation.
pub fn object_colour(k: usize) -> [u8; 3] {
    PALETTE[k % PALETTE.len()]
}

/// Black or white, whichever reads better on `background`.
fn ink_on(background: [u8; 3]) -> [u8; 3] {
    let [r, g, b] = background.map(f64::from);
    if 0.299 * r + 0.587 * g + 0.114 * b > 140.0 {
        [0, 0, 0]
    } else {
        [255, 255, 255]
    }
}

/// The longest of 1 cm, 2 cm, 5 cm … 2 m that is at most `max_px` long at `pixels_per_m`,
/// with its label; `None` when even 1 cm is longer (or the scale is not a finite positive).
fn scale_bar_length(pixels_per_m: f64, max_px: f64) -> Option<(f64, String)> {
    if !(pixels_per_m.is_finite() && pixels_per_m > 0.0) {
        return None;
    }
    [
        (2.0, "2 M"),
        (1.0, "1 M"),
        (0.5, "50 CM"),
        (0.2, "20 CM"),
        (0.1, "10 CM"),
        (0.05, "5 CM"),
        (0.02, "2 CM"),
        (0.01, "1 CM"),
    ]
    .into_iter()
    .find(|(m, _)| m * pixels_per_m <= max_px)
    .map(|(m, label)| (m, label.to_owned()))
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

impl Picture {
    /// Fills a rectangle (clipped to the picture).
    pub fn fill(&mut self, col: i64, row: i64, width: usize, height: usize, colour: [u8; 3]) {
        for r in row..row + height as i64 {
            for c in col..col + width as i64 {
                self.set(c, r, colour);
            }
        }
    }

    /// Darkens a rectangle (clipped), keeping `keep` of each pixel's brightness.
    pub fn shade(&mut self, col: i64, row: i64, width: usize, height: usize, keep: f32) {
        for r in row.max(0)..(row + height as i64).min(self.height as i64) {
            for c in col.max(0)..(col + width as i64).min(self.width as i64) {
                let at = 3 * (r as usize * self.width + c as usize);
                for v in &mut self.rgb[at..at + 3] {
                    *v = (f32::from(*v) * keep) as u8;
                }
            }
        }
    }

    /// Draws `text` with its top left corner at `(col, row)`, `scale` pixels per font pixel.
    pub fn text(&mut self, text: &str, col: i64, row: i64, scale: usize, colour: [u8; 3]) {
        draw_text(text, col, row, scale, |c, r| self.set(c, r, colour));
    }

    /// A number on a square of `colour` with a dark border, its top left corner at
    /// `(col, row)`; returns its `(width, height)`.
    pub fn number_tag(
        &mut self,
        n: usize,
        col: i64,
        row: i64,
        scale: usize,
        colour: [u8; 3],
    ) -> (usize, usize) {
        let text = n.to_string();
        let (tw, th) = text_size(&text, scale);
        let pad = scale + 1;
        let (w, h) = (tw + 2 * pad, th + 2 * pad);
        self.fill(col, row, w, h, [0, 0, 0]);
        self.fill(col + 1, row + 1, w - 2, h - 2, colour);
        self.text(
            &text,
            col + pad as i64,
            row + pad as i64,
            scale,
            ink_on(colour),
        );
        (w, h)
    }

    /// A legend on a shaded box with its top left corner at `(col, row)`: one row per entry,
    /// its swatch then its text. Returns the box's `(width, height)` ([`legend_size`]).
    pub fn legend(
        &mut self,
        entries: &[(Swatch, String)],
        col: i64,
        row: i64,
        scale: usize,
    ) -> (usize, usize) {
        let LegendLayout {
            line_h,
            pad,
            width,
            height,
        } = LegendLayout::of(entries, scale);
        let swatch_w = |s: &Swatch| swatch_width(s, scale);
        self.shade(col, row, width, height, 0.3);
        for (i, (swatch, text)) in entries.iter().enumerate() {
            let top = row + (pad + i * line_h) as i64;
            let left = col + pad as i64;
            let mid = top + (line_h / 2) as i64 - 1;
            let w = (6 * scale + 4) as i64;
            match swatch {
                Swatch::Square(c) => self.fill(left, top + 1, w as usize, line_h - 4, *c),
                Swatch::Line(c) => self.line(
                    [left as f64, mid as f64],
                    [(left + w) as f64, mid as f64],
                    *c,
                ),
                Swatch::TwoLines(a, b) => {
                    let (r1, r2) = ((mid - 2) as f64, (mid + 2) as f64);
                    self.line([left as f64, r1], [(left + w) as f64, r1], *a);
                    self.line([left as f64, r2], [(left + w) as f64, r2], *b);
                }
                Swatch::Dot(c) => {
                    let d = 2 * scale + 3;
                    self.fill(left + (w - d as i64) / 2, mid - (d / 2) as i64, d, d, *c);
                }
                Swatch::Numbered(colours) => {
                    let mut at = left;
                    for (k, c) in colours.iter().enumerate() {
                        let (tw, _) = self.number_tag(k, at, top, scale, *c);
                        at += (tw + scale) as i64;
                    }
                }
            }
            let text_left = left + (swatch_w(swatch) + 2 * scale) as i64;
            let text_top = top + ((line_h - GLYPH_HEIGHT * scale) / 2) as i64;
            self.text(text, text_left, text_top, scale, TEXT);
        }
        (width, height)
    }

    /// A scale bar on a shaded box whose bottom left corner is at `(col, bottom)`: the
    /// longest round length up to `max_px` at `pixels_per_m`, labelled, with `suffix` after
    /// the length ("AT 1.2 M", say). Nothing when no length fits.
    pub fn scale_bar(
        &mut self,
        pixels_per_m: f64,
        max_px: f64,
        col: i64,
        bottom: i64,
        scale: usize,
        suffix: &str,
    ) {
        let Some((metres, label)) = scale_bar_length(pixels_per_m, max_px) else {
            return;
        };
        let label = if suffix.is_empty() {
            label
        } else {
            format!("{label} {suffix}")
        };
        let bar_px = (metres * pixels_per_m).round() as usize;
        let pad = 2 * scale + 1;
        let (tw, th) = text_size(&label, scale);
        let bar_h = 2 * scale + 1;
        let width = bar_px.max(tw) + 2 * pad;
        let height = th + bar_h + 3 * pad;
        let top = bottom - height as i64;
        self.shade(col, top, width, height, 0.3);
        self.text(&label, col + pad as i64, top + pad as i64, scale, TEXT);
        let bar_top = top + (th + 2 * pad) as i64;
        self.fill(col + pad as i64, bar_top, bar_px, bar_h, TEXT);
        // End ticks.
        for x in [col + pad as i64, col + (pad + bar_px) as i64 - 1] {
            self.fill(x, bar_top - scale as i64, 1, bar_h + 2 * scale, TEXT);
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
            tint(&mut picture, p as usize, PLANE, 0.6);
        }
    }
    for (k, object) in scene.objects.iter().enumerate() {
        for &p in &object.pixels {
            tint(&mut picture, p as usize, object_colour(k), 0.15);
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
    draw_object_numbers(&mut picture, scene);
    let scale = text_scale(width);
    let legend = legend_entries(scene);
    picture.legend(&legend, 4, 4, scale);
    if let Some((pixels_per_m, distance_m)) = image_scale(cloud, scene) {
        let suffix = format!("AT {distance_m:.1} M");
        picture.scale_bar(
            pixels_per_m,
            width as f64 / 4.0,
            4,
            height as i64 - 4,
            scale,
            &suffix,
        );
    }
    picture
}

/// The legend of a segmentation picture.
fn legend_entries(scene: &Scene) -> Vec<(Swatch, String)> {
    let objects = (0..scene.objects.len().min(PALETTE.len()))
        .map(object_colour)
        .collect::<Vec<_>>();
    let objects_text = match scene.objects.len() {
        0 => "NO OBJECTS".to_owned(),
        n if n > PALETTE.len() => format!("OBJECTS ({n}, COLOURS REPEAT)"),
        _ => "OBJECTS".to_owned(),
    };
    vec![
        (Swatch::Square(PLANE), "PLANE".to_owned()),
        (Swatch::Line(HULL), "HULL".to_owned()),
        (Swatch::Numbered(objects), objects_text),
        (
            Swatch::TwoLines(MAJOR_AXIS, MINOR_AXIS),
            "BOX AXES".to_owned(),
        ),
    ]
}

/// Each object's number on a tag in its colour, right of its pixels' top right corner (left
/// of its top left corner where the right runs out of the picture).
fn draw_object_numbers(picture: &mut Picture, scene: &Scene) {
    let width = picture.width;
    if width == 0 {
        return;
    }
    let scale = text_scale(width);
    for (k, object) in scene.objects.iter().enumerate() {
        let Some((min_col, max_col, min_row)) =
            object
                .pixels
                .iter()
                .fold(None, |acc: Option<(usize, usize, usize)>, &p| {
                    let (c, r) = (p as usize % width, p as usize / width);
                    Some(match acc {
                        None => (c, c, r),
                        Some((lo, hi, top)) => (lo.min(c), hi.max(c), top.min(r)),
                    })
                })
        else {
            continue;
        };
        let (tw, _) = text_size(&k.to_string(), scale);
        let tag_w = tw + 2 * (scale + 1);
        let col = if max_col + 3 + tag_w < width {
            max_col as i64 + 3
        } else {
            min_col as i64 - 3 - tag_w as i64
        };
        picture.number_tag(k, col, min_row as i64, scale, object_colour(k));
    }
}

/// Pixels per metre across the image at the support plane's centre (else at the median
/// depth), and that distance: from the intrinsics, or estimated from the cloud's points
/// (a PCD file has none).
fn image_scale(cloud: &OrganizedCloud, scene: &Scene) -> Option<(f64, f64)> {
    let fx = match cloud.intrinsics() {
        Some(i) => i.fx,
        None => estimate_fx(cloud)?,
    };
    let plane_depth =
        scene
            .support
            .as_ref()
            .zip(scene.base.as_ref())
            .and_then(|(support, base)| {
                let v = support.hull.vertices();
                if v.is_empty() {
                    return None;
                }
                let n = v.len() as f64;
                let (x, y) = v
                    .iter()
                    .fold((0.0, 0.0), |(x, y), p| (x + p[0] / n, y + p[1] / n));
                let z = support.fit.z_at(x, y);
                let c = base.point_to_camera([x as f32, y as f32, z as f32]);
                (c[2] > 1e-3).then_some(f64::from(c[2]))
            });
    let depth = plane_depth.or_else(|| median_depth(cloud))?;
    Some((fx / depth, depth))
}

fn median_depth(cloud: &OrganizedCloud) -> Option<f64> {
    let mut zs: Vec<f32> = cloud
        .z()
        .iter()
        .copied()
        .filter(|z| z.is_finite() && *z > 0.0)
        .collect();
    if zs.is_empty() {
        return None;
    }
    let mid = zs.len() / 2;
    let (_, m, _) = zs.select_nth_unstable_by(mid, f32::total_cmp);
    Some(f64::from(*m))
}

/// The focal length in pixels from the points of the middle rows: between the leftmost and
/// the rightmost valid pixel of a row, columns per unit of `x / z`.
fn estimate_fx(cloud: &OrganizedCloud) -> Option<f64> {
    let (w, h) = (cloud.width(), cloud.height());
    let (x, z) = (cloud.x(), cloud.z());
    let mut estimates: Vec<f64> = (h / 4..h - h / 4)
        .step_by((h / 16).max(1))
        .filter_map(|r| {
            let valid = |c: &usize| z.get(r * w + c).is_some_and(|v| v.is_finite() && *v > 0.0);
            let first = (0..w).find(valid)?;
            let last = (0..w).rev().find(valid)?;
            let ratio = |c: usize| f64::from(x[r * w + c] / z[r * w + c]);
            let span = ratio(last) - ratio(first);
            (last > first + w / 4 && span > 1e-6).then(|| (last - first) as f64 / span)
        })
        .collect();
    if estimates.is_empty() {
        return None;
    }
    let mid = estimates.len() / 2;
    let (_, m, _) = estimates.select_nth_unstable_by(mid, f64::total_cmp);
    Some(*m)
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
                picture.line(pa, pb, HULL);
            }
        }
    }
    for object in &scene.objects {
        let c = object.box_center_m;
        let top = c[2] + object.height_m / 2.0;
        let centre = [c[0], c[1], top];
        for (axis, half, colour) in [
            (object.axes[0], object.extents_m[0] / 2.0, MAJOR_AXIS),
            (object.axes[1], object.extents_m[1] / 2.0, MINOR_AXIS),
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

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::pipeline::{Perception, PerceptionParams};
    use interfaces::{DepthFrame, Intrinsics, Pose};

    /// A camera 1 m above a floor looking straight down at a 20 cm block right of the centre.
    fn block_scene() -> (OrganizedCloud, Scene) {
        let t_base_camera = Pose::from_xyz_rpy([0.0, 0.0, 1.0], std::f64::consts::PI, 0.0, 0.0);
        let (w, h) = (320usize, 240usize);
        let depth: Vec<u16> = (0..w * h)
            .map(|i| {
                if (180..230).contains(&(i % w)) && (100..150).contains(&(i / w)) {
                    800
                } else {
                    1000
                }
            })
            .collect();
        let frame = DepthFrame::from_depth_mm(
            w as u32,
            h as u32,
            &depth,
            Intrinsics::kinect(w as u32, h as u32),
            t_base_camera,
        );
        let mut params = PerceptionParams::default();
        params.roi_posed.min_height_m = -0.1;
        let (scene, cloud) = Perception::new(params).perceive_frame(&frame).unwrap();
        assert_eq!(scene.objects.len(), 1);
        (cloud, scene)
    }

    fn pixel(p: &Picture, col: usize, row: usize) -> [u8; 3] {
        let at = 3 * (row * p.width + col);
        [p.rgb[at], p.rgb[at + 1], p.rgb[at + 2]]
    }

    /// The picture had no object numbers, legend or scale, so "object 0" in the text could
    /// not be matched to a colour.
    #[test]
    fn the_picture_numbers_the_objects_and_has_a_legend_and_a_scale_bar() {
        let (cloud, scene) = block_scene();
        let p = render(&cloud, &scene);
        let entries = legend_entries(&scene);
        let (legend_w, legend_h) = legend_size(&entries, text_scale(p.width));
        // Object 0's tag: pixels of exactly its colour (the object itself is tinted) outside
        // the legend, right of the object's pixels and level with its top.
        let object = &scene.objects[0];
        let max_col = object
            .pixels
            .iter()
            .map(|&i| i as usize % p.width)
            .max()
            .unwrap();
        let min_row = object
            .pixels
            .iter()
            .map(|&i| i as usize / p.width)
            .min()
            .unwrap();
        let tag: Vec<(usize, usize)> = (0..p.height)
            .flat_map(|r| (0..p.width).map(move |c| (c, r)))
            .filter(|&(c, r)| c > 4 + legend_w || r > 4 + legend_h)
            .filter(|&(c, r)| pixel(&p, c, r) == object_colour(0))
            .collect();
        assert!(!tag.is_empty(), "no number tag");
        assert!(
            tag.iter()
                .all(|&(c, r)| c > max_col && r >= min_row && r < min_row + 20),
            "tag beside the object's top right: {tag:?}"
        );
        // The digit is drawn in black on the tag.
        let (c0, r0) = tag[0];
        assert!((r0..r0 + 12).any(|r| (c0..c0 + 10).any(|c| pixel(&p, c, r) == [0, 0, 0])));
        // The legend's text is white on the shaded box at the top left.
        let white_in_legend = (4..4 + legend_h)
            .flat_map(|r| (4..4 + legend_w).map(move |c| (c, r)))
            .filter(|&(c, r)| pixel(&p, c, r) == TEXT)
            .count();
        assert!(white_in_legend > 100, "{white_in_legend}");
        // The scale bar at the bottom left: 1 m away, fx = 262.5 px, a quarter of the width
        // (80 px) holds 20 cm = 52.5 px.
        assert_eq!(
            scale_bar_length(262.5, 80.0),
            Some((0.2, "20 CM".to_owned()))
        );
        let longest_white_run = (p.height - 30..p.height)
            .map(|r| {
                let mut best = 0;
                let mut run = 0;
                for c in 0..p.width / 2 {
                    run = if pixel(&p, c, r) == TEXT { run + 1 } else { 0 };
                    best = best.max(run);
                }
                best
            })
            .max()
            .unwrap();
        assert!(
            (51..=54).contains(&longest_white_run),
            "{longest_white_run}"
        );
    }

    #[test]
    fn scale_bar_lengths_are_round_and_fit() {
        assert_eq!(
            scale_bar_length(500.0, 160.0),
            Some((0.2, "20 CM".to_owned()))
        );
        assert_eq!(
            scale_bar_length(500.0, 260.0),
            Some((0.5, "50 CM".to_owned()))
        );
        assert_eq!(scale_bar_length(5000.0, 40.0), None);
        assert_eq!(scale_bar_length(f64::NAN, 40.0), None);
    }
}
