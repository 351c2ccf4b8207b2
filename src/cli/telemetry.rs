//! The telemetry of one run as `mantis run` and `mantis exec` attach it: the recording
//! (`--record`), the Foxglove live view (`--foxglove`), the Zenoh monitor publisher (always)
//! and Groot2 (`--groot2`), saying on stderr where each serves and what each lost.

use std::path::Path;
use std::time::Duration;

use executive::{Registry, RunOutcome, Tree};
use interfaces::Keys;
use interfaces::zenoh::Session;
use telemetry::{RecordOptions, Telemetry, TelemetryOptions};

use super::groot2::Groot2Args;

/// Starts the recorder (when `record` or `foxglove_port`), the monitor publisher and the
/// Groot2 server (when `groot2` asks for it; with the node models of `registry`, the one that
/// loaded `tree`) and attaches them to `tree`; says where.
#[allow(clippy::too_many_arguments)]
pub(super) async fn attach(
    program: &str,
    session: &Session,
    keys: &Keys,
    registry: &Registry,
    tree: &mut Tree,
    record: Option<&Path>,
    foxglove_port: Option<u16>,
    groot2: &Groot2Args,
) -> anyhow::Result<Telemetry> {
    let options = TelemetryOptions {
        record: record.map(Path::to_path_buf),
        recording: RecordOptions {
            foxglove_port,
            ..RecordOptions::default()
        },
        groot2: groot2.options(),
        ..TelemetryOptions::default()
    };
    let telemetry = Telemetry::attach(session, keys, tree, registry, options).await?;
    if let Some(path) = record {
        eprintln!("{program}: recording to {}", path.display());
    }
    if let Some(port) = telemetry.foxglove_port() {
        eprintln!("{program}: Foxglove WebSocket on ws://127.0.0.1:{port}");
    }
    if let Some(port) = telemetry.groot2_port() {
        eprintln!(
            "{program}: Groot2 on tcp://{}:{port} (publisher on port {})",
            groot2.groot2_address,
            u32::from(port) + 1
        );
    }
    Ok(telemetry)
}

/// Publishes the outcome, finishes the recording and stops Groot2; every message the monitor
/// or the recorder dropped and every failure is a warning on stderr: the run's result stands.
pub(super) async fn finish(
    program: &str,
    telemetry: Telemetry,
    outcome: &RunOutcome,
    stamp: Duration,
) {
    for warning in telemetry.finish(outcome, stamp).await.warnings() {
        eprintln!("warning: {program}: {warning}");
    }
}
