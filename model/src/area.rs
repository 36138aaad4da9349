//! Spheres in the workspace: the robots an area kill destroys at once, and
//! the robots a jam silences while it lasts (MODEL.md "Correlated failures
//! and jamming"). Both hold what is inside or on the sphere's surface, as a
//! radar range holds what is at exactly that distance.

use glam::DVec3;
use rand::RngExt;

use crate::Body;
use crate::streams::{Purpose, stream};

/// A ball of the workspace (km).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    pub center: DVec3,
    pub radius_km: f64,
}

impl Sphere {
    pub fn holds(&self, position: DVec3) -> bool {
        position.distance(self.center) <= self.radius_km
    }

    /// The live robots inside, by index.
    pub fn live_inside(&self, bodies: &[Body]) -> Vec<usize> {
        (0..bodies.len())
            .filter(|&i| bodies[i].is_alive() && self.holds(bodies[i].position))
            .collect()
    }
}

/// A jam: from tick `from_tick` up to (not including) `until_tick`, a live
/// robot inside `sphere` neither detects nor is detected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jam {
    pub from_tick: u64,
    pub until_tick: u64,
    pub sphere: Sphere,
}

impl Jam {
    pub fn is_active(&self, tick: u64) -> bool {
        (self.from_tick..self.until_tick).contains(&tick)
    }
}

/// Sets every body's `jammed` flag for `tick`: alive and inside an active
/// jam. Positions are the tick's, so a robot that drives out of the sphere
/// is heard again at the next tick.
/// `jams` is any cloneable iterator, so that the world can pass its
/// schedule's jams at every tick without collecting them.
pub fn mark_jammed<I>(bodies: &mut [Body], jams: I, tick: u64)
where
    I: IntoIterator<Item = Jam>,
    I::IntoIter: Clone,
{
    let active = jams.into_iter().filter(|jam| jam.is_active(tick));
    for body in bodies.iter_mut() {
        body.jammed = body.is_alive() && active.clone().any(|jam| jam.sphere.holds(body.position));
    }
}

/// The robot an area kill with `center = "random-robot"` is centred on: a
/// live robot drawn with stream(seed, Victim, 3, 0, tick); None when none
/// is alive.
pub fn choose_center_robot(bodies: &[Body], seed: u64, tick: u64) -> Option<usize> {
    let live: Vec<usize> = (0..bodies.len())
        .filter(|&i| bodies[i].is_alive())
        .collect();
    if live.is_empty() {
        return None;
    }
    let pick = stream(seed, Purpose::Victim, 3, 0, tick).random_range(0..live.len());
    Some(live[pick])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::DeathCause;

    fn on_x(xs: &[f64]) -> Vec<Body> {
        xs.iter()
            .map(|&x| Body::new(DVec3::new(x, 0.0, 0.0), 5.0))
            .collect()
    }

    fn ball(x: f64, radius_km: f64) -> Sphere {
        Sphere {
            center: DVec3::new(x, 0.0, 0.0),
            radius_km,
        }
    }

    #[test]
    fn a_sphere_holds_its_surface_and_only_live_robots_count() {
        let mut bodies = on_x(&[0.0, 2.0, 2.0 + 1e-9, 1.0]);
        bodies[3].destroy(DeathCause::Random);
        assert_eq!(ball(0.0, 2.0).live_inside(&bodies), [0, 1]);
    }

    #[test]
    fn jams_silence_live_robots_inside_while_active() {
        let mut bodies = on_x(&[0.0, 1.0, 10.0, 0.5]);
        bodies[3].destroy(DeathCause::Random);
        let jam = Jam {
            from_tick: 5,
            until_tick: 8,
            sphere: ball(0.0, 1.0),
        };
        let jammed = |bodies: &[Body]| bodies.iter().map(|b| b.jammed).collect::<Vec<_>>();
        mark_jammed(&mut bodies, [jam], 4);
        assert_eq!(jammed(&bodies), [false; 4]);
        mark_jammed(&mut bodies, [jam], 5);
        assert_eq!(jammed(&bodies), [true, true, false, false]);
        mark_jammed(&mut bodies, [jam], 7);
        assert_eq!(jammed(&bodies), [true, true, false, false]);
        mark_jammed(&mut bodies, [jam], 8);
        assert_eq!(
            jammed(&bodies),
            [false; 4],
            "until_tick is the first free tick"
        );
    }

    #[test]
    fn the_center_robot_is_live_and_fixed_by_seed_and_tick() {
        let mut bodies = on_x(&[0.0, 1.0, 2.0, 3.0, 4.0]);
        bodies[2].destroy(DeathCause::Random);
        let picks: Vec<usize> = (0..200)
            .map(|tick| choose_center_robot(&bodies, 9, tick).unwrap())
            .collect();
        assert!(!picks.contains(&2));
        for v in [0, 1, 3, 4] {
            assert!(picks.contains(&v), "robot index {v} is never drawn");
        }
        assert_eq!(choose_center_robot(&bodies, 9, 17), Some(picks[17]));
        for b in &mut bodies {
            b.destroy(DeathCause::Random);
        }
        assert_eq!(choose_center_robot(&bodies, 9, 0), None);
    }
}
