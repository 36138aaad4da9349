//! A steered run's interventions as the scenario entries that cause them:
//! each kill a `[[failure]]` and each jam a `[[jam]]` at the tick the world
//! applied it, after the scenario's own (the world appended them so), and
//! a stop as the horizon. Pause, step, resume and rate change no result
//! and leave no entry.

use swarm_results::Intervention;

use super::{AreaAt, Request};
use crate::scenario::{Failure, Jam, Kill, Scenario};
use crate::wire;

/// The scenario that gives `scenario`'s run with `interventions` made, byte
/// for byte in lockstep.
pub fn replay(scenario: &Scenario, interventions: &[Intervention]) -> Scenario {
    let mut out = scenario.clone();
    let dt = scenario.dt_s;
    let at = |tick: u64| tick as f64 * dt;
    let requests: Vec<(u64, Request, &Intervention)> = interventions
        .iter()
        .filter_map(|i| Request::parse(&i.what).ok().map(|r| (i.tick, r, i)))
        .collect();
    let stop = requests
        .iter()
        .find(|(_, r, _)| *r == Request::Stop)
        .map(|(tick, _, _)| *tick);
    let mut jams = Vec::new();
    for (tick, request, record) in &requests {
        let failure = |kill: Kill| Failure {
            at_s: at(*tick),
            until_s: None,
            kill,
            count: None,
            fallback: None,
            repeat: None,
            radius_km: None,
            center_km: None,
            center: None,
        };
        let entry = match request {
            Request::KillRobot(id) => failure(Kill::Robot(*id)),
            Request::KillCutVertex => failure(Kill::CutVertex),
            Request::KillMaxDegree => failure(Kill::MaxDegree),
            Request::KillRandom(n) => Failure {
                count: Some(*n),
                ..failure(Kill::Random)
            },
            Request::KillArea {
                at: place,
                radius_km,
            } => {
                let mut f = Failure {
                    radius_km: Some(*radius_km),
                    ..failure(Kill::Area)
                };
                match place {
                    AreaAt::Point(c) => f.center_km = Some(*c),
                    AreaAt::Robot(_) => f.center_km = record.center_km,
                    AreaAt::RandomRobot => f.center = Some("random-robot".into()),
                }
                f
            }
            Request::Jam {
                center_km,
                radius_km,
            } => {
                jams.push((*tick, *center_km, *radius_km, None));
                continue;
            }
            Request::Unjam(j) => {
                if let Some(jam) = jams.get_mut(*j as usize - 1) {
                    jam.3 = Some(*tick);
                }
                continue;
            }
            Request::Pause | Request::Resume | Request::Step(_) | Request::Rate(_) => continue,
            Request::Stop => break,
        };
        out.failure.push(entry);
    }
    let end = stop.unwrap_or_else(|| swarm_model::horizon_ticks(scenario.max_time_s, dt));
    for (from, center_km, radius_km, until) in jams {
        out.jam.push(Jam {
            at_s: at(from),
            until_s: at(until.unwrap_or(end).min(end)),
            center_km,
            radius_km,
        });
    }
    if let Some(last) = stop {
        end_at(&mut out, scenario, last);
    }
    out
}

/// A stop at `last`: the horizon there, each failure at the tick it was
/// drawn for and kept only if it came by then, each jam cut there.
fn end_at(out: &mut Scenario, scenario: &Scenario, last: u64) {
    let dt = scenario.dt_s;
    let ticks = wire::failure_specs(scenario);
    out.max_time_s = last as f64 * dt;
    let own = scenario.failure.len();
    let mut kept = Vec::new();
    for (index, mut f) in std::mem::take(&mut out.failure).into_iter().enumerate() {
        let tick = match index < own {
            true => ticks[index].tick,
            false => (f.at_s / dt).round() as u64,
        };
        if tick > last {
            continue;
        }
        if f.until_s.take().is_some() {
            f.at_s = tick as f64 * dt;
        }
        kept.push(f);
    }
    out.failure = kept;
    out.jam.retain_mut(|jam| {
        jam.until_s = jam.until_s.min(out.max_time_s);
        (jam.at_s / dt).round() < (jam.until_s / dt).round()
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::from_toml_str;

    fn steered(tick: u64, what: &str) -> Intervention {
        Intervention {
            tick,
            what: what.into(),
            by: "test".into(),
            destroyed: None,
            center_km: None,
        }
    }

    #[test]
    fn kills_and_jams_follow_the_scenarios_own_at_their_ticks() {
        let s = from_toml_str("dt_s = 0.5\n[[failure]]\nat_s = 3.0\nkill = 2\n").unwrap();
        let mut around = steered(8, "kill area robot 4 2.5");
        around.center_km = Some([1.0, 2.0, 3.0]);
        let r = replay(
            &s,
            &[
                steered(4, "pause"),
                steered(4, "step 2"),
                steered(6, "kill cut-vertex"),
                steered(6, "jam 10,10,10 5"),
                around,
                steered(9, "unjam 1"),
                steered(9, "rate 20"),
            ],
        );
        assert_eq!(r.failure.len(), 3);
        assert_eq!(r.failure[0], s.failure[0]);
        assert_eq!(
            (r.failure[1].at_s, r.failure[1].kill),
            (3.0, Kill::CutVertex)
        );
        assert_eq!(r.failure[2].center_km, Some([1.0, 2.0, 3.0]));
        assert_eq!((r.jam[0].at_s, r.jam[0].until_s), (3.0, 4.5));
        assert_eq!(r.max_time_s, s.max_time_s);
        // The world's schedule and the replay's agree tick for tick.
        let ticks: Vec<u64> = wire::failure_specs(&r).iter().map(|f| f.tick).collect();
        assert_eq!(ticks, [6, 6, 8, 6]);
    }

    #[test]
    fn a_stop_is_the_horizon_and_what_came_after_it_goes() {
        let s = from_toml_str(
            "dt_s = 1.0\nmax_time_s = 300.0\n[[failure]]\nat_s = 10.0\nuntil_s = 20.0\nkill = \"random\"\n[[failure]]\nat_s = 200.0\nkill = 3\n[[jam]]\nat_s = 5.0\nuntil_s = 250.0\ncenter_km = [1.0, 1.0, 1.0]\nradius_km = 2.0\n",
        )
        .unwrap();
        let drawn = wire::failure_specs(&s)[0].tick;
        let r = replay(&s, &[steered(40, "jam 3,3,3 1"), steered(50, "stop")]);
        assert_eq!(r.max_time_s, 50.0);
        assert_eq!(r.failure.len(), 1, "the kill at 200 s never came");
        assert_eq!(
            (r.failure[0].at_s, r.failure[0].until_s),
            (drawn as f64, None)
        );
        assert_eq!(r.jam.len(), 2);
        assert!(r.jam.iter().all(|j| j.until_s == 50.0));
        assert!(crate::scenario::from_toml_str(&r.to_resolved_toml()).is_ok());
    }
}
