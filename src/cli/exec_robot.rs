//! What `mantis exec` needs to run a tree of skills against a robot in other processes: a
//! Zenoh session, the skills' resources (a [`RobotLink`] and a [`GraspLog`]), the clock the
//! tree counts its time on (the robot's, [`RobotClock`], or the wall's), and the
//! [`Heartbeats`] the robot driver's watchdog follows while the tree commands the robot.
//!
//! A tree without skills (or whose skills are all substituted by test nodes) needs none of it
//! and runs offline, as before.

use std::fmt::Write as _;
use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use executive::{Resources, Substitution, SubstitutionRules, Tree, TreeOptions};
use interfaces::Keys;
use interfaces::zenoh::Session;
use serde::Serialize;
use skills::{GraspLog, Heartbeats, RobotClock, RobotLink, Timeouts};

/// Which clock a tree's Timeout, Delay, Sleep and skills count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ClockChoice {
    /// The robot's when the tree uses skills and the robot answers, the wall's otherwise.
    Auto,
    /// The robot's published clock (simulated time against `mantis sim`); the robot must answer.
    Robot,
    /// Wall time from the start of `mantis exec`.
    Wall,
}

/// A grasp attempt of `ExecuteGrasp` in `mantis exec --json` (fields in
/// docs/json-outputs.md): tree clock, map frame, numbers as measured (not rounded).
#[derive(Debug, Serialize)]
pub struct ExecGraspOutput {
    /// Tree clock, seconds.
    pub stamp_s: f64,
    /// `side` or `top`.
    pub kind: &'static str,
    /// `right` or `left`.
    pub arm: &'static str,
    /// It held the object.
    pub success: bool,
    /// The tree halted it and the robot was stopped.
    pub halted: bool,
    /// Why it failed or where it was halted.
    pub reason: Option<String>,
    /// The grasp position in the map, as the robot believed it, metres.
    pub position_map_m: [f64; 3],
    /// The centre of the object it aimed at, map frame, metres.
    pub target_map_m: [f64; 3],
}

/// The resources a tree of skills runs on (over the caller's Zenoh session).
#[derive(Debug)]
pub struct RobotConnection {
    grasps: GraspLog,
    /// The heartbeats to the driver's watchdog while the tree commands the robot.
    _heartbeats: Option<Heartbeats>,
}

impl RobotConnection {
    /// The grasp attempts of the run (`mantis exec --json`).
    pub fn grasps_output(&self) -> Vec<ExecGraspOutput> {
        self.grasps
            .attempts()
            .into_iter()
            .map(|a| ExecGraspOutput {
                stamp_s: a.stamp_s,
                kind: a.kind.as_str(),
                arm: a.arm.as_str(),
                success: a.success,
                halted: a.halted,
                reason: a.reason,
                position_map_m: a.position_map_m,
                target_map_m: a.target_map_m,
            })
            .collect()
    }

    /// One line per grasp attempt of the run (empty when there was none).
    pub fn grasp_lines(&self) -> String {
        let mut text = String::new();
        for a in self.grasps.attempts() {
            let outcome = match &a.reason {
                None if a.success => "held".to_owned(),
                None => "not held".to_owned(),
                Some(reason) if a.halted => format!("halted: {reason}"),
                Some(reason) => format!("failed: {reason}"),
            };
            let _ = writeln!(
                text,
                "grasp at {:.1} s: {} with the {} arm, {outcome}",
                a.stamp_s, a.kind, a.arm
            );
        }
        text
    }
}

/// Where a tree is loaded from again: its file, and the registry that loaded it (built-ins,
/// skills, remote leaves).
#[derive(Debug, Clone, Copy)]
pub struct TreeSource<'a> {
    /// The registry.
    pub registry: &'a executive::Registry,
    /// The tree file.
    pub path: &'a Path,
}

/// True when a node of `tree` is a skill that runs as itself (not replaced by a test node).
fn uses_skills(tree: &Tree, rules: Option<&SubstitutionRules>) -> bool {
    let mut skills_only = executive::Registry::empty();
    if skills::register(&mut skills_only).is_err() {
        return true;
    }
    tree.nodes().iter().any(|node| {
        let substitute = rules.and_then(|r| r.lookup(&node.path));
        let runs_as_itself = !matches!(substitute, Some(Substitution::Test(_)));
        runs_as_itself && skills_only.model(&node.id).is_some()
    })
}

/// The services besides the robot that the skills of `tree` call (not replaced by test nodes).
fn services_called(tree: &Tree, rules: Option<&SubstitutionRules>) -> skills::ServicesCalled {
    tree.nodes()
        .iter()
        .filter(|node| {
            let substitute = rules.and_then(|r| r.lookup(&node.path));
            !matches!(substitute, Some(Substitution::Test(_)))
        })
        .map(|node| skills::services_called(&node.id))
        .fold(skills::ServicesCalled::default(), |a, b| {
            skills::ServicesCalled {
                perception: a.perception || b.perception,
                planner: a.planner || b.planner,
            }
        })
}

/// Connects `tree` to the robot when it needs to: when it uses skills, or `--clock robot`.
///
/// First waits up to `discovery` for the services the skills call (the robot's state, and
/// perception and the grasp planner when a skill of the tree calls them) to be announced, so the parts of a distributed run may start in any
/// order. Returns the tree to run, rebuilt from `path` with the skills' resources and the chosen
/// clock added to `options`, and the connection to close afterwards; the tree as it was and no
/// connection when it needs neither.
///
/// # Errors
/// `--clock robot` and the robot does not answer, or the file changed while loading.
pub async fn connect(
    clock: ClockChoice,
    session: &Session,
    keys: &Keys,
    tree: Tree,
    source: TreeSource<'_>,
    options: &TreeOptions,
    discovery: Duration,
) -> anyhow::Result<(Tree, Option<RobotConnection>)> {
    let TreeSource { registry, path } = source;
    let from = executive::TreeSource::file(path);
    connect_source(
        clock, session, keys, tree, registry, &from, options, discovery,
    )
    .await
}

/// [`connect`] for a tree from any [`executive::TreeSource`] (a file or XML text).
///
/// # Errors
/// As [`connect`].
#[allow(clippy::too_many_arguments)]
pub async fn connect_source(
    clock: ClockChoice,
    session: &Session,
    keys: &Keys,
    tree: Tree,
    registry: &executive::Registry,
    source: &executive::TreeSource,
    options: &TreeOptions,
    discovery: Duration,
) -> anyhow::Result<(Tree, Option<RobotConnection>)> {
    let skilled = uses_skills(&tree, options.substitutions.as_ref());
    if !skilled && clock != ClockChoice::Robot {
        return Ok((tree, None));
    }
    let mut needed = vec![("the robot", keys.robot_state_query())];
    let called = services_called(&tree, options.substitutions.as_ref());
    if called.perception {
        needed.push(("perception", keys.perception_query()));
    }
    if called.planner {
        needed.push(("the grasp planner", keys.planner_grasp()));
    }
    wait_for_services(session, &needed, discovery).await;
    let link = RobotLink::new(session.clone(), keys.clone(), Timeouts::default());
    let grasps = GraspLog::new();
    let mut options = options
        .clone()
        .with_resources(Resources::new().with(link.clone()).with(grasps.clone()));
    if let Some(clock) = robot_clock(clock, &link).await? {
        options = options.with_clock(clock);
    }
    let tree = registry
        .load_source(source, &options)
        .map_err(|e| anyhow::anyhow!("{e}"))
        .with_context(|| {
            format!(
                "cannot load {} again with the robot's resources and clock",
                source.name()
            )
        })?;
    // A tree of skills commands the robot: the driver's watchdog follows these heartbeats.
    let heartbeats = if skilled {
        Some(
            Heartbeats::start(session, keys)
                .await
                .context("cannot start the heartbeats to the robot's watchdog")?,
        )
    } else {
        None
    };
    Ok((
        tree,
        Some(RobotConnection {
            grasps,
            _heartbeats: heartbeats,
        }),
    ))
}

/// Longest wait for one liveliness answer while looking for the services.
const LIVELINESS_QUERY: Duration = Duration::from_millis(200);
/// Pause between two looks for the services.
const DISCOVERY_PAUSE: Duration = Duration::from_millis(100);

/// Waits until every service in `needed` (`(what, key)`) has announced itself, for at most
/// `limit`; says once on stderr what it waits for, and goes on without the missing ones after
/// `limit` (the skills then report them by name when they call).
async fn wait_for_services(session: &Session, needed: &[(&str, String)], limit: Duration) {
    let deadline = Instant::now() + limit;
    let mut said = false;
    loop {
        let mut missing = Vec::new();
        for (what, key) in needed {
            if !interfaces::service::is_alive(session, key, LIVELINESS_QUERY).await {
                missing.push(format!("{what} (`{key}`)"));
            }
        }
        if missing.is_empty() {
            if said {
                eprintln!("mantis exec: all services are up");
            }
            return;
        }
        if Instant::now() >= deadline {
            if !limit.is_zero() {
                eprintln!(
                    "warning: still no {} after {:.0} s; running the tree without",
                    missing.join(", "),
                    limit.as_secs_f64()
                );
            }
            return;
        }
        if !said {
            eprintln!(
                "mantis exec: waiting for {} (up to {:.0} s, --wait-for-services)",
                missing.join(", "),
                limit.as_secs_f64()
            );
            said = true;
        }
        tokio::time::sleep(DISCOVERY_PAUSE).await;
    }
}

/// The robot's clock unless `--clock wall`; with `auto`, the wall clock when the robot does
/// not answer (the skills then report the missing driver themselves).
async fn robot_clock(choice: ClockChoice, link: &RobotLink) -> anyhow::Result<Option<RobotClock>> {
    match choice {
        ClockChoice::Wall => Ok(None),
        ClockChoice::Robot => RobotClock::start(link)
            .await
            .map(Some)
            .context("--clock robot: cannot follow the robot's clock"),
        ClockChoice::Auto => match RobotClock::start(link).await {
            Ok(clock) => Ok(Some(clock)),
            Err(e) => {
                eprintln!("warning: the tree runs on the wall clock: {e}");
                Ok(None)
            }
        },
    }
}
