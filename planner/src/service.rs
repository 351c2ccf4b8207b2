//! The planner as a Zenoh service: answers [`GraspRequest`]s on `mantis/<robot>/planner/grasp`
//! with [`GraspPlan`]s.
//!
//! A request whose points do not decode or that fails validation gets a service error naming
//! the field; the service keeps serving.

use interfaces::topics::TopicPublisher;
use interfaces::zenoh::Session;
use interfaces::{BulkError, GraspPlan, GraspRequest, Keys, RobotGeometry, ServeError, Service};

use crate::error::PlanError;
use crate::options::PlannerOptions;
use crate::plan::plan;

/// Why a request could not be answered; sent back as the service error's message.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RequestError {
    /// A point list is not a whole number of `f32` triples.
    #[error("request field `{field}`: {source}")]
    Points {
        /// `object` or `obstacles`.
        field: &'static str,
        /// What is wrong with the bytes.
        source: BulkError,
    },
    /// The request's geometry, options or points are invalid.
    #[error("invalid grasp request: {0}")]
    Plan(#[from] PlanError),
}

/// What the service plans with when a request does not say.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlannerConfig {
    /// The robot geometry for requests without one.
    pub geometry: RobotGeometry,
    /// Sampling and choice options; each request sets kinds, arms and `with_candidates`.
    pub options: PlannerOptions,
}

/// Answers one request: decodes its points and plans with its geometry or the configured one.
pub fn answer(request: &GraspRequest, config: &PlannerConfig) -> Result<GraspPlan, RequestError> {
    let object = request
        .object
        .to_points()
        .map_err(|source| RequestError::Points {
            field: "object",
            source,
        })?;
    let obstacles = request
        .obstacles
        .to_points()
        .map_err(|source| RequestError::Points {
            field: "obstacles",
            source,
        })?;
    let geometry = request.geometry.unwrap_or(config.geometry);
    let options = PlannerOptions {
        kinds: request.kinds.clone(),
        arms: request.arms.clone(),
        with_candidates: request.with_candidates,
        ..config.options.clone()
    };
    Ok(plan(
        &object,
        &obstacles,
        request.support_height_m,
        &geometry,
        &options,
    )?)
}

/// Serves `keys.planner_grasp()` on `session` until the returned [`Service`] is dropped.
///
/// Each request is planned on tokio's blocking pool so that large point sets do not stall
/// the runtime. Every plan answered is also published on `keys.planner_plans()`, for
/// monitors and recorders. Must be called inside a tokio runtime.
pub async fn serve_planner(
    session: &Session,
    keys: &Keys,
    config: PlannerConfig,
) -> Result<Service, ServeError> {
    let config = std::sync::Arc::new(config);
    let plans = std::sync::Arc::new(
        interfaces::topics::PLANNER_PLANS
            .publisher(session, keys)
            .await
            .map_err(|e| ServeError {
                key: e.key,
                message: e.message,
            })?,
    );
    interfaces::topics::PLANNER_GRASP
        .serve(session, keys, move |request: GraspRequest| {
            let config = config.clone();
            let plans = plans.clone();
            async move {
                let plan =
                    match tokio::task::spawn_blocking(move || answer(&request, &config)).await {
                        Ok(result) => result.map_err(|e| e.to_string())?,
                        Err(join) => return Err(format!("planning task failed: {join}")),
                    };
                publish_plan(&plans, &plan).await;
                Ok(plan)
            }
        })
        .await
}

/// Publishes a plan for monitors; a plan that cannot be published is logged, the reply
/// still goes out.
async fn publish_plan(plans: &TopicPublisher<GraspPlan>, plan: &GraspPlan) {
    if let Err(e) = plans.put(plan).await {
        tracing::debug!(key = plans.key(), error = %e, "cannot publish the grasp plan");
    }
}
