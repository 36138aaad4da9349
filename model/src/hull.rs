//! The size of the convex hull of a set of points: its volume in 3D, its
//! area in the x-y plane (MODEL.md "Tasks": dispersion's coverage).
//!
//! The points are first snapped to an integer grid of 2^31 to 2^32 cells
//! along the longest side of their bounding box, so that every orientation
//! test is exact (an `i128` determinant) and the hull is the same whatever
//! the order of the points: no tolerance to tune, no inconsistent face, no
//! panic on coplanar, collinear or coincident points. The snapping moves a
//! point by at most one part in 2^32 of the swarm's extent (5 µm over
//! 20 km), far below any noise of the model, and a set that is flat to
//! within that measures (nearly) 0. Fewer than 4 points (3 in
//! the plane), or points with no volume (area), give 0; points that are
//! not finite are left out.
//!
//! Written here rather than taken from a crate: parry3d-f64's hull
//! panics on some degenerate inputs (dimforge/parry#49, open) and brings
//! nalgebra and about 60 crates into every process; quickhull is f32 and
//! pins another glam; chull converts through big integers and unwraps
//! comparisons of floats.

use glam::DVec3;

/// At most this many grid cells along the longest side of the bounding
/// box (at least half as many). With coordinates in [0, 2^33], a 3×3
/// determinant of differences stays below 6·2^99 and the volume's sum
/// over 2·10^4 faces below 2^117: exact in `i128`.
const GRID: f64 = 4_294_967_296.0;

type Point = [i64; 3];

/// The volume of the convex hull of `points` (km³), or with `planar` the
/// area of the hull of their (x, y) (km²): the measure of the hull in the
/// robots' space.
pub fn hull_measure(points: &[DVec3], planar: bool) -> f64 {
    let axes = if planar { 2 } else { 3 };
    let Some((grid, cell_km)) = snap(points, axes) else {
        return 0.0;
    };
    if planar {
        twice_area(&grid) as f64 / 2.0 * cell_km * cell_km
    } else {
        six_volume(&grid) as f64 / 6.0 * cell_km * cell_km * cell_km
    }
}

/// The finite points on the grid (only the first `axes` coordinates;
/// the rest 0), sorted and without duplicates, and the size of one cell
/// (km); None when there are no finite points or they all coincide.
fn snap(points: &[DVec3], axes: usize) -> Option<(Vec<Point>, f64)> {
    let finite: Vec<DVec3> = points.iter().copied().filter(|p| p.is_finite()).collect();
    let lo = finite.iter().copied().reduce(DVec3::min)?;
    let hi = finite.iter().copied().reduce(DVec3::max)?;
    let extent = (hi - lo).to_array()[..axes]
        .iter()
        .fold(0.0f64, |m, &e| m.max(e));
    if !(extent > 0.0 && extent.is_finite()) {
        return None;
    }
    // A power of two, so that scaling is exact: points collinear or
    // coplanar in their f64 differences stay so on the grid.
    let per_km = 2f64.powi((GRID / extent).log2().floor() as i32);
    let mut grid: Vec<Point> = finite
        .iter()
        .map(|p| {
            let mut q = [0i64; 3];
            for (axis, cell) in q.iter_mut().enumerate().take(axes) {
                *cell = ((p[axis] - lo[axis]) * per_km).round() as i64;
            }
            q
        })
        .collect();
    grid.sort_unstable();
    grid.dedup();
    Some((grid, 1.0 / per_km))
}

fn sub(a: Point, b: Point) -> [i128; 3] {
    [0, 1, 2].map(|c| i128::from(a[c]) - i128::from(b[c]))
}

/// det[b − a, c − a, d − a]: > 0 when d is on the side of the plane (a, b,
/// c) that its normal (b − a) × (c − a) points to.
fn orient(a: Point, b: Point, c: Point, d: Point) -> i128 {
    let (u, v, w) = (sub(b, a), sub(c, a), sub(d, a));
    u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
        + u[2] * (v[0] * w[1] - v[1] * w[0])
}

/// (b − a) × (c − a) in the x-y plane.
fn cross_xy(a: Point, b: Point, c: Point) -> i128 {
    let (u, v) = (sub(b, a), sub(c, a));
    u[0] * v[1] - u[1] * v[0]
}

/// Twice the area of the hull of sorted, distinct points in the x-y plane
/// (Andrew's monotone chain, then the shoelace formula).
fn twice_area(points: &[Point]) -> i128 {
    if points.len() < 3 {
        return 0;
    }
    // Lower hull left to right, then upper hull right to left: only
    // strict left turns are kept, so collinear points drop out. Each
    // chain ends at the point the other starts with, dropped once.
    fn extend_chain(hull: &mut Vec<Point>, start: usize, p: Point) {
        while hull.len() >= start + 2
            && cross_xy(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0
        {
            hull.pop();
        }
        hull.push(p);
    }
    let mut hull: Vec<Point> = Vec::with_capacity(points.len() + 1);
    for &p in points {
        extend_chain(&mut hull, 0, p);
    }
    hull.pop();
    let start = hull.len();
    for &p in points.iter().rev() {
        extend_chain(&mut hull, start, p);
    }
    hull.pop();
    let n = hull.len();
    let shoelace: i128 = (0..n)
        .map(|i| {
            let (a, b) = (hull[i], hull[(i + 1) % n]);
            i128::from(a[0]) * i128::from(b[1]) - i128::from(b[0]) * i128::from(a[1])
        })
        .sum();
    shoelace.abs()
}

/// Six times the volume of the hull of distinct points (incremental
/// construction with exact orientation tests; faces oriented outward).
fn six_volume(points: &[Point]) -> i128 {
    let Some(start) = initial_tetrahedron(points) else {
        return 0;
    };
    let [a, b, c, d] = start.map(|i| i as u32);
    let mut faces: Vec<[u32; 3]> = [[a, b, c], [a, b, d], [a, c, d], [b, c, d]]
        .into_iter()
        .map(|[x, y, z]| {
            let inside = start
                .into_iter()
                .map(|i| i as u32)
                .find(|i| ![x, y, z].contains(i))
                .expect("a tetrahedron has a fourth vertex");
            let at = |i: u32| points[i as usize];
            // Outward: the fourth vertex is behind every face.
            if orient(at(x), at(y), at(z), at(inside)) > 0 {
                [x, z, y]
            } else {
                [x, y, z]
            }
        })
        .collect();
    let mut visible = Vec::new();
    let mut edges: Vec<(u32, u32)> = Vec::new();
    for (index, &p) in points.iter().enumerate() {
        if start.contains(&index) {
            continue;
        }
        let at = |i: u32| points[i as usize];
        visible.clear();
        visible.extend((0..faces.len()).filter(|&f| {
            let [x, y, z] = faces[f];
            orient(at(x), at(y), at(z), p) > 0
        }));
        if visible.is_empty() {
            continue; // inside or on the hull
        }
        edges.clear();
        for &f in &visible {
            let [x, y, z] = faces[f];
            edges.extend([(x, y), (y, z), (z, x)]);
        }
        // Few faces are visible at a time: a sorted list beats hashing.
        edges.sort_unstable();
        // The horizon: edges of visible faces whose twin is not one.
        let mut new_faces = Vec::new();
        for &f in &visible {
            let [x, y, z] = faces[f];
            for (u, v) in [(x, y), (y, z), (z, x)] {
                if edges.binary_search(&(v, u)).is_err() {
                    new_faces.push([u, v, index as u32]);
                }
            }
        }
        // Visible indices ascend: removing from the back keeps the rest valid.
        for &f in visible.iter().rev() {
            faces.swap_remove(f);
        }
        faces.extend(new_faces);
    }
    let origin = [0i64; 3];
    let total: i128 = faces
        .iter()
        .map(|&[x, y, z]| {
            orient(
                origin,
                points[x as usize],
                points[y as usize],
                points[z as usize],
            )
        })
        .sum();
    total.abs()
}

/// Four points of `points` spanning a volume, by index: the first point,
/// the one farthest from it, the one farthest from their line, the one
/// farthest from their plane. None when every point lies in one plane.
fn initial_tetrahedron(points: &[Point]) -> Option<[usize; 4]> {
    let first = 0;
    let p0 = *points.first()?;
    let norm2 = |v: [i128; 3]| v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    let far = (0..points.len()).max_by_key(|&i| norm2(sub(points[i], p0)))?;
    let p1 = points[far];
    let line = sub(p1, p0);
    // (p − p0) × line, exact; its squared length (which would overflow
    // i128) only ranks the candidates, in f64.
    let off_line = |i: usize| {
        let w = sub(points[i], p0);
        [
            line[1] * w[2] - line[2] * w[1],
            line[2] * w[0] - line[0] * w[2],
            line[0] * w[1] - line[1] * w[0],
        ]
    };
    let rank = |c: [i128; 3]| c.iter().map(|&x| (x as f64) * (x as f64)).sum::<f64>();
    let third =
        (0..points.len()).max_by(|&i, &j| rank(off_line(i)).total_cmp(&rank(off_line(j))))?;
    if off_line(third) == [0; 3] {
        return None;
    }
    let p2 = points[third];
    let fourth = (0..points.len()).max_by_key(|&i| orient(p0, p1, p2, points[i]).abs())?;
    (orient(p0, p1, p2, points[fourth]) != 0).then_some([first, far, third, fourth])
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn v(x: f64, y: f64, z: f64) -> DVec3 {
        DVec3::new(x, y, z)
    }

    fn cube(side: f64) -> Vec<DVec3> {
        (0..8)
            .map(|i| {
                let bit = |b: u32| if i & (1 << b) != 0 { side } else { 0.0 };
                v(bit(0), bit(1), bit(2))
            })
            .collect()
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-8 * b.abs().max(1.0)
    }

    #[test]
    fn a_cube_and_its_inside() {
        let mut points = cube(2.0);
        assert!(close(hull_measure(&points, false), 8.0));
        points.extend([v(1.0, 1.0, 1.0), v(0.5, 1.5, 0.2), v(2.0, 1.0, 1.0)]);
        assert!(
            close(hull_measure(&points, false), 8.0),
            "inside and on a face"
        );
        assert!(close(hull_measure(&points, true), 4.0), "its shadow on x-y");
    }

    #[test]
    fn a_tetrahedron_and_a_triangle() {
        let points = [
            v(0.0, 0.0, 0.0),
            v(3.0, 0.0, 0.0),
            v(0.0, 3.0, 0.0),
            v(0.0, 0.0, 3.0),
        ];
        assert!(close(hull_measure(&points, false), 4.5));
        assert!(close(hull_measure(&points[..3], true), 4.5));
    }

    #[test]
    fn degenerate_sets_measure_zero_and_never_panic() {
        let none: [DVec3; 0] = [];
        assert_eq!(hull_measure(&none, false), 0.0);
        assert_eq!(hull_measure(&[v(1.0, 2.0, 3.0)], false), 0.0);
        assert_eq!(
            hull_measure(&[v(1.0, 2.0, 3.0); 5], false),
            0.0,
            "coincident"
        );
        let line: Vec<DVec3> = (0..6)
            .map(|i| v(f64::from(i), 2.0 * f64::from(i), 1.0))
            .collect();
        assert_eq!(hull_measure(&line, false), 0.0, "collinear");
        assert_eq!(hull_measure(&line, true), 0.0, "collinear in the plane");
        let plane: Vec<DVec3> = (0..20)
            .map(|i| v(f64::from(i % 5), f64::from(i / 5), 7.0))
            .collect();
        assert_eq!(hull_measure(&plane, false), 0.0, "coplanar");
        assert!(close(hull_measure(&plane, true), 12.0), "its area");
        assert_eq!(
            hull_measure(
                &[v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0)],
                false
            ),
            0.0
        );
        let with_nan = [
            v(0.0, 0.0, 0.0),
            v(f64::NAN, 0.0, 0.0),
            v(1.0, 0.0, 0.0),
            v(0.0, 1.0, 0.0),
            v(0.0, 0.0, 1.0),
        ];
        assert!(
            close(hull_measure(&with_nan, false), 1.0 / 6.0),
            "the NaN left out"
        );
        // A vertical segment has no area in the plane, and a z-only extent
        // does not make one.
        assert_eq!(
            hull_measure(
                &[v(0.0, 0.0, 0.0), v(0.0, 0.0, 5.0), v(0.0, 0.0, 9.0)],
                true
            ),
            0.0
        );
    }

    #[test]
    fn nearly_flat_sets_keep_a_consistent_hull() {
        // Points a hair off a plane, the case that breaks tolerance-based
        // hulls: the volume is small and not negative.
        let points: Vec<DVec3> = (0..200)
            .map(|i| {
                let t = f64::from(i);
                v(
                    (t * 0.37).sin() * 10.0,
                    (t * 0.91).cos() * 10.0,
                    (t * 1.3).sin() * 1e-7,
                )
            })
            .collect();
        let volume = hull_measure(&points, false);
        assert!((0.0..1e-3).contains(&volume), "{volume}");
    }

    #[test]
    fn a_sphere_approaches_its_volume() {
        // Fibonacci points on a sphere of radius 10: every point a vertex.
        let n = 2000;
        let points: Vec<DVec3> = (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (f64::from(i) + 0.5) / f64::from(n);
                let r = (1.0 - z * z).sqrt();
                let phi = f64::from(i) * 2.399_963_229_728_653;
                v(r * phi.cos(), r * phi.sin(), z) * 10.0
            })
            .collect();
        let volume = hull_measure(&points, false);
        let ball = 4.0 / 3.0 * std::f64::consts::PI * 1000.0;
        assert!(
            volume < ball && volume > 0.99 * ball,
            "{volume} against {ball}"
        );
    }

    /// The hull's volume by brute force: the tetrahedra of each triple of
    /// points that is a face (every other point on one side).
    fn brute_volume(points: &[DVec3]) -> f64 {
        let Some((grid, cell)) = snap(points, 3) else {
            return 0.0;
        };
        let n = grid.len();
        let origin = [0i64; 3];
        let mut six = 0i128;
        for a in 0..n {
            for b in a + 1..n {
                for c in b + 1..n {
                    let sides: Vec<i128> = (0..n)
                        .map(|d| orient(grid[a], grid[b], grid[c], grid[d]).signum())
                        .collect();
                    let above = sides.iter().filter(|&&s| s > 0).count();
                    let below = sides.iter().filter(|&&s| s < 0).count();
                    let on = sides.iter().filter(|&&s| s == 0).count();
                    if on == 3 && (above == 0 || below == 0) && (above + below) > 0 {
                        let sign = if above == 0 { 1 } else { -1 };
                        six += sign * orient(origin, grid[a], grid[b], grid[c]);
                    } else if on > 3 {
                        // Coplanar faces: brute force cannot triangulate
                        // them simply; the cases below avoid them.
                        return f64::NAN;
                    }
                }
            }
        }
        six.abs() as f64 / 6.0 * cell * cell * cell
    }

    proptest! {
        #[test]
        fn matches_brute_force_and_ignores_order(
            raw in prop::collection::vec(prop::array::uniform3(-50.0f64..50.0), 4..14),
            rotation in 0usize..14,
        ) {
            let points: Vec<DVec3> = raw.iter().map(|&p| DVec3::from_array(p)).collect();
            let volume = hull_measure(&points, false);
            prop_assert!(volume >= 0.0 && volume.is_finite());
            let brute = brute_volume(&points);
            if brute.is_finite() {
                prop_assert!(close(volume, brute), "{} against {}", volume, brute);
            }
            let mut turned = points.clone();
            turned.rotate_left(rotation % points.len());
            prop_assert_eq!(hull_measure(&turned, false).to_bits(), volume.to_bits());
            let area = hull_measure(&points, true);
            prop_assert!(area >= 0.0 && area.is_finite());
            prop_assert_eq!(hull_measure(&turned, true).to_bits(), area.to_bits());
        }

        #[test]
        fn grid_points_with_many_coplanar_faces_stay_exact(
            raw in prop::collection::vec(prop::array::uniform3(0i32..4), 4..40),
        ) {
            // Integer points on a small lattice: many coincident, coplanar
            // and collinear subsets. The hull of a subset of a box is at
            // most the box, and adding the box's corners gives the box.
            let mut points: Vec<DVec3> = raw
                .iter()
                .map(|p| v(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])))
                .collect();
            let volume = hull_measure(&points, false);
            prop_assert!((0.0..=27.0 + 1e-9).contains(&volume), "{}", volume);
            points.extend(cube(3.0));
            prop_assert!(close(hull_measure(&points, false), 27.0));
            prop_assert!(close(hull_measure(&points, true), 9.0));
        }
    }
}
