//! A robot agent in Rust to start from (README "Write your own agent"):
//! it heads for the centroid of what it sees, `gain` times its distance
//! per second, and, once it has seen fewer than `want` robots for two ticks
//! in a row, stays put and grows its radar range by `grow_km` a tick. Name
//! it in a scenario:
//!
//! ```toml
//! [[agent]]
//! robots = ["2-10"]
//! command = ["./target/release/examples/centroid-agent"]
//! params = { gain = 0.5, want = 3, grow_km = 1.0 }
//! ```
//!
//! Its state (ticks alone) is reset in `on_run`: one process serves every
//! run of a campaign while N stays the same.

use std::process::ExitCode;

use swarm_agent::{Context, Controller, DVec3, Decision, run_controller};

#[derive(Default)]
struct Centroid {
    gain: f64,
    want: usize,
    grow_km: f64,
    /// Ticks in a row this run with fewer than `want` robots in sight.
    alone: u64,
}

impl Controller for Centroid {
    fn on_run(&mut self, context: &mut Context) {
        // Parameters come with the process, the same for every run; a run's
        // settings (context.config) may differ from one run to the next.
        let params = &context.params;
        self.gain = params.f64_or("gain", 1.0);
        self.want = params.i64_or("want", 1).max(0) as usize;
        self.grow_km = params.f64_or("grow_km", 0.0);
        self.alone = 0;
        eprintln!(
            "centroid-agent {}: run {} with params {}",
            context.id, context.config.run, context.params
        );
    }

    fn decide(&mut self, detections: &[DVec3], range_km: f64, context: &mut Context) -> Decision {
        // A value of its own, beside the ground truth in agent_values.csv.
        context.log("seen", detections.len() as f64);
        let config = &context.config;
        if detections.len() < self.want {
            // Alone for two ticks in a row: look further.
            self.alone += 1;
            let range = match self.alone >= 2 {
                true => (range_km + self.grow_km).min(config.max_range_km),
                false => range_km,
            };
            return Decision::new(DVec3::ZERO, range);
        }
        self.alone = 0;
        let centroid = detections.iter().sum::<DVec3>() / detections.len().max(1) as f64;
        // The world caps a speed above Ms (and counts it): cap it here.
        let velocity = (centroid * self.gain).clamp_length_max(config.max_speed_km_s);
        Decision::new(velocity, range_km)
    }
}

fn main() -> ExitCode {
    run_controller(Centroid::default())
}
