//! The simulator's clock as the executive's clock, so Timeout, Delay and Sleep follow
//! simulated time in `mantis run`.

use std::time::Duration;

use futures::future::BoxFuture;

/// Longest wall-clock nap between two looks at the simulated time.
const MAX_NAP: Duration = Duration::from_millis(20);

/// Simulated time: it jumps with every command and runs at the simulation's speed between them.
#[derive(Debug, Clone)]
pub struct SimTime(pub sim::Clock);

impl executive::Clock for SimTime {
    fn now(&self) -> Duration {
        interfaces::seconds::clamped_duration(self.0.now_s())
    }

    fn sleep_until(&self, deadline: Duration) -> BoxFuture<'static, ()> {
        let clock = self.0.clone();
        Box::pin(async move {
            loop {
                let now_s = clock.now_s();
                let left_s = deadline.as_secs_f64() - now_s;
                if left_s <= 0.0 {
                    return;
                }
                let speed = clock.speed();
                let nap = if speed > 0.0 {
                    interfaces::seconds::clamped_duration(left_s / speed).min(MAX_NAP)
                } else {
                    MAX_NAP
                };
                tokio::time::sleep(nap).await;
            }
        })
    }
}
