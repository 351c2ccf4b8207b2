//! `mantis check TREE…`: validate tree files against the registered node models, and
//! `mantis check --models`: print those models for Groot2.

use std::path::PathBuf;
use std::process::ExitCode;

use executive::TreeOptions;

/// Arguments of `mantis check`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Tree files (BehaviorTree.CPP v4 XML); every tree in each file is validated.
    #[arg(required_unless_present = "models")]
    pub trees: Vec<PathBuf>,
    /// Print the registered node models as Groot2 `<TreeNodesModel>` XML (import it in Groot2).
    #[arg(long)]
    pub models: bool,
    /// With --models: also list the built-in nodes.
    #[arg(long, requires = "models")]
    pub with_builtins: bool,
}

/// Runs `mantis check`: 0 when every file is valid, 1 when any has problems (all printed).
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let registry = super::registry();
    if args.models {
        print!("{}", registry.models_xml(args.with_builtins));
    }
    let mut failed = false;
    for path in &args.trees {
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
