//! Depth frames into the scene messages the service publishes: the pipeline and the tracker,
//! one frame at a time, as [`service`](crate::service) runs them and as a replay of a
//! recording runs them again.

use interfaces::{PerceptionInput, PointSet, SceneObjects, StageTimings};

use crate::message::{FrameStamp, object_message, scene_message_with};
use crate::pipeline::{Perception, PerceptionParams};
use crate::plane::RegionOfInterest;
use crate::tracker::{Detection, Tracker, TrackerParams};

/// Which objects of a frame a scene reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Tracking {
    /// Born tracks with their smoothed state (the stream).
    Tracked,
    /// Every object as this frame measured it, with its track's id (fresh queries: a skill
    /// acts on what it sees now, not on a history averaged over a move).
    Measured,
}

/// The pipeline and the tracker of one perception service.
///
/// ```
/// use interfaces::{DepthFrame, Intrinsics, PerceptionInput, Pose};
/// use perception::{Perceiver, PerceptionParams, Tracking};
///
/// let frame = DepthFrame::from_depth_mm(4, 3, &[0; 12], Intrinsics::kinect(4, 3), Pose::IDENTITY);
/// let input = PerceptionInput { frame, support: None, exclude: vec![], region: None };
/// let mut perceiver = Perceiver::new(PerceptionParams::default(), Default::default());
/// let scene = perceiver.perceive(&input, Tracking::Measured);
/// assert!(scene.objects.is_empty() && scene.note.is_some()); // no valid depth: a note says so
/// ```
#[derive(Debug)]
pub struct Perceiver {
    perception: Perception,
    tracker: Tracker,
}

impl Perceiver {
    /// A pipeline with `params` and a tracker with `tracker`, with no tracks yet.
    pub fn new(params: PerceptionParams, tracker: TrackerParams) -> Self {
        Perceiver {
            perception: Perception::new(params),
            tracker: Tracker::new(tracker),
        }
    }

    /// Perceives `input`'s frame with its settings (support band, excluded boxes, region),
    /// updates the tracks and returns the scene with points; a frame that cannot be perceived
    /// yields a scene whose `note` says why. `dropped_frames` is left 0 for the caller.
    pub fn perceive(&mut self, input: &PerceptionInput, tracking: Tracking) -> SceneObjects {
        let Perceiver {
            perception,
            tracker,
        } = self;
        let frame = &input.frame;
        let configured = perception.params().roi_posed;
        if let Some(band) = input.support {
            perception.set_roi_posed(RegionOfInterest {
                min_height_m: band.min_height_m as f32,
                max_height_m: band.max_height_m as f32,
                ..configured
            });
        }
        perception.set_excluded(input.exclude.clone());
        perception.set_region(input.region);
        let perceived = perception.perceive_frame(frame);
        perception.set_roi_posed(configured);
        perception.set_excluded(Vec::new());
        perception.set_region(None);
        match perceived {
            Ok((scene, _cloud)) => {
                let detections: Vec<Detection> = scene
                    .objects
                    .iter()
                    .map(|o| Detection {
                        centroid_m: o.centroid_m,
                        box_center_m: o.box_center_m,
                        extents_m: o.extents_m,
                    })
                    .collect();
                let tracked = tracker.update(&detections, &frame.t_map_base);
                let objects = scene
                    .objects
                    .iter()
                    .zip(&tracked)
                    .filter(|(_, t)| t.born || tracking == Tracking::Measured)
                    .map(|(o, t)| {
                        let mut m = object_message(o, t.id, t.age_frames, true);
                        if tracking == Tracking::Tracked {
                            m.centroid_m = t.smoothed.centroid_m;
                            m.box_center_m = t.smoothed.box_center_m;
                            m.extents_m = t.smoothed.extents_m;
                        }
                        m
                    })
                    .collect();
                let stamp = FrameStamp {
                    sequence: frame.sequence,
                    stamp_s: frame.stamp_s,
                    t_map_base: frame.t_map_base,
                };
                scene_message_with(&scene, stamp, objects, true)
            }
            Err(e) => {
                let mut message = note_scene(e.to_string(), 0);
                message.frame_sequence = frame.sequence;
                message.stamp_s = frame.stamp_s;
                message
            }
        }
    }
}

/// A scene with no plane and no objects whose `note` says why.
pub(crate) fn note_scene(note: String, dropped: u64) -> SceneObjects {
    SceneObjects {
        frame_sequence: 0,
        stamp_s: 0.0,
        t_map_base: Default::default(),
        plane: None,
        objects: Vec::new(),
        other_points: PointSet::default(),
        note: Some(note),
        timings: StageTimings::default(),
        dropped_frames: dropped,
    }
}
