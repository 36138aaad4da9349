//! The flocking and dispersion laws reach their tasks' success on stated
//! scenarios, in the model's step without processes (MODEL.md "One step
//! k": sense with S_i(k), control, range update, move with noise): the
//! laws of `controllers/` and the tasks' own scorers of the model crate,
//! on the paper's noise (D = 0.05 km, D_R = 0.01 km), dt = 1 s, Ms =
//! 0.2 km/s, M = 10, no anchor. The end-to-end runs of the same
//! scenarios are the orchestrator's to test.

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use robot_agent::controllers::{ControllerKind, ControllerParams, DVec3, decide_for_task};
use swarm_model::task::{Dispersion, Flocking, Task, TaskContext, TaskSummary, TickState};
use swarm_model::{Body, graph, sensing};

/// A run of `ticks` ticks of `task` from `start`, every robot on the law.
pub fn simulate(
    task: &Task,
    start: &[DVec3],
    ticks: u64,
    seed: u64,
) -> (TaskSummary, Vec<Vec<f64>>) {
    let n = start.len();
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
    let context = TaskContext {
        robots: n as u32,
        dt_s: 1.0,
        max_time_s: ticks as f64,
        rendezvous_km: 3.0,
        max_range_km: 50.0,
        max_speed_km_s: 0.2,
        planar: false,
        seed,
    };
    task.validate(&context).expect("the task is valid");
    let range = task.radar_range_km().expect("the law keeps a range");
    let mut bodies: Vec<Body> = start.iter().map(|&p| Body::new(p, range)).collect();
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let process = Normal::new(0.0, 0.05).unwrap();
    let radar = Normal::new(0.0, 0.01).unwrap();
    let mut noise =
        |d: &Normal<f64>| DVec3::new(d.sample(&mut rng), d.sample(&mut rng), d.sample(&mut rng));
    let mut scorer = task.scorer(&context);
    let mut timeline = Vec::new();
    for tick in 0..=ticks {
        let decisions: Vec<_> = (0..n)
            .map(|i| {
                let detections: Vec<DVec3> = sensing::seen_by(&bodies, i)
                    .map(|(_, r)| r + noise(&radar))
                    .collect();
                decide_for_task(task, &params, &detections, bodies[i].range_km)
            })
            .collect();
        let velocities: Vec<DVec3> = decisions.iter().map(|d| d.velocity_km_s).collect();
        let adjacency = graph::adjacency(&bodies);
        timeline.push(scorer.observe(&TickState {
            tick,
            bodies: &bodies,
            velocities: &velocities,
            adjacency: &adjacency,
            radio: None,
            reported: &[],
        }));
        for (body, d) in bodies.iter_mut().zip(&decisions) {
            body.position += d.velocity_km_s * params.dt_s + noise(&process);
            body.range_km = d.next_range_km;
        }
    }
    (scorer.finish(), timeline)
}

/// N robots uniform in a cube of `side_km`, from `seed`.
pub fn cube(n: usize, side_km: f64, seed: u64) -> Vec<DVec3> {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let unit = rand_distr::Uniform::new(0.0, side_km).unwrap();
    (0..n)
        .map(|_| {
            DVec3::new(
                unit.sample(&mut rng),
                unit.sample(&mut rng),
                unit.sample(&mut rng),
            )
        })
        .collect()
}

#[test]
fn twenty_robots_in_a_10_km_cube_form_a_lattice_and_keep_it() {
    // The proximity graph within r = 6 km is in one piece at the start:
    // the α-lattice does not join pieces beyond r (Olfati-Saber's
    // fragmentation), and nothing here knows where the others are.
    for seed in 1..=4 {
        let start = cube(20, 10.0, seed);
        let (summary, timeline) = simulate(&Task::Flocking(Flocking::default()), &start, 300, seed);
        let TaskSummary::Flocking(s) = summary else {
            unreachable!()
        };
        let energy: Vec<f64> = timeline.iter().map(|m| m[3]).collect();
        println!(
            "seed {seed}: {s:?}\nenergy every 30 ticks: {:?}",
            energy.iter().step_by(30).collect::<Vec<_>>()
        );
        assert!(s.outcome.success && s.outcome.success_at_end, "{s:?}");
        assert!(s.outcome.time_to_success_s < Some(120.0), "{s:?}");
        assert!(
            energy[0] > 5.0 * s.last.deviation_energy,
            "it formed: {energy:?}"
        );
        assert!(s.last.order > 0.9, "the flock migrates together: {s:?}");
    }
}

#[test]
fn twenty_robots_in_a_5_km_cube_spread_out_in_one_piece() {
    for seed in 1..=4 {
        let start = cube(20, 5.0, seed);
        let (summary, timeline) =
            simulate(&Task::Dispersion(Dispersion::default()), &start, 300, seed);
        let TaskSummary::Dispersion(s) = summary else {
            unreachable!()
        };
        let hull: Vec<f64> = timeline.iter().map(|m| m[0]).collect();
        println!(
            "seed {seed}: {s:?}\nhull every 30 ticks: {:?}",
            hull.iter().step_by(30).collect::<Vec<_>>()
        );
        assert!(s.outcome.success && s.outcome.success_at_end, "{s:?}");
        assert!(s.outcome.time_to_success_s < Some(120.0), "{s:?}");
        assert!(
            s.hull_volume_plateau > 20.0 * hull[0],
            "it spread: {hull:?}"
        );
        assert!(timeline.iter().all(|m| m[1] == 1.0), "always in one piece");
        assert!(s.last.min_neighbours >= Dispersion::default().k, "{s:?}");
    }
}
