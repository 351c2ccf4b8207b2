//! `mantis fmt TREE… [--write | --check]`: write tree files back as canonical XML, comments
//! kept ([`executive::format_xml`]).
//!
//! One file without a flag is printed on stdout; `--write` rewrites each file that is not
//! canonical yet; `--check` lists them and exits 1 when there is one. Exit 2 when a file
//! cannot be read or is not well-formed XML (file:line:column).

use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `mantis fmt`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Tree files (BehaviorTree.CPP v4 XML).
    #[arg(required = true)]
    pub trees: Vec<PathBuf>,
    /// Rewrite the files in place.
    #[arg(long, conflicts_with = "check")]
    pub write: bool,
    /// Only say which files are not canonical (exit 1 when one is not).
    #[arg(long)]
    pub check: bool,
}

/// Runs `mantis fmt`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if !args.write && !args.check && args.trees.len() > 1 {
        anyhow::bail!(
            "{} files given: print one at a time, or give --write or --check",
            args.trees.len()
        );
    }
    let mut unformatted = 0;
    let mut broken = false;
    for path in &args.trees {
        let text = match std::fs::read_to_string(path) {
            Ok(text) => text,
            Err(e) => {
                eprintln!("error: cannot read {}: {e}", path.display());
                broken = true;
                continue;
            }
        };
        let formatted = match executive::format_xml(&text, &path.display().to_string()) {
            Ok(formatted) => formatted,
            Err(d) => {
                eprintln!("{d}");
                broken = true;
                continue;
            }
        };
        if args.check {
            if formatted != text {
                println!(
                    "{}: not canonical (mantis fmt --write rewrites it)",
                    path.display()
                );
                unformatted += 1;
            }
        } else if args.write {
            if formatted != text {
                std::fs::write(path, &formatted)
                    .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
                eprintln!("mantis fmt: rewrote {}", path.display());
            }
        } else {
            print!("{formatted}");
        }
    }
    Ok(if broken {
        ExitCode::from(2)
    } else if unformatted > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
