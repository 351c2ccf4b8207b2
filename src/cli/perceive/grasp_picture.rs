//! `--render OUT.png` with `--grasps`: the segmentation picture with, to its right, one
//! top-down panel per object drawn as the seed paper's Fig. 3 by [`planner::render_top_down`].
//!
//! Each panel looks down on the support plane with the frame's x (forward, away from the
//! camera) pointing up and y (left) pointing left, as the camera sees the scene: the object's
//! points blue, every other point above the plane grey, rejected candidates as faint lines
//! from pre-grasp to grasp, feasible ones red with a disc sized by their score, and the chosen
//! grasp as a blue dot with its x axis (red, towards the finger tips) and y axis (green,
//! towards the left finger). A frame in the object's colour of the segmentation surrounds its
//! panel, with the object's number at its top left corner and a scale bar at its bottom left;
//! panels follow the object order left to right, and a legend of the grasp colours closes
//! the row. An object the planner refused has no panel.

use perception::{Picture, Scene, Swatch, legend_size, object_colour, text_scale};
use planner::top_down_colours as colours;
use planner::{RenderOptions, TopDownImage, render_top_down};

use super::grasps::{SceneGrasps, obstacles_of};

/// Width of the coloured frame around a panel, pixels.
const FRAME_PX: usize = 6;
/// Gap between the pictures, pixels.
const GAP_PX: usize = 8;
/// Smallest height of the composed picture, pixels (panels of small images stay legible).
const MIN_HEIGHT_PX: usize = 360;
/// Background between the pictures.
const BACKGROUND: [u8; 3] = [40, 40, 40];

/// Copies a `width × height` RGB block into `out` at `(col, row)`, clipped to `out`.
fn blit(out: &mut Picture, rgb: &[u8], width: usize, height: usize, col: usize, row: usize) {
    for r in 0..height.min(out.height.saturating_sub(row)) {
        let cols = width.min(out.width.saturating_sub(col));
        let src = 3 * r * width;
        let dst = 3 * ((row + r) * out.width + col);
        if let (Some(s), Some(d)) = (
            rgb.get(src..src + 3 * cols),
            out.rgb.get_mut(dst..dst + 3 * cols),
        ) {
            d.copy_from_slice(s);
        }
    }
}

/// Fills a `width × height` rectangle of `out` at `(col, row)` with `rgb`.
fn fill(out: &mut Picture, col: usize, row: usize, width: usize, height: usize, rgb: [u8; 3]) {
    let block: Vec<u8> = std::iter::repeat_n(rgb, width * height).flatten().collect();
    blit(out, &block, width, height, col, row);
}

/// The legend of the panels' colours.
fn grasp_legend() -> Vec<(Swatch, String)> {
    vec![
        (Swatch::Square(colours::OBJECT), "OBJECT POINTS".to_owned()),
        (Swatch::Square(colours::OBSTACLE), "OTHER POINTS".to_owned()),
        (Swatch::Line(colours::REJECTED), "REJECTED GRASP".to_owned()),
        (
            Swatch::Dot(colours::FEASIBLE),
            "FEASIBLE GRASP (SIZE: SCORE)".to_owned(),
        ),
        (Swatch::Dot(colours::CHOSEN), "CHOSEN GRASP".to_owned()),
        (
            Swatch::TwoLines(colours::CHOSEN_X, colours::CHOSEN_Y),
            "ITS X (FINGERS), Y AXES".to_owned(),
        ),
    ]
}

/// Top-down panels of every planned object with its number (the colour of its frame).
fn panels(scene: &Scene, grasps: &SceneGrasps, side_px: u32) -> Vec<(TopDownImage, usize)> {
    // The scale is as large as the panel allows: the longer side fills `side_px`.
    let opts = RenderOptions {
        pixels_per_m: 2000.0,
        max_side_px: side_px,
        ..RenderOptions::default()
    };
    let mut obstacles = Vec::new();
    grasps
        .plans
        .iter()
        .filter_map(|p| {
            let plan = p.outcome.as_ref().ok()?;
            let object = scene.objects.get(p.object)?;
            obstacles_of(scene, p.object, &mut obstacles);
            let image = render_top_down(plan, &object.points_base, &obstacles, &opts);
            Some((image, p.object))
        })
        .collect()
}

/// The segmentation picture with one framed top-down panel per planned object to its right.
/// The plans must hold their candidates (planned `with_candidates`).
pub fn compose(segmentation: &Picture, scene: &Scene, grasps: &SceneGrasps) -> Picture {
    let height = segmentation.height.max(MIN_HEIGHT_PX);
    let side_px = u32::try_from(height - 2 * FRAME_PX).unwrap_or(u32::MAX);
    let panels = panels(scene, grasps, side_px);
    let scale = text_scale(segmentation.width);
    let legend = grasp_legend();
    let (legend_w, legend_h) = legend_size(&legend, scale);
    let width = segmentation.width
        + panels
            .iter()
            .map(|(p, _)| GAP_PX + p.width as usize + 2 * FRAME_PX)
            .sum::<usize>()
        + if panels.is_empty() {
            0
        } else {
            GAP_PX + legend_w
        };
    let mut out = Picture {
        width,
        height,
        rgb: vec![0; 3 * width * height],
    };
    fill(&mut out, 0, 0, width, height, BACKGROUND);
    blit(
        &mut out,
        &segmentation.rgb,
        segmentation.width,
        segmentation.height,
        0,
        0,
    );
    let mut col = segmentation.width;
    for (panel, object) in &panels {
        let (w, h) = (panel.width as usize, panel.height as usize);
        let row = (height - h - 2 * FRAME_PX) / 2;
        col += GAP_PX;
        let colour = object_colour(*object);
        fill(
            &mut out,
            col,
            row,
            w + 2 * FRAME_PX,
            h + 2 * FRAME_PX,
            colour,
        );
        blit(&mut out, &panel.rgb, w, h, col + FRAME_PX, row + FRAME_PX);
        out.number_tag(*object, col as i64, row as i64, scale, colour);
        out.scale_bar(
            panel.pixels_per_m,
            w as f64 / 3.0,
            (col + FRAME_PX) as i64 + 2,
            (row + FRAME_PX + h) as i64 - 2,
            scale,
            "",
        );
        col += w + 2 * FRAME_PX;
    }
    if !panels.is_empty() {
        let top = height.saturating_sub(legend_h) / 2;
        out.legend(&legend, (col + GAP_PX) as i64, top as i64, scale);
    }
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    fn picture(width: usize, height: usize, rgb: [u8; 3]) -> Picture {
        Picture {
            width,
            height,
            rgb: std::iter::repeat_n(rgb, width * height).flatten().collect(),
        }
    }

    #[test]
    fn blit_clips_at_the_border() {
        let mut out = picture(3, 3, [0, 0, 0]);
        let block = picture(2, 2, [9, 9, 9]);
        blit(&mut out, &block.rgb, 2, 2, 2, 2);
        let set = out.rgb.chunks_exact(3).filter(|c| c[0] == 9).count();
        assert_eq!(set, 1);
        assert_eq!(&out.rgb[3 * 8..3 * 9], &[9, 9, 9]);
    }
}
