//! Where the robots start: the paper's uniform cube, or deployments built to
//! split (a chain, clusters joined by bridges, a ring, a grid). Pure: the
//! orchestrator turns a deployment into placements before a run, the world
//! places them as it places `[[robot]]`s.
//!
//! Each kind guarantees a property of the true graph at S(0), all ranges
//! equal to `range_km` (tested):
//! - chain: a path, every inner robot a cut vertex; the anchor (robot 1)
//!   at one end;
//! - clusters: cliques joined only through their bridges, each bridge a cut
//!   vertex; robot 1 at the centre of cluster 1;
//! - ring: a cycle, no cut vertex until two robots die; robot 1 first on it;
//! - grid: a square grid in a plane, each robot linked to exactly its grid
//!   neighbours (degree 2 at a corner, 3 on an edge, 4 inside); robot 1 at
//!   a corner.
//!
//! Positions are drawn from the seed, one keyed stream per robot (as the
//! uniform cube's): a small jitter that keeps the property, and the cluster
//! members' places in their balls. Chains and cluster rows lie along the
//! workspace's space diagonal, rings and grids in its middle plane.
//!
//! Planar (`[dynamics] planar`): every robot starts in the plane z = 0,
//! with the x and y of the same draws; chains and cluster rows lie along
//! the plane's diagonal instead (the space diagonal seen from above would
//! shorten every spacing by √(2/3) and break the kind's property), so each
//! kind keeps its property in the plane.

use rand::RngExt;

use crate::DVec3;
use crate::streams::{Purpose, stream};

/// How robots are deployed at S(0).
#[derive(Debug, Clone, PartialEq)]
pub enum Deployment {
    /// Uniform in the workspace cube (the paper's; drawn by the world).
    Uniform,
    Clusters {
        clusters: u32,
        radius_km: f64,
        bridges: u32,
    },
    Chain {
        spacing_km: f64,
    },
    Ring {
        spacing_km: f64,
    },
    Grid {
        spacing_km: f64,
    },
}

/// A deployment that cannot be built: the key, its value and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key} = {value}: {reason}")]
pub struct DeploymentError {
    pub key: &'static str,
    pub value: String,
    pub reason: String,
}

fn refuse(key: &'static str, value: impl ToString, reason: impl Into<String>) -> DeploymentError {
    DeploymentError {
        key,
        value: value.to_string(),
        reason: reason.into(),
    }
}

/// A point uniform in the ball of `radius`, from `rng` (rejection).
fn in_ball(rng: &mut impl RngExt, radius: f64) -> DVec3 {
    loop {
        let p = DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        if p.length_squared() <= 1.0 {
            return p * radius;
        }
    }
}

/// The jitter that keeps a neighbour at `near` in range and the closest
/// non-neighbour at `far` out of it: a quarter of the smaller margin.
fn jitter(range_km: f64, near: f64, far: f64) -> f64 {
    0.25 * (range_km - near).min(far - range_km)
}

/// The unit diagonal the rows lie along: the space's, or the plane's.
fn diagonal(planar: bool) -> DVec3 {
    if planar {
        DVec3::new(1.0, 1.0, 0.0) / 2f64.sqrt()
    } else {
        DVec3::ONE / 3f64.sqrt()
    }
}

impl Deployment {
    /// Every robot's start, index = id − 1, or `None` for the uniform cube
    /// (the world draws it, as it always has); `planar`: in the plane z = 0.
    pub fn positions(
        &self,
        robots: u32,
        seed: u64,
        workspace_km: f64,
        range_km: f64,
        planar: bool,
    ) -> Result<Option<Vec<[f64; 3]>>, DeploymentError> {
        let n = robots as usize;
        let centre = DVec3::splat(workspace_km / 2.0);
        let rng = |id: usize| stream(seed, Purpose::InitialPosition, id as u32 + 1, 0, 0);
        let points: Vec<DVec3> = match *self {
            Deployment::Uniform => return Ok(None),
            Deployment::Chain { spacing_km: s } => {
                if !(s > range_km / 2.0 && s < range_km) {
                    return Err(refuse(
                        "deployment.spacing_km",
                        s,
                        format!(
                            "a chain needs initial_range_km / 2 < spacing_km < initial_range_km \
                             ({} < spacing < {range_km}): neighbours in range, the next ones not",
                            range_km / 2.0
                        ),
                    ));
                }
                let j = jitter(range_km, s, 2.0 * s) / 2.0;
                let length = (n.saturating_sub(1)) as f64 * s;
                let dir = diagonal(planar);
                let start = centre - dir * (length / 2.0);
                (0..n)
                    .map(|k| start + dir * (k as f64 * s) + in_ball(&mut rng(k), j))
                    .collect()
            }
            Deployment::Ring { spacing_km: s } => {
                if n < 3 {
                    return Err(refuse("robots", robots, "a ring needs at least 3 robots"));
                }
                let step = std::f64::consts::TAU / n as f64;
                let radius = s / (2.0 * (step / 2.0).sin());
                let second = 2.0 * radius * step.sin();
                let far = if n > 3 { second } else { f64::INFINITY };
                if !(s < range_km && far > range_km) {
                    return Err(refuse(
                        "deployment.spacing_km",
                        s,
                        format!(
                            "a ring of {n} needs neighbours within initial_range_km = {range_km} \
                             and the second neighbours ({second:.2} km apart) beyond it"
                        ),
                    ));
                }
                let j = jitter(range_km, s, far.min(2.0 * range_km)) / 2.0;
                (0..n)
                    .map(|k| {
                        let a = k as f64 * step;
                        centre
                            + DVec3::new(radius * a.cos(), radius * a.sin(), 0.0)
                            + in_ball(&mut rng(k), j)
                    })
                    .collect()
            }
            Deployment::Grid { spacing_km: s } => {
                if !(s < range_km && s * 2f64.sqrt() > range_km) {
                    return Err(refuse(
                        "deployment.spacing_km",
                        s,
                        format!(
                            "a grid needs initial_range_km / sqrt(2) < spacing_km < initial_range_km \
                             ({:.3} < spacing < {range_km}): side neighbours in range, diagonal ones not",
                            range_km / 2f64.sqrt()
                        ),
                    ));
                }
                let j = jitter(range_km, s, s * 2f64.sqrt()) / 2.0;
                let cols = (n as f64).sqrt().ceil().max(1.0) as usize;
                let rows = n.div_ceil(cols);
                let corner = centre
                    - DVec3::new(
                        (cols - 1) as f64 * s / 2.0,
                        (rows - 1) as f64 * s / 2.0,
                        0.0,
                    );
                (0..n)
                    .map(|k| {
                        let (c, r) = (k % cols, k / cols);
                        corner
                            + DVec3::new(c as f64 * s, r as f64 * s, 0.0)
                            + in_ball(&mut rng(k), j)
                    })
                    .collect()
            }
            Deployment::Clusters {
                clusters,
                radius_km: r,
                bridges,
            } => {
                let row = (centre, diagonal(planar));
                self.clusters(n, clusters, r, bridges, range_km, row, rng)?
            }
        };
        // In the plane: the same draws, seen from above (a jitter or a place
        // in a ball stays within its radius there).
        let points: Vec<DVec3> = match planar {
            true => points.into_iter().map(crate::in_plane).collect(),
            false => points,
        };
        let fits = points
            .iter()
            .all(|p| p.min_element() >= 0.0 && p.max_element() <= workspace_km);
        if !fits {
            return Err(refuse(
                "workspace.size_km",
                workspace_km,
                format!(
                    "the {} deployment of {robots} robots does not fit the workspace: raise workspace.size_km or lower the spacing or the robots",
                    self.kind()
                ),
            ));
        }
        Ok(Some(points.iter().map(|p| p.to_array()).collect()))
    }

    #[allow(clippy::too_many_arguments)]
    fn clusters(
        &self,
        n: usize,
        clusters: u32,
        r: f64,
        bridges: u32,
        range_km: f64,
        (centre, dir): (DVec3, DVec3),
        rng: impl Fn(usize) -> rand_pcg::Pcg64Mcg,
    ) -> Result<Vec<DVec3>, DeploymentError> {
        let c = clusters as usize;
        let b = bridges as usize;
        if c == 0 {
            return Err(refuse(
                "deployment.clusters",
                clusters,
                "must be at least 1",
            ));
        }
        if !(r > 0.0 && r < range_km / 2.0) {
            return Err(refuse(
                "deployment.cluster_radius_km",
                r,
                format!(
                    "must be above 0 and below initial_range_km / 2 = {}, so that each cluster is \
                     linked together at S(0)",
                    range_km / 2.0
                ),
            ));
        }
        if c > 1 && b == 0 {
            return Err(refuse(
                "deployment.bridges",
                bridges,
                "clusters are joined through their bridges: at least 1",
            ));
        }
        let bridge_robots = b * (c - 1);
        // A cluster holds its centre and a gate towards each neighbour.
        let smallest = if c > 2 {
            3
        } else if c == 2 {
            2
        } else {
            1
        };
        if n < bridge_robots + c * smallest {
            return Err(refuse(
                "robots",
                n,
                format!(
                    "{c} clusters of at least {smallest} robots and {bridge_robots} bridge robots \
                     need at least {}",
                    bridge_robots + c * smallest
                ),
            ));
        }
        // Bridges and gates 3/4 of a range apart: linked, and the next but
        // one out of range.
        let gap = 0.75 * range_km;
        let distance = 2.0 * r + (b + 1) as f64 * gap;
        let length = (c - 1) as f64 * distance;
        let first = centre - dir * (length / 2.0);
        let members = n - bridge_robots;
        let j = jitter(range_km, gap, 2.0 * gap) / 2.0;
        let mut points = Vec::with_capacity(n);
        for k in 0..c {
            let middle = first + dir * (k as f64 * distance);
            let size = members / c + usize::from(k < members % c);
            let mut gates = Vec::new();
            if k > 0 {
                gates.push(middle - dir * r);
            }
            if k + 1 < c {
                gates.push(middle + dir * r);
            }
            for m in 0..size {
                let id = points.len();
                let p = match m {
                    0 => middle,
                    m if m <= gates.len() => gates[m - 1],
                    _ => middle + in_ball(&mut rng(id), r),
                };
                points.push(p);
            }
            if k + 1 < c {
                let gate = middle + dir * r;
                for i in 1..=b {
                    let id = points.len();
                    points.push(gate + dir * (i as f64 * gap) + in_ball(&mut rng(id), j));
                }
            }
        }
        Ok(points)
    }

    pub fn kind(&self) -> &'static str {
        match self {
            Deployment::Uniform => "uniform",
            Deployment::Clusters { .. } => "clusters",
            Deployment::Chain { .. } => "chain",
            Deployment::Ring { .. } => "ring",
            Deployment::Grid { .. } => "grid",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Body;
    use crate::graph::{adjacency, articulation_points, weak_components};

    const RANGE: f64 = 5.0;

    /// Each property is checked in 3D and in the plane.
    const PLANAR: [bool; 2] = [false, true];

    fn bodies(d: &Deployment, n: u32, seed: u64, planar: bool) -> Vec<Body> {
        d.positions(n, seed, 100.0, RANGE, planar)
            .unwrap()
            .unwrap()
            .into_iter()
            .map(|p| Body::new(DVec3::from_array(p), RANGE))
            .collect()
    }

    fn degree(adj: &[Vec<usize>], i: usize) -> usize {
        adj[i].len()
    }

    #[test]
    fn uniform_is_left_to_the_world() {
        for planar in PLANAR {
            let positions = Deployment::Uniform.positions(20, 1, 20.0, RANGE, planar);
            assert_eq!(positions, Ok(None));
        }
    }

    #[test]
    fn a_chain_is_a_path_whose_inner_robots_are_all_cut_vertices() {
        for (seed, planar) in (1..20).flat_map(|seed| PLANAR.map(|p| (seed, p))) {
            // 2.6 km: the space diagonal seen from above would put the
            // second neighbours (4.2 km) in range.
            let spacing_km = if seed % 2 == 0 { 4.5 } else { 2.6 };
            let b = bodies(&Deployment::Chain { spacing_km }, 20, seed, planar);
            let adj = adjacency(&b);
            let alive = vec![true; b.len()];
            for (i, seen) in adj.iter().enumerate() {
                let expected: Vec<usize> = [i.wrapping_sub(1), i + 1]
                    .into_iter()
                    .filter(|&j| j < 20)
                    .collect();
                assert_eq!(*seen, expected, "seed {seed} {planar}, robot {}", i + 1);
            }
            assert_eq!(
                articulation_points(&adj, &alive),
                (1..19).collect::<Vec<_>>()
            );
        }
    }

    #[test]
    fn clusters_are_joined_only_through_their_bridges() {
        for (clusters, bridges) in [(3, 1), (2, 2), (4, 2)] {
            let d = Deployment::Clusters {
                clusters,
                radius_km: 1.5,
                bridges,
            };
            for (seed, planar) in (1..10).flat_map(|seed| PLANAR.map(|p| (seed, p))) {
                let b = bodies(&d, 20, seed, planar);
                let adj = adjacency(&b);
                let alive = vec![true; b.len()];
                assert_eq!(weak_components(&adj, &alive), 1);
                // The bridges: the robots on no cluster's ball.
                let cuts = articulation_points(&adj, &alive);
                let bridge_ids = bridge_indices(&b, clusters, bridges);
                for bridge in &bridge_ids {
                    assert!(
                        cuts.contains(bridge),
                        "bridge {} not a cut vertex",
                        bridge + 1
                    );
                }
                let mut without = alive.clone();
                for &i in &bridge_ids {
                    without[i] = false;
                }
                assert_eq!(
                    weak_components(&adj, &without),
                    clusters as usize,
                    "seed {seed} {planar}: clusters linked other than by their bridges"
                );
            }
        }
    }

    /// The bridge robots' indices, from the construction's id order.
    fn bridge_indices(b: &[Body], clusters: u32, bridges: u32) -> Vec<usize> {
        let (c, bb) = (clusters as usize, bridges as usize);
        let members = b.len() - bb * (c - 1);
        let mut at = 0;
        let mut out = Vec::new();
        for k in 0..c {
            at += members / c + usize::from(k < members % c);
            if k + 1 < c {
                out.extend(at..at + bb);
                at += bb;
            }
        }
        out
    }

    #[test]
    fn a_ring_has_no_cut_vertex_until_two_robots_die() {
        for (seed, planar) in (1..20).flat_map(|seed| PLANAR.map(|p| (seed, p))) {
            let b = bodies(&Deployment::Ring { spacing_km: 4.5 }, 20, seed, planar);
            let adj = adjacency(&b);
            let alive = vec![true; 20];
            assert!(articulation_points(&adj, &alive).is_empty());
            assert!((0..20).all(|i| degree(&adj, i) == 2));
            let mut one_dead = alive.clone();
            one_dead[7] = false;
            assert_eq!(weak_components(&adj, &one_dead), 1);
            assert!(!articulation_points(&adj, &one_dead).is_empty());
        }
    }

    #[test]
    fn a_grids_degrees_are_its_grid_neighbours() {
        for (n, planar) in [9u32, 20, 25]
            .into_iter()
            .flat_map(|n| PLANAR.map(|p| (n, p)))
        {
            let b = bodies(&Deployment::Grid { spacing_km: 4.5 }, n, 3, planar);
            let adj = adjacency(&b);
            let cols = (f64::from(n)).sqrt().ceil() as usize;
            for i in 0..n as usize {
                let (c, r) = ((i % cols) as i64, (i / cols) as i64);
                let neighbours = [(c - 1, r), (c + 1, r), (c, r - 1), (c, r + 1)]
                    .into_iter()
                    .filter(|&(x, y)| {
                        x >= 0
                            && y >= 0
                            && (x as usize) < cols
                            && ((y as usize) * cols + x as usize) < n as usize
                    })
                    .count();
                assert_eq!(degree(&adj, i), neighbours, "N = {n}, robot {}", i + 1);
            }
        }
    }

    #[test]
    fn the_same_seed_gives_the_same_deployment_and_another_seed_another() {
        let d = Deployment::Clusters {
            clusters: 3,
            radius_km: 1.5,
            bridges: 1,
        };
        let a = d.positions(20, 5, 100.0, RANGE, false).unwrap();
        assert_eq!(a, d.positions(20, 5, 100.0, RANGE, false).unwrap());
        assert_ne!(a, d.positions(20, 6, 100.0, RANGE, false).unwrap());
    }

    #[test]
    fn a_planar_deployment_lies_in_z_0_and_a_ring_or_grid_keeps_its_x_and_y() {
        let kinds = [
            Deployment::Chain { spacing_km: 4.5 },
            Deployment::Ring { spacing_km: 4.5 },
            Deployment::Grid { spacing_km: 4.5 },
            Deployment::Clusters {
                clusters: 3,
                radius_km: 1.5,
                bridges: 1,
            },
        ];
        for d in kinds {
            let flat = d.positions(20, 5, 100.0, RANGE, true).unwrap().unwrap();
            assert!(flat.iter().all(|p| p[2] == 0.0), "{d:?}: {flat:?}");
            // A ring and a grid lie in a plane of the cube already: seen from
            // above, the same places.
            if matches!(d, Deployment::Ring { .. } | Deployment::Grid { .. }) {
                let solid = d.positions(20, 5, 100.0, RANGE, false).unwrap().unwrap();
                for (a, b) in flat.iter().zip(&solid) {
                    assert_eq!((a[0], a[1]), (b[0], b[1]), "{d:?}");
                }
            }
        }
    }

    #[test]
    fn impossible_deployments_are_refused_naming_the_key() {
        let cases: [(Deployment, u32, f64, &str); 8] = [
            (
                Deployment::Chain { spacing_km: 5.0 },
                20,
                100.0,
                "deployment.spacing_km",
            ),
            (
                Deployment::Chain { spacing_km: 2.0 },
                20,
                100.0,
                "deployment.spacing_km",
            ),
            (
                Deployment::Chain { spacing_km: 4.5 },
                20,
                20.0,
                "workspace.size_km",
            ),
            (
                Deployment::Grid { spacing_km: 3.0 },
                20,
                100.0,
                "deployment.spacing_km",
            ),
            (Deployment::Ring { spacing_km: 4.5 }, 2, 100.0, "robots"),
            (
                Deployment::Clusters {
                    clusters: 3,
                    radius_km: 3.0,
                    bridges: 1,
                },
                20,
                100.0,
                "deployment.cluster_radius_km",
            ),
            (
                Deployment::Clusters {
                    clusters: 3,
                    radius_km: 1.5,
                    bridges: 0,
                },
                20,
                100.0,
                "deployment.bridges",
            ),
            (
                Deployment::Clusters {
                    clusters: 6,
                    radius_km: 1.5,
                    bridges: 2,
                },
                20,
                100.0,
                "robots",
            ),
        ];
        for (d, n, w, key) in cases {
            let e = d.positions(n, 1, w, RANGE, false).unwrap_err();
            assert_eq!(e.key, key, "{d:?}: {e}");
        }
    }
}
