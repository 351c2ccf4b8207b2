//! Points grouped by their segment label: runs of equal labels in point order, and the
//! counting sort of the point indices by label.
//!
//! Neighbouring points mostly share a label (they are the pixels of one row of one segment),
//! so the per-label passes go run by run: a run's accumulator stays in registers and is
//! written back once, where a point-by-point update of `array[label]` makes every point wait
//! for the store of the one before it.

use std::ops::Range;

/// The runs of equal labels of `labels`, in order: `(label, range of point indices)`.
pub(crate) fn label_runs(labels: &[u32]) -> impl Iterator<Item = (usize, Range<usize>)> + '_ {
    let mut at = 0;
    std::iter::from_fn(move || {
        let &label = labels.get(at)?;
        let start = at;
        at += 1;
        while labels.get(at) == Some(&label) {
            at += 1;
        }
        Some((label as usize, start..at))
    })
}

/// Groups point indices by label (counting sort): label `c` owns
/// `members[starts[c]..starts[c + 1]]`, in increasing index order. `cursor` is scratch.
/// Every label is below `components`.
pub(crate) fn group_by_label(
    labels: &[u32],
    components: usize,
    starts: &mut Vec<u32>,
    members: &mut Vec<u32>,
    cursor: &mut Vec<u32>,
) {
    starts.clear();
    starts.resize(components + 1, 0);
    for (label, run) in label_runs(labels) {
        starts[label + 1] += run.len() as u32;
    }
    for c in 0..components {
        starts[c + 1] += starts[c];
    }
    members.clear();
    members.resize(labels.len(), 0);
    cursor.clear();
    cursor.extend_from_slice(&starts[..components]);
    for (label, run) in label_runs(labels) {
        let at = cursor[label] as usize;
        let len = run.len();
        for (member, k) in members[at..at + len].iter_mut().zip(run) {
            *member = k as u32;
        }
        cursor[label] += len as u32;
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn runs_cover_every_point_once_in_order() {
        let labels = [2, 2, 0, 1, 1, 1, 2, 0, 0];
        let runs: Vec<_> = label_runs(&labels).collect();
        assert_eq!(
            runs,
            vec![(2, 0..2), (0, 2..3), (1, 3..6), (2, 6..7), (0, 7..9)]
        );
        assert_eq!(label_runs(&[]).count(), 0);
    }

    #[test]
    fn grouping_matches_a_point_by_point_counting_sort() {
        let labels: Vec<u32> = (0..500u32).map(|k| (k / 7 + k * k / 13) % 11).collect();
        let (mut starts, mut members, mut cursor) = (Vec::new(), Vec::new(), Vec::new());
        group_by_label(&labels, 11, &mut starts, &mut members, &mut cursor);
        for c in 0..11 {
            let expected: Vec<u32> = (0..labels.len() as u32)
                .filter(|&k| labels[k as usize] == c as u32)
                .collect();
            assert_eq!(
                members[starts[c] as usize..starts[c + 1] as usize],
                expected[..]
            );
        }
        assert_eq!(starts[11] as usize, labels.len());
    }
}
