//! `mantis check TREE…`: validate tree files (filled in by the executive issue).

use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `mantis check`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Tree files (BehaviorTree.CPP v4 XML).
    #[arg(required = true)]
    pub trees: Vec<PathBuf>,
}

/// Runs `mantis check`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!(
        "mantis check is not built yet (executive issue); {} file(s) given",
        args.trees.len()
    )
}
