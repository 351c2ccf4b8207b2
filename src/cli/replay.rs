//! `mantis replay FILE.mcap [--perception]`: the timeline of a recorded run.
//!
//! Reads the CBOR channels the recorder wrote (one per Zenoh key expression,
//! [`telemetry::Recording`]) and prints, in
//! recording order, the tree's structure, every node transition, every service call with its
//! latency and the outcome, then a summary. A file whose recording process was killed has no
//! summary section: it is read up to its last complete chunk and the replay says so.
//! `--perception` runs perception again on every recorded depth frame that has a recorded
//! scene and compares the result with the objects recorded for that frame ([`compare`]).
//!
//! A ROS 2 bag (an MCAP file of CDR messages, as `ros2 bag record -s mcap` writes) is listed
//! instead: its topics with their types and message counts, and with `--topic` the objects
//! perception finds in every frame of that depth topic ([`run_ros2_bag`]).
//!
//! Exit codes: 0 the file was read (even if it ends early) and, with `--perception`, every
//! frame agrees; 1 with `--perception`, a frame differs or none could be compared; 2 the file
//! cannot be read at all or is not an MCAP file.

mod compare;

use super::ros2_bag::{FrameSelection, Ros2Bag};

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use interfaces::topics::Published;
use interfaces::{NodeStatus, NodeTransition};
use perception::{Orientation, Perception, PerceptionParams};
use telemetry::Recording;

/// Arguments of `mantis replay`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The recording (written by `--record` on `mantis exec` or `mantis run`).
    pub file: PathBuf,
    /// Run perception again on the recorded depth frames and compare with the recorded objects.
    #[arg(long)]
    pub perception: bool,
    /// In a ROS 2 bag: perceive every frame of this depth topic (sensor_msgs/msg/Image or
    /// PointCloud2) and print the objects of each.
    #[arg(long, value_name = "TOPIC")]
    pub topic: Option<String>,
    /// In a ROS 2 bag, with an image --topic: its camera info topic (default: camera_info
    /// beside it, else the bag's only one).
    #[arg(long, value_name = "TOPIC", requires = "topic")]
    pub camera_info: Option<String>,
}

fn describe_transition(t: &NodeTransition) -> String {
    let mut line = format!("{}: {} -> {}", t.path, t.previous, t.status);
    if let Some(reason) = &t.reason {
        line.push_str(&format!(" ({reason})"));
    }
    line
}

/// Prints the timeline; times are seconds since the first recorded message.
fn print_timeline(r: &Recording) {
    let start = r.entries.first().map_or(0, |(t, _)| *t);
    println!("{:>9}  {:>9}  event", "t_s", "tree_s");
    for (log_time, entry) in &r.entries {
        let t_s = log_time.saturating_sub(start) as f64 / 1e9;
        let (tree_s, text) = match entry {
            Published::ExecutiveStructure(s) => (
                None,
                format!("structure {} ({} nodes)", s.tree_id, s.nodes.len()),
            ),
            Published::ExecutiveStatus(t) => (Some(t.stamp_s), describe_transition(t)),
            Published::ExecutiveCalls(c) => (
                None,
                format!(
                    "call {} {:.1} ms {}",
                    c.key,
                    c.latency_ms,
                    c.error.as_deref().unwrap_or("ok")
                ),
            ),
            Published::ExecutiveOutcome(o) => (
                Some(o.stamp_s),
                match &o.reason {
                    Some(reason) => format!("outcome {}: {reason}", o.status),
                    None => format!("outcome {}", o.status),
                },
            ),
            _ => continue,
        };
        let tree = tree_s.map_or("-".to_owned(), |s| format!("{s:.3}"));
        println!("{t_s:>9.3}  {tree:>9}  {text}");
    }
}

fn print_summary(r: &Recording) {
    let mut transitions = 0u64;
    let mut failures = 0u64;
    let mut frames = 0u64;
    let mut inputs = 0u64;
    let mut scenes = 0u64;
    let mut calls: BTreeMap<&str, (u64, f64, f64, u64)> = BTreeMap::new();
    let mut outcome = None;
    for (_, e) in &r.entries {
        match e {
            Published::ExecutiveStatus(t) => {
                transitions += 1;
                failures += u64::from(t.status == NodeStatus::Failure);
            }
            Published::ExecutiveCalls(c) => {
                let s = calls.entry(&c.key).or_insert((0, 0.0, 0.0, 0));
                s.0 += 1;
                s.1 += c.latency_ms;
                s.2 = s.2.max(c.latency_ms);
                s.3 += u64::from(!c.ok());
            }
            Published::ExecutiveOutcome(o) => outcome = Some(o),
            Published::CameraDepth(_) => frames += 1,
            Published::PerceptionInput(_) => inputs += 1,
            Published::PerceptionObjects(_) => scenes += 1,
            _ => {}
        }
    }
    println!(
        "summary: {} messages on {} channels; {transitions} transitions ({failures} to FAILURE), \
         {frames} depth frames, {inputs} triggered frames, {scenes} scenes",
        r.messages,
        r.channels.len()
    );
    for (key, (n, total, max, errors)) in &calls {
        println!(
            "calls {key}: {n}, mean {:.1} ms, max {max:.1} ms, {errors} failed",
            total / *n as f64
        );
    }
    match outcome {
        Some(o) => println!(
            "outcome: {}{} ({} monitoring messages dropped)",
            o.status,
            o.reason
                .as_ref()
                .map_or(String::new(), |r| format!(": {r}")),
            o.dropped_messages
        ),
        None => println!("outcome: none recorded (the run did not finish while recording)"),
    }
    for u in &r.undecodable {
        println!("undecodable: {u}");
    }
    if let Some(e) = &r.ended_early {
        println!(
            "note: the file ends early ({e}); it was read up to its last complete chunk \
             (the recording process was probably killed)"
        );
    }
}

/// Runs `mantis replay`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let bytes = std::fs::read(&args.file)
        .with_context(|| format!("cannot read {}", args.file.display()))?;
    if Ros2Bag::holds_ros2_messages(&bytes) {
        anyhow::ensure!(
            !args.perception,
            "{} is a ROS 2 bag: --perception compares a mantis recording's scenes; give \
             --topic DEPTH_TOPIC to perceive a topic's frames",
            args.file.display()
        );
        return run_ros2_bag(&args, Ros2Bag::from_bytes(&args.file, bytes)?);
    }
    anyhow::ensure!(
        args.topic.is_none(),
        "{}: --topic reads a ROS 2 bag; this file has no CDR channel (a mantis recording?)",
        args.file.display()
    );
    let recording =
        Recording::read(&bytes).map_err(|e| anyhow::anyhow!("{} {e}", args.file.display()))?;
    print_timeline(&recording);
    print_summary(&recording);
    if args.perception {
        let recorded = recording.entries.iter().filter_map(|(_, e)| match e {
            Published::CameraDepth(f) => Some(compare::Recorded::Frame(f)),
            Published::PerceptionInput(i) => Some(compare::Recorded::Input(i)),
            Published::PerceptionObjects(s) => Some(compare::Recorded::Scene(s)),
            _ => None,
        });
        return Ok(compare::run(recorded));
    }
    Ok(ExitCode::SUCCESS)
}

/// Lists a ROS 2 bag's topics and, with `--topic`, prints the objects of every frame of it.
pub fn run_ros2_bag(args: &Args, bag: Ros2Bag) -> anyhow::Result<ExitCode> {
    println!("ROS 2 bag {}", args.file.display());
    println!("{:<40}  {:<36}  messages", "topic", "type");
    for t in bag.topics() {
        println!("{:<40}  {:<36}  {}", t.name, t.type_name, t.messages);
    }
    let Some(topic) = &args.topic else {
        return Ok(ExitCode::SUCCESS);
    };
    let mut perception = Perception::new(PerceptionParams::default());
    let (mut frames, mut objects, mut without_plane) = (0usize, 0usize, 0usize);
    println!(
        "{:>9}  {:>5}  objects (box centre and extents, metres, estimated base frame)",
        "t_s", "frame"
    );
    bag.for_each_frame(
        topic,
        args.camera_info.as_deref(),
        FrameSelection::All,
        |frame| {
            let scene = perception.perceive(&frame.cloud, Orientation::Estimate);
            frames += 1;
            objects += scene.objects.len();
            without_plane += usize::from(scene.support.is_none());
            let listed: Vec<String> = scene
                .objects
                .iter()
                .map(|o| {
                    format!(
                        "[{:.3}, {:.3}, {:.3}] {:.3}x{:.3}x{:.3}",
                        o.box_center_m[0],
                        o.box_center_m[1],
                        o.box_center_m[2],
                        o.extents_m[0],
                        o.extents_m[1],
                        o.extents_m[2]
                    )
                })
                .collect();
            let note = scene
                .note
                .as_deref()
                .map_or(String::new(), |n| format!(" ({n})"));
            println!(
                "{:>9.3}  {:>5}  {}{}{note}",
                frame.log_time_s,
                frame.index,
                scene.objects.len(),
                if listed.is_empty() {
                    String::new()
                } else {
                    format!(": {}", listed.join("; "))
                }
            );
            Ok(())
        },
    )?;
    println!(
        "summary: {frames} frames of {topic}, {objects} objects, {without_plane} frames without a support plane"
    );
    Ok(ExitCode::SUCCESS)
}
