//! Zenoh session configuration: the embedded default and the options every subcommand takes.

use std::path::PathBuf;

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
    pub async fn open(&self) -> Result<zenoh::Session, ZenohConfigError> {
        let config = self.to_config()?;
        zenoh::open(config)
            .await
            .map_err(|e| ZenohConfigError::Open(e.to_string()))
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
