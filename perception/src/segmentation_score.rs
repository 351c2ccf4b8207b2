//! Scores a segmentation against per-pixel ground truth (labelled clouds such as mOSD: object id
//! = label / 10, ids 0 and below [`FIRST_OBJECT_LABEL`] / 10 are the support or no data).
//!
//! Every ground-truth object is the set of its *valid* pixels (holes carry no point a segment
//! could contain). Its best segment is the one of highest intersection over union (pixels); the
//! object is *matched* when that IoU is at least [`MATCH_IOU`]. An object is *over*-segmented
//! when two or more segments each cover at least [`COVER_FRACTION`] of it; a segment is an
//! *under*-segmentation when it covers at least that fraction of two or more objects.

/// Smallest label of an object pixel (labels 0–9: no data and the support, 10–19 unused).
pub const FIRST_OBJECT_LABEL: u32 = 20;
/// IoU at which a ground-truth object counts as matched.
pub const MATCH_IOU: f64 = 0.5;
/// Fraction of an object a segment must cover to count for over- and under-segmentation.
pub const COVER_FRACTION: f64 = 0.2;

/// The score of one segmented scene.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SegmentationScore {
    /// Ground-truth object ids (label / 10) in increasing order, with their best IoU.
    pub best_iou: Vec<(u32, f64)>,
    /// Number of segments scored.
    pub segments: usize,
    /// Objects whose best IoU is at least `MATCH_IOU` (0.5).
    pub matched: usize,
    /// Objects split over two or more segments that each cover ≥ `COVER_FRACTION` (0.2) of them.
    pub over: usize,
    /// Segments that cover ≥ `COVER_FRACTION` (0.2) of two or more objects.
    pub under: usize,
}

impl SegmentationScore {
    /// Number of ground-truth objects.
    pub fn gt_objects(&self) -> usize {
        self.best_iou.len()
    }

    /// Mean of the objects' best IoU; 0 without objects.
    pub fn mean_best_iou(&self) -> f64 {
        if self.best_iou.is_empty() {
            return 0.0;
        }
        self.best_iou.iter().map(|(_, v)| v).sum::<f64>() / self.best_iou.len() as f64
    }
}

/// Scores `segments` (row-major pixel indices, one slice per segment) against `labels` (one per
/// pixel); `valid[i]` says whether pixel `i` holds a point. Pixel indices outside the image
/// count towards their segment's size but match no object.
pub fn score_segmentation(
    labels: &[u32],
    valid: &[bool],
    segments: &[&[u32]],
) -> SegmentationScore {
    // Dense object index per pixel (u32::MAX: no object).
    let mut ids: Vec<u32> = labels
        .iter()
        .zip(valid)
        .filter(|&(&l, &v)| v && l >= FIRST_OBJECT_LABEL)
        .map(|(&l, _)| l / 10)
        .collect();
    ids.sort_unstable();
    ids.dedup();
    let mut truth_size = vec![0usize; ids.len()];
    let object_of = |i: usize| -> Option<usize> {
        let (&l, &v) = (labels.get(i)?, valid.get(i)?);
        if !v || l < FIRST_OBJECT_LABEL {
            return None;
        }
        ids.binary_search(&(l / 10)).ok()
    };
    for i in 0..labels.len() {
        if let Some(o) = object_of(i) {
            truth_size[o] += 1;
        }
    }
    // Intersections, segment-major.
    let n = ids.len();
    let mut inter = vec![0usize; segments.len() * n];
    for (s, pixels) in segments.iter().enumerate() {
        for &p in pixels.iter() {
            if let Some(o) = object_of(p as usize) {
                inter[s * n + o] += 1;
            }
        }
    }
    let covers =
        |s: usize, o: usize| inter[s * n + o] as f64 >= COVER_FRACTION * truth_size[o] as f64;
    let mut score = SegmentationScore {
        segments: segments.len(),
        ..SegmentationScore::default()
    };
    for (o, &id) in ids.iter().enumerate() {
        let best = (0..segments.len())
            .map(|s| {
                let i = inter[s * n + o];
                let union = truth_size[o] + segments[s].len() - i;
                if union == 0 {
                    0.0
                } else {
                    i as f64 / union as f64
                }
            })
            .fold(0.0f64, f64::max);
        score.best_iou.push((id, best));
        if best >= MATCH_IOU {
            score.matched += 1;
        }
        if (0..segments.len())
            .filter(|&s| inter[s * n + o] > 0 && covers(s, o))
            .count()
            >= 2
        {
            score.over += 1;
        }
    }
    score.under = (0..segments.len())
        .filter(|&s| {
            (0..n)
                .filter(|&o| inter[s * n + o] > 0 && covers(s, o))
                .count()
                >= 2
        })
        .count();
    score
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 10-pixel strip: object 2 on pixels 0..4, object 3 on 4..8, table on 8..10.
    fn labels() -> (Vec<u32>, Vec<bool>) {
        let labels = vec![20, 20, 21, 20, 30, 30, 30, 30, 1, 1];
        (labels, vec![true; 10])
    }

    #[test]
    fn a_perfect_segmentation_matches_every_object() {
        let (labels, valid) = labels();
        let score = score_segmentation(&labels, &valid, &[&[0, 1, 2, 3], &[4, 5, 6, 7]]);
        assert_eq!(score.gt_objects(), 2);
        assert_eq!(score.matched, 2);
        assert_eq!((score.over, score.under), (0, 0));
        assert!((score.mean_best_iou() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn one_joined_segment_is_an_under_segmentation() {
        let (labels, valid) = labels();
        let score = score_segmentation(&labels, &valid, &[&[0, 1, 2, 3, 4, 5, 6, 7]]);
        assert_eq!(score.matched, 2);
        assert_eq!(score.under, 1);
        assert!((score.mean_best_iou() - 0.5).abs() < 1e-12);
        // With a table pixel added, the IoU drops below 0.5: no match.
        let score = score_segmentation(&labels, &valid, &[&[0, 1, 2, 3, 4, 5, 6, 7, 8]]);
        assert_eq!(score.matched, 0);
    }

    #[test]
    fn a_split_object_is_an_over_segmentation_and_holes_do_not_count() {
        let (labels, mut valid) = labels();
        valid[3] = false;
        let score = score_segmentation(&labels, &valid, &[&[0], &[1, 2], &[4, 5, 6, 7]]);
        // Object 2 has 3 valid pixels; segment {1, 2} covers 2/3 (IoU 0.667), {0} 1/3.
        assert_eq!(score.over, 1);
        assert_eq!(score.matched, 2);
        assert!((score.best_iou[0].1 - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(score.under, 0);
    }
}
