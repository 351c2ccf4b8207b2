//! Remote leaves for `check` and `exec`: node models announced over Zenoh by other processes
//! (docs/remote-leaves.md) or read from a file, registered beside the built-ins and skills.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use executive::{LoadError, Registry, RemoteLeafModel};
use interfaces::Keys;
use interfaces::zenoh::Session;

/// Options of the commands that load trees with remote leaves.
#[derive(Debug, Clone, clap::Args)]
pub struct RemoteLeafArgs {
    /// Remote leaf models from this JSON file (one announcement or an array of them, the
    /// fields of docs/remote-leaves.md), besides the ones announced over Zenoh.
    #[arg(long, value_name = "FILE.json")]
    pub remote_models: Option<PathBuf>,
    /// When the session listens or connects and the tree uses nodes not known here: look for
    /// remote leaves announced under `mantis/<robot>/nodes/`, while those nodes are the tree's
    /// only problems, up to this long, seconds.
    #[arg(long, value_name = "SECS", default_value = "3", value_parser = remote_wait)]
    pub remote_wait: Duration,
    /// Fail a remote leaf whose process does not reply to a tick within this long, seconds
    /// (default: the model's `timeout_s`, else 5).
    #[arg(long, value_name = "SECS", value_parser = remote_timeout)]
    pub remote_timeout: Option<Duration>,
}

fn remote_wait(text: &str) -> Result<Duration, String> {
    super::seconds_up_to_a_day("--remote-wait", text)
}

fn remote_timeout(text: &str) -> Result<Duration, String> {
    let d = super::seconds_up_to_a_day("--remote-timeout", text)?;
    if d.is_zero() {
        return Err("--remote-timeout must be more than 0 seconds".into());
    }
    Ok(d)
}

/// What [`load_with_remote_leaves`] loaded (or its last failure), the registry it used last,
/// and the session the remote leaves call over (when it opened one).
pub(crate) struct WithRemote<T, E> {
    pub registry: Registry,
    pub session: Option<Session>,
    pub loaded: Result<T, E>,
}

/// A failed load, judged by what remote leaves announced later could mend. Discovery goes on
/// while some tree's only problems are node IDs the registry lacks; any other problem ends it
/// at once, since waiting does not mend a syntax error.
pub(crate) trait AwaitsNodes {
    /// The trees' problems, when that is what failed (none for a failure around them).
    fn load_errors(&self) -> &[LoadError];

    /// Some tree's only problems are node IDs the registry lacks.
    fn awaits_nodes(&self) -> bool {
        self.load_errors().iter().any(LoadError::awaits_nodes)
    }

    /// Some problem is a node ID the registry lacks: worth one look at the announced remote
    /// leaves, so that their models are used for the report.
    fn names_unknown_nodes(&self) -> bool {
        self.load_errors()
            .iter()
            .flat_map(|e| &e.diagnostics)
            .any(|d| d.unknown_node.is_some())
    }
}

impl AwaitsNodes for LoadError {
    fn load_errors(&self) -> &[LoadError] {
        std::slice::from_ref(self)
    }
}

/// Several files' failures.
impl AwaitsNodes for Vec<LoadError> {
    fn load_errors(&self) -> &[LoadError] {
        self
    }
}

/// Longest single discovery query.
const DISCOVERY_QUERY: Duration = Duration::from_secs(1);
/// Pause between two discovery queries.
const DISCOVERY_PAUSE: Duration = Duration::from_millis(200);

/// Calls `load` with the registry of the built-ins and skills; when that fails (or `always`,
/// for printing every model) and remote leaves may help (a models file, or a session that
/// reaches other processes), opens the session and calls `load` again with the remote leaves
/// added, discovering them again while `load` fails only for want of nodes ([`AwaitsNodes`]),
/// up to `--remote-wait`. A failure of `load` is left in [`WithRemote::loaded`], for the
/// caller to print.
///
/// # Errors
/// The models file cannot be used, or the Zenoh session does not open.
pub(crate) async fn load_with_remote_leaves<T, E: AwaitsNodes>(
    args: &RemoteLeafArgs,
    zenoh: &super::ZenohArgs,
    keys: &Keys,
    what: &str,
    always: bool,
    mut load: impl FnMut(&Registry) -> Result<T, E>,
) -> anyhow::Result<WithRemote<T, E>> {
    let base = super::registry();
    let discover = zenoh.reaches_other_processes();
    if args.remote_models.is_none() && !(always && discover) {
        let loaded = load(&base);
        if !discover || known_suffice(&loaded) {
            return Ok(WithRemote {
                registry: base,
                session: None,
                loaded,
            });
        }
    }
    let from_file = models_file(args)?;
    let session = zenoh.options().open().await?;
    let (registry, loaded) =
        load_discovering(args, &from_file, &session, keys, what, discover, load).await;
    Ok(WithRemote {
        registry,
        session: Some(session),
        loaded,
    })
}

/// The models of `--remote-models` (none without it).
///
/// # Errors
/// The file cannot be read or holds an invalid model.
pub(crate) fn models_file(args: &RemoteLeafArgs) -> anyhow::Result<Vec<RemoteLeafModel>> {
    match &args.remote_models {
        Some(path) => executive::remote_leaves_from_json_file(path).map_err(anyhow::Error::msg),
        None => Ok(Vec::new()),
    }
}

/// Calls `load` with the built-ins and the skills alone when no models file is given, and only
/// when that fails naming nodes not known here and `discover`, as [`load_discovering`] does; `mantis run` and the execution server load this way over the
/// session they already have.
pub(crate) async fn load_known_first<T, E: AwaitsNodes>(
    args: &RemoteLeafArgs,
    from_file: &[RemoteLeafModel],
    session: &Session,
    keys: &Keys,
    what: &str,
    discover: bool,
    mut load: impl FnMut(&Registry) -> Result<T, E>,
) -> (Registry, Result<T, E>) {
    if from_file.is_empty() {
        let base = super::registry();
        let loaded = load(&base);
        if !discover || known_suffice(&loaded) {
            return (base, loaded);
        }
    }
    load_discovering(args, from_file, session, keys, what, discover, load).await
}

/// Calls `load` with the built-ins, the skills and the remote leaves of `from_file` and (when
/// `discover`) those announced over `session`, discovering them again while `load` fails only
/// for want of nodes, up to `--remote-wait`; says on stderr which remote leaves it used and which it
/// left out. The registry used last and what `load` returned with it.
pub(crate) async fn load_discovering<T, E: AwaitsNodes>(
    args: &RemoteLeafArgs,
    from_file: &[RemoteLeafModel],
    session: &Session,
    keys: &Keys,
    what: &str,
    discover: bool,
    mut load: impl FnMut(&Registry) -> Result<T, E>,
) -> (Registry, Result<T, E>) {
    let base = super::registry();
    let deadline = Instant::now() + args.remote_wait;
    loop {
        let mut found = from_file.to_vec();
        let mut problems = Vec::new();
        if discover {
            let left = deadline.saturating_duration_since(Instant::now());
            let wait = left.clamp(Duration::from_millis(50), DISCOVERY_QUERY);
            match executive::discover_remote_leaves(session, keys, wait).await {
                Ok(discovered) => {
                    let known: Vec<String> = found.iter().map(|m| m.id().to_string()).collect();
                    found.extend(
                        discovered
                            .leaves
                            .into_iter()
                            .filter(|m| !known.iter().any(|k| k == m.id())),
                    );
                    problems = discovered.problems;
                }
                Err(e) => problems.push(e.to_string()),
            }
        }
        let registry = with_remote(
            &base,
            &found,
            session,
            keys,
            args.remote_timeout,
            &mut problems,
        );
        let result = load(&registry);
        if settled(&result) || !discover || Instant::now() >= deadline {
            for p in &problems {
                eprintln!("warning: remote leaf not used: {p}");
            }
            if !found.is_empty() {
                let names: Vec<String> = found
                    .iter()
                    .map(|m| format!("{} ({})", m.id(), m.process))
                    .collect();
                eprintln!("{what}: remote leaves: {}", names.join(", "));
            }
            return (registry, result);
        }
        tokio::time::sleep(DISCOVERY_PAUSE).await;
    }
}

/// Whether a load with the built-ins and skills alone is final: it succeeded, or no problem is
/// a node they lack (else one discovery round gives those nodes' models to the report).
fn known_suffice<T, E: AwaitsNodes>(loaded: &Result<T, E>) -> bool {
    loaded
        .as_ref()
        .err()
        .is_none_or(|e| !e.names_unknown_nodes())
}

/// Whether a load is done with: it succeeded, or failed for more than nodes not known yet.
fn settled<T, E: AwaitsNodes>(loaded: &Result<T, E>) -> bool {
    loaded.as_ref().err().is_none_or(|e| !e.awaits_nodes())
}

/// `base` with the remote leaves `found` registered; a remote ID that `base` already has
/// (a built-in or a skill) is left out with a problem.
fn with_remote(
    base: &Registry,
    found: &[RemoteLeafModel],
    session: &Session,
    keys: &Keys,
    timeout: Option<Duration>,
    problems: &mut Vec<String>,
) -> Registry {
    let mut registry = base.clone();
    for leaf in found {
        if let Err(e) = registry.register_remote(leaf.clone(), session.clone(), keys, timeout) {
            problems.push(format!(
                "`{}` of `{}`: {e} (a built-in or a skill has that ID)",
                leaf.id(),
                leaf.process
            ));
        }
    }
    registry
}
