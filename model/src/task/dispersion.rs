//! Dispersion (MODEL.md "Tasks: dispersion"): spread out while each robot
//! keeps at least k neighbours in radar range. Each robot, on its own
//! anonymous detections, is pushed away from every neighbour by a spring
//! of the radar's reach while it has k of them within a safety fraction
//! of its range, and pulled to their centroid while it has fewer; a line
//! search keeps k (or all it has, if fewer) within that fraction, were
//! they to stay still. robot-agent's law is `controllers/dispersion.rs`,
//! Python's `dispersion_velocity`.
//!
//! Coverage is the hull of the largest weak component of the sensing
//! graph: its volume, or its area in a planar run. Success: that hull at
//! least a fraction of its plateau (the mean over the run's last
//! `plateau_s`) with the graph in one piece. The run goes on to the
//! horizon, so that a failure after success is seen.

use serde::{Deserialize, Serialize};

use super::{
    Metrics, Outcome, OutcomeTracker, TaskContext, TaskError, TickState, ensure, ensure_finite,
    ticks_in,
};
use crate::{graph, hull, laplacian};

/// `[task] kind = "dispersion"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Dispersion {
    /// The neighbours each robot keeps within `safety · range_km`.
    pub k: u32,
    /// The radar range the law keeps and reasons with (km).
    pub range_km: f64,
    /// Velocity per km of the spring or of the way to the centroid (1/s).
    pub gain: f64,
    /// The fraction of the range within which neighbours count as kept:
    /// the margin left for them to move.
    pub safety: f64,
    /// Success: the hull at least this fraction of its plateau...
    pub success_fraction: f64,
    /// ...the plateau being its mean over the run's last this long (s).
    pub plateau_s: f64,
    /// λ₂ is computed again at most this often (s; 0: at every tick whose
    /// links changed). Its cost grows as N³ (BENCHMARKS.md): between two
    /// computations the metric repeats the last one. Unset: every tick up
    /// to [`LAMBDA2_EVERY_TICK_UP_TO`] robots, every (N/100)² ticks beyond
    /// ([`Dispersion::lambda2_every_ticks`]), so that λ₂ stays a small part
    /// of a tick at any N.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lambda2_every_s: Option<f64>,
}

/// Up to this many robots λ₂ is computed at every tick by default: it costs
/// 0.3 ms at N = 100 against a 2 ms tick, and 240 ms at N = 1,000 against
/// a 37 ms one (BENCHMARKS.md "Tasks").
pub const LAMBDA2_EVERY_TICK_UP_TO: u32 = 100;

impl Default for Dispersion {
    fn default() -> Self {
        Self {
            k: 3,
            range_km: 10.0,
            gain: 0.05,
            safety: 0.8,
            success_fraction: 0.9,
            plateau_s: 30.0,
            lambda2_every_s: None,
        }
    }
}

/// The per-tick metrics' names.
pub const METRICS: &[&str] = &[
    "hull_volume",
    "components",
    "algebraic_connectivity",
    "min_neighbours",
];

/// One tick's metrics, over the live robots and the true sensing graph.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TickMetrics {
    /// The volume (km³) of the convex hull of the largest weak component
    /// (ties: the one with the smallest id), or in a planar run its area
    /// (km²); 0 when it spans none ([`hull::hull_measure`]).
    pub hull_volume: f64,
    /// Weak components (connectivity.csv's `weak_components`).
    pub components: u32,
    /// λ₂ of the weak graph's Laplacian ([`laplacian`]), 0 in pieces.
    pub algebraic_connectivity: f64,
    /// The fewest robots one live robot detects (0 when none is alive).
    pub min_neighbours: u32,
}

impl Metrics for TickMetrics {
    fn values(&self) -> Vec<f64> {
        vec![
            self.hull_volume,
            f64::from(self.components),
            self.algebraic_connectivity,
            f64::from(self.min_neighbours),
        ]
    }
}

/// Dispersion's own scores of one run; its score is the hull volume.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    #[serde(flatten)]
    pub outcome: Outcome,
    /// At the last tick.
    #[serde(flatten)]
    pub last: TickMetrics,
    /// The hull's mean over the run's last `plateau_s`.
    pub hull_volume_plateau: f64,
    /// Its largest value.
    pub hull_volume_max: f64,
}

impl Dispersion {
    pub fn validate(&self, context: &TaskContext) -> Result<(), TaskError> {
        ensure_finite(&[
            ("range_km", self.range_km),
            ("gain", self.gain),
            ("safety", self.safety),
            ("success_fraction", self.success_fraction),
            ("plateau_s", self.plateau_s),
            ("lambda2_every_s", self.lambda2_every_s.unwrap_or(0.0)),
        ])?;
        if let Some(every) = self.lambda2_every_s {
            ensure(
                (0.0..=context.max_time_s).contains(&every),
                "lambda2_every_s",
                every,
                format!(
                    "must be >= 0 and at most max_time_s = {} s",
                    context.max_time_s
                ),
            )?;
        }
        if context.robots as usize > laplacian::MAX_DENSE_ROBOTS {
            return Err(TaskError {
                key: "robots".into(),
                value: f64::from(context.robots),
                reason: format!(
                    "dispersion takes at most {} robots: its λ₂ is a dense eigenvalue problem \
                     (32 MB and seconds a computation at that size)",
                    laplacian::MAX_DENSE_ROBOTS
                ),
            });
        }
        ensure(
            self.k < context.robots,
            "k",
            f64::from(self.k),
            format!(
                "must be below robots = {}: a robot has at most N − 1 neighbours",
                context.robots
            ),
        )?;
        ensure(
            self.range_km > 0.0 && self.range_km <= context.max_range_km,
            "range_km",
            self.range_km,
            format!(
                "must be > 0 and at most radar.max_range_km = {} km",
                context.max_range_km
            ),
        )?;
        ensure(self.gain > 0.0, "gain", self.gain, "must be > 0")?;
        ensure(
            self.safety > 0.0 && self.safety <= 1.0,
            "safety",
            self.safety,
            "must be in (0, 1]: the fraction of the range neighbours are kept within",
        )?;
        ensure(
            self.success_fraction > 0.0 && self.success_fraction <= 1.0,
            "success_fraction",
            self.success_fraction,
            "must be in (0, 1]",
        )?;
        ensure(
            self.plateau_s > 0.0 && self.plateau_s <= context.max_time_s,
            "plateau_s",
            self.plateau_s,
            format!(
                "must be > 0 and at most max_time_s = {} s",
                context.max_time_s
            ),
        )
    }

    /// The ticks between two computations of λ₂ (0: every tick whose links
    /// changed): `lambda2_every_s`, or unset ⌈(N/100)²⌉ for N above
    /// [`LAMBDA2_EVERY_TICK_UP_TO`] (100 ticks at N = 1,000: 2.4 ms a tick
    /// on average), a rule of N alone so that a run's metrics do not
    /// depend on the machine.
    pub fn lambda2_every_ticks(&self, robots: u32, dt_s: f64) -> u64 {
        match self.lambda2_every_s {
            Some(every) => ticks_in(every, dt_s),
            None if robots <= LAMBDA2_EVERY_TICK_UP_TO => 0,
            None => {
                let n = u64::from(robots);
                let per = u64::from(LAMBDA2_EVERY_TICK_UP_TO);
                (n * n).div_ceil(per * per)
            }
        }
    }

    pub fn scorer(&self, context: &TaskContext) -> Scorer {
        Scorer {
            success_fraction: self.success_fraction,
            plateau_ticks: ticks_in(self.plateau_s, context.dt_s).max(1),
            dt_s: context.dt_s,
            planar: context.planar,
            lambda2: Lambda2Memo {
                every_ticks: self.lambda2_every_ticks(context.robots, context.dt_s),
                ..Lambda2Memo::default()
            },
            first_tick: None,
            first_failure: None,
            hull: Vec::new(),
            one_piece: Vec::new(),
            last: None,
        }
    }
}

/// The metrics of one tick: a pure function of the live robots' true
/// positions and the true sensing graph. `planar` measures areas.
pub fn metrics(tick: &TickState<'_>, planar: bool) -> TickMetrics {
    let alive = tick.alive();
    let labels = graph::weak_labels(tick.adjacency, &alive);
    let (hull_volume, components) = largest_hull(tick, &labels, planar);
    let algebraic_connectivity =
        laplacian::algebraic_connectivity(tick.adjacency, &alive).unwrap_or(0.0);
    TickMetrics {
        hull_volume,
        components,
        algebraic_connectivity,
        min_neighbours: min_neighbours(tick, &alive),
    }
}

/// The hull of the largest weak component, and how many there are.
fn largest_hull(tick: &TickState<'_>, labels: &[Option<usize>], planar: bool) -> (f64, u32) {
    let mut sizes = vec![0usize; labels.len()];
    for label in labels.iter().flatten() {
        sizes[*label] += 1;
    }
    let components = graph::component_count(labels) as u32;
    // The largest; ties to the smallest label, its smallest index.
    let Some(largest) = (0..sizes.len())
        .rev()
        .max_by_key(|&l| sizes[l])
        .filter(|&l| sizes[l] > 0)
    else {
        return (0.0, components);
    };
    let points: Vec<glam::DVec3> = (0..labels.len())
        .filter(|&v| labels[v] == Some(largest))
        .map(|v| tick.bodies[v].position)
        .collect();
    (hull::hull_measure(&points, planar), components)
}

fn min_neighbours(tick: &TickState<'_>, alive: &[bool]) -> u32 {
    (0..tick.bodies.len())
        .filter(|&i| alive[i])
        .map(|i| {
            tick.adjacency.get(i).map_or(0, |out| {
                out.iter()
                    .filter(|&&j| alive.get(j).copied().unwrap_or(false))
                    .count()
            })
        })
        .min()
        .unwrap_or(0) as u32
}

/// λ₂ depends only on the weak graph's links, not on where the robots are:
/// a tick with the same links as the last computed one has the same λ₂.
/// Otherwise it is computed again, at most every `every_ticks` ticks.
#[derive(Debug, Clone, Default)]
struct Lambda2Memo {
    every_ticks: u64,
    links: Vec<(u32, u32)>,
    alive: Vec<bool>,
    computed: Option<(u64, f64)>,
}

impl Lambda2Memo {
    fn get(&mut self, tick: &TickState<'_>, alive: Vec<bool>) -> f64 {
        // Within the spacing the links need not even be listed (at N =
        // 1,000 listing and sorting them costs more than the rest).
        if let Some((at, value)) = self.computed
            && tick.tick < at + self.every_ticks
        {
            return value;
        }
        let mut links: Vec<(u32, u32)> = Vec::new();
        for (i, out) in tick.adjacency.iter().enumerate() {
            for &j in out {
                if alive.get(i) == Some(&true) && alive.get(j) == Some(&true) && i != j {
                    links.push((i.min(j) as u32, i.max(j) as u32));
                }
            }
        }
        links.sort_unstable();
        links.dedup();
        match self.computed {
            Some((_, value)) if links == self.links && alive == self.alive => value,
            _ => {
                let value =
                    laplacian::algebraic_connectivity(tick.adjacency, &alive).unwrap_or(0.0);
                self.computed = Some((tick.tick, value));
                self.links = links;
                self.alive = alive;
                value
            }
        }
    }
}

/// Follows one run: it keeps the hull and whether the graph was in one
/// piece at each tick, since the plateau is known only at the end.
#[derive(Debug, Clone)]
pub struct Scorer {
    success_fraction: f64,
    plateau_ticks: u64,
    dt_s: f64,
    planar: bool,
    lambda2: Lambda2Memo,
    first_tick: Option<u64>,
    first_failure: Option<u64>,
    /// Per tick from `first_tick`, in order.
    hull: Vec<f64>,
    one_piece: Vec<bool>,
    last: Option<TickMetrics>,
}

impl Scorer {
    /// The next tick (ticks in order, one each).
    pub fn observe(&mut self, tick: &TickState<'_>) -> TickMetrics {
        let alive = tick.alive();
        let labels = graph::weak_labels(tick.adjacency, &alive);
        let (hull_volume, components) = largest_hull(tick, &labels, self.planar);
        let m = TickMetrics {
            hull_volume,
            components,
            min_neighbours: min_neighbours(tick, &alive),
            algebraic_connectivity: self.lambda2.get(tick, alive),
        };
        self.first_tick.get_or_insert(tick.tick);
        if tick.failure_struck() {
            self.first_failure.get_or_insert(tick.tick);
        }
        self.hull.push(m.hull_volume);
        self.one_piece.push(m.components == 1);
        self.last = Some(m);
        m
    }

    pub fn finish(self) -> Summary {
        let ticks = self.hull.len();
        let window = (self.plateau_ticks as usize).min(ticks).max(1);
        let plateau = if ticks == 0 {
            0.0
        } else {
            self.hull[ticks - window..].iter().sum::<f64>() / window as f64
        };
        let bar = self.success_fraction * plateau;
        let mut outcome = OutcomeTracker::new(self.dt_s, "hull_volume");
        let first = self.first_tick.unwrap_or(0);
        for (index, (&volume, &one_piece)) in self.hull.iter().zip(&self.one_piece).enumerate() {
            let tick = first + index as u64;
            let failed = self.first_failure.is_some_and(|f| tick >= f);
            outcome.observe(
                tick,
                failed,
                volume,
                one_piece && plateau > 0.0 && volume >= bar,
            );
        }
        Summary {
            outcome: outcome.finish(),
            last: self.last.unwrap_or(TickMetrics {
                hull_volume: 0.0,
                components: 0,
                algebraic_connectivity: 0.0,
                min_neighbours: 0,
            }),
            hull_volume_plateau: plateau,
            hull_volume_max: self.hull.iter().copied().fold(0.0, f64::max),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::tests::context;
    use crate::{Body, DVec3, DeathCause};

    fn v(x: f64, y: f64, z: f64) -> DVec3 {
        DVec3::new(x, y, z)
    }

    /// A unit tetrahedron scaled by `s`, plus robots at `extra`, range 20.
    fn swarm(s: f64, extra: &[DVec3]) -> Vec<Body> {
        let mut points = vec![
            v(0.0, 0.0, 0.0),
            v(s, 0.0, 0.0),
            v(0.0, s, 0.0),
            v(0.0, 0.0, s),
        ];
        points.extend_from_slice(extra);
        points.into_iter().map(|p| Body::new(p, 20.0)).collect()
    }

    fn observe(scorer: &mut Scorer, tick: u64, bodies: &[Body]) -> TickMetrics {
        let adjacency = graph::adjacency(bodies);
        scorer.observe(&TickState {
            tick,
            bodies,
            velocities: &[],
            adjacency: &adjacency,
            radio: None,
            reported: &[],
        })
    }

    #[test]
    fn the_hull_is_the_largest_components() {
        // A tetrahedron of side 6 (volume 36) and a far pair.
        let b = swarm(6.0, &[v(100.0, 0.0, 0.0), v(101.0, 0.0, 0.0)]);
        let adjacency = graph::adjacency(&b);
        let tick = TickState {
            tick: 0,
            bodies: &b,
            velocities: &[],
            adjacency: &adjacency,
            radio: None,
            reported: &[],
        };
        let m = metrics(&tick, false);
        assert!((m.hull_volume - 36.0).abs() < 1e-6, "{m:?}");
        assert_eq!(
            (m.components, m.algebraic_connectivity, m.min_neighbours),
            (2, 0.0, 1)
        );
        // In the plane: the component's shadow, a right triangle of 18.
        assert!((metrics(&tick, true).hull_volume - 18.0).abs() < 1e-6);
        // The tetrahedron alone: K4, λ₂ = 4.
        let alone = graph::adjacency(&b[..4]);
        let m = metrics(
            &TickState {
                tick: 0,
                bodies: &b[..4],
                velocities: &[],
                adjacency: &alone,
                radio: None,
                reported: &[],
            },
            false,
        );
        assert!((m.algebraic_connectivity - 4.0).abs() < 1e-9, "{m:?}");
        assert_eq!(m.min_neighbours, 3);
    }

    #[test]
    fn ties_of_size_go_to_the_smallest_id_and_nobody_gives_zeros() {
        // Two pairs of equal size: the first pair's hull (both are flat: 0)
        // and no panic; no robot at all: zeros.
        let b: Vec<Body> = [0.0, 1.0, 50.0, 51.0]
            .iter()
            .map(|&x| Body::new(v(x, 0.0, 0.0), 5.0))
            .collect();
        let adjacency = graph::adjacency(&b);
        let labels = graph::weak_labels(&adjacency, &[true; 4]);
        let tick = TickState {
            tick: 0,
            bodies: &b,
            velocities: &[],
            adjacency: &adjacency,
            radio: None,
            reported: &[],
        };
        assert_eq!(largest_hull(&tick, &labels, true), (0.0, 2));
        let nobody = metrics(
            &TickState {
                tick: 0,
                bodies: &[],
                velocities: &[],
                adjacency: &[],
                radio: None,
                reported: &[],
            },
            false,
        );
        assert_eq!(
            nobody,
            TickMetrics {
                hull_volume: 0.0,
                components: 0,
                algebraic_connectivity: 0.0,
                min_neighbours: 0
            }
        );
    }

    #[test]
    fn success_is_near_the_plateau_in_one_piece() {
        let task = Dispersion {
            plateau_s: 2.0,
            ..Dispersion::default()
        };
        let mut scorer = task.scorer(&context());
        // Side 3, 5.8, 6, 6: volumes 4.5, 32.5, 36, 36; the plateau is 36,
        // 90 % of it 32.4, first reached at tick 1.
        for (tick, side) in [3.0, 5.8, 6.0, 6.0].into_iter().enumerate() {
            observe(&mut scorer, tick as u64, &swarm(side, &[]));
        }
        let s = scorer.clone().finish();
        assert!((s.hull_volume_plateau - 36.0).abs() < 1e-6);
        assert_eq!(s.outcome.time_to_success_s, Some(1.0));
        assert!(s.outcome.success_at_end);
        // A kill at tick 4 splits nothing but shrinks the hull to a
        // triangle (0): the plateau falls to 18 and the end is no success.
        let mut cut = swarm(6.0, &[]);
        cut[3].destroy(DeathCause::Area);
        observe(&mut scorer, 4, &cut);
        let s = scorer.finish();
        assert!((s.hull_volume_plateau - 18.0).abs() < 1e-6);
        assert!(!s.outcome.success_at_end);
        assert_eq!(s.outcome.failure_s, Some(4.0));
        assert!((s.outcome.score_before_failure.unwrap() - 36.0).abs() < 1e-6);
        assert_eq!(s.outcome.score_after_failure, Some(0.0));
        assert_eq!(s.outcome.time_to_success_after_failure_s, None);
        assert!((s.hull_volume_max - 36.0).abs() < 1e-6);
    }

    #[test]
    fn in_pieces_is_no_success_however_large() {
        let mut scorer = Dispersion::default().scorer(&context());
        for tick in 0..3 {
            observe(&mut scorer, tick, &swarm(6.0, &[v(100.0, 0.0, 0.0)]));
        }
        let s = scorer.finish();
        assert!(!s.outcome.success);
        assert!(s.hull_volume_plateau > 35.0);
    }

    #[test]
    fn the_memo_gives_what_computing_gives() {
        let mut scorer = Dispersion::default().scorer(&context());
        let shapes = [
            swarm(6.0, &[]),
            swarm(6.5, &[]),
            swarm(6.0, &[v(30.0, 0.0, 0.0)]),
            swarm(6.0, &[v(15.0, 0.0, 0.0)]),
            swarm(6.0, &[v(15.0, 0.0, 0.0)]),
        ];
        for (tick, b) in shapes.iter().enumerate() {
            let got = observe(&mut scorer, tick as u64, b);
            let adjacency = graph::adjacency(b);
            let fresh = metrics(
                &TickState {
                    tick: 0,
                    bodies: b,
                    velocities: &[],
                    adjacency: &adjacency,
                    radio: None,
                    reported: &[],
                },
                false,
            );
            assert_eq!(got, fresh, "tick {tick}");
        }
    }

    #[test]
    fn unset_lambda2_is_computed_every_tick_up_to_100_robots_and_spaced_beyond() {
        let unset = Dispersion::default();
        assert_eq!(unset.lambda2_every_ticks(20, 1.0), 0);
        assert_eq!(unset.lambda2_every_ticks(100, 1.0), 0);
        assert_eq!(unset.lambda2_every_ticks(101, 1.0), 2);
        assert_eq!(unset.lambda2_every_ticks(200, 1.0), 4);
        assert_eq!(unset.lambda2_every_ticks(1000, 0.5), 100);
        let given = Dispersion {
            lambda2_every_s: Some(0.0),
            ..Dispersion::default()
        };
        assert_eq!(
            given.lambda2_every_ticks(1000, 1.0),
            0,
            "0 means every tick"
        );
        // Unset is not written back: a resolved scenario stays unset.
        let text = serde_json::to_string(&unset).unwrap();
        assert!(!text.contains("lambda2"), "{text}");
        let refused = Dispersion {
            lambda2_every_s: Some(-1.0),
            ..Dispersion::default()
        }
        .validate(&context())
        .unwrap_err();
        assert_eq!(refused.key, "task.lambda2_every_s", "{refused}");
    }

    #[test]
    fn lambda2_every_s_spaces_out_the_computations() {
        let task = Dispersion {
            lambda2_every_s: Some(2.0),
            ..Dispersion::default()
        };
        let mut scorer = task.scorer(&context());
        // K4 (λ₂ = 4), a fifth robot out of range (0), in range (K5: 5),
        // out again twice: computed at ticks 0, 2 and 4, each value
        // repeated at the tick after it.
        let k4 = swarm(6.0, &[]);
        let apart = swarm(6.0, &[v(30.0, 0.0, 0.0)]);
        let near = swarm(6.0, &[v(15.0, 0.0, 0.0)]);
        let got: Vec<f64> = [&k4, &apart, &near, &apart, &apart]
            .iter()
            .enumerate()
            .map(|(tick, b)| observe(&mut scorer, tick as u64, b).algebraic_connectivity)
            .collect();
        assert!((got[0] - 4.0).abs() < 1e-9 && got[1] == got[0], "{got:?}");
        assert!((got[2] - 5.0).abs() < 1e-9 && got[3] == got[2], "{got:?}");
        assert_eq!(got[4], 0.0, "{got:?}");
    }

    #[test]
    fn bounds_name_the_key_and_the_bound() {
        let refused = |d: Dispersion| d.validate(&context()).unwrap_err();
        let e = refused(Dispersion {
            k: 10,
            ..Dispersion::default()
        });
        assert_eq!((e.key.as_str(), e.value), ("task.k", 10.0));
        assert!(e.reason.contains("robots = 10"), "{e}");
        assert_eq!(
            refused(Dispersion {
                range_km: 51.0,
                ..Dispersion::default()
            })
            .key,
            "task.range_km"
        );
        assert_eq!(
            refused(Dispersion {
                gain: -1.0,
                ..Dispersion::default()
            })
            .key,
            "task.gain"
        );
        assert_eq!(
            refused(Dispersion {
                safety: 0.0,
                ..Dispersion::default()
            })
            .key,
            "task.safety"
        );
        assert_eq!(
            refused(Dispersion {
                success_fraction: 1.5,
                ..Dispersion::default()
            })
            .key,
            "task.success_fraction"
        );
        assert_eq!(
            refused(Dispersion {
                plateau_s: 0.0,
                ..Dispersion::default()
            })
            .key,
            "task.plateau_s"
        );
        assert_eq!(
            refused(Dispersion {
                range_km: f64::NAN,
                ..Dispersion::default()
            })
            .reason,
            "must be a finite number"
        );
    }
}
