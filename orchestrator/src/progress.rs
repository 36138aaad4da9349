//! `swarm run`'s progress on a terminal: one indicatif bar on stderr, first
//! the start-up (processes started and ready, of N + 2), then the ticks
//! (simulated time of the horizon, wall time, ticks/s and, in realtime,
//! the time scale achieved). A realtime run shows it from the start (it
//! paces itself on the wall clock, up to horizon / time_scale); a lockstep
//! run once it has taken a second, so that short runs print nothing but
//! their summary. Never drawn when stderr is not a terminal.

use std::io::IsTerminal;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use swarm_engine::scenario::{ClockMode, Scenario};
use swarm_engine::{Startup, StartupProgress};
use swarm_results::{ResultsError, Summary, Tick, TickSink};

/// A lockstep run's bar appears once the run has taken this long.
const SHOW_AFTER: Duration = Duration::from_secs(1);
/// The bar's text is remade at most this often (ticks come by the thousand).
const REDRAW_EVERY: Duration = Duration::from_millis(100);

/// The bar on the terminal now, if any: other text on stderr (children's
/// lines, warnings) is written above it instead of through it.
static ON_SCREEN: Mutex<Option<ProgressBar>> = Mutex::new(None);

/// Writes to stderr through `write`, with the bar (if one is drawn) lifted
/// for it and drawn again below.
pub fn above_the_bar(write: impl FnOnce()) {
    let bar = ON_SCREEN.lock().map(|bar| bar.clone()).unwrap_or_default();
    match bar {
        Some(bar) => bar.suspend(write),
        None => write(),
    }
}

/// Makes `bar` the one other text is written above (none: no bar).
pub fn put_on_screen(bar: Option<&ProgressBar>) {
    if let Ok(mut on_screen) = ON_SCREEN.lock() {
        *on_screen = bar.cloned();
    }
}

/// A run's progress bar, told of its start-up by the engine and of its
/// ticks through a [`TickProgress`].
pub struct Progress {
    bar: ProgressBar,
    begun: Instant,
    horizon_ticks: u64,
    dt_s: f64,
    /// Realtime: the time scale asked for.
    time_scale: Option<f64>,
    state: Mutex<State>,
}

#[derive(Default)]
struct State {
    shown: bool,
    /// Cleared: nothing is drawn any more.
    done: bool,
    last_drawn: Option<Instant>,
    /// The first tick received and when: the origin of the rates.
    first_tick: Option<(u64, Instant)>,
}

impl Progress {
    /// The progress of a run of `scenario`, if stderr is a terminal.
    pub fn on_terminal(scenario: &Scenario) -> Option<Arc<Self>> {
        std::io::stderr()
            .is_terminal()
            .then(|| Arc::new(Self::new(scenario)))
    }

    fn new(scenario: &Scenario) -> Self {
        let realtime = scenario.clock.mode == ClockMode::Realtime;
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
        bar.set_style(ProgressStyle::with_template("{bar:30} {msg}").expect("a valid template"));
        if realtime {
            bar.set_draw_target(ProgressDrawTarget::stderr());
            put_on_screen(Some(&bar));
        }
        Self {
            bar,
            begun: Instant::now(),
            horizon_ticks: scenario.horizon_ticks(),
            dt_s: scenario.dt_s,
            time_scale: realtime.then_some(scenario.clock.time_scale),
            state: Mutex::new(State {
                shown: realtime,
                ..State::default()
            }),
        }
    }

    /// Removes the bar from the terminal, for good.
    pub fn clear(&self) {
        let mut state = self.state.lock().expect("progress state");
        if !std::mem::replace(&mut state.done, true) {
            put_on_screen(None);
            self.bar.finish_and_clear();
        }
    }

    fn ticked(&self, tick: u64) {
        let now = Instant::now();
        let (first, since) = *self
            .state
            .lock()
            .expect("progress state")
            .first_tick
            .get_or_insert((tick, now));
        self.draw(now, tick, self.horizon_ticks, || {
            ticking_line(&Ticking {
                tick,
                horizon_ticks: self.horizon_ticks,
                dt_s: self.dt_s,
                ticks: tick.saturating_sub(first),
                wall_s: (now - since).as_secs_f64(),
                time_scale: self.time_scale,
            })
        });
    }

    /// Shows `line` with the bar at `position` of `length`, if the bar is
    /// shown (or now due) and was not redrawn just before.
    fn draw(&self, now: Instant, position: u64, length: u64, line: impl FnOnce() -> String) {
        let mut state = self.state.lock().expect("progress state");
        if state.done {
            return;
        }
        if !state.shown {
            if now - self.begun < SHOW_AFTER {
                return;
            }
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
            put_on_screen(Some(&self.bar));
            state.shown = true;
        } else if state.last_drawn.is_some_and(|at| now - at < REDRAW_EVERY) {
            return;
        }
        state.last_drawn = Some(now);
        self.bar.set_length(length);
        self.bar.set_position(position);
        self.bar.set_message(line());
    }
}

impl StartupProgress for Progress {
    fn starting(&self, now: Startup) {
        let elapsed_s = self.begun.elapsed().as_secs_f64();
        let length = u64::from(now.processes);
        self.draw(Instant::now(), u64::from(now.ready), length, || {
            startup_line(now, elapsed_s)
        });
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.clear();
    }
}

/// The run's ticks, handed to its [`Progress`].
pub struct TickProgress(pub Arc<Progress>);

impl TickSink for TickProgress {
    fn tick(&mut self, tick: &Tick) -> Result<(), ResultsError> {
        self.0.ticked(tick.tick);
        Ok(())
    }

    fn finish(self: Box<Self>, _: &Summary) -> Result<(), ResultsError> {
        self.0.clear();
        Ok(())
    }
}

/// The start-up's line.
pub fn startup_line(now: Startup, elapsed_s: f64) -> String {
    format!(
        "starting: {} of {} processes ready ({} started), {elapsed_s:.1} s",
        now.ready, now.processes, now.started
    )
}

/// What the ticking line says.
#[derive(Debug, Clone, Copy)]
pub struct Ticking {
    pub tick: u64,
    pub horizon_ticks: u64,
    pub dt_s: f64,
    /// Ticks since the first one received, `wall_s` ago.
    pub ticks: u64,
    pub wall_s: f64,
    /// Realtime: the time scale asked for.
    pub time_scale: Option<f64>,
}

/// The ticking line, e.g. `t = 42.0 of 300.0 s simulated, 4.2 s wall,
/// 10.0 ticks/s, time scale 9.98 (asked 10)`.
pub fn ticking_line(t: &Ticking) -> String {
    let mut line = format!(
        "t = {:.1} of {:.1} s simulated, {:.1} s wall",
        t.tick as f64 * t.dt_s,
        t.horizon_ticks as f64 * t.dt_s,
        t.wall_s
    );
    if t.ticks > 0 && t.wall_s > 0.0 {
        let rate = t.ticks as f64 / t.wall_s;
        line.push_str(&match rate {
            r if r >= 100.0 => format!(", {r:.0} ticks/s"),
            r => format!(", {r:.1} ticks/s"),
        });
        if let Some(asked) = t.time_scale {
            line.push_str(&format!(
                ", time scale {:.2} (asked {asked})",
                rate * t.dt_s
            ));
        }
    }
    line
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_startup_line_counts_ready_and_started_processes() {
        let now = Startup {
            processes: 1002,
            started: 1002,
            ready: 412,
        };
        assert_eq!(
            startup_line(now, 3.24),
            "starting: 412 of 1002 processes ready (1002 started), 3.2 s"
        );
    }

    #[test]
    fn a_realtime_ticking_line_gives_the_time_scale_asked_and_achieved() {
        let t = Ticking {
            tick: 42,
            horizon_ticks: 300,
            dt_s: 1.0,
            ticks: 40,
            wall_s: 4.0,
            time_scale: Some(10.0),
        };
        assert_eq!(
            ticking_line(&t),
            "t = 42.0 of 300.0 s simulated, 4.0 s wall, 10.0 ticks/s, time scale 10.00 (asked 10)"
        );
    }

    #[test]
    fn a_lockstep_ticking_line_has_no_time_scale_and_no_rate_before_a_second_tick() {
        let mut t = Ticking {
            tick: 5000,
            horizon_ticks: 10_000,
            dt_s: 0.1,
            ticks: 4990,
            wall_s: 2.0,
            time_scale: None,
        };
        assert_eq!(
            ticking_line(&t),
            "t = 500.0 of 1000.0 s simulated, 2.0 s wall, 2495 ticks/s"
        );
        t.ticks = 0;
        t.wall_s = 0.0;
        assert_eq!(
            ticking_line(&t),
            "t = 500.0 of 1000.0 s simulated, 0.0 s wall"
        );
    }
}
