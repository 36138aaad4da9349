//! One tick's detections for every observer: the model's [`detect`] over
//! the live observers, on one thread or several, each observer looking only
//! at the robots a grid of cells puts near enough to be in its range.
//!
//! An observer's list depends only on the true states and its own keyed
//! streams (see [`crate::model`]), never on which thread computed it or
//! what else was computed before: the result is the same with 1 thread or
//! 8 (tested here and end to end).

use glam::DVec3;
use swarm_model::Body;

use crate::model::{RadarParams, detect_among};

/// Below this many live observers a sweep stays on the radar's thread:
/// starting a thread costs tens of microseconds, a small tick's whole work.
pub const PARALLEL_FROM: usize = 128;

/// Whether a tick with these observers is worth sweeping as a whole (on
/// threads) rather than observer by observer as each is published.
pub fn worth_sweeping(observes: &[bool]) -> bool {
    observes.iter().filter(|&&o| o).count() >= PARALLEL_FROM
}

/// Every observer's detections of one tick.
#[derive(Debug)]
pub struct Sweep {
    threads: usize,
    lists: Vec<Vec<[f64; 3]>>,
    grid: Grid,
    /// A scratch list of candidates per thread.
    scratch: Vec<Vec<usize>>,
}

impl Sweep {
    /// For a run of `robots` robots, on `threads` threads (at least 1).
    pub fn new(robots: usize, threads: usize) -> Self {
        let threads = threads.max(1);
        Self {
            threads,
            lists: (0..robots).map(|_| Vec::new()).collect(),
            grid: Grid::default(),
            scratch: (0..threads).map(|_| Vec::new()).collect(),
        }
    }

    pub fn threads(&self) -> usize {
        self.threads
    }

    pub fn set_threads(&mut self, threads: usize) {
        self.threads = threads.max(1);
        self.scratch.resize_with(self.threads, Vec::new);
    }

    /// Computes the detections at `tick` of every robot `observes` names
    /// (index = id − 1); the others' lists are emptied.
    pub fn run(&mut self, params: &RadarParams, tick: u64, bodies: &[Body], observes: &[bool]) {
        assert_eq!(bodies.len(), self.lists.len(), "a sweep is for one N");
        self.grid.build(bodies);
        let threads = if worth_sweeping(observes) {
            self.threads
        } else {
            1
        };
        let grid = &self.grid;
        let work = |first: usize, lists: &mut [Vec<[f64; 3]>], scratch: &mut Vec<usize>| {
            for (offset, list) in lists.iter_mut().enumerate() {
                let index = first + offset;
                if !observes[index] {
                    list.clear();
                    continue;
                }
                let id = index as u32 + 1;
                if grid.near(&bodies[index], scratch) {
                    detect_among(params, id, tick, bodies, scratch.iter().copied(), list);
                } else {
                    detect_among(params, id, tick, bodies, 0..bodies.len(), list);
                }
            }
        };
        if threads == 1 {
            work(0, &mut self.lists, &mut self.scratch[0]);
            return;
        }
        let chunk = self.lists.len().div_ceil(threads);
        std::thread::scope(|scope| {
            let mut parts = self
                .lists
                .chunks_mut(chunk)
                .zip(self.scratch.iter_mut())
                .enumerate();
            let (_, (mine, my_scratch)) = parts.next().expect("at least one robot");
            for (part, (lists, scratch)) in parts {
                scope.spawn(move || work(part * chunk, lists, scratch));
            }
            work(0, mine, my_scratch);
        });
    }

    /// Robot `index`'s detections of the last [`run`](Self::run).
    pub fn list(&self, index: usize) -> &[[f64; 3]] {
        &self.lists[index]
    }
}

/// Live robots sorted into cubic cells (a counting sort: `members` holds
/// the indices cell by cell, ascending within a cell).
#[derive(Debug, Default)]
struct Grid {
    /// No grid this tick: every observer looks at every robot.
    off: bool,
    origin: DVec3,
    cell_km: f64,
    dims: [usize; 3],
    starts: Vec<usize>,
    members: Vec<usize>,
    ranges: Vec<f64>,
}

impl Grid {
    /// Sorts the live robots into cells as wide as the median live range,
    /// made wider if that would give more than a few cells per robot.
    fn build(&mut self, bodies: &[Body]) {
        self.off = true;
        let live = || bodies.iter().filter(|b| b.is_alive());
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        self.ranges.clear();
        for b in live() {
            lo = lo.min(b.position);
            hi = hi.max(b.position);
            self.ranges.push(b.range_km);
        }
        let count = self.ranges.len();
        if count < 2 || !(lo.is_finite() && hi.is_finite()) {
            return;
        }
        let middle = count / 2;
        let (_, median, _) = self.ranges.select_nth_unstable_by(middle, f64::total_cmp);
        let mut cell_km = *median;
        if !(cell_km.is_finite() && cell_km > 0.0) {
            return;
        }
        let extent = hi - lo;
        let dims_for = |cell: f64| extent.to_array().map(|e| ((e / cell).floor() as usize) + 1);
        let mut dims = dims_for(cell_km);
        while dims.iter().product::<usize>() > 4 * count + 64 {
            cell_km *= 1.5;
            dims = dims_for(cell_km);
        }
        self.origin = lo;
        self.cell_km = cell_km;
        self.dims = dims;
        let cells = dims.iter().product::<usize>();
        self.starts.clear();
        self.starts.resize(cells + 1, 0);
        for b in live() {
            let c = self.cell_of(b.position);
            self.starts[c + 1] += 1;
        }
        for c in 0..cells {
            self.starts[c + 1] += self.starts[c];
        }
        self.members.clear();
        self.members.resize(count, 0);
        let mut next = self.starts.clone();
        for (index, b) in bodies.iter().enumerate().filter(|(_, b)| b.is_alive()) {
            let c = self.cell_of(b.position);
            self.members[next[c]] = index;
            next[c] += 1;
        }
        self.off = false;
    }

    fn axis(&self, x: f64, axis: usize) -> usize {
        let i = ((x - self.origin[axis]) / self.cell_km).floor();
        (i.max(0.0) as usize).min(self.dims[axis] - 1)
    }

    fn cell_of(&self, p: DVec3) -> usize {
        let [x, y, z] = [0, 1, 2].map(|a| self.axis(p[a], a));
        (z * self.dims[1] + y) * self.dims[0] + x
    }

    /// Puts into `out`, ascending, every live robot whose cell meets the
    /// box of half-side S around `from` (so every robot within its range,
    /// since the cell of a point moves monotonically with it). Returns
    /// false, leaving `out` alone, when there is no grid or the box covers
    /// most of it: looking at everyone is then cheaper.
    fn near(&self, from: &Body, out: &mut Vec<usize>) -> bool {
        if self.off || !(from.range_km.is_finite() && from.position.is_finite()) {
            return false;
        }
        let s = from.range_km;
        let lo = [0, 1, 2].map(|a| self.axis(from.position[a] - s, a));
        let hi = [0, 1, 2].map(|a| self.axis(from.position[a] + s, a));
        let covered: usize = (0..3).map(|a| hi[a] - lo[a] + 1).product();
        if 2 * covered > self.starts.len() - 1 {
            return false;
        }
        out.clear();
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                let row = (z * self.dims[1] + y) * self.dims[0];
                let cells = self.starts[row + lo[0]]..self.starts[row + hi[0] + 1];
                out.extend_from_slice(&self.members[cells]);
            }
        }
        out.sort_unstable();
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::detect;
    use proptest::prelude::*;

    fn everyone(params: &RadarParams, tick: u64, bodies: &[Body]) -> Vec<Vec<[f64; 3]>> {
        (1..=bodies.len() as u32)
            .map(|id| {
                let mut out = Vec::new();
                detect(params, id, tick, bodies, &mut out);
                out
            })
            .collect()
    }

    fn swept(
        threads: usize,
        params: &RadarParams,
        tick: u64,
        bodies: &[Body],
    ) -> Vec<Vec<[f64; 3]>> {
        let mut sweep = Sweep::new(bodies.len(), threads);
        let observes = vec![true; bodies.len()];
        sweep.run(params, tick, bodies, &observes);
        (0..bodies.len()).map(|i| sweep.list(i).to_vec()).collect()
    }

    /// `n` robots spread over `side` km with ranges in [r_min, r_max], some dead.
    fn swarm(n: usize, side: f64, r_min: f64, r_max: f64) -> impl Strategy<Value = Vec<Body>> {
        proptest::collection::vec(
            (
                [0.0..side, 0.0..side, 0.0..side],
                r_min..=r_max,
                proptest::bool::weighted(0.05),
            ),
            n,
        )
        .prop_map(|robots| {
            robots
                .into_iter()
                .map(|(p, r, dead)| {
                    let mut b = Body::new(DVec3::from_array(p), r);
                    if dead {
                        b.destroy(swarm_model::DeathCause::Random);
                    }
                    b
                })
                .collect()
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        /// Small ranges (the grid prunes) and large ones (it steps aside):
        /// the sweep equals detect for each observer, on 1 and 3 threads.
        #[test]
        fn equals_detect_for_every_observer_on_any_threads(
            bodies in prop_oneof![swarm(300, 40.0, 0.5, 4.0), swarm(200, 10.0, 2.0, 30.0)],
            seed in 0u64..1000,
            tick in 0u64..50,
        ) {
            let params = RadarParams {
                seed,
                noise_km: 0.05,
                planar: false,
            };
            let want = everyone(&params, tick, &bodies);
            prop_assert_eq!(&swept(1, &params, tick, &bodies), &want);
            prop_assert_eq!(&swept(3, &params, tick, &bodies), &want);
        }
    }

    #[test]
    fn robots_exactly_at_range_on_a_cell_edge_are_found() {
        // Ranges of 1 km on a line of 1 km spacing: every neighbour sits on
        // the edge of the observer's range and of a cell.
        let bodies: Vec<Body> = (0..400)
            .map(|i| Body::new(DVec3::new(f64::from(i), 0.0, 0.0), 1.0))
            .collect();
        let params = RadarParams {
            seed: 3,
            noise_km: 0.0,
            planar: false,
        };
        let got = swept(2, &params, 0, &bodies);
        assert_eq!(got, everyone(&params, 0, &bodies));
        assert_eq!(got[10].len(), 2);
    }

    #[test]
    fn those_not_observing_get_empty_lists() {
        let bodies: Vec<Body> = (0..5)
            .map(|i| Body::new(DVec3::new(f64::from(i), 0.0, 0.0), 10.0))
            .collect();
        let mut sweep = Sweep::new(5, 1);
        let params = RadarParams {
            seed: 1,
            noise_km: 0.0,
            planar: false,
        };
        sweep.run(&params, 0, &bodies, &[true; 5]);
        assert_eq!(sweep.list(2).len(), 4);
        sweep.run(&params, 1, &bodies, &[true, true, false, true, true]);
        assert!(sweep.list(2).is_empty());
    }
}
