//! `mantis replay --perception`: perceive the recorded depth frames again and compare the
//! objects with those recorded for the same frame.

use std::process::ExitCode;

use interfaces::{DepthFrame, SceneObjects};

/// Perceives one depth frame into the objects on its support plane.
pub trait Perceive {
    /// The scene of `frame`, or why there is none.
    fn perceive(&mut self, frame: &DepthFrame) -> Result<SceneObjects, String>;
}

/// The perception pipeline of this build.
///
/// The `perception` crate does not expose its pipeline yet; when it does, return it here
/// (a `Perceive` impl calling its frame-to-`SceneObjects` function).
fn perceiver() -> Result<Box<dyn Perceive>, String> {
    Err(
        "this build of mantis has no perception pipeline to run (the perception crate \
         exposes none yet)"
            .to_owned(),
    )
}

/// How one frame's new scene compares with the recorded one.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameComparison {
    /// The frame's sequence number.
    pub frame: u64,
    /// Objects recorded for the frame.
    pub recorded: usize,
    /// Objects perceived now.
    pub perceived: usize,
    /// Difference of the support plane heights, metres (`None` when either has no plane).
    pub plane_height_diff_m: Option<f64>,
    /// Largest distance between a recorded centroid and the nearest new one, metres.
    pub max_centroid_diff_m: Option<f64>,
}

fn distance_m(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Compares a recorded scene with a new one of the same frame.
pub fn compare(recorded: &SceneObjects, perceived: &SceneObjects) -> FrameComparison {
    let plane_height_diff_m = match (&recorded.plane, &perceived.plane) {
        (Some(a), Some(b)) => Some((a.height_m - b.height_m).abs()),
        _ => None,
    };
    let max_centroid_diff_m = recorded
        .objects
        .iter()
        .filter_map(|r| {
            perceived
                .objects
                .iter()
                .map(|p| distance_m(r.centroid_m, p.centroid_m))
                .min_by(f64::total_cmp)
        })
        .max_by(f64::total_cmp);
    FrameComparison {
        frame: recorded.frame_sequence,
        recorded: recorded.objects.len(),
        perceived: perceived.objects.len(),
        plane_height_diff_m,
        max_centroid_diff_m,
    }
}

/// Compares every recorded frame that has a recorded scene; prints one line per frame.
pub fn compare_all<'a>(
    perception: &mut dyn Perceive,
    frames: impl Iterator<Item = &'a DepthFrame>,
    scenes: impl Iterator<Item = &'a SceneObjects>,
) -> Vec<Result<FrameComparison, String>> {
    let recorded: std::collections::BTreeMap<u64, &SceneObjects> =
        scenes.map(|s| (s.frame_sequence, s)).collect();
    frames
        .filter_map(|f| recorded.get(&f.sequence).map(|s| (f, *s)))
        .map(|(frame, scene)| {
            perception
                .perceive(frame)
                .map(|now| compare(scene, &now))
                .map_err(|e| format!("frame {}: {e}", frame.sequence))
        })
        .collect()
}

fn mm(v: Option<f64>) -> String {
    v.map_or("-".to_owned(), |m| format!("{:.1} mm", m * 1e3))
}

/// Runs the comparison and prints it; exit 1 when a frame's object count differs.
pub fn run<'a>(
    frames: impl Iterator<Item = &'a DepthFrame>,
    scenes: impl Iterator<Item = &'a SceneObjects>,
) -> anyhow::Result<ExitCode> {
    let mut perception = perceiver().map_err(|e| anyhow::anyhow!("--perception: {e}"))?;
    let results = compare_all(&mut *perception, frames, scenes);
    let mut differing = 0usize;
    for r in &results {
        match r {
            Ok(c) => {
                differing += usize::from(c.recorded != c.perceived);
                println!(
                    "perception frame {}: recorded {} objects, now {}; plane height diff {}, \
                     largest centroid diff {}",
                    c.frame,
                    c.recorded,
                    c.perceived,
                    mm(c.plane_height_diff_m),
                    mm(c.max_centroid_diff_m)
                );
            }
            Err(e) => {
                differing += 1;
                println!("perception {e}");
            }
        }
    }
    println!(
        "perception: {} frames compared, {differing} differ in their objects",
        results.len()
    );
    Ok(if differing == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use interfaces::{Intrinsics, PerceivedObject, Pose, Pose2, SupportPlane};

    fn object(id: u32, centroid_m: [f64; 3]) -> PerceivedObject {
        PerceivedObject {
            id,
            centroid_m,
            box_center_m: centroid_m,
            extents_m: [0.1, 0.05, 0.2],
            axes: [[1.0, 0.0], [0.0, 1.0]],
            height_m: 0.2,
            point_count: 100,
            mean_rgb: None,
            age_frames: 1,
            points: Default::default(),
            pixels: Default::default(),
        }
    }

    fn scene(frame_sequence: u64, height_m: f64, objects: Vec<PerceivedObject>) -> SceneObjects {
        SceneObjects {
            frame_sequence,
            stamp_s: 0.0,
            t_map_base: Pose2::default(),
            plane: Some(SupportPlane {
                normal: [0.0, 0.0, 1.0],
                height_m,
                inliers: 1000,
                hull: Vec::new(),
            }),
            objects,
            other_points: Default::default(),
            note: None,
            timings: Default::default(),
            dropped_frames: 0,
        }
    }

    /// Answers each frame with a fixed scene (a test double standing for the pipeline).
    struct Fixed(SceneObjects);

    impl Perceive for Fixed {
        fn perceive(&mut self, frame: &DepthFrame) -> Result<SceneObjects, String> {
            if frame.sequence == 9 {
                return Err("all depth invalid".to_owned());
            }
            Ok(self.0.clone())
        }
    }

    #[test]
    fn frames_are_matched_by_sequence_and_compared() {
        let recorded = [
            scene(
                3,
                0.75,
                vec![object(0, [0.6, 0.0, 0.85]), object(1, [0.6, 0.2, 0.85])],
            ),
            scene(9, 0.75, vec![]),
        ];
        let now = scene(
            3,
            0.752,
            vec![object(7, [0.6, 0.2, 0.851]), object(8, [0.603, 0.0, 0.85])],
        );
        let mut frames: Vec<DepthFrame> = [3u64, 5, 9]
            .iter()
            .map(|s| {
                let mut f = DepthFrame::from_depth_mm(
                    2,
                    1,
                    &[0, 0],
                    Intrinsics::kinect(2, 1),
                    Pose::IDENTITY,
                );
                f.sequence = *s;
                f
            })
            .collect();
        frames.sort_by_key(|f| f.sequence);
        let results = compare_all(&mut Fixed(now), frames.iter(), recorded.iter());
        assert_eq!(results.len(), 2, "frame 5 has no recorded scene");
        let first = results[0].as_ref().unwrap();
        assert_eq!((first.frame, first.recorded, first.perceived), (3, 2, 2));
        assert!((first.plane_height_diff_m.unwrap() - 0.002).abs() < 1e-9);
        assert!((first.max_centroid_diff_m.unwrap() - 0.003).abs() < 1e-9);
        assert_eq!(
            results[1].as_ref().unwrap_err(),
            "frame 9: all depth invalid"
        );
    }
}
