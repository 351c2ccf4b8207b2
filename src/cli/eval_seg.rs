//! `mantis eval-seg PATH...`: scores perception's segmentation on labelled organized PCD files
//! (a `label` field: object id = label / 10, labels 0–9 the support or no data), per scene and
//! in total, as text or as one JSON object: `{"scenes": [{"file", "gt_objects", "segments",
//! "matched", "mean_best_iou", "best_iou": [{"object", "iou"}], "over", "under", "ms", "note"}],
//! "total": {"scenes", "gt_objects", "segments", "matched", "mean_best_iou", "over", "under",
//! "ms_mean", "ms_median"}}` (`matched`: objects whose best segment has IoU ≥ 0.5 in pixels;
//! `over`: objects split over two or more segments each covering ≥ 20 % of them; `under`:
//! segments covering ≥ 20 % of two or more objects; `ms`: normals to objects).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use perception::{
    Orientation, Perception, PerceptionParams, SegmentationMethod, SegmentationScore, read_pcd,
    score_segmentation,
};
use serde::Serialize;

use super::rounding::round;

/// Arguments of `mantis eval-seg`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Labelled PCD files, or folders whose `.pcd` files are all scored (in natural order:
    /// learn2 before learn10).
    #[arg(required = true)]
    pub paths: Vec<PathBuf>,
    /// Print one JSON object instead of text: `scenes` (per file) and `total`; every field and
    /// unit in docs/eval-seg.md.
    #[arg(long)]
    pub json: bool,
    /// Segmentation method (default: the pipeline's default, organized).
    #[arg(long, value_name = "organized|euclidean", value_parser = super::perceive::parse_segmentation)]
    pub segmentation: Option<SegmentationMethod>,
    /// Keep every N-th pixel of every N-th row before perceiving (4: 640x480 → 160x120).
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=16))]
    pub subsample: u32,
}

/// One scored scene.
#[derive(Debug)]
struct SceneResult {
    file: String,
    score: SegmentationScore,
    ms: f64,
    note: Option<String>,
}

/// The files `paths` name: files as given, folders' `.pcd` files in natural order.
fn collect_files(paths: &[PathBuf]) -> anyhow::Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for path in paths {
        if path.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(path)
                .with_context(|| format!("{}: cannot list the folder", path.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("pcd")))
                .collect();
            found.sort_by_key(|p| natural_key(p));
            anyhow::ensure!(
                !found.is_empty(),
                "{}: no .pcd files in the folder",
                path.display()
            );
            files.extend(found);
        } else {
            files.push(path.clone());
        }
    }
    Ok(files)
}

/// Sort key that orders `learn2` before `learn10`: the name with its digit runs as numbers.
fn natural_key(path: &Path) -> Vec<(String, u64)> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut key = Vec::new();
    let mut text = String::new();
    let mut digits = String::new();
    for ch in name.chars() {
        if ch.is_ascii_digit() {
            digits.push(ch);
        } else {
            if !digits.is_empty() {
                key.push((
                    std::mem::take(&mut text),
                    digits.parse().unwrap_or(u64::MAX),
                ));
                digits.clear();
            }
            text.push(ch);
        }
    }
    key.push((text, digits.parse().unwrap_or(0)));
    key
}

fn score_file(
    file: &Path,
    args: &Args,
    perception: &mut Perception,
) -> anyhow::Result<SceneResult> {
    let mut cloud = read_pcd(file)?;
    if args.subsample > 1 {
        cloud = cloud.subsample(args.subsample as usize)?;
    }
    let Some(labels) = cloud.labels() else {
        anyhow::bail!(
            "{}: no `label` field; eval-seg needs per-pixel ground truth (object id = label / 10)",
            file.display()
        );
    };
    let scene = perception.perceive(&cloud, Orientation::Estimate);
    let valid: Vec<bool> = cloud.z().iter().map(|z| !z.is_nan()).collect();
    let segments: Vec<&[u32]> = scene.objects.iter().map(|o| o.pixels.as_slice()).collect();
    let score = score_segmentation(labels, &valid, &segments);
    Ok(SceneResult {
        file: file.file_name().map_or_else(
            || file.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        ),
        score,
        ms: scene.timings.total_ms,
        note: scene.note,
    })
}

/// `mantis eval-seg --json`: every scene's score and the totals (fields in docs/eval-seg.md).
#[derive(Debug, Serialize)]
struct EvalSegOutput<'a> {
    scenes: Vec<SceneOutput<'a>>,
    total: TotalOutput,
}

/// One scene's score.
#[derive(Debug, Serialize)]
struct SceneOutput<'a> {
    file: &'a str,
    gt_objects: usize,
    segments: usize,
    matched: usize,
    mean_best_iou: f64,
    best_iou: Vec<ObjectIou>,
    over: usize,
    under: usize,
    ms: f64,
    note: Option<&'a str>,
}

/// A ground-truth object's best IoU.
#[derive(Debug, Serialize)]
struct ObjectIou {
    object: u32,
    iou: f64,
}

/// Totals over the scenes.
#[derive(Debug, Serialize)]
struct TotalOutput {
    scenes: usize,
    gt_objects: usize,
    segments: usize,
    matched: usize,
    mean_best_iou: f64,
    over: usize,
    under: usize,
    ms_mean: f64,
    ms_median: f64,
}

/// Totals over scenes: objects, segments, matched, mean best IoU over all objects, over,
/// under, mean ms per frame.
fn totals(results: &[SceneResult]) -> TotalOutput {
    let objects: usize = results.iter().map(|r| r.score.gt_objects()).sum();
    let iou_sum: f64 = results
        .iter()
        .flat_map(|r| r.score.best_iou.iter().map(|(_, v)| v))
        .sum();
    let mut ms: Vec<f64> = results.iter().map(|r| r.ms).collect();
    ms.sort_by(f64::total_cmp);
    TotalOutput {
        scenes: results.len(),
        gt_objects: objects,
        segments: results.iter().map(|r| r.score.segments).sum(),
        matched: results.iter().map(|r| r.score.matched).sum(),
        mean_best_iou: round(
            if objects == 0 {
                0.0
            } else {
                iou_sum / objects as f64
            },
            4,
        ),
        over: results.iter().map(|r| r.score.over).sum(),
        under: results.iter().map(|r| r.score.under).sum(),
        ms_mean: round(ms.iter().sum::<f64>() / ms.len().max(1) as f64, 3),
        ms_median: round(ms.get(ms.len() / 2).copied().unwrap_or(0.0), 3),
    }
}

fn scene_output(r: &SceneResult) -> SceneOutput<'_> {
    SceneOutput {
        file: &r.file,
        gt_objects: r.score.gt_objects(),
        segments: r.score.segments,
        matched: r.score.matched,
        mean_best_iou: round(r.score.mean_best_iou(), 4),
        best_iou: r
            .score
            .best_iou
            .iter()
            .map(|(id, v)| ObjectIou {
                object: *id,
                iou: round(*v, 4),
            })
            .collect(),
        over: r.score.over,
        under: r.score.under,
        ms: round(r.ms, 3),
        note: r.note.as_deref(),
    }
}

fn print_text(results: &[SceneResult], total: &TotalOutput) {
    println!(
        "{:<24} {:>7} {:>8} {:>7} {:>9} {:>4} {:>5} {:>8}",
        "scene", "objects", "segments", "matched", "mean IoU", "over", "under", "ms"
    );
    for r in results {
        println!(
            "{:<24} {:>7} {:>8} {:>7} {:>9.3} {:>4} {:>5} {:>8.2}",
            r.file,
            r.score.gt_objects(),
            r.score.segments,
            r.score.matched,
            r.score.mean_best_iou(),
            r.score.over,
            r.score.under,
            r.ms
        );
    }
    println!(
        "total: {} scenes, {} objects, {} segments, {} matched (IoU >= 0.5), mean best IoU {:.4}, over {}, under {}, {:.3} ms per frame (median)",
        total.scenes,
        total.gt_objects,
        total.segments,
        total.matched,
        total.mean_best_iou,
        total.over,
        total.under,
        total.ms_median
    );
}

/// Runs `mantis eval-seg`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let files = collect_files(&args.paths)?;
    let mut params = PerceptionParams::default();
    if let Some(method) = args.segmentation {
        params.segmentation = method;
    }
    let mut perception = Perception::new(params);
    let results = files
        .iter()
        .map(|f| score_file(f, &args, &mut perception))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let total = totals(&results);
    if args.json {
        let output = EvalSegOutput {
            scenes: results.iter().map(scene_output).collect(),
            total,
        };
        println!("{}", serde_json::to_string(&output)?);
    } else {
        print_text(&results, &total);
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn natural_order_puts_learn2_before_learn10() {
        let mut v: Vec<PathBuf> = ["learn10.pcd", "learn2.pcd", "learn1.pcd"]
            .iter()
            .map(PathBuf::from)
            .collect();
        v.sort_by_key(|p| natural_key(p));
        assert_eq!(
            v,
            ["learn1.pcd", "learn2.pcd", "learn10.pcd"]
                .iter()
                .map(PathBuf::from)
                .collect::<Vec<_>>()
        );
    }
}
