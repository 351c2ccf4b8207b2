//! A top-down picture of a plan like the seed paper's Fig. 3: obstacle and object points,
//! rejected candidates faint, feasible ones as red discs sized by score, the chosen grasp as
//! a larger RGB-coded coordinate frame.

use interfaces::{GraspPlan, Pose};

/// How to draw the picture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderOptions {
    /// Scale, pixels per metre (600).
    pub pixels_per_m: f64,
    /// Free border around the object and the candidates, metres (0.05).
    pub margin_m: f64,
    /// Largest width or height; the scale shrinks to fit, pixels (1024).
    pub max_side_px: u32,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            pixels_per_m: 600.0,
            margin_m: 0.05,
            max_side_px: 1024,
        }
    }
}

/// An 8-bit RGB image, row-major, top row first, of the horizontal plane seen from above:
/// base-frame x (forward) points up, y (left) points left.
#[derive(Debug, Clone, PartialEq)]
pub struct TopDownImage {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// `3 × width × height` bytes.
    pub rgb: Vec<u8>,
    /// Base-frame `[x, y]` at the top-left corner, metres.
    pub top_left_m: [f64; 2],
    /// Scale, pixels per metre.
    pub pixels_per_m: f64,
}

/// The PNG encoder failed (only on a failing writer).
#[derive(Debug, thiserror::Error)]
#[error("cannot encode the {width}x{height} picture as PNG: {message}")]
pub struct PngError {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// The encoder's message.
    pub message: String,
}

impl TopDownImage {
    /// Encodes the image as PNG into `out`.
    pub fn write_png<W: std::io::Write>(&self, out: W) -> Result<(), PngError> {
        let err = |e: png::EncodingError| PngError {
            width: self.width,
            height: self.height,
            message: e.to_string(),
        };
        let mut encoder = png::Encoder::new(out, self.width, self.height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(err)?;
        writer.write_image_data(&self.rgb).map_err(err)?;
        writer.finish().map_err(err)
    }

    /// The pixel `(col, row)` showing the base-frame point `xy_m`, if inside the image.
    pub fn pixel_of(&self, xy_m: [f64; 2]) -> Option<(u32, u32)> {
        let col = (self.top_left_m[1] - xy_m[1]) * self.pixels_per_m;
        let row = (self.top_left_m[0] - xy_m[0]) * self.pixels_per_m;
        let inside =
            col >= 0.0 && row >= 0.0 && col < f64::from(self.width) && row < f64::from(self.height);
        inside.then_some((col as u32, row as u32))
    }

    /// The colour at pixel `(col, row)`, if inside.
    pub fn pixel(&self, col: u32, row: u32) -> Option<[u8; 3]> {
        if col >= self.width || row >= self.height {
            return None;
        }
        let i = 3 * (row as usize * self.width as usize + col as usize);
        Some([self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]])
    }
}

/// The colours of [`render_top_down`], for legends.
pub mod top_down_colours {
    /// Points above the support plane other than the object's.
    pub const OBSTACLE: [u8; 3] = [150, 150, 150];
    /// The object's points.
    pub const OBJECT: [u8; 3] = [60, 110, 220];
    /// A rejected candidate (line from pre-grasp to grasp, small disc).
    pub const REJECTED: [u8; 3] = [225, 225, 225];
    /// A feasible candidate (disc sized by its score).
    pub const FEASIBLE: [u8; 3] = [220, 30, 30];
    /// The chosen grasp's centre.
    pub const CHOSEN: [u8; 3] = [0, 0, 230];
    /// The chosen grasp's x axis (towards the finger tips).
    pub const CHOSEN_X: [u8; 3] = [230, 0, 0];
    /// The chosen grasp's y axis (towards the left finger).
    pub const CHOSEN_Y: [u8; 3] = [0, 170, 0];
    /// The background.
    pub const BACKGROUND: [u8; 3] = [255, 255, 255];
}

use top_down_colours::{CHOSEN, CHOSEN_X, CHOSEN_Y, FEASIBLE, OBJECT, OBSTACLE, REJECTED};

/// The image being drawn, with its base-frame → pixel mapping.
struct Canvas {
    image: TopDownImage,
    max_xy: [f64; 2],
    ppm: f64,
}

impl Canvas {
    fn to_px(&self, xy: [f64; 2]) -> (f64, f64) {
        (
            (self.max_xy[1] - xy[1]) * self.ppm,
            (self.max_xy[0] - xy[0]) * self.ppm,
        )
    }

    fn put(&mut self, col: i64, row: i64, rgb: [u8; 3]) {
        let (w, h) = (i64::from(self.image.width), i64::from(self.image.height));
        if col >= 0 && row >= 0 && col < w && row < h {
            let i = 3 * (row * w + col) as usize;
            self.image.rgb[i..i + 3].copy_from_slice(&rgb);
        }
    }

    fn disk(&mut self, xy: [f64; 2], radius_px: f64, rgb: [u8; 3]) {
        let (c, r) = self.to_px(xy);
        let n = radius_px.ceil() as i64;
        for dr in -n..=n {
            for dc in -n..=n {
                if ((dr * dr + dc * dc) as f64) <= radius_px * radius_px {
                    self.put(c as i64 + dc, r as i64 + dr, rgb);
                }
            }
        }
    }

    fn line(&mut self, a: [f64; 2], b: [f64; 2], thickness_px: f64, rgb: [u8; 3]) {
        let (ca, ra) = self.to_px(a);
        let (cb, rb) = self.to_px(b);
        let steps = (cb - ca).abs().max((rb - ra).abs()).ceil().max(1.0) as usize;
        for k in 0..=steps {
            let t = k as f64 / steps as f64;
            let (c, r) = (ca + t * (cb - ca), ra + t * (rb - ra));
            let xy = [self.max_xy[0] - r / self.ppm, self.max_xy[1] - c / self.ppm];
            if thickness_px <= 1.0 {
                self.put(c as i64, r as i64, rgb);
            } else {
                self.disk(xy, 0.5 * thickness_px, rgb);
            }
        }
    }
}

fn xy(p: &Pose) -> [f64; 2] {
    [p.position[0], p.position[1]]
}

fn axis_xy(p: &Pose, axis: nalgebra::Vector3<f64>) -> [f64; 2] {
    let v = p.to_isometry().rotation * axis;
    [v.x, v.y]
}

/// The view: around the object's points, the candidates and the chosen grasp.
fn view_bounds(
    plan: &GraspPlan,
    object_points: &[[f32; 3]],
    margin_m: f64,
) -> ([f64; 2], [f64; 2]) {
    let c = plan.object.center_m;
    let (mut lo, mut hi) = ([c[0], c[1]], [c[0], c[1]]);
    let mut grow = |p: [f64; 2]| {
        for k in 0..2 {
            if p[k].is_finite() {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    };
    object_points
        .iter()
        .for_each(|p| grow([f64::from(p[0]), f64::from(p[1])]));
    for g in plan
        .candidates
        .iter()
        .map(|c| &c.grasp)
        .chain(plan.chosen.iter())
    {
        grow(xy(&g.grasp_pose));
        grow(xy(&g.pregrasp_pose));
    }
    (
        [lo[0] - margin_m, lo[1] - margin_m],
        [hi[0] + margin_m, hi[1] + margin_m],
    )
}

/// Draws the plan's candidates (the plan must have been asked `with_candidates`) over the
/// object and obstacle points, seen from above with x forward pointing up.
pub fn render_top_down(
    plan: &GraspPlan,
    object_points: &[[f32; 3]],
    obstacle_points: &[[f32; 3]],
    opts: &RenderOptions,
) -> TopDownImage {
    let (lo, hi) = view_bounds(plan, object_points, opts.margin_m.max(0.0));
    let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-3);
    let max_side = f64::from(opts.max_side_px.max(16));
    let ppm = opts.pixels_per_m.clamp(1.0, max_side / extent);
    let width = (((hi[1] - lo[1]) * ppm).ceil() as u32).clamp(1, opts.max_side_px.max(16));
    let height = (((hi[0] - lo[0]) * ppm).ceil() as u32).clamp(1, opts.max_side_px.max(16));
    let mut canvas = Canvas {
        image: TopDownImage {
            width,
            height,
            rgb: vec![255; 3 * width as usize * height as usize],
            top_left_m: hi,
            pixels_per_m: ppm,
        },
        max_xy: hi,
        ppm,
    };
    for (points, rgb) in [(obstacle_points, OBSTACLE), (object_points, OBJECT)] {
        for p in points
            .iter()
            .filter(|p| p[0].is_finite() && p[1].is_finite())
        {
            let (c, r) = canvas.to_px([f64::from(p[0]), f64::from(p[1])]);
            canvas.put(c as i64, r as i64, rgb);
        }
    }
    let radius_px = |score: f64| 2.0 + 0.012 * ppm * score.clamp(0.0, 1.0);
    for cand in plan.candidates.iter().filter(|c| c.rejected.is_some()) {
        let g = &cand.grasp;
        canvas.line(xy(&g.pregrasp_pose), xy(&g.grasp_pose), 1.0, REJECTED);
        canvas.disk(xy(&g.grasp_pose), 1.5, REJECTED);
    }
    for cand in plan.candidates.iter().filter(|c| c.rejected.is_none()) {
        let g = &cand.grasp;
        canvas.line(xy(&g.pregrasp_pose), xy(&g.grasp_pose), 1.0, FEASIBLE);
        canvas.disk(xy(&g.grasp_pose), radius_px(g.score), FEASIBLE);
    }
    if let Some(g) = &plan.chosen {
        let o = xy(&g.grasp_pose);
        let len = 0.06;
        for (axis, rgb) in [
            (nalgebra::Vector3::x(), CHOSEN_X),
            (nalgebra::Vector3::y(), CHOSEN_Y),
        ] {
            let d = axis_xy(&g.grasp_pose, axis);
            canvas.line(o, [o[0] + len * d[0], o[1] + len * d[1]], 4.0, rgb);
        }
        canvas.disk(o, 4.0, CHOSEN);
    }
    canvas.image
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::{PlannerOptions, plan};
    use interfaces::RobotGeometry;

    fn box_points() -> Vec<[f32; 3]> {
        let mut pts = Vec::new();
        for i in 0..=20 {
            for j in 0..=20 {
                let (u, v) = (i as f32 / 20.0, j as f32 / 20.0);
                pts.push([0.42 + 0.05 * u, -0.225 + 0.05 * v, 0.87]);
                pts.push([0.42, -0.225 + 0.05 * u, 0.75 + 0.12 * v]);
            }
        }
        pts
    }

    #[test]
    fn picture_shows_feasible_discs_rejected_candidates_and_the_chosen_frame() {
        let object = box_points();
        let obstacles: Vec<[f32; 3]> = (0..50)
            .map(|i| [0.40, 0.0 + 0.002 * i as f32, 0.8])
            .collect();
        let opts = PlannerOptions {
            with_candidates: true,
            ..Default::default()
        };
        let p = plan(&object, &obstacles, 0.75, &RobotGeometry::cosero(), &opts).unwrap();
        let chosen = p.chosen.unwrap();
        assert!(p.candidates.iter().any(|c| c.rejected.is_some()));
        let img = render_top_down(&p, &object, &obstacles, &RenderOptions::default());
        assert_eq!(img.rgb.len(), 3 * (img.width * img.height) as usize);
        let count = |rgb: [u8; 3]| img.rgb.chunks_exact(3).filter(|c| *c == rgb).count();
        assert!(count(FEASIBLE) > 20, "feasible discs");
        assert!(count(REJECTED) > 5, "rejected candidates");
        assert!(
            count([230, 0, 0]) > 20 && count([0, 170, 0]) > 20,
            "chosen frame"
        );
        assert!(count(OBJECT) > 50);
        // The chosen grasp's centre is blue, a feasible candidate's centre red.
        let at = |p: &interfaces::Pose| {
            let (c, r) = img.pixel_of([p.position[0], p.position[1]]).unwrap();
            img.pixel(c, r).unwrap()
        };
        assert_eq!(at(&chosen.grasp_pose), [0, 0, 230]);
        let other = p
            .candidates
            .iter()
            .find(|c| c.rejected.is_none() && c.grasp.grasp_pose != chosen.grasp_pose)
            .unwrap();
        assert_eq!(at(&other.grasp.grasp_pose), FEASIBLE);
        let mut png = Vec::new();
        img.write_png(&mut png).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        assert!(chosen.score > 0.0);
    }
}
