//! A Rust agent that talks (README "Robots that talk"): every tick it
//! broadcasts a message of the run's largest size, `[radio] max_bytes`
//! (its id, then the tick, then filler), counts what it heard under
//! `heard`, and keeps still. The radio benchmark runs it
//! (scripts/radio_bench.py); it is also the one-function shape of a Rust
//! controller that talks:
//!
//! ```toml
//! [radio]
//! [[agent]]
//! robots = ["1-20"]
//! command = ["./target/release/examples/chatter-agent"]
//! params = { log = true }
//! ```
//!
//! In a run without `[radio]` its messages are refused and it only keeps
//! still; with `params = { mute = true }` it sends nothing (what the radio
//! costs when nobody talks).

use std::process::ExitCode;

use swarm_agent::{Context, DVec3, Decision, run_agent};

fn main() -> ExitCode {
    run_agent(
        |_detections: &[DVec3], range_km: f64, context: &mut Context| {
            if context.params.bool_or("log", false) {
                context.log("heard", context.inbox.len() as f64);
            }
            let mute = context.params.bool_or("mute", false);
            if let Some(max) = context.radio_max_bytes().filter(|_| !mute) {
                let mut message = Vec::with_capacity(max);
                message.extend_from_slice(&context.id.to_le_bytes());
                message.extend_from_slice(&context.tick.to_le_bytes());
                message.resize(max, 0xA5);
                message.truncate(max);
                // Refused only beyond one a tick, which this never sends.
                let _ = context.send(&message);
            }
            Decision::new(DVec3::ZERO, range_km)
        },
    )
}
