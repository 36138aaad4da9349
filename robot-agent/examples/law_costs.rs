//! What one robot's decision costs under each task's law, alone (pure):
//!
//! ```sh
//! cargo run --release -p robot-agent --example law_costs
//! ```
//!
//! For 5, 20, 100 and 1,000 detections (a robot of a swarm of N sees at
//! most N − 1), spread within the law's range, the median time of one
//! decision of [P] (the rendezvous), flocking and dispersion, over 2,001
//! decisions each, and each law's time as a multiple of [P]'s.

use std::time::{Duration, Instant};

use rand::{RngExt, SeedableRng};
use robot_agent::controllers::{ControllerKind, ControllerParams, DVec3, decide_for_task};
use swarm_model::task::{Dispersion, Flocking, Task};

fn median(mut samples: Vec<Duration>) -> Duration {
    samples.sort();
    samples[samples.len() / 2]
}

fn main() {
    let params = ControllerParams {
        kind: ControllerKind::P,
        max_speed_km_s: 0.2,
        dt_s: 1.0,
        lambda_steps: 10,
        clamp_to_target: false,
        n_min: 5,
        range_step_km: 5.0,
        max_range_km: 50.0,
    };
    let laws = [
        ("P", Task::default(), 5.0),
        ("flocking", Task::Flocking(Flocking::default()), 6.0),
        ("dispersion", Task::Dispersion(Dispersion::default()), 10.0),
    ];
    println!("median time of one decision (2,001 decisions each)");
    println!(
        "{:>10} | {:>10} {:>10} {:>10} | {:>8} {:>10}",
        "detections", "P", "flocking", "dispersion", "flock/P", "disp/P"
    );
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
    for count in [5usize, 20, 100, 1000] {
        let mut medians = Vec::new();
        for (_, task, range_km) in &laws {
            let detections: Vec<DVec3> = (0..count)
                .map(|_| {
                    let direction = DVec3::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                    );
                    direction.normalize_or_zero() * rng.random_range(0.0..*range_km)
                })
                .collect();
            let samples: Vec<Duration> = (0..2001)
                .map(|_| {
                    let started = Instant::now();
                    std::hint::black_box(decide_for_task(task, &params, &detections, *range_km));
                    started.elapsed()
                })
                .collect();
            medians.push(median(samples));
        }
        let us = |d: Duration| d.as_secs_f64() * 1e6;
        println!(
            "{:>10} | {:>8.2} µs {:>7.2} µs {:>7.2} µs | {:>7.1}× {:>9.1}×",
            count,
            us(medians[0]),
            us(medians[1]),
            us(medians[2]),
            us(medians[1]) / us(medians[0]),
            us(medians[2]) / us(medians[0]),
        );
    }
}
