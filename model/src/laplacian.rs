//! The algebraic connectivity λ₂ of the true graph (MODEL.md "Tasks":
//! dispersion): the second smallest eigenvalue of the Laplacian L = D − A
//! of the weak graph among live robots, where i and j are linked when
//! either sees the other (the rule of connectivity.csv's weak components),
//! each link of weight 1.
//!
//! λ₂ > 0 exactly when that graph is connected, so a graph in pieces gives
//! 0 without any eigenvalue computed; so do fewer than two live robots.
//! Otherwise L is reduced to a tridiagonal matrix by Householder
//! reflections (Golub & Van Loan, Algorithm 8.3.1, eigenvalues only) and
//! λ₂ is found by bisection on its Sturm sequence: exact to rounding,
//! deterministic, O(n³) in time and n² in memory (MODEL.md gives its cost).
//! A dense solver from a crate (nalgebra's `SymmetricEigen`) costs the
//! same O(n³) and brings 20 crates into every process.

use crate::graph;

/// Most live robots λ₂ is computed for: the dense matrix of 2,000 is
/// 32 MB and takes seconds (BENCHMARKS.md). Beyond, the value is not known.
pub const MAX_DENSE_ROBOTS: usize = 2_000;

/// λ₂ of the weak graph of `adjacency` (out-neighbours by index) among the
/// robots `alive` says are; 0 when it is not connected or has fewer than
/// two robots; None beyond [`MAX_DENSE_ROBOTS`] live robots.
pub fn algebraic_connectivity(adjacency: &[Vec<usize>], alive: &[bool]) -> Option<f64> {
    let labels = graph::weak_labels(adjacency, alive);
    let live: Vec<usize> = (0..labels.len()).filter(|&v| labels[v].is_some()).collect();
    if live.len() < 2 || graph::component_count(&labels) != 1 {
        return Some(0.0);
    }
    if live.len() > MAX_DENSE_ROBOTS {
        return None;
    }
    let laplacian = weak_laplacian(adjacency, &labels, &live);
    let (diagonal, off) = tridiagonal(laplacian, live.len());
    Some(nth_smallest(&diagonal, &off, 1).max(0.0))
}

/// L of the weak graph among `live` robots (their order gives the rows),
/// dense and row-major.
fn weak_laplacian(adjacency: &[Vec<usize>], labels: &[Option<usize>], live: &[usize]) -> Vec<f64> {
    let n = live.len();
    let mut row_of = vec![usize::MAX; adjacency.len()];
    for (row, &v) in live.iter().enumerate() {
        row_of[v] = row;
    }
    let mut l = vec![0.0; n * n];
    for &i in live {
        for &j in &adjacency[i] {
            if j == i || labels.get(j).copied().flatten().is_none() {
                continue;
            }
            let (a, b) = (row_of[i], row_of[j]);
            // i→j and j→i are one link.
            if l[a * n + b] == 0.0 {
                l[a * n + b] = -1.0;
                l[b * n + a] = -1.0;
                l[a * n + a] += 1.0;
                l[b * n + b] += 1.0;
            }
        }
    }
    l
}

/// The diagonal and the subdiagonal of a tridiagonal matrix similar to the
/// symmetric `a` (n × n, row-major; consumed). Every loop runs over whole
/// rows, so it vectorises without reordering a sum.
fn tridiagonal(mut a: Vec<f64>, n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut off = vec![0.0; n.saturating_sub(1)];
    let mut v = vec![0.0; n];
    let mut p = vec![0.0; n];
    for k in 0..n.saturating_sub(2) {
        let lo = k + 1;
        // x = a[lo.., k], the column below the diagonal.
        let norm = (lo..n)
            .map(|r| a[r * n + k] * a[r * n + k])
            .sum::<f64>()
            .sqrt();
        if norm == 0.0 {
            continue; // already reduced
        }
        let x0 = a[lo * n + k];
        let alpha = if x0 > 0.0 { -norm } else { norm };
        // v = x − α·e₁ and β = 2 / vᵀv: H = I − β·v·vᵀ maps x to α·e₁.
        for r in lo..n {
            v[r] = a[r * n + k];
        }
        v[lo] -= alpha;
        let vv: f64 = (lo..n).map(|r| v[r] * v[r]).sum();
        let beta = 2.0 / vv;
        // p = β·A₂₂·v as a sum of rows (A₂₂ is symmetric).
        p[lo..n].fill(0.0);
        for r in lo..n {
            let scale = beta * v[r];
            let row = &a[r * n + lo..r * n + n];
            for (pc, &arc) in p[lo..n].iter_mut().zip(row) {
                *pc += scale * arc;
            }
        }
        // w = p − (β·pᵀv / 2)·v, kept in p; then A₂₂ −= v·wᵀ + w·vᵀ.
        let pv: f64 = (lo..n).map(|r| p[r] * v[r]).sum();
        let half = beta * pv / 2.0;
        for r in lo..n {
            p[r] -= half * v[r];
        }
        for r in lo..n {
            let (vr, wr) = (v[r], p[r]);
            let row = &mut a[r * n + lo..r * n + n];
            for ((arc, &vc), &wc) in row.iter_mut().zip(&v[lo..n]).zip(&p[lo..n]) {
                *arc -= vr * wc + wr * vc;
            }
        }
        off[k] = alpha;
    }
    let diagonal: Vec<f64> = (0..n).map(|i| a[i * n + i]).collect();
    if n >= 2 {
        off[n - 2] = a[(n - 1) * n + n - 2];
    }
    (diagonal, off)
}

/// How many eigenvalues of the tridiagonal (d, e) are below `x` (the
/// signs of its Sturm sequence, as LDLᵀ pivots).
fn count_below(d: &[f64], e2: &[f64], x: f64) -> usize {
    let mut count = 0;
    let mut q = 1.0;
    for i in 0..d.len() {
        let coupling = if i == 0 { 0.0 } else { e2[i - 1] / q };
        q = d[i] - x - coupling;
        if q == 0.0 {
            // A zero pivot: perturb it by a rounding's worth, as LAPACK's
            // dstebz does.
            q = -f64::EPSILON * (x.abs() + 1.0);
        }
        count += usize::from(q < 0.0);
    }
    count
}

/// The eigenvalue of index `k` (from 0, ascending) of the symmetric
/// tridiagonal matrix with diagonal `d` and subdiagonal `e`, by bisection
/// to the last bit.
fn nth_smallest(d: &[f64], e: &[f64], k: usize) -> f64 {
    let e2: Vec<f64> = e.iter().map(|x| x * x).collect();
    // Gershgorin's discs hold every eigenvalue.
    let radius = |i: usize| {
        let left = if i > 0 { e[i - 1].abs() } else { 0.0 };
        left + e.get(i).map_or(0.0, |x| x.abs())
    };
    let mut lo = (0..d.len())
        .map(|i| d[i] - radius(i))
        .fold(f64::INFINITY, f64::min);
    let mut hi = (0..d.len())
        .map(|i| d[i] + radius(i))
        .fold(f64::NEG_INFINITY, f64::max);
    lo -= f64::EPSILON * (lo.abs() + 1.0);
    hi += f64::EPSILON * (hi.abs() + 1.0);
    // count(lo) ≤ k < count(hi) throughout; 2,200 halvings span every
    // f64, so the bound only guards against a NaN.
    let mut mid = lo;
    for _ in 0..2_200 {
        mid = lo + (hi - lo) / 2.0;
        if mid <= lo || mid >= hi {
            break;
        }
        if count_below(d, &e2, mid) > k {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    mid
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Adjacency from undirected edges, each given one way only (the weak
    /// rule links both).
    fn one_way(n: usize, edges: &[(usize, usize)]) -> Vec<Vec<usize>> {
        let mut adj = vec![Vec::new(); n];
        for &(a, b) in edges {
            adj[a].push(b);
        }
        adj
    }

    fn lambda2(adj: &[Vec<usize>]) -> f64 {
        algebraic_connectivity(adj, &vec![true; adj.len()]).expect("small graphs are computed")
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9 * b.abs().max(1.0)
    }

    #[test]
    fn known_spectra() {
        use std::f64::consts::PI;
        // Path P_n: 2 − 2cos(π/n). Cycle C_n: 2 − 2cos(2π/n). Complete
        // K_n: n. Star S_n: 1.
        for n in [2usize, 3, 5, 10, 40] {
            let path = one_way(n, &(0..n - 1).map(|i| (i, i + 1)).collect::<Vec<_>>());
            assert!(
                close(lambda2(&path), 2.0 - 2.0 * (PI / n as f64).cos()),
                "path {n}"
            );
            let complete: Vec<(usize, usize)> = (0..n)
                .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
                .collect();
            assert!(
                close(lambda2(&one_way(n, &complete)), n as f64),
                "complete {n}"
            );
            if n >= 3 {
                let cycle = one_way(n, &(0..n).map(|i| (i, (i + 1) % n)).collect::<Vec<_>>());
                assert!(
                    close(lambda2(&cycle), 2.0 - 2.0 * (2.0 * PI / n as f64).cos()),
                    "cycle {n}"
                );
                let star = one_way(n, &(1..n).map(|i| (0, i)).collect::<Vec<_>>());
                assert!(close(lambda2(&star), 1.0), "star {n}");
            }
        }
    }

    #[test]
    fn a_long_path_keeps_its_tiny_lambda2() {
        // P_1000: λ₂ ≈ 9.87e-6, far below the rest of the spectrum's scale.
        let n = 1000;
        let path = one_way(n, &(0..n - 1).map(|i| (i, i + 1)).collect::<Vec<_>>());
        let expected = 2.0 - 2.0 * (std::f64::consts::PI / n as f64).cos();
        let got = lambda2(&path);
        assert!((got - expected).abs() < 1e-12, "{got} against {expected}");
    }

    #[test]
    fn both_ways_is_one_link() {
        let mut adj = one_way(3, &[(0, 1), (1, 2)]);
        let once = lambda2(&adj);
        adj[1].push(0);
        adj[2].push(1);
        assert_eq!(lambda2(&adj).to_bits(), once.to_bits());
    }

    #[test]
    fn pieces_few_robots_and_the_dead_give_zero() {
        assert_eq!(algebraic_connectivity(&[], &[]), Some(0.0));
        assert_eq!(algebraic_connectivity(&[vec![]], &[true]), Some(0.0));
        assert_eq!(lambda2(&one_way(4, &[(0, 1), (2, 3)])), 0.0);
        // A path 0-1-2 whose middle died: two pieces.
        let path = one_way(3, &[(0, 1), (1, 2)]);
        assert_eq!(
            algebraic_connectivity(&path, &[true, false, true]),
            Some(0.0)
        );
        // Its end died: the pair left has λ₂ = 2.
        let pair = algebraic_connectivity(&path, &[true, true, false]).unwrap();
        assert!(close(pair, 2.0), "{pair}");
    }

    #[test]
    fn too_many_robots_are_not_computed() {
        let n = MAX_DENSE_ROBOTS + 1;
        let star = one_way(n, &(1..n).map(|i| (0, i)).collect::<Vec<_>>());
        assert_eq!(algebraic_connectivity(&star, &vec![true; n]), None);
        // In pieces it is known without computing.
        assert_eq!(
            algebraic_connectivity(&vec![vec![]; n], &vec![true; n]),
            Some(0.0)
        );
    }

    /// λ₂ by brute force: the Rayleigh quotient's minimum over 1⊥ through
    /// Jacobi rotations on the dense Laplacian.
    fn jacobi_lambda2(adj: &[Vec<usize>]) -> f64 {
        let n = adj.len();
        let mut a = vec![vec![0.0f64; n]; n];
        for (i, out) in adj.iter().enumerate() {
            for &j in out {
                if i != j && a[i][j] == 0.0 {
                    a[i][j] = -1.0;
                    a[j][i] = -1.0;
                    a[i][i] += 1.0;
                    a[j][j] += 1.0;
                }
            }
        }
        for _ in 0..100 {
            for p in 0..n {
                for q in p + 1..n {
                    if a[p][q].abs() < 1e-300 {
                        continue;
                    }
                    let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                    let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                    let t = if theta == 0.0 { 1.0 } else { t };
                    let c = 1.0 / (t * t + 1.0).sqrt();
                    let s = t * c;
                    for row in a.iter_mut() {
                        let (akp, akq) = (row[p], row[q]);
                        row[p] = c * akp - s * akq;
                        row[q] = s * akp + c * akq;
                    }
                    let (head, tail) = a.split_at_mut(q);
                    for (apk, aqk) in head[p].iter_mut().zip(tail[0].iter_mut()) {
                        let (x, y) = (*apk, *aqk);
                        *apk = c * x - s * y;
                        *aqk = s * x + c * y;
                    }
                }
            }
        }
        let mut eig: Vec<f64> = (0..n).map(|i| a[i][i]).collect();
        eig.sort_by(f64::total_cmp);
        eig[1]
    }

    proptest! {
        #[test]
        fn matches_jacobi_on_random_connected_graphs(
            n in 2usize..12,
            extra in prop::collection::vec((0usize..12, 0usize..12), 0..30),
        ) {
            // A spanning path keeps it connected; the extra links vary it.
            let mut edges: Vec<(usize, usize)> = (0..n - 1).map(|i| (i, i + 1)).collect();
            edges.extend(extra.into_iter().filter(|&(a, b)| a < n && b < n));
            let adj = one_way(n, &edges);
            let got = lambda2(&adj);
            let want = jacobi_lambda2(&adj);
            prop_assert!((got - want).abs() < 1e-9, "{} against {}", got, want);
        }
    }
}
