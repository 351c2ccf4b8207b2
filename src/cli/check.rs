//! `mantis check TREE…`: validate tree files (or the trees of scenario files, after the
//! scenarios themselves) against the registered node models (the
//! built-ins, the skills, and remote leaves announced over Zenoh with `--connect`/`--listen`
//! or read with `--remote-models`), `mantis check --models`: print those models for
//! Groot2, and `mantis check --xsd`: print an XML Schema of the tree files they make.

use std::path::PathBuf;
use std::process::ExitCode;

use executive::TreeOptions;

/// Arguments of `mantis check`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Tree files (BehaviorTree.CPP v4 XML), every tree in each file validated; or scenario
    /// files (`.toml`): the scenario validated, then its tree.
    #[arg(required_unless_present_any = ["models", "xsd"])]
    pub trees: Vec<PathBuf>,
    /// Print the registered node models as Groot2 `<TreeNodesModel>` XML (import it in Groot2).
    #[arg(long)]
    pub models: bool,
    /// Print an XML Schema (XSD 1.0) of the tree files the registered nodes make (built-ins,
    /// skills, remote leaves), for editors.
    #[arg(long, conflicts_with = "models")]
    pub xsd: bool,
    /// With --models: also list the built-in nodes.
    #[arg(long, requires = "models")]
    pub with_builtins: bool,
    /// Remote leaves: models announced over Zenoh or from a file.
    #[command(flatten)]
    pub remote: super::remote_leaves::RemoteLeafArgs,
    /// Zenoh session options for discovering remote leaves (`mantis/<robot>/nodes/`).
    #[command(flatten)]
    pub zenoh: super::ZenohArgs,
}

/// Runs `mantis check`: 0 when every file is valid, 1 when any has problems (all printed).
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    // Scenario files stand for their trees, once they are valid themselves.
    let mut failed = false;
    let mut trees = Vec::with_capacity(args.trees.len());
    for path in &args.trees {
        if path
            .extension()
            .is_none_or(|e| !e.eq_ignore_ascii_case("toml"))
        {
            trees.push(path.clone());
            continue;
        }
        match sim::Scenario::load(path)
            .map_err(|e| e.to_string())
            .and_then(|s| {
                scenario_worlds_build(&s)?;
                Ok(s)
            }) {
            Ok(scenario) => {
                let tree = scenario.tree_path();
                println!(
                    "{}: scenario ok (its world builds): tree {}",
                    path.display(),
                    tree.display()
                );
                trees.push(tree);
            }
            Err(e) => {
                failed = true;
                println!("{e}");
                println!(
                    "{}: the scenario is invalid; its tree is not checked",
                    path.display()
                );
            }
        }
    }
    // A tree named twice (by two scenarios, or by a scenario and on the command line) is
    // checked once.
    let mut seen = std::collections::HashSet::new();
    trees.retain(|t| seen.insert(std::fs::canonicalize(t).unwrap_or_else(|_| t.clone())));
    let registry = registry(&args, &trees)?;
    if args.models {
        print!("{}", registry.models_xml(args.with_builtins));
    }
    if args.xsd {
        print!("{}", registry.xsd());
    }
    for path in &trees {
        match registry.check_file(path, &TreeOptions::default()) {
            Ok(s) => {
                for w in &s.warnings {
                    println!("{}:{}:{}: warning: {}", w.file, w.line, w.column, w.message);
                }
                let main = s.main.as_deref().unwrap_or("none");
                println!(
                    "{}: ok: {} tree(s) [{}], main tree {main} with {} nodes, {} file(s) read",
                    path.display(),
                    s.trees.len(),
                    s.trees.join(", "),
                    s.nodes,
                    s.files
                );
            }
            Err(e) => {
                failed = true;
                for d in &e.diagnostics {
                    println!("{d}");
                }
                println!("{}: {} problem(s)", path.display(), e.diagnostics.len());
            }
        }
    }
    Ok(if failed {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// Builds the scenario's world with its own seed, or each trial's of a `[trials]` table:
/// placements that find no room, bodies that overlap or rest on nothing are errors too.
fn scenario_worlds_build(scenario: &sim::Scenario) -> Result<(), String> {
    let seed = scenario.file.scenario.seed;
    let name = scenario.path.display();
    let trials = scenario.trials();
    if trials.is_empty() {
        return sim::Simulation::new(scenario, seed)
            .map(drop)
            .map_err(|e| format!("{name}: with its seed {seed}: {e}"));
    }
    for (n, t) in trials.iter().enumerate() {
        sim::Simulation::new(&t.scenario, seed.wrapping_add(t.seed_offset)).map_err(|e| {
            format!(
                "{name}: trial {} ({} at {:.1}°): {e}",
                n + 1,
                t.object,
                t.yaw_deg
            )
        })?;
    }
    Ok(())
}

/// The registry to check with: the built-ins and skills, and the remote leaves when some tree
/// names nodes not known without them or the models are printed (discovered while some tree's
/// only problems are unknown node IDs, up to `--remote-wait`).
fn registry(args: &Args, trees: &[PathBuf]) -> anyhow::Result<executive::Registry> {
    if args.remote.remote_models.is_none() && !args.zenoh.reaches_other_processes() {
        return Ok(super::registry());
    }
    let keys = args.zenoh.keys()?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()?;
    let all_check = |registry: &executive::Registry| {
        let failing: Vec<executive::LoadError> = trees
            .iter()
            .filter_map(|path| registry.check_file(path, &TreeOptions::default()).err())
            .collect();
        if failing.is_empty() {
            Ok(())
        } else {
            Err(failing)
        }
    };
    runtime.block_on(async {
        let with = super::remote_leaves::load_with_remote_leaves(
            &args.remote,
            &args.zenoh,
            &keys,
            "mantis check",
            args.models || args.xsd,
            all_check,
        )
        .await?;
        if let Some(session) = with.session {
            let _ = tokio::time::timeout(std::time::Duration::from_secs(5), session.close()).await;
        }
        // Files that do not check are checked again by `run`, which prints their problems.
        Ok(with.registry)
    })
}
