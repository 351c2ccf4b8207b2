//! `mantis replay --perception`: perceive the recorded depth frames again and compare the
//! objects with those recorded for the same frame.
//!
//! A recorded scene names its frame by sequence number. The frame is in the recording on
//! `perception/input` when a fresh query triggered it (with the query's support band,
//! excluded boxes and region; perceived as measured) or on `robot/camera/depth` when the
//! service perceived the camera stream (perceived as tracked). Scenes are perceived again in
//! recording order by one [`Perceiver`], pipeline and tracker as the service ran them, so the
//! track ids and the smoothing follow the same history.
//!
//! Objects are paired by nearest centroid (closest pairs first, each object once); a frame
//! differs when its object count differs or a pair is further apart than
//! [`TOLERANCE_M`] in centroid or size.

use std::collections::BTreeMap;
use std::process::ExitCode;

use interfaces::{DepthFrame, PerceivedObject, PerceptionInput, SceneObjects};
use perception::{Perceiver, Tracking};

/// Centroid and size differences up to this are agreement, metres.
pub const TOLERANCE_M: f64 = 0.005;

/// Perceives one recorded frame into the objects on its support plane.
pub trait Perceive {
    /// The scene of `input`'s frame with its settings.
    fn perceive(&mut self, input: &PerceptionInput, tracking: Tracking) -> SceneObjects;
}

impl Perceive for Perceiver {
    fn perceive(&mut self, input: &PerceptionInput, tracking: Tracking) -> SceneObjects {
        Perceiver::perceive(self, input, tracking)
    }
}

/// A recorded message `compare_all` reads, in recording order.
#[derive(Debug, Clone, Copy)]
pub enum Recorded<'a> {
    /// A frame of the camera stream.
    Frame(&'a DepthFrame),
    /// A frame a fresh query triggered, with the query's settings.
    Input(&'a PerceptionInput),
    /// A scene perception published.
    Scene(&'a SceneObjects),
}

/// How one frame's new scene compares with the recorded one.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameComparison {
    /// The frame's sequence number.
    pub frame: u64,
    /// How the frame reached perception (and how it was perceived again).
    pub tracking: Tracking,
    /// Objects recorded for the frame.
    pub recorded: usize,
    /// Objects perceived now.
    pub perceived: usize,
    /// Difference of the support plane heights, metres (`None` when either has no plane).
    pub plane_height_diff_m: Option<f64>,
    /// Largest centroid distance of a pair of objects, metres (`None`: no pair).
    pub max_centroid_diff_m: Option<f64>,
    /// Largest difference of a pair's box sizes (extents sorted, then compared), metres.
    pub max_size_diff_m: Option<f64>,
    /// The recorded scene's note, when it had one (why it has no objects, say).
    pub recorded_note: Option<String>,
}

impl FrameComparison {
    /// True when the object counts agree and every pair agrees within [`TOLERANCE_M`].
    pub fn agrees(&self) -> bool {
        self.recorded == self.perceived
            && self.max_centroid_diff_m.is_none_or(|d| d <= TOLERANCE_M)
            && self.max_size_diff_m.is_none_or(|d| d <= TOLERANCE_M)
    }
}

fn distance_m(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn size_diff_m(a: &PerceivedObject, b: &PerceivedObject) -> f64 {
    let sorted = |o: &PerceivedObject| {
        let mut e = o.extents_m;
        e.sort_by(f64::total_cmp);
        e
    };
    let (ea, eb) = (sorted(a), sorted(b));
    (0..3)
        .map(|k| (ea[k] - eb[k]).abs())
        .chain([(a.height_m - b.height_m).abs()])
        .fold(0.0, f64::max)
}

/// Pairs recorded with new objects, closest centroids first, each object at most once:
/// `(recorded index, new index, centroid distance)`.
fn pairs(recorded: &[PerceivedObject], perceived: &[PerceivedObject]) -> Vec<(usize, usize, f64)> {
    let mut all: Vec<(usize, usize, f64)> = recorded
        .iter()
        .enumerate()
        .flat_map(|(i, r)| {
            perceived
                .iter()
                .enumerate()
                .map(move |(j, p)| (i, j, distance_m(r.centroid_m, p.centroid_m)))
        })
        .collect();
    all.sort_by(|a, b| a.2.total_cmp(&b.2));
    let (mut used_r, mut used_p) = (vec![false; recorded.len()], vec![false; perceived.len()]);
    all.into_iter()
        .filter(|&(i, j, _)| {
            let free = !used_r[i] && !used_p[j];
            if free {
                used_r[i] = true;
                used_p[j] = true;
            }
            free
        })
        .collect()
}

/// Compares a recorded scene with a new one of the same frame.
pub fn compare(
    recorded: &SceneObjects,
    perceived: &SceneObjects,
    tracking: Tracking,
) -> FrameComparison {
    let plane_height_diff_m = match (&recorded.plane, &perceived.plane) {
        (Some(a), Some(b)) => Some((a.height_m - b.height_m).abs()),
        _ => None,
    };
    let paired = pairs(&recorded.objects, &perceived.objects);
    let max_centroid_diff_m = paired.iter().map(|p| p.2).max_by(f64::total_cmp);
    let max_size_diff_m = paired
        .iter()
        .map(|&(i, j, _)| size_diff_m(&recorded.objects[i], &perceived.objects[j]))
        .max_by(f64::total_cmp);
    FrameComparison {
        frame: recorded.frame_sequence,
        tracking,
        recorded: recorded.objects.len(),
        perceived: perceived.objects.len(),
        plane_height_diff_m,
        max_centroid_diff_m,
        max_size_diff_m,
        recorded_note: recorded.note.clone(),
    }
}

/// What `compare_all` found.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Comparisons {
    /// One per recorded scene whose frame is in the recording, in recording order.
    pub frames: Vec<FrameComparison>,
    /// Recorded scenes whose frame is not in the recording.
    pub without_frame: usize,
}

/// Perceives again, in recording order, the frame of every recorded scene whose frame was
/// recorded before it, and compares.
pub fn compare_all<'a>(
    perception: &mut dyn Perceive,
    recorded: impl Iterator<Item = Recorded<'a>>,
) -> Comparisons {
    let mut inputs: BTreeMap<u64, &PerceptionInput> = BTreeMap::new();
    let mut frames: BTreeMap<u64, &DepthFrame> = BTreeMap::new();
    let mut out = Comparisons::default();
    for entry in recorded {
        match entry {
            Recorded::Frame(f) => {
                frames.insert(f.sequence, f);
            }
            Recorded::Input(i) => {
                inputs.insert(i.frame.sequence, i);
            }
            Recorded::Scene(scene) => {
                let sequence = scene.frame_sequence;
                let now = if let Some(input) = inputs.remove(&sequence) {
                    let now = perception.perceive(input, Tracking::Measured);
                    compare(scene, &now, Tracking::Measured)
                } else if let Some(frame) = frames.remove(&sequence) {
                    let input = PerceptionInput {
                        frame: frame.clone(),
                        support: None,
                        exclude: Vec::new(),
                        region: None,
                    };
                    let now = perception.perceive(&input, Tracking::Tracked);
                    compare(scene, &now, Tracking::Tracked)
                } else {
                    out.without_frame += 1;
                    continue;
                };
                out.frames.push(now);
            }
        }
    }
    out
}

fn mm(v: Option<f64>) -> String {
    v.map_or("-".to_owned(), |m| format!("{:.1} mm", m * 1e3))
}

fn largest(values: impl Iterator<Item = Option<f64>>) -> Option<f64> {
    values.flatten().max_by(f64::total_cmp)
}

/// One line per compared frame.
pub fn frame_line(c: &FrameComparison) -> String {
    let how = match c.tracking {
        Tracking::Measured => "fresh query",
        _ => "camera stream",
    };
    let mut line = format!(
        "perception frame {} ({how}): recorded {} objects, now {}; largest centroid diff {}, \
         largest size diff {}, plane height diff {}{}",
        c.frame,
        c.recorded,
        c.perceived,
        mm(c.max_centroid_diff_m),
        mm(c.max_size_diff_m),
        mm(c.plane_height_diff_m),
        if c.agrees() { "" } else { "  DIFFERS" }
    );
    if let Some(note) = &c.recorded_note {
        line.push_str(&format!(" (recorded note: {note})"));
    }
    line
}

/// The summary line.
pub fn summary_line(c: &Comparisons) -> String {
    let differing = c.frames.iter().filter(|f| !f.agrees()).count();
    let mut line = format!(
        "perception: {} frames compared, {differing} differ (object count, or centroid or size \
         beyond {:.0} mm); largest centroid diff {}, largest size diff {}",
        c.frames.len(),
        TOLERANCE_M * 1e3,
        mm(largest(c.frames.iter().map(|f| f.max_centroid_diff_m))),
        mm(largest(c.frames.iter().map(|f| f.max_size_diff_m))),
    );
    if c.without_frame > 0 {
        line.push_str(&format!(
            "; {} recorded scenes have no recorded frame (a recording made before \
             `perception/input` existed, or frames the recorder dropped)",
            c.without_frame
        ));
    }
    line
}

/// Runs the comparison and prints it; exit 1 when a frame differs or none could be compared.
pub fn run<'a>(recorded: impl Iterator<Item = Recorded<'a>>) -> ExitCode {
    // The parameters the service ran with, so a frame perceived again can agree.
    let mut perceiver = Perceiver::new(
        perception::service::ServiceConfig::default_params(),
        Default::default(),
    );
    let results = compare_all(&mut perceiver, recorded);
    for c in &results.frames {
        println!("{}", frame_line(c));
    }
    println!("{}", summary_line(&results));
    let all_agree = results.frames.iter().all(FrameComparison::agrees);
    if results.frames.is_empty() {
        println!("perception: nothing to compare (no recorded scene has its frame recorded)");
    }
    if all_agree && !results.frames.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use interfaces::{Intrinsics, Pose, Pose2, SupportPlane};

    fn object(id: u32, centroid_m: [f64; 3], extents_m: [f64; 3]) -> PerceivedObject {
        PerceivedObject {
            id,
            centroid_m,
            box_center_m: centroid_m,
            extents_m,
            axes: [[1.0, 0.0], [0.0, 1.0]],
            height_m: extents_m[2],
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

    fn frame(sequence: u64) -> DepthFrame {
        let mut f =
            DepthFrame::from_depth_mm(2, 1, &[0, 0], Intrinsics::kinect(2, 1), Pose::IDENTITY);
        f.sequence = sequence;
        f
    }

    /// Answers each frame with a fixed scene and notes how it was asked (a test double
    /// standing for the pipeline).
    struct Fixed(SceneObjects, Vec<(u64, Tracking)>);

    impl Perceive for Fixed {
        fn perceive(&mut self, input: &PerceptionInput, tracking: Tracking) -> SceneObjects {
            self.1.push((input.frame.sequence, tracking));
            let mut s = self.0.clone();
            s.frame_sequence = input.frame.sequence;
            s
        }
    }

    #[test]
    fn scenes_are_matched_to_their_frames_and_compared() {
        let e = [0.1, 0.05, 0.2];
        let recorded = [
            scene(
                3,
                0.75,
                vec![
                    object(0, [0.6, 0.0, 0.85], e),
                    object(1, [0.6, 0.2, 0.85], e),
                ],
            ),
            scene(7, 0.75, vec![object(0, [0.6, 0.0, 0.85], e)]),
            scene(9, 0.75, vec![]),
        ];
        let now = scene(
            0,
            0.752,
            vec![
                object(7, [0.6, 0.2, 0.851], [0.05, 0.1, 0.2]),
                object(8, [0.603, 0.0, 0.85], [0.1, 0.05, 0.21]),
            ],
        );
        let (f3, f5) = (frame(3), frame(5));
        let input7 = PerceptionInput {
            frame: frame(7),
            support: None,
            exclude: vec![],
            region: None,
        };
        let entries = [
            Recorded::Frame(&f3),
            Recorded::Frame(&f5),
            Recorded::Scene(&recorded[0]),
            Recorded::Input(&input7),
            Recorded::Scene(&recorded[1]),
            Recorded::Scene(&recorded[2]),
        ];
        let mut double = Fixed(now, Vec::new());
        let results = compare_all(&mut double, entries.into_iter());
        assert_eq!(
            double.1,
            vec![(3, Tracking::Tracked), (7, Tracking::Measured)],
            "frame 5 has no scene, frame 9 is not recorded"
        );
        assert_eq!(results.without_frame, 1);
        let first = &results.frames[0];
        assert_eq!((first.frame, first.recorded, first.perceived), (3, 2, 2));
        assert!((first.plane_height_diff_m.unwrap() - 0.002).abs() < 1e-9);
        assert!((first.max_centroid_diff_m.unwrap() - 0.003).abs() < 1e-9);
        // Extents compared sorted (the axes may swap), the height as well.
        assert!((first.max_size_diff_m.unwrap() - 0.01).abs() < 1e-9);
        assert!(!first.agrees(), "the height differs by 10 mm");
        let second = &results.frames[1];
        assert_eq!((second.recorded, second.perceived), (1, 2));
        assert!(!second.agrees());
        assert!(summary_line(&results).contains("2 frames compared, 2 differ"));
    }

    #[test]
    fn the_pipeline_perceives_a_recorded_input_as_it_did() {
        // A camera 1 m above a floor looking down at a 20 cm block (the crate's example).
        let t_base_camera = Pose::from_xyz_rpy([0.0, 0.0, 1.0], std::f64::consts::PI, 0.0, 0.0);
        let (w, h) = (80usize, 60usize);
        let depth: Vec<u16> = (0..w * h)
            .map(|i| {
                if (30..50).contains(&(i % w)) && (20..40).contains(&(i / w)) {
                    800
                } else {
                    1000
                }
            })
            .collect();
        let mut frame = DepthFrame::from_depth_mm(
            w as u32,
            h as u32,
            &depth,
            Intrinsics::kinect(80, 60),
            t_base_camera,
        );
        frame.sequence = 4;
        let input = PerceptionInput {
            frame,
            support: Some(interfaces::SupportBand {
                min_height_m: -0.1,
                max_height_m: 0.1,
            }),
            exclude: vec![],
            region: None,
        };
        let mut live = Perceiver::new(Default::default(), Default::default());
        let recorded = live.perceive(&input, Tracking::Measured);
        assert_eq!(recorded.objects.len(), 1, "{recorded:?}");
        let mut again = Perceiver::new(Default::default(), Default::default());
        let results = compare_all(
            &mut again,
            [Recorded::Input(&input), Recorded::Scene(&recorded)].into_iter(),
        );
        let c = &results.frames[0];
        assert!(c.agrees(), "{c:?}");
        assert_eq!(c.max_centroid_diff_m, Some(0.0));
        // Without the query's support band the floor is outside the default band: no plane,
        // no object, and the comparison says so.
        let mut no_band = input.clone();
        no_band.support = None;
        let mut again = Perceiver::new(Default::default(), Default::default());
        let now = again.perceive(&no_band, Tracking::Measured);
        assert!(!compare(&recorded, &now, Tracking::Measured).agrees());
    }
}
