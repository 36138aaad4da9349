//! Who sees whom: the one rule behind the radar's detections and the true
//! graph. Robot i detects robot j ≠ i iff both are alive, neither is
//! jammed, and ‖u_j − u_i‖ ≤ S_i(k). The rule is directed: i may see j while j does not
//! see i.

use glam::DVec3;

use crate::Body;

/// The robots `observer` (an index) detects, in index order, each with
/// its true relative position u_j − u_i. A dead or unknown observer
/// detects nothing.
pub fn seen_by(bodies: &[Body], observer: usize) -> impl Iterator<Item = (usize, DVec3)> + '_ {
    let from = bodies.get(observer).filter(|b| b.is_alive());
    bodies.iter().enumerate().filter_map(move |(j, to)| {
        (j != observer)
            .then(|| sees(from?, to))
            .flatten()
            .map(|r| (j, r))
    })
}

/// The rule for one ordered pair of distinct robots: `to`'s true position
/// relative to `from` if `from` (alive) detects it.
#[inline]
pub fn sees(from: &Body, to: &Body) -> Option<DVec3> {
    let relative = to.position - from.position;
    let both_radiate = from.is_alive() && to.is_alive() && !from.jammed && !to.jammed;
    (both_radiate && relative.length() <= from.range_km).then_some(relative)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::DeathCause;

    fn at(x: f64, range_km: f64) -> Body {
        Body::new(DVec3::new(x, 0.0, 0.0), range_km)
    }

    fn seen(bodies: &[Body], i: usize) -> Vec<usize> {
        seen_by(bodies, i).map(|(j, _)| j).collect()
    }

    #[test]
    fn range_is_inclusive_and_directed() {
        let bodies = [at(0.0, 5.0), at(5.0, 2.0), at(5.0 + 1e-9, 9.0)];
        assert_eq!(seen(&bodies, 0), [1]);
        assert!(seen(&bodies, 1).contains(&2) && !seen(&bodies, 1).contains(&0));
        assert_eq!(seen(&bodies, 2), [0, 1]);
        let relative: Vec<DVec3> = seen_by(&bodies, 0).map(|(_, r)| r).collect();
        assert_eq!(relative, [DVec3::new(5.0, 0.0, 0.0)]);
    }

    #[test]
    fn self_dead_and_unknown_robots_are_never_seen() {
        let mut bodies = [at(0.0, 50.0), at(0.0, 50.0), at(1.0, 50.0)];
        assert_eq!(seen(&bodies, 0), [1, 2]);
        bodies[1].destroy(DeathCause::Random);
        assert_eq!(seen(&bodies, 0), [2]);
        assert!(seen(&bodies, 1).is_empty(), "the dead see nothing");
        assert!(seen(&bodies, 7).is_empty());
    }

    #[test]
    fn a_jammed_robot_neither_sees_nor_is_seen() {
        let mut bodies = [at(0.0, 50.0), at(1.0, 50.0), at(2.0, 50.0)];
        bodies[1].jammed = true;
        assert_eq!(seen(&bodies, 0), [2]);
        assert_eq!(seen(&bodies, 2), [0]);
        assert!(seen(&bodies, 1).is_empty());
    }
}
