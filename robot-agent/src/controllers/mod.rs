//! The robot's controllers: pure functions from its own detections and its
//! current radar range to a velocity and the range for the next step.
//!
//! Nothing here knows about processes or shared memory, so every rule of
//! MODEL.md ("Controllers", "Tasks") is tested directly; the agent loop
//! only calls [`decide`] (the paper's rendezvous) or [`decide_for_task`]
//! (any task: the one place a task is mapped to its law).

pub mod adaptive_range;
pub mod consensus;
pub mod dispersion;
pub mod flocking;
pub mod parallel_circumcenter;

pub use glam::DVec3;
pub use swarm_agent::Decision;
pub use swarm_model::ControllerKind;
use swarm_model::task::Task;

/// Everything a controller needs besides its detections (MODEL.md symbols:
/// Ms, dt, M, N_min, β, S_u).
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerParams {
    pub kind: ControllerKind,
    /// Ms.
    pub max_speed_km_s: f64,
    /// dt, > 0.
    pub dt_s: f64,
    /// M: the line search tries λ ∈ {1/M, …, 1}.
    pub lambda_steps: u32,
    /// Aim at T instead of overshooting it when ‖T‖ < Ms·dt (off in the paper).
    pub clamp_to_target: bool,
    /// N_min.
    pub n_min: u32,
    /// β.
    pub range_step_km: f64,
    /// S_u.
    pub max_range_km: f64,
}

/// One robot's step-k decision from its own detections (relative positions,
/// self at the origin) and its current range S_i(k).
pub fn decide(params: &ControllerParams, detections: &[DVec3], range_km: f64) -> Decision {
    let circumcenter_velocity = || {
        parallel_circumcenter::velocity(
            detections,
            range_km,
            params.max_speed_km_s,
            params.dt_s,
            params.lambda_steps,
            params.clamp_to_target,
        )
    };
    match params.kind {
        ControllerKind::P => Decision {
            velocity_km_s: circumcenter_velocity(),
            next_range_km: adaptive_range::next_range(
                detections.len(),
                range_km,
                params.n_min,
                params.range_step_km,
                params.max_range_km,
            ),
        },
        ControllerKind::R => Decision {
            velocity_km_s: circumcenter_velocity(),
            next_range_km: range_km,
        },
        ControllerKind::Static => Decision {
            velocity_km_s: DVec3::ZERO,
            next_range_km: range_km,
        },
    }
}

/// One robot's step-k decision for `task`: the rendezvous runs `params.kind`
/// ([`decide`]); flocking and dispersion run their own law with
/// `params`' Ms, dt, M and S_u; a `Static` robot (the anchor) stays still
/// in every task.
pub fn decide_for_task(
    task: &Task,
    params: &ControllerParams,
    detections: &[DVec3],
    range_km: f64,
) -> Decision {
    match task {
        _ if params.kind == ControllerKind::Static => decide(params, detections, range_km),
        Task::Rendezvous(_) => decide(params, detections, range_km),
        Task::Flocking(law) => {
            flocking::decide(law, detections, params.max_speed_km_s, params.max_range_km)
        }
        Task::Dispersion(law) => dispersion::decide(
            law,
            detections,
            params.max_speed_km_s,
            params.dt_s,
            params.lambda_steps,
            params.max_range_km,
        ),
        // The robots hold still; the law itself is in the messages
        // (`consensus::update`, run by the agent with its inbox).
        Task::Consensus(law) => Decision {
            velocity_km_s: DVec3::ZERO,
            next_range_km: law.range_km,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_model::task::{Dispersion, Flocking};

    fn params(kind: ControllerKind) -> ControllerParams {
        ControllerParams {
            kind,
            max_speed_km_s: 0.2,
            dt_s: 1.0,
            lambda_steps: 10,
            clamp_to_target: false,
            n_min: 5,
            range_step_km: 5.0,
            max_range_km: 50.0,
        }
    }

    #[test]
    fn p_moves_and_grows_its_range_when_lonely() {
        let d = decide(
            &params(ControllerKind::P),
            &[DVec3::new(4.0, 0.0, 0.0)],
            5.0,
        );
        assert_eq!(d.velocity_km_s, DVec3::new(0.2, 0.0, 0.0));
        assert_eq!(d.next_range_km, 10.0);
    }

    #[test]
    fn p_keeps_its_range_with_enough_neighbours() {
        let dets = [DVec3::new(1.0, 0.0, 0.0); 5];
        let d = decide(&params(ControllerKind::P), &dets, 5.0);
        assert_eq!(d.next_range_km, 5.0);
    }

    #[test]
    fn p_grows_its_range_without_neighbours_but_stays_put() {
        let d = decide(&params(ControllerKind::P), &[], 5.0);
        assert_eq!(d.velocity_km_s, DVec3::ZERO);
        assert_eq!(d.next_range_km, 10.0);
    }

    #[test]
    fn r_moves_like_p_but_keeps_its_range() {
        let dets = [DVec3::new(4.0, 0.0, 0.0)];
        let p = decide(&params(ControllerKind::P), &dets, 5.0);
        let r = decide(&params(ControllerKind::R), &dets, 5.0);
        assert_eq!(r.velocity_km_s, p.velocity_km_s);
        assert_eq!(r.next_range_km, 5.0);
    }

    #[test]
    fn static_never_moves_nor_changes_range() {
        let d = decide(
            &params(ControllerKind::Static),
            &[DVec3::new(4.0, 0.0, 0.0)],
            5.0,
        );
        assert_eq!(d.velocity_km_s, DVec3::ZERO);
        assert_eq!(d.next_range_km, 5.0);
    }

    #[test]
    fn each_task_runs_its_own_law_and_the_anchor_stays_still() {
        let dets = [DVec3::new(3.0, 0.0, 0.0)];
        let p = params(ControllerKind::P);
        let rendezvous = decide_for_task(&Task::default(), &p, &dets, 5.0);
        assert_eq!(rendezvous, decide(&p, &dets, 5.0));
        let f = Flocking::default();
        let flock = decide_for_task(&Task::Flocking(f.clone()), &p, &dets, 5.0);
        assert_eq!(flock, flocking::decide(&f, &dets, 0.2, 50.0));
        assert_ne!(flock, rendezvous);
        let d = Dispersion::default();
        let spread = decide_for_task(&Task::Dispersion(d.clone()), &p, &dets, 5.0);
        assert_eq!(spread, dispersion::decide(&d, &dets, 0.2, 1.0, 10, 50.0));
        for task in [Task::default(), Task::Flocking(f), Task::Dispersion(d)] {
            let anchor = decide_for_task(&task, &params(ControllerKind::Static), &dets, 5.0);
            assert_eq!(anchor.velocity_km_s, DVec3::ZERO, "{}", task.kind());
            assert_eq!(anchor.next_range_km, 5.0);
        }
    }
}
