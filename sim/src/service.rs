//! The robot interface on Zenoh: every key and its message types come from the table of
//! `interfaces::topics`.
//!
//! Queryables: `robot/cmd/{base,torso,head,arm,gripper,compliance,stop,pour}` (reply with a
//! [`CommandResult`] when the motion ends), `robot/camera/trigger` (renders one frame now),
//! `robot/state/query`, `sim/score` (the score sheet as it stands, a
//! [`ScoreReport`](crate::ScoreReport)), and `operator/<topic>` for every topic the scenario
//! answers when asked.
//! Publications: `robot/state` after every command and at the camera rate, `robot/camera/depth`
//! at the simulated camera rate while something subscribes, `sim/events`, and the timed
//! `operator/<topic>` messages. Malformed requests get an error reply; the sim keeps serving.
//!
//! In real-time mode ([`Simulation::with_realtime`]) a command runs over its duration ÷ the
//! clock's speed (`crate::realtime`): the state is published every 10 ms while it runs, a
//! newer command or `cmd/stop` stops it (reply `Stopped` with the state reached), and the
//! watchdog stops it when the executive's heartbeats on `executive/heartbeat` stop or its
//! liveliness token on `executive/alive` ends (`docs/robot-motion.md`).

use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use interfaces::zenoh::sample::SampleKind;

use interfaces::topics::{self, DeclareError, TopicPublisher};
use interfaces::zenoh::Session;
use interfaces::{
    CameraTrigger, CommandResult, DepthFrame, Keys, OperatorMessage, RobotState, Service,
    StopCause, WorldEvent, codec,
};
use serde::de::DeserializeOwned;

use crate::realtime::{CommandFn, MOTION_TICK, RunningCommand, Started, Watchdog};
use crate::simulation::Simulation;

/// How long a stop waits for the caller of the stopped command to take its reply.
const REPLY_HANDOVER: Duration = Duration::from_secs(1);

/// How the robot interface is served.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ServeOptions {
    /// The watchdog timeout (real-time mode): this long without a heartbeat from an executive
    /// whose heartbeats armed it, and every motion has stopped.
    pub watchdog_timeout: Duration,
}

impl Default for ServeOptions {
    fn default() -> Self {
        ServeOptions {
            watchdog_timeout: interfaces::DEFAULT_WATCHDOG_TIMEOUT,
        }
    }
}

/// The slowest clock real-time mode runs at, simulated seconds per wall second (a frozen clock
/// would never end a command).
pub const MIN_REALTIME_SPEED: f64 = 0.01;

/// Why the service could not start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ServiceError {
    /// A queryable could not be declared.
    #[error(transparent)]
    Serve(#[from] interfaces::ServeError),
    /// A publisher or a subscriber of a topic could not be declared.
    #[error(transparent)]
    Declare(#[from] DeclareError),
    /// The liveliness subscriber of the executive's token could not be declared.
    #[error("cannot declare the liveliness subscriber of `{key}`: {message}")]
    Liveliness {
        /// The key expression.
        key: String,
        /// Zenoh's message.
        message: String,
    },
}

struct Shared {
    sim: Mutex<Simulation>,
    /// The command running in real time (lock order: `sim`, then `running`, then `watchdog`).
    running: Mutex<Option<Box<RunningCommand>>>,
    watchdog: Mutex<Watchdog>,
    /// The clock's speed in real-time mode; `None` in instant mode.
    realtime_speed: Option<f64>,
    events_sent: Mutex<usize>,
    state_pub: TopicPublisher<RobotState>,
    events_pub: TopicPublisher<WorldEvent>,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

impl Shared {
    /// Publishes the state and the events not yet published.
    async fn publish(&self, state: &RobotState, events: Vec<WorldEvent>) {
        put(&self.state_pub, state).await;
        for e in &events {
            put(&self.events_pub, e).await;
        }
    }

    /// The events not yet published. In real-time mode the world is put back to a command's
    /// start now and then, with fewer events than were published: the count never goes back,
    /// so nothing is published twice.
    fn drain_events(&self, sim: &Simulation) -> Vec<WorldEvent> {
        let mut sent = lock(&self.events_sent);
        let new = sim.world.events.get(*sent..).unwrap_or_default().to_vec();
        *sent = (*sent).max(sim.world.events.len());
        new
    }
}

/// Publishes `value`; a frame's depth and colour go out without being copied.
async fn put<T: serde::Serialize>(publisher: &TopicPublisher<T>, value: &T) {
    if let Err(e) = publisher.put(value).await {
        tracing::warn!(error = %e, "cannot publish");
    }
}

/// The running robot interface; dropping it stops serving.
pub struct SimService {
    shared: Arc<Shared>,
    _services: Vec<Service>,
    _watch: Vec<interfaces::zenoh::pubsub::Subscriber<()>>,
    ticker: tokio::task::JoinHandle<()>,
    driver: Option<tokio::task::JoinHandle<()>>,
}

impl std::fmt::Debug for SimService {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SimService")
            .field("services", &self._services.len())
            .finish()
    }
}

impl Drop for SimService {
    fn drop(&mut self) {
        self.ticker.abort();
        if let Some(driver) = &self.driver {
            driver.abort();
        }
    }
}

impl SimService {
    /// The simulated clock (share it with an in-process executive).
    pub fn clock(&self) -> crate::Clock {
        lock(&self.shared.sim).clock()
    }

    /// Runs `f` on the simulation (for in-process callers: scoring, the clock, tests).
    pub fn with_simulation<R>(&self, f: impl FnOnce(&mut Simulation) -> R) -> R {
        f(&mut lock(&self.shared.sim))
    }
}

/// Declares one command queryable running `run` on the simulation in a blocking task (in
/// real-time mode: over its duration, see [`realtime_command`]).
async fn command<Req>(
    session: &Session,
    keys: &Keys,
    command: topics::Service<Req, CommandResult>,
    shared: &Arc<Shared>,
    run: fn(&mut Simulation, &Req) -> CommandResult,
) -> Result<Service, ServiceError>
where
    Req: DeserializeOwned + Send + 'static,
{
    let shared = shared.clone();
    let preempt = if command.suffix() == topics::STOP_COMMAND.suffix() {
        StopCause::StopCommand
    } else {
        StopCause::NewerCommand
    };
    let service = command
        .serve(session, keys, move |req: Req| {
            let shared = shared.clone();
            async move {
                if let Some(speed) = shared.realtime_speed {
                    let run: CommandFn = Box::new(move |sim| run(sim, &req));
                    return realtime_command(shared, speed, preempt, run).await;
                }
                let worker = shared.clone();
                let (result, events) = tokio::task::spawn_blocking(move || {
                    let mut sim = lock(&worker.sim);
                    let result = run(&mut sim, &req);
                    let events = worker.drain_events(&sim);
                    (result, events)
                })
                .await
                .map_err(|e| format!("the simulator failed while executing the command: {e}"))?;
                shared.publish(&result.state, events).await;
                Ok::<CommandResult, String>(result)
            }
        })
        .await?;
    Ok(service)
}

/// One command in real time: stops the running one (`preempt` says why), starts this one and
/// waits for its end or its stop.
async fn realtime_command(
    shared: Arc<Shared>,
    speed: f64,
    preempt: StopCause,
    run: CommandFn,
) -> Result<CommandResult, String> {
    let worker = shared.clone();
    let (started, handed_over, events) = tokio::task::spawn_blocking(move || {
        let mut sim = lock(&worker.sim);
        let mut running = lock(&worker.running);
        let handed_over = running
            .take()
            .map(|stopped| stopped.stop(&mut sim, speed, preempt));
        let started = match RunningCommand::start(&mut sim, run) {
            Started::Done(result) => Ok(*result),
            Started::Running(command, reply) => {
                *running = Some(command);
                Err(reply)
            }
        };
        let events = worker.drain_events(&sim);
        (started, handed_over, events)
    })
    .await
    .map_err(|e| format!("the simulator failed while executing the command: {e}"))?;
    if let Some(taken) = handed_over {
        // The stopped command's reply goes out before this one's.
        let _ = tokio::time::timeout(REPLY_HANDOVER, taken).await;
    }
    match started {
        Ok(result) => {
            shared.publish(&result.state, events).await;
            Ok(result)
        }
        Err(reply) => {
            let (result, ack) = reply
                .await
                .map_err(|_| "the simulator stopped while the command ran".to_owned())?;
            let _ = ack.send(());
            Ok(result)
        }
    }
}

/// Moves the running command on every [`MOTION_TICK`], publishes the state while it runs,
/// completes it when its time has come, and stops it when the watchdog trips.
async fn drive(shared: Arc<Shared>, speed: f64) {
    let mut interval = tokio::time::interval(MOTION_TICK);
    interval.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    loop {
        interval.tick().await;
        let worker = shared.clone();
        let update = tokio::task::spawn_blocking(move || {
            let mut sim = lock(&worker.sim);
            let mut running = lock(&worker.running);
            let tripped = lock(&worker.watchdog).trip(MOTION_TICK);
            let command = running.take()?;
            if let Some(cause) = tripped {
                tracing::warn!(%cause, "watchdog: stopping the robot");
                command.stop(&mut sim, speed, cause);
            } else if command.is_due(speed) {
                command.complete(&mut sim);
            } else {
                command.show_progress(&mut sim, speed);
                *running = Some(command);
            }
            Some((sim.state(), worker.drain_events(&sim)))
        })
        .await;
        match update {
            Ok(Some((state, events))) => shared.publish(&state, events).await,
            Ok(None) => {}
            Err(e) => tracing::warn!(error = %e, "the simulator failed while moving"),
        }
    }
}

/// The watchdog's inputs: heartbeats on `executive/heartbeat`, the executive's liveliness token.
async fn watch_executive(
    session: &Session,
    keys: &Keys,
    shared: &Arc<Shared>,
) -> Result<Vec<interfaces::zenoh::pubsub::Subscriber<()>>, ServiceError> {
    let s = shared.clone();
    let beats = topics::EXECUTIVE_HEARTBEAT
        .subscribe(session, keys, move |beat| match beat {
            Ok(_) => lock(&s.watchdog).beat(),
            Err(e) => tracing::warn!(error = %e, "undecodable heartbeat ignored"),
        })
        .await?;
    let key = keys.executive_alive();
    let s = shared.clone();
    let tokens = session
        .liveliness()
        .declare_subscriber(key.clone())
        .callback(move |sample| {
            if sample.kind() == SampleKind::Delete {
                lock(&s.watchdog).token_ended();
            }
        })
        .await
        .map_err(|e| ServiceError::Liveliness {
            key: key.clone(),
            message: e.to_string(),
        })?;
    Ok(vec![beats, tokens])
}

/// Serves `sim` on `session` under `keys` until the returned handle is dropped. Must be called
/// inside a multi-threaded tokio runtime.
pub async fn serve(
    session: &Session,
    keys: &Keys,
    sim: Simulation,
) -> Result<SimService, ServiceError> {
    serve_with(session, keys, sim, ServeOptions::default()).await
}

/// [`serve`] with options (the watchdog's timeout).
pub async fn serve_with(
    session: &Session,
    keys: &Keys,
    sim: Simulation,
    options: ServeOptions,
) -> Result<SimService, ServiceError> {
    let state_pub = topics::ROBOT_STATE.publisher(session, keys).await?;
    let events_pub = topics::WORLD_EVENTS.publisher(session, keys).await?;
    let depth_pub = topics::CAMERA_DEPTH.publisher(session, keys).await?;
    let topics = sim.operator.asked_topics();
    let realtime_speed = sim
        .is_realtime()
        .then(|| sim.clock().speed().max(MIN_REALTIME_SPEED));
    let shared = Arc::new(Shared {
        sim: Mutex::new(sim),
        running: Mutex::new(None),
        watchdog: Mutex::new(Watchdog::new(options.watchdog_timeout)),
        realtime_speed,
        events_sent: Mutex::new(0),
        state_pub,
        events_pub,
    });
    let mut services = command_services(session, keys, &shared).await?;
    services.extend(query_services(session, keys, &shared, topics).await?);
    let (watch, driver) = match realtime_speed {
        Some(speed) => (
            watch_executive(session, keys, &shared).await?,
            Some(tokio::spawn(drive(shared.clone(), speed))),
        ),
        None => (Vec::new(), None),
    };
    let ticker = tokio::spawn(stream(
        session.clone(),
        keys.clone(),
        shared.clone(),
        depth_pub,
    ));
    Ok(SimService {
        shared,
        _services: services,
        _watch: watch,
        ticker,
        driver,
    })
}

/// The `robot/cmd/*` queryables.
async fn command_services(
    session: &Session,
    keys: &Keys,
    shared: &Arc<Shared>,
) -> Result<Vec<Service>, ServiceError> {
    Ok(vec![
        command(
            session,
            keys,
            topics::BASE_COMMAND,
            shared,
            Simulation::base,
        )
        .await?,
        command(
            session,
            keys,
            topics::TORSO_COMMAND,
            shared,
            Simulation::torso,
        )
        .await?,
        command(
            session,
            keys,
            topics::HEAD_COMMAND,
            shared,
            Simulation::head,
        )
        .await?,
        command(session, keys, topics::ARM_COMMAND, shared, Simulation::arm).await?,
        command(
            session,
            keys,
            topics::GRIPPER_COMMAND,
            shared,
            Simulation::gripper,
        )
        .await?,
        command(
            session,
            keys,
            topics::COMPLIANCE_COMMAND,
            shared,
            Simulation::compliance,
        )
        .await?,
        command(
            session,
            keys,
            topics::STOP_COMMAND,
            shared,
            Simulation::stop,
        )
        .await?,
        command(
            session,
            keys,
            topics::POUR_COMMAND,
            shared,
            Simulation::pour,
        )
        .await?,
    ])
}

/// The state query, the camera trigger and the operator's answers.
async fn query_services(
    session: &Session,
    keys: &Keys,
    shared: &Arc<Shared>,
    topics: Vec<String>,
) -> Result<Vec<Service>, ServiceError> {
    let s = shared.clone();
    let mut services = vec![
        topics::ROBOT_STATE_QUERY
            .serve_any_request(session, keys, move || {
                let s = s.clone();
                async move {
                    let mut sim = lock(&s.sim);
                    sim.tick();
                    Ok::<RobotState, String>(sim.state())
                }
            })
            .await?,
    ];
    let s = shared.clone();
    services.push(
        topics::SIM_SCORE
            .serve_any_request(session, keys, move || {
                let s = s.clone();
                async move {
                    let mut sim = lock(&s.sim);
                    sim.tick();
                    Ok::<_, String>(sim.score())
                }
            })
            .await?,
    );
    let s = shared.clone();
    services.push(
        topics::CAMERA_TRIGGER
            .serve(session, keys, move |t: CameraTrigger| trigger(s.clone(), t))
            .await?,
    );
    for topic in topics {
        let s = shared.clone();
        let key = keys.operator(&topic);
        services.push(
            interfaces::serve(session, &key, move |question: OperatorMessage| {
                let s = s.clone();
                let topic = topic.clone();
                async move {
                    tracing::info!(%topic, from = %question.from, text = %question.text, "asked");
                    lock(&s.sim)
                        .operator
                        .answer(&topic)
                        .ok_or_else(|| format!("nobody answers on operator/{topic}"))
                }
            })
            .await?,
        );
    }
    Ok(services)
}

/// Renders one frame on demand.
async fn trigger(shared: Arc<Shared>, t: CameraTrigger) -> Result<DepthFrame, String> {
    let (w, h) = match t.resolution {
        None => {
            let [w, h] = lock(&shared.sim).settings().camera;
            (w, h)
        }
        Some((w, h)) => {
            if let Some(e) = crate::render::resolution_error(w, h) {
                return Err(format!("camera trigger {e}"));
            }
            (w, h)
        }
    };
    tokio::task::spawn_blocking(move || lock(&shared.sim).render(w, h).frame)
        .await
        .map_err(|e| format!("the renderer failed: {e}"))
}

/// Streams depth frames at the simulated camera rate while someone subscribes, the state at the
/// same rate, and the timed operator messages.
async fn stream(
    session: Session,
    keys: Keys,
    shared: Arc<Shared>,
    depth_pub: TopicPublisher<DepthFrame>,
) {
    let (rate, speed) = {
        let sim = lock(&shared.sim);
        (sim.settings().camera_rate_hz, sim.clock().speed())
    };
    let frame_period_s = 1.0 / rate;
    let wall_period = Duration::from_secs_f64((frame_period_s / speed.max(1.0)).max(0.005));
    let mut last_frame_s = f64::NEG_INFINITY;
    let mut interval = tokio::time::interval(wall_period);
    interval.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    loop {
        interval.tick().await;
        let (now, state, due, events) = {
            let mut sim = lock(&shared.sim);
            sim.tick();
            let now = sim.world.time_s;
            let due = sim.operator.due(now);
            let events = shared.drain_events(&sim);
            (now, sim.state(), due, events)
        };
        for (topic, msg) in due {
            match (
                session.declare_publisher(keys.operator(&topic)).await,
                codec::encode(&msg),
            ) {
                (Ok(p), Ok(bytes)) => {
                    if let Err(e) = p.put(bytes).await {
                        tracing::warn!(%topic, error = %e, "cannot publish operator message");
                    }
                }
                _ => tracing::warn!(%topic, "cannot publish operator message"),
            }
        }
        if now - last_frame_s < frame_period_s - 1e-9 {
            if !events.is_empty() {
                shared.publish(&state, events).await;
            }
            continue;
        }
        last_frame_s = now;
        shared.publish(&state, events).await;
        if !depth_pub.is_watched().await {
            continue;
        }
        let worker = shared.clone();
        match tokio::task::spawn_blocking(move || lock(&worker.sim).frame()).await {
            Ok(frame) => put(&depth_pub, &frame).await,
            Err(e) => tracing::warn!(error = %e, "renderer failed"),
        }
    }
}
