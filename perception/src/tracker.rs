//! A multi-object tracker over the objects of successive frames.
//!
//! Tracks live in the map frame (each frame's objects are moved there with the base pose of
//! that frame), so they stay put while the robot drives. Each frame, detections are associated
//! to tracks greedily by increasing centroid distance, within a gate; an associated track's
//! centroid, box centre and extents are smoothed exponentially. A new detection opens a
//! tentative track, which is born (gets published) after `birth_frames` consecutive hits; a
//! track dies after `death_frames` consecutive misses. Ids are never reused.

use interfaces::Pose2;

/// Tracker parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerParams {
    /// Largest centroid distance between a track and a detection that may be associated, metres.
    pub gate_m: f64,
    /// Weight of a new detection in the smoothed state, in (0, 1]; 1 keeps no history.
    pub smoothing: f64,
    /// Consecutive hits before a track is born.
    pub birth_frames: u32,
    /// Consecutive misses before a track dies.
    pub death_frames: u32,
}

impl Default for TrackerParams {
    fn default() -> Self {
        TrackerParams {
            gate_m: 0.08,
            smoothing: 0.5,
            birth_frames: 2,
            death_frames: 5,
        }
    }
}

/// One object of a frame as the tracker sees it, in the base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    /// Mean of the points, metres.
    pub centroid_m: [f64; 3],
    /// Bounding-box centre, metres.
    pub box_center_m: [f64; 3],
    /// Bounding-box extents, metres.
    pub extents_m: [f64; 3],
}

/// A track's state, in the map frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Track {
    /// Stable id.
    pub id: u32,
    /// Smoothed centroid, map frame, metres.
    pub centroid_map_m: [f64; 3],
    /// Smoothed box centre, map frame, metres.
    pub box_center_map_m: [f64; 3],
    /// Smoothed extents, metres.
    pub extents_m: [f64; 3],
    /// Frames since the track was opened.
    pub age_frames: u32,
    /// Consecutive frames with a detection.
    pub hits: u32,
    /// Consecutive frames without one.
    pub misses: u32,
    /// True once born.
    pub born: bool,
}

/// What the tracker says about one detection of the current frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackedDetection {
    /// The track's id.
    pub id: u32,
    /// Frames since the track was opened.
    pub age_frames: u32,
    /// True when the track is born (publish it).
    pub born: bool,
    /// The smoothed state, moved back into this frame's base frame.
    pub smoothed: Detection,
}

/// Counts since the tracker started.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TrackerCounts {
    /// Tracks born.
    pub births: u64,
    /// Born tracks that died.
    pub deaths: u64,
    /// Tracks alive now (born or tentative).
    pub alive: usize,
}

/// The multi-object tracker.
#[derive(Debug, Clone, Default)]
pub struct Tracker {
    params: TrackerParams,
    tracks: Vec<Track>,
    next_id: u32,
    births: u64,
    deaths: u64,
}

fn to_map(t_map_base: &Pose2, p: [f64; 3]) -> [f64; 3] {
    let (s, c) = t_map_base.yaw_rad.sin_cos();
    [
        t_map_base.x_m + c * p[0] - s * p[1],
        t_map_base.y_m + s * p[0] + c * p[1],
        p[2],
    ]
}

fn to_base(t_map_base: &Pose2, p: [f64; 3]) -> [f64; 3] {
    let (s, c) = t_map_base.yaw_rad.sin_cos();
    let (dx, dy) = (p[0] - t_map_base.x_m, p[1] - t_map_base.y_m);
    [c * dx + s * dy, -s * dx + c * dy, p[2]]
}

fn blend(old: [f64; 3], new: [f64; 3], w: f64) -> [f64; 3] {
    std::array::from_fn(|k| old[k] + w * (new[k] - old[k]))
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

impl Tracker {
    /// A tracker with these parameters.
    pub fn new(params: TrackerParams) -> Self {
        Tracker {
            params,
            ..Self::default()
        }
    }

    /// The live tracks.
    pub fn tracks(&self) -> &[Track] {
        &self.tracks
    }

    /// Births, deaths and live tracks so far.
    pub fn counts(&self) -> TrackerCounts {
        TrackerCounts {
            births: self.births,
            deaths: self.deaths,
            alive: self.tracks.len(),
        }
    }

    /// Greedy association by increasing distance within the gate (ties: lower indices): the
    /// track of each detection, if any.
    fn associate(&self, in_map: &[[f64; 3]]) -> Vec<Option<usize>> {
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for (t, track) in self.tracks.iter().enumerate() {
            for (d, c) in in_map.iter().enumerate() {
                let dist = distance(track.centroid_map_m, *c);
                if dist <= self.params.gate_m {
                    pairs.push((dist, t, d));
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let mut track_of: Vec<Option<usize>> = vec![None; in_map.len()];
        let mut taken = vec![false; self.tracks.len()];
        for (_, t, d) in pairs {
            if !taken[t] && track_of[d].is_none() {
                taken[t] = true;
                track_of[d] = Some(t);
            }
        }
        track_of
    }

    /// Updates the tracks with the detections of one frame taken with the base at `t_map_base`;
    /// returns, per detection, its track.
    pub fn update(
        &mut self,
        detections: &[Detection],
        t_map_base: &Pose2,
    ) -> Vec<TrackedDetection> {
        let in_map: Vec<[f64; 3]> = detections
            .iter()
            .map(|d| to_map(t_map_base, d.centroid_m))
            .collect();
        let mut track_of = self.associate(&in_map);
        let mut matched = vec![false; self.tracks.len()];
        for t in track_of.iter().flatten() {
            matched[*t] = true;
        }
        let w = self.params.smoothing.clamp(1e-3, 1.0);
        for (t, track) in self.tracks.iter_mut().enumerate() {
            track.age_frames += 1;
            if !matched[t] {
                track.hits = 0;
                track.misses += 1;
            }
        }
        for (d, det) in detections.iter().enumerate() {
            match track_of[d] {
                Some(t) => {
                    let track = &mut self.tracks[t];
                    track.centroid_map_m = blend(track.centroid_map_m, in_map[d], w);
                    track.box_center_map_m = blend(
                        track.box_center_map_m,
                        to_map(t_map_base, det.box_center_m),
                        w,
                    );
                    track.extents_m = blend(track.extents_m, det.extents_m, w);
                    track.hits += 1;
                    track.misses = 0;
                }
                None => {
                    self.tracks.push(Track {
                        id: self.next_id,
                        centroid_map_m: in_map[d],
                        box_center_map_m: to_map(t_map_base, det.box_center_m),
                        extents_m: det.extents_m,
                        age_frames: 1,
                        hits: 1,
                        misses: 0,
                        born: false,
                    });
                    self.next_id += 1;
                    track_of[d] = Some(self.tracks.len() - 1);
                }
            }
        }
        for track in &mut self.tracks {
            if !track.born && track.hits >= self.params.birth_frames.max(1) {
                track.born = true;
                self.births += 1;
            }
        }
        let out = self.tracked(&track_of, t_map_base);
        let death = self.params.death_frames.max(1);
        let deaths = self
            .tracks
            .iter()
            .filter(|t| t.misses >= death && t.born)
            .count();
        self.tracks.retain(|t| t.misses < death);
        self.deaths += deaths as u64;
        out
    }

    /// The tracks of the detections (every detection has one after an update), in the base
    /// frame of `t_map_base`.
    fn tracked(&self, track_of: &[Option<usize>], t_map_base: &Pose2) -> Vec<TrackedDetection> {
        track_of
            .iter()
            .filter_map(|t| t.and_then(|t| self.tracks.get(t)))
            .map(|track| TrackedDetection {
                id: track.id,
                age_frames: track.age_frames,
                born: track.born,
                smoothed: Detection {
                    centroid_m: to_base(t_map_base, track.centroid_map_m),
                    box_center_m: to_base(t_map_base, track.box_center_map_m),
                    extents_m: track.extents_m,
                },
            })
            .collect()
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    fn det(x: f64, y: f64) -> Detection {
        Detection {
            centroid_m: [x, y, 0.8],
            box_center_m: [x, y, 0.8],
            extents_m: [0.1, 0.05, 0.2],
        }
    }

    #[test]
    fn ids_are_stable_under_noise_and_order() {
        let mut tracker = Tracker::new(TrackerParams::default());
        let pose = Pose2::default();
        let first = tracker.update(&[det(0.5, 0.0), det(0.8, 0.3)], &pose);
        let (a, b) = (first[0].id, first[1].id);
        assert!(!first[0].born, "born only after two hits");
        for k in 0..10 {
            let jitter = if k % 2 == 0 { 0.01 } else { -0.01 };
            // Detections come in either order.
            let out = tracker.update(&[det(0.8 + jitter, 0.3), det(0.5, jitter)], &pose);
            assert_eq!((out[0].id, out[1].id), (b, a));
            assert!(out[0].born && out[1].born);
        }
        let c = tracker.counts();
        assert_eq!((c.births, c.deaths, c.alive), (2, 0, 2));
    }

    #[test]
    fn smoothing_damps_a_jump_and_the_gate_rejects_a_far_one() {
        let params = TrackerParams {
            birth_frames: 1,
            ..TrackerParams::default()
        };
        let mut tracker = Tracker::new(params);
        let pose = Pose2::default();
        let id = tracker.update(&[det(0.5, 0.0)], &pose)[0].id;
        let out = tracker.update(&[det(0.54, 0.0)], &pose)[0];
        assert_eq!(out.id, id);
        assert!((out.smoothed.centroid_m[0] - 0.52).abs() < 1e-9);
        // 0.3 m away: outside the gate, a new track.
        let out = tracker.update(&[det(0.82, 0.0)], &pose)[0];
        assert_ne!(out.id, id);
    }

    #[test]
    fn tracks_die_after_misses_and_ids_are_not_reused() {
        let mut tracker = Tracker::new(TrackerParams::default());
        let pose = Pose2::default();
        let id = tracker.update(&[det(0.5, 0.0)], &pose)[0].id;
        tracker.update(&[det(0.5, 0.0)], &pose);
        for _ in 0..4 {
            tracker.update(&[], &pose);
            assert_eq!(tracker.counts().alive, 1);
        }
        tracker.update(&[], &pose);
        assert_eq!(
            tracker.counts(),
            TrackerCounts {
                births: 1,
                deaths: 1,
                alive: 0
            }
        );
        let again = tracker.update(&[det(0.5, 0.0)], &pose)[0].id;
        assert_ne!(again, id);
    }

    #[test]
    fn tracks_stay_put_in_the_map_while_the_base_moves() {
        let mut tracker = Tracker::new(TrackerParams::default());
        // The object is at (1, 0) in the map; the base drives forward and turns.
        let mut ids = Vec::new();
        for k in 0..5 {
            let pose = Pose2::new(0.05 * k as f64, 0.0, 0.1 * k as f64);
            let in_base = to_base(&pose, [1.0, 0.0, 0.8]);
            let out = tracker.update(&[det(in_base[0], in_base[1])], &pose)[0];
            ids.push(out.id);
            assert!((out.smoothed.centroid_m[0] - in_base[0]).abs() < 1e-9);
        }
        assert!(ids.iter().all(|&i| i == ids[0]));
    }
}
