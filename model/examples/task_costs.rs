//! What each task's per-tick metrics cost the orchestrator, alone (pure):
//!
//! ```sh
//! cargo run --release -p swarm-model --example task_costs [N ...]
//! ```
//!
//! For N = 20, 100 and 1,000 (or the N given) on the shipped kinds of
//! deployment (the uniform cube, three clusters, a chain), the robots
//! random-walk with the model's process noise from tick to tick (D =
//! 0.05 km, no controller); each tick's true graph is built as the
//! orchestrator builds it, and the task's scorer observes the tick. It
//! prints the median CPU time of one tick's metrics for each task (the
//! dispersion scorer's λ₂ is reused while the graph's links stay the
//! same), that of dispersion's λ₂ and hull alone (computed afresh), and,
//! for scale, what
//! the orchestrator already spends on a tick's connectivity (the true
//! graph, its weak and strong components).

use std::time::Duration;

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use swarm_model::deployment::Deployment;
use swarm_model::task::{Dispersion, Flocking, Task, TaskContext, TickState};
use swarm_model::{Body, DVec3, graph, hull, laplacian};

const NOISE_KM: f64 = 0.05;

/// This thread's CPU time: what a computation costs whatever else the
/// machine runs (the shared 2-core machine is rarely idle).
fn cpu_now() -> Duration {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a valid timespec for the call to fill.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    Duration::new(t.tv_sec as u64, t.tv_nsec as u32)
}

/// The CPU time `f` takes, and what it returns.
fn timed<T>(f: impl FnOnce() -> T) -> (Duration, T) {
    let started = cpu_now();
    let value = f();
    (cpu_now() - started, value)
}

fn median(mut samples: Vec<Duration>) -> Duration {
    samples.sort();
    samples[samples.len() / 2]
}

fn shown(d: Duration) -> String {
    let us = d.as_secs_f64() * 1e6;
    if us >= 1e4 {
        format!("{:.1} ms", us / 1e3)
    } else {
        format!("{us:.1} µs")
    }
}

/// The deployment's positions at S(0) = `range_km` (the uniform cube as
/// the world draws it).
fn deploy(kind: &str, n: u32, range_km: f64) -> Vec<DVec3> {
    let (deployment, workspace) = match kind {
        "uniform" => {
            return (1..=n)
                .map(|id| {
                    use rand::RngExt;
                    let mut rng = swarm_model::streams::stream(
                        1,
                        swarm_model::streams::Purpose::InitialPosition,
                        id,
                        0,
                        0,
                    );
                    DVec3::new(rng.random(), rng.random(), rng.random()) * 20.0
                })
                .collect();
        }
        "clusters" => (
            Deployment::Clusters {
                clusters: 3,
                radius_km: 1.5,
                bridges: 1,
            },
            20.0 + 3.0 * range_km,
        ),
        _ => (
            Deployment::Chain {
                spacing_km: 0.9 * range_km,
            },
            f64::from(n) * range_km + 10.0,
        ),
    };
    deployment
        .positions(n, 1, workspace, range_km, false)
        .expect("the deployment fits")
        .expect("not the uniform cube")
        .into_iter()
        .map(DVec3::from_array)
        .collect()
}

fn main() {
    let sizes: Vec<u32> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("N is a number"))
        .collect();
    let sizes = if sizes.is_empty() {
        vec![20, 100, 1000]
    } else {
        sizes
    };
    let flocking = Flocking::default();
    let dispersion = Dispersion::default();
    let tasks = [
        ("rendezvous", Task::default(), 5.0),
        (
            "flocking",
            Task::Flocking(flocking.clone()),
            flocking.interaction_range_km(),
        ),
        (
            "dispersion",
            Task::Dispersion(dispersion.clone()),
            dispersion.range_km,
        ),
    ];
    println!(
        "median CPU time per tick of the metrics alone (one thread; ticks: 101 up to N = 100, 11 beyond)"
    );
    println!(
        "{:>5} {:>10} | {:>12} | {:>11} {:>11} {:>11} | {:>11} {:>11}",
        "N",
        "deployment",
        "connectivity",
        "rendezvous",
        "flocking",
        "dispersion",
        "λ₂ fresh",
        "hull"
    );
    let normal = Normal::new(0.0, NOISE_KM).expect("a positive std");
    for &n in &sizes {
        let ticks = if n <= 100 { 101 } else { 11 };
        let context = TaskContext {
            robots: n,
            dt_s: 1.0,
            max_time_s: 300.0,
            rendezvous_km: 3.0,
            max_range_km: 50.0,
            max_speed_km_s: 0.2,
            planar: false,
            seed: 1,
        };
        for kind in ["uniform", "clusters", "chain"] {
            let mut row = Vec::new();
            let mut connectivity = Vec::new();
            let (mut lambda2, mut hull_cost) = (Vec::new(), Vec::new());
            for (name, task, range_km) in &tasks {
                let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
                let mut bodies: Vec<Body> = deploy(kind, n, *range_km)
                    .into_iter()
                    .map(|p| Body::new(p, *range_km))
                    .collect();
                let velocities = vec![DVec3::new(0.05, 0.0, 0.0); n as usize];
                let mut scorer = task.scorer(&context);
                let mut samples = Vec::new();
                for tick in 0..ticks {
                    for b in &mut bodies {
                        b.position += DVec3::new(
                            normal.sample(&mut rng),
                            normal.sample(&mut rng),
                            normal.sample(&mut rng),
                        );
                    }
                    let (cost, adjacency) = timed(|| {
                        let adjacency = graph::adjacency(&bodies);
                        let alive = vec![true; bodies.len()];
                        let labels = graph::weak_labels(&adjacency, &alive);
                        std::hint::black_box((
                            graph::component_count(&labels),
                            graph::strong_components(&adjacency, &alive),
                        ));
                        adjacency
                    });
                    if *name == "rendezvous" {
                        connectivity.push(cost);
                    }
                    let state = TickState {
                        tick,
                        bodies: &bodies,
                        velocities: &velocities,
                        adjacency: &adjacency,
                        radio: None,
                        reported: &[],
                    };
                    let (cost, metrics) = timed(|| scorer.observe(&state));
                    std::hint::black_box(metrics);
                    samples.push(cost);
                    if *name == "dispersion" {
                        let alive = vec![true; bodies.len()];
                        let (cost, fresh) =
                            timed(|| laplacian::algebraic_connectivity(&adjacency, &alive));
                        std::hint::black_box(fresh);
                        lambda2.push(cost);
                        let positions: Vec<DVec3> = bodies.iter().map(|b| b.position).collect();
                        let (cost, measure) = timed(|| hull::hull_measure(&positions, false));
                        std::hint::black_box(measure);
                        hull_cost.push(cost);
                    }
                }
                std::hint::black_box(scorer.finish());
                row.push(median(samples));
            }
            println!(
                "{:>5} {:>10} | {:>12} | {:>11} {:>11} {:>11} | {:>11} {:>11}",
                n,
                kind,
                shown(median(connectivity)),
                shown(row[0]),
                shown(row[1]),
                shown(row[2]),
                shown(median(lambda2)),
                shown(median(hull_cost)),
            );
        }
    }
}
