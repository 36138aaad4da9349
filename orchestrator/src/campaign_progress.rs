//! `swarm campaign`'s progress on stderr: a bar with ETA and runs/s on a
//! terminal, a plain line every few seconds otherwise.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

pub struct CampaignProgress {
    bar: Option<indicatif::ProgressBar>,
    total: usize,
    started: Instant,
    last_line: Instant,
}

impl CampaignProgress {
    /// Progress over `total` runs, from now.
    pub fn new(total: usize) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = indicatif::ProgressBar::new(total as u64);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} runs, {per_sec}, ETA {eta}",
                )
                .expect("valid template"),
            );
            crate::progress::put_on_screen(Some(&bar));
            bar
        });
        Self {
            bar,
            total,
            started: Instant::now(),
            last_line: Instant::now(),
        }
    }

    /// `done` runs of the total are recorded.
    pub fn advance(&mut self, done: usize) {
        if let Some(bar) = &self.bar {
            bar.set_position(done as u64);
        } else if self.last_line.elapsed() >= Duration::from_secs(5) || done == self.total {
            self.last_line = Instant::now();
            let secs = self.started.elapsed().as_secs_f64();
            let rate = done as f64 / secs.max(1e-9);
            let eta = (self.total - done) as f64 / rate.max(1e-9);
            eprintln!(
                "swarm campaign: {done}/{} runs, {rate:.1} runs/s, ETA {eta:.0} s",
                self.total
            );
        }
    }

    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            crate::progress::put_on_screen(None);
            bar.finish_and_clear();
        }
    }
}
