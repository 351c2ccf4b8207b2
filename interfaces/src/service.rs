//! Typed request/reply services over Zenoh queryables.
//!
//! [`serve`] declares a queryable that decodes each request, runs the handler and replies;
//! a request it cannot decode gets an error reply and the service keeps serving. It also
//! declares a liveliness token on the service's key, so callers and monitors see the service
//! come and go. [`call`] sends one request with an explicit timeout and tells apart a missing
//! service, a timeout, a handler's error and an undecodable reply.

use std::future::Future;
use std::time::{Duration, Instant};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use zenoh::Session;
use zenoh::query::{ConsolidationMode, QueryTarget};

use crate::codec::{self, CodecError};
use crate::monitoring::ServiceCall;

/// What a service sends back instead of a reply when it cannot answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ServiceFault {
    /// `true` when the request could not be decoded, `false` when the handler failed.
    pub bad_request: bool,
    /// What went wrong.
    pub message: String,
}

/// Why a call did not return a reply.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CallError {
    /// Nothing serves the key (or the service went away without answering).
    #[error("no service answers on `{key}`")]
    NoService {
        /// The key expression.
        key: String,
    },
    /// The service is up (its liveliness token is visible to this session) but the query
    /// ended without a reply: most likely Zenoh's access control refused it (Zenoh resolves a
    /// refused query as if nothing served the key; the liveliness token tells the two apart),
    /// else the service dropped the query without answering.
    #[error(
        "service `{key}` is up but its query ended without a reply: the access-control \
         configuration (`access_control` in the Zenoh configuration of this session or of the \
         service's) denies `query` on `{key}` to this session's user (allow `query` on that key \
         for the user, or connect as a user who may), or the service dropped the query without \
         answering"
    )]
    Refused {
        /// The key expression.
        key: String,
    },
    /// The service did not answer in time.
    #[error("service `{key}` did not answer within {} ms", timeout.as_millis())]
    Timeout {
        /// The key expression.
        key: String,
        /// The timeout that passed.
        timeout: Duration,
    },
    /// The handler failed and said why.
    #[error("service `{key}` failed: {message}")]
    Service {
        /// The key expression.
        key: String,
        /// The handler's message.
        message: String,
    },
    /// The service could not decode the request.
    #[error("service `{key}` rejected the request: {message}")]
    BadRequest {
        /// The key expression.
        key: String,
        /// The decoder's message.
        message: String,
    },
    /// The reply (or error reply) was not what the caller expected.
    #[error("reply from `{key}` is undecodable: {source}")]
    Decode {
        /// The key expression.
        key: String,
        /// What the decoder said.
        source: CodecError,
    },
    /// The request could not be encoded or sent.
    #[error("cannot send the request to `{key}`: {message}")]
    Send {
        /// The key expression.
        key: String,
        /// Zenoh's or the encoder's message.
        message: String,
    },
}

/// Why a service could not be declared.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("cannot declare service `{key}`: {message}")]
pub struct ServeError {
    /// The key expression.
    pub key: String,
    /// Zenoh's message.
    pub message: String,
}

/// A running service; dropping it undeclares the queryable and its liveliness token.
#[derive(Debug)]
pub struct Service {
    key: String,
    task: tokio::task::JoinHandle<()>,
    _token: zenoh::liveliness::LivelinessToken,
}

impl Service {
    /// The key expression served.
    pub fn key(&self) -> &str {
        &self.key
    }
}

impl Drop for Service {
    fn drop(&mut self) {
        self.task.abort();
    }
}

/// Serves `key` with `handler` until the returned [`Service`] is dropped.
///
/// Each query runs in its own task, so a slow request does not hold up the next. A request
/// that does not decode as `Req` is answered with a [`ServiceFault`] (`bad_request`), a
/// handler error with one that carries the handler's message. Must be called inside a tokio
/// runtime.
pub async fn serve<Req, Rep, E, H, Fut>(
    session: &Session,
    key: &str,
    handler: H,
) -> Result<Service, ServeError>
where
    Req: DeserializeOwned + Send + 'static,
    Rep: Serialize + Send + 'static,
    E: std::fmt::Display + Send + 'static,
    H: Fn(Req) -> Fut + Send + Sync + 'static,
    Fut: Future<Output = Result<Rep, E>> + Send + 'static,
{
    let serve_error = |e: zenoh::Error| ServeError {
        key: key.to_owned(),
        message: e.to_string(),
    };
    let queryable = session
        .declare_queryable(key.to_owned())
        .await
        .map_err(serve_error)?;
    let token = session
        .liveliness()
        .declare_token(key.to_owned())
        .await
        .map_err(serve_error)?;
    let handler = std::sync::Arc::new(handler);
    let served_key = key.to_owned();
    let task = tokio::spawn(async move {
        while let Ok(query) = queryable.recv_async().await {
            let handler = handler.clone();
            let key = served_key.clone();
            tokio::spawn(async move {
                let request = decode_request::<Req>(query.payload());
                let answer = match request {
                    Ok(req) => match handler(req).await {
                        Ok(rep) => codec::encode_zbytes(&rep).map_err(|e| ServiceFault {
                            bad_request: false,
                            message: e.to_string(),
                        }),
                        Err(e) => Err(ServiceFault {
                            bad_request: false,
                            message: e.to_string(),
                        }),
                    },
                    Err(e) => Err(ServiceFault {
                        bad_request: true,
                        message: e.to_string(),
                    }),
                };
                let sent = match answer {
                    Ok(bytes) => query.reply(query.key_expr().clone(), bytes).await,
                    Err(fault) => {
                        tracing::debug!(key = %key, message = %fault.message, "service fault");
                        match codec::encode(&fault) {
                            Ok(bytes) => query.reply_err(bytes).await,
                            Err(e) => query.reply_err(e.to_string().into_bytes()).await,
                        }
                    }
                };
                if let Err(e) = sent {
                    tracing::warn!(key = %key, error = %e, "cannot send reply");
                }
            });
        }
    });
    Ok(Service {
        key: key.to_owned(),
        task,
        _token: token,
    })
}

/// CBOR `null`: what an argument-less request (`()`, a unit struct) encodes to.
const CBOR_NULL: [u8; 1] = [0xf6];
/// CBOR `{}`: what a request whose fields are all optional encodes to with none given.
const CBOR_EMPTY_MAP: [u8; 1] = [0xa0];

/// Decodes a query's payload as `Req`.
///
/// A query without a payload, or with an empty one (a plain `z_get`, `session.get(key)` in
/// any client), is read as a request without arguments: CBOR `null`, else `{}` (every field
/// absent). A request type that needs fields refuses it with an error that says so.
pub fn decode_request<Req: DeserializeOwned>(
    payload: Option<&zenoh::bytes::ZBytes>,
) -> Result<Req, CodecError> {
    match payload {
        Some(p) if !p.is_empty() => codec::decode_zbytes::<Req>(p),
        _ => codec::decode::<Req>(&CBOR_NULL).or_else(|_| {
            codec::decode::<Req>(&CBOR_EMPTY_MAP).map_err(|e| {
                let message = match e {
                    CodecError::Decode { message, .. } => message,
                    other => other.to_string(),
                };
                CodecError::Decode {
                    type_name: std::any::type_name::<Req>(),
                    len: 0,
                    message: format!(
                        "an empty payload stands for a request without arguments, and this \
                         service needs some ({message}); send the request as CBOR"
                    ),
                }
            })
        }),
    }
}

/// Sends `request` to the service on `key` and waits at most `timeout` for its reply.
///
/// A key nothing serves fails at once with [`CallError::NoService`] instead of waiting; a
/// query that access control refuses fails as soon with [`CallError::Refused`].
pub async fn call<Req, Rep>(
    session: &Session,
    key: &str,
    request: &Req,
    timeout: Duration,
) -> Result<Rep, CallError>
where
    Req: Serialize + ?Sized,
    Rep: DeserializeOwned,
{
    let payload = codec::encode_zbytes(request).map_err(|e| CallError::Send {
        key: key.to_owned(),
        message: e.to_string(),
    })?;
    let sample = request_reply(session, key, payload, timeout).await?;
    codec::decode_zbytes(sample.payload()).map_err(|source| CallError::Decode {
        key: key.to_owned(),
        source,
    })
}

/// [`call`], then publishes a [`ServiceCall`] record of it (latency, error) on `calls_key`
/// (normally [`Keys::executive_calls`](crate::Keys::executive_calls)), so that recorders and
/// `mantis replay` see every call with its latency.
///
/// The record is published whatever the call's result; a record that cannot be published is
/// logged (debug) and does not change the result.
pub async fn call_reported<Req, Rep>(
    session: &Session,
    calls_key: &str,
    key: &str,
    request: &Req,
    timeout: Duration,
) -> Result<Rep, CallError>
where
    Req: Serialize + ?Sized,
    Rep: DeserializeOwned,
{
    let started_unix_s = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64());
    let started = Instant::now();
    let result = call(session, key, request, timeout).await;
    let record = ServiceCall {
        key: key.to_owned(),
        started_unix_s,
        latency_ms: started.elapsed().as_secs_f64() * 1e3,
        error: result.as_ref().err().map(ToString::to_string),
    };
    if let Err(e) = publish_call_record(session, calls_key, &record).await {
        tracing::debug!(key = %calls_key, error = %e, "cannot publish the service call record");
    }
    result
}

/// Publishes one [`ServiceCall`] record on `calls_key`, for callers that time their calls
/// themselves.
pub async fn publish_call_record(
    session: &Session,
    calls_key: &str,
    record: &ServiceCall,
) -> Result<(), CallError> {
    let send_error = |message: String| CallError::Send {
        key: calls_key.to_owned(),
        message,
    };
    let bytes = codec::encode(record).map_err(|e| send_error(e.to_string()))?;
    session
        .put(calls_key, bytes)
        .await
        .map_err(|e| send_error(e.to_string()))
}

/// [`call`] without the codec: sends raw bytes and returns the raw reply bytes.
pub async fn call_raw(
    session: &Session,
    key: &str,
    payload: Vec<u8>,
    timeout: Duration,
) -> Result<Vec<u8>, CallError> {
    let sample = request_reply(session, key, payload.into(), timeout).await?;
    Ok(sample.payload().to_bytes().into_owned())
}

/// How long a query that ended without a reply waits for the service's liveliness token, to
/// tell a refused query ([`CallError::Refused`]) from a key nothing serves.
const REFUSAL_PROBE: Duration = Duration::from_millis(500);

/// Sends one query and returns the first reply's sample, or the error that replaced it.
async fn request_reply(
    session: &Session,
    key: &str,
    payload: zenoh::bytes::ZBytes,
    timeout: Duration,
) -> Result<zenoh::sample::Sample, CallError> {
    let started = Instant::now();
    // Zenoh's own timeout is set a little later than ours so that ours decides: a reply
    // channel that closes before our deadline means nothing answered the query.
    let replies = session
        .get(key)
        .payload(payload)
        .target(QueryTarget::BestMatching)
        .consolidation(ConsolidationMode::None)
        .timeout(timeout + Duration::from_millis(250))
        .await
        .map_err(|e| CallError::Send {
            key: key.to_owned(),
            message: e.to_string(),
        })?;
    let remaining = timeout.saturating_sub(started.elapsed());
    let reply = match tokio::time::timeout(remaining, replies.recv_async()).await {
        Err(_) => {
            return Err(CallError::Timeout {
                key: key.to_owned(),
                timeout,
            });
        }
        Ok(Err(_closed)) => {
            // No reply at all: nothing serves the key, or access control refused the query.
            let probe = remaining.min(REFUSAL_PROBE);
            return Err(if is_alive(session, key, probe).await {
                CallError::Refused {
                    key: key.to_owned(),
                }
            } else {
                CallError::NoService {
                    key: key.to_owned(),
                }
            });
        }
        Ok(Ok(reply)) => reply,
    };
    match reply.into_result() {
        Ok(sample) => Ok(sample),
        Err(err) => {
            let bytes = err.payload().to_bytes();
            match codec::decode::<ServiceFault>(&bytes) {
                Ok(fault) if fault.bad_request => Err(CallError::BadRequest {
                    key: key.to_owned(),
                    message: fault.message,
                }),
                Ok(fault) => Err(CallError::Service {
                    key: key.to_owned(),
                    message: fault.message,
                }),
                Err(_) => Err(CallError::Service {
                    key: key.to_owned(),
                    message: String::from_utf8_lossy(&bytes).into_owned(),
                }),
            }
        }
    }
}

/// True when a liveliness token is declared on `key` (a service is up), asked with `timeout`.
pub async fn is_alive(session: &Session, key: &str, timeout: Duration) -> bool {
    let Ok(replies) = session.liveliness().get(key).timeout(timeout).await else {
        return false;
    };
    replies.recv_async().await.is_ok()
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::{CameraTrigger, Pose2, StopCommand, TorsoCommand};

    #[test]
    fn an_empty_payload_is_a_request_without_arguments() {
        let empty = zenoh::bytes::ZBytes::new();
        for payload in [None, Some(&empty)] {
            decode_request::<()>(payload).unwrap();
            decode_request::<serde::de::IgnoredAny>(payload).unwrap();
            assert_eq!(
                decode_request::<StopCommand>(payload).unwrap(),
                StopCommand {}
            );
            assert_eq!(
                decode_request::<CameraTrigger>(payload).unwrap(),
                CameraTrigger::default()
            );
            assert_eq!(
                decode_request::<TorsoCommand>(payload).unwrap(),
                TorsoCommand::default()
            );
        }
    }

    #[test]
    fn an_empty_payload_for_a_request_with_fields_says_what_it_needs() {
        let e = decode_request::<Pose2>(None).unwrap_err().to_string();
        assert!(
            e.contains("empty payload") && e.contains("x_m") && e.contains("Pose2"),
            "{e}"
        );
    }

    #[test]
    fn a_payload_is_decoded_as_it_is() {
        let bytes = codec::encode_zbytes(&Pose2::new(1.0, 2.0, 0.5)).unwrap();
        assert_eq!(
            decode_request::<Pose2>(Some(&bytes)).unwrap(),
            Pose2::new(1.0, 2.0, 0.5)
        );
        let e = decode_request::<StopCommand>(Some(&codec::encode_zbytes(&7u8).unwrap()));
        assert!(e.is_err());
    }
}
