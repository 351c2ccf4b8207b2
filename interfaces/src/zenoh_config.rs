//! Zenoh session configuration: the embedded default and the options every subcommand takes.

use std::path::PathBuf;
use std::time::{Duration, Instant};

/// First pause between two attempts to open a session whose endpoints do not answer yet.
const FIRST_RETRY_PAUSE: Duration = Duration::from_millis(100);
/// Longest pause between two attempts.
const MAX_RETRY_PAUSE: Duration = Duration::from_secs(1);

/// How to set up the Zenoh session: the embedded default, plus endpoints or a full config file.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ZenohOptions {
    /// Endpoints to listen on, e.g. `tcp/127.0.0.1:7447`.
    pub listen: Vec<String>,
    /// Endpoints to connect to.
    pub connect: Vec<String>,
    /// A full Zenoh json5 configuration (TLS, user/password, access control); `listen` and
    /// `connect`, when given, replace the file's endpoints.
    pub config_file: Option<PathBuf>,
    /// Turn off the implicit shared-memory transport for large payloads.
    pub no_shared_memory: bool,
    /// How long [`ZenohOptions::open`] keeps trying when the configuration connects to
    /// endpoints that do not answer yet (a router started after its clients); zero tries once.
    pub connect_retry: Duration,
}

/// A configuration that Zenoh does not accept.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ZenohConfigError {
    /// The config file could not be read or parsed.
    #[error("cannot load Zenoh configuration {path}: {message}")]
    File {
        /// The file.
        path: PathBuf,
        /// Zenoh's message.
        message: String,
    },
    /// An endpoint is malformed.
    #[error(
        "invalid Zenoh endpoint `{endpoint}` for --{option}: {message}; expected e.g. tcp/127.0.0.1:7447"
    )]
    Endpoint {
        /// `listen` or `connect`.
        option: &'static str,
        /// The endpoint.
        endpoint: String,
        /// Zenoh's message.
        message: String,
    },
    /// A setting could not be applied.
    #[error("cannot set Zenoh option `{key}`: {message}")]
    Setting {
        /// The configuration key.
        key: String,
        /// Zenoh's message.
        message: String,
    },
    /// The session could not be opened.
    #[error("cannot open the Zenoh session: {0}")]
    Open(String),
    /// The endpoints to connect to did not answer within the retry time.
    #[error(
        "cannot open the Zenoh session: no answer from {endpoints} within {waited_s:.0} s ({message}); \
         start the router or peer there first, or wait longer with --connect-timeout"
    )]
    Unreachable {
        /// The endpoints, as configured.
        endpoints: String,
        /// How long it was tried, seconds.
        waited_s: f64,
        /// Zenoh's last message.
        message: String,
    },
}

/// Zenoh's error text without the source location it appends (` at /…/file.rs:123.`), which
/// names a path in the build machine's cargo registry and means nothing to a user.
pub fn without_source_location(message: &str) -> String {
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(at) = rest.find(" at ") {
        let after = &rest[at + 4..];
        let token_end = after.find(char::is_whitespace).unwrap_or(after.len());
        let token = after[..token_end].trim_end_matches('.');
        let is_location = token
            .rsplit_once(':')
            .is_some_and(|(file, line)| file.ends_with(".rs") && line.parse::<u32>().is_ok());
        if is_location {
            out.push_str(&rest[..at]);
            rest = &after[token_end..];
        } else {
            out.push_str(&rest[..at + 4]);
            rest = after;
        }
    }
    out.push_str(rest);
    out.trim_end().to_string()
}

fn set(config: &mut zenoh::Config, key: &str, json5: &str) -> Result<(), ZenohConfigError> {
    config
        .insert_json5(key, json5)
        .map_err(|e| ZenohConfigError::Setting {
            key: key.to_owned(),
            message: e.to_string(),
        })
}

impl ZenohOptions {
    /// Builds the Zenoh configuration.
    ///
    /// Without a file: peer mode, multicast and gossip scouting off, listening only on the
    /// endpoints given (none by default: in-process components share one session).
    pub fn to_config(&self) -> Result<zenoh::Config, ZenohConfigError> {
        let mut config = match &self.config_file {
            Some(path) => zenoh::Config::from_file(path).map_err(|e| ZenohConfigError::File {
                path: path.clone(),
                message: e.to_string(),
            })?,
            None => {
                let mut c = zenoh::Config::default();
                set(&mut c, "mode", "\"peer\"")?;
                set(&mut c, "scouting/multicast/enabled", "false")?;
                set(&mut c, "scouting/gossip/enabled", "false")?;
                set(&mut c, "listen/endpoints", "[]")?;
                set(&mut c, "connect/endpoints", "[]")?;
                c
            }
        };
        for (option, endpoints, key) in [
            ("listen", &self.listen, "listen/endpoints"),
            ("connect", &self.connect, "connect/endpoints"),
        ] {
            if endpoints.is_empty() {
                continue;
            }
            for e in endpoints {
                e.parse::<zenoh::config::EndPoint>()
                    .map_err(|err| ZenohConfigError::Endpoint {
                        option,
                        endpoint: e.clone(),
                        message: err.to_string(),
                    })?;
            }
            let json = serde_json::to_string(endpoints).map_err(|e| ZenohConfigError::Setting {
                key: key.to_owned(),
                message: e.to_string(),
            })?;
            set(&mut config, key, &json)?;
        }
        if self.no_shared_memory {
            set(&mut config, "transport/shared_memory/enabled", "false")?;
        }
        Ok(config)
    }

    /// Opens a session with this configuration.
    ///
    /// When the configuration connects to endpoints, a failure is retried (with pauses growing
    /// from 0.1 s to 1 s) for up to [`ZenohOptions::connect_retry`], so the parts of a
    /// distributed run can start in any order; a warning says once that it is waiting.
    ///
    /// # Errors
    /// [`ZenohConfigError::Unreachable`] when the endpoints did not answer in time, other
    /// variants for a configuration Zenoh refuses.
    pub async fn open(&self) -> Result<zenoh::Session, ZenohConfigError> {
        let config = self.to_config()?;
        let endpoints = connect_endpoints(&config);
        let started = Instant::now();
        let mut pause = FIRST_RETRY_PAUSE;
        let mut warned = false;
        loop {
            let message = match zenoh::open(config.clone()).await {
                Ok(session) => return Ok(session),
                Err(e) => without_source_location(&e.to_string()),
            };
            let Some(endpoints) = &endpoints else {
                return Err(ZenohConfigError::Open(message));
            };
            let waited = started.elapsed();
            if waited + pause > self.connect_retry {
                if self.connect_retry.is_zero() {
                    return Err(ZenohConfigError::Open(message));
                }
                return Err(ZenohConfigError::Unreachable {
                    endpoints: endpoints.clone(),
                    waited_s: waited.as_secs_f64(),
                    message,
                });
            }
            if !warned {
                tracing::warn!(
                    "waiting for {endpoints} to answer (up to {:.0} s): {message}",
                    self.connect_retry.as_secs_f64()
                );
                warned = true;
            }
            tokio::time::sleep(pause).await;
            pause = (pause * 2).min(MAX_RETRY_PAUSE);
        }
    }
}

/// The endpoints a configuration connects to, as its JSON has them; `None` when there are none.
fn connect_endpoints(config: &zenoh::Config) -> Option<String> {
    let json = config.get_json("connect/endpoints").ok()?;
    let value: serde_json::Value = serde_json::from_str(&json).ok()?;
    let mut found = Vec::new();
    collect_strings(&value, &mut found);
    (!found.is_empty()).then(|| found.join(", "))
}

/// Every string in a JSON value (endpoint lists may be per mode: `{router: […], peer: […]}`).
fn collect_strings(value: &serde_json::Value, out: &mut Vec<String>) {
    match value {
        serde_json::Value::String(s) => out.push(s.clone()),
        serde_json::Value::Array(items) => items.iter().for_each(|v| collect_strings(v, out)),
        serde_json::Value::Object(map) => map.values().for_each(|v| collect_strings(v, out)),
        _ => {}
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn default_listens_nowhere_and_does_not_scout() {
        let c = ZenohOptions::default().to_config().unwrap();
        assert_eq!(
            c.get_json("listen/endpoints").unwrap().replace(' ', ""),
            "[]"
        );
        assert_eq!(c.get_json("scouting/multicast/enabled").unwrap(), "false");
        assert_eq!(c.get_json("scouting/gossip/enabled").unwrap(), "false");
        assert_eq!(c.get_json("mode").unwrap(), "\"peer\"");
    }

    #[test]
    fn bad_endpoint_is_named() {
        let o = ZenohOptions {
            listen: vec!["nonsense".into()],
            ..Default::default()
        };
        let e = o.to_config().unwrap_err().to_string();
        assert!(e.contains("nonsense") && e.contains("--listen"), "{e}");
    }

    #[test]
    fn source_locations_are_cut_from_zenoh_messages() {
        let raw = "Unable to connect to any of [tcp/127.0.0.1:7447]! at \
                   /root/.cargo/registry/src/index/zenoh-1.10.2/src/net/runtime/orchestrator.rs:447.";
        assert_eq!(
            without_source_location(raw),
            "Unable to connect to any of [tcp/127.0.0.1:7447]!"
        );
        let kept = "look at tcp/127.0.0.1:7447 now";
        assert_eq!(without_source_location(kept), kept);
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn an_absent_router_is_retried_for_the_connect_time_then_named() {
        let endpoint = unused_endpoint();
        let o = ZenohOptions {
            connect: vec![endpoint.clone()],
            connect_retry: Duration::from_millis(600),
            config_file: Some(client_config_file()),
            ..Default::default()
        };
        let started = Instant::now();
        let e = o.open().await.expect_err("nothing listens there");
        assert!(started.elapsed() >= Duration::from_millis(300), "{e}");
        let text = e.to_string();
        assert!(
            text.contains(&endpoint) && text.contains("--connect-timeout"),
            "{text}"
        );
        assert!(!text.contains(".rs:"), "{text}");
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn a_router_that_starts_late_is_reached() {
        let endpoint = unused_endpoint();
        let client = ZenohOptions {
            connect: vec![endpoint.clone()],
            connect_retry: Duration::from_secs(20),
            config_file: Some(client_config_file()),
            ..Default::default()
        };
        let router = ZenohOptions {
            listen: vec![endpoint],
            ..Default::default()
        };
        let late_router = tokio::spawn(async move {
            tokio::time::sleep(Duration::from_millis(700)).await;
            router.open().await
        });
        let session = client.open().await.expect("the router came up");
        let router = late_router.await.unwrap().unwrap();
        session.close().await.unwrap();
        router.close().await.unwrap();
    }

    /// A loopback endpoint nothing listens on: a port bound, noted and closed again.
    fn unused_endpoint() -> String {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        format!("tcp/127.0.0.1:{port}")
    }

    /// The repository's client configuration (client mode: it fails when nothing answers).
    fn client_config_file() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../config/zenoh/client.json5")
    }

    #[test]
    fn endpoints_are_applied() {
        let o = ZenohOptions {
            listen: vec!["tcp/127.0.0.1:0".into()],
            connect: vec!["tcp/127.0.0.1:7447".into()],
            ..Default::default()
        };
        let c = o.to_config().unwrap();
        assert!(
            c.get_json("listen/endpoints")
                .unwrap()
                .contains("127.0.0.1:0")
        );
        assert!(c.get_json("connect/endpoints").unwrap().contains("7447"));
    }
}
