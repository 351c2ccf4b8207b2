//! The executive's heartbeat to the robot driver's watchdog: an [`interfaces::Heartbeat`] on
//! `mantis/<robot>/executive/heartbeat` every [`interfaces::HEARTBEAT_PERIOD`] while a run that
//! commands the robot is live (`docs/robot-motion.md`). The driver stops every motion when
//! the heartbeats stop (the process was killed, hangs, or lost its connection).

use interfaces::zenoh::Session;
use interfaces::{HEARTBEAT_PERIOD, Heartbeat, Keys, topics};

use crate::error::SkillError;

/// Publishes heartbeats until dropped.
#[derive(Debug)]
pub struct Heartbeats {
    task: tokio::task::JoinHandle<()>,
}

impl Heartbeats {
    /// Starts publishing the heartbeats of `keys`' robot on `session` (inside a tokio runtime).
    ///
    /// # Errors
    /// The publisher cannot be declared.
    pub async fn start(session: &Session, keys: &Keys) -> Result<Heartbeats, SkillError> {
        let publisher = topics::EXECUTIVE_HEARTBEAT
            .publisher(session, keys)
            .await
            .map_err(|e| SkillError::Task(e.to_string()))?;
        let task = tokio::spawn(async move {
            let mut interval = tokio::time::interval(HEARTBEAT_PERIOD);
            interval.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
            for sequence in 0u64.. {
                interval.tick().await;
                let beat = Heartbeat {
                    sequence,
                    period_s: HEARTBEAT_PERIOD.as_secs_f64(),
                };
                if let Err(e) = publisher.put(&beat).await {
                    tracing::debug!(error = %e, "cannot publish a heartbeat");
                }
            }
        });
        Ok(Heartbeats { task })
    }
}

impl Drop for Heartbeats {
    fn drop(&mut self) {
        self.task.abort();
    }
}
