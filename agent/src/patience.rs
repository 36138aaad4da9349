//! How long a robot waits for its detections before it looks anyway.

use std::time::{Duration, Instant};

use swarm_model::ClockMode;
use swarm_protocol::RunConfig;

/// The shortest a wait for detections lasts before the robot looks anyway.
const POLL: Duration = Duration::from_millis(50);

/// How long to wait for detections before looking anyway (a wake-up can
/// be lost). In lockstep, twice the last tick's interval, within [`POLL`]
/// and a quarter of the robot's deadline: a fixed 50 ms woke each robot of
/// a 100 ms tick (N = 1,000) two extra times per tick, a third of the
/// robots' CPU. In realtime the next detections are due one period after
/// the last: wait until a quarter period past that, then look every
/// quarter period (200 µs to 50 ms), so that a lost wake-up costs no tick
/// and a robot wakes once per tick when none is lost (polling every
/// quarter period all along made N = 100 at 100 Hz use 1.2 cores against
/// 0.8 and miss ten times as often).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Patience {
    last_detections: Option<Instant>,
    longest: Duration,
    poll: Duration,
    /// Realtime: the tick period (the poll is fixed by it).
    period: Option<Duration>,
}

impl Patience {
    pub(crate) fn new() -> Self {
        Self {
            last_detections: None,
            longest: POLL,
            poll: POLL,
            period: None,
        }
    }

    pub(crate) fn for_run(&mut self, config: &RunConfig) {
        self.period = (config.clock_mode() == Some(ClockMode::Realtime))
            .then(|| Duration::from_nanos(config.tick_period_ns()));
        match self.period {
            Some(period) => self.poll = (period / 4).clamp(Duration::from_micros(200), POLL),
            None => {
                self.longest =
                    (Duration::from_millis(u64::from(config.robot_timeout_ms)) / 4).max(POLL)
            }
        }
    }

    pub(crate) fn detections_came(&mut self) {
        let now = Instant::now();
        if let Some(last) = self.last_detections.replace(now)
            && self.period.is_none()
        {
            self.poll = (2 * (now - last)).clamp(POLL, self.longest);
        }
    }

    /// The next wait's timeout.
    pub(crate) fn timeout(&self) -> Duration {
        match (self.period, self.last_detections) {
            (Some(period), Some(last)) => {
                let due = last + period + self.poll;
                due.saturating_duration_since(Instant::now()).max(self.poll)
            }
            _ => self.poll,
        }
    }
}
