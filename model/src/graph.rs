//! The true graph among live robots at one tick (MODEL.md "Connectivity
//! under failures"): edge i→j iff both are alive, i ≠ j and
//! ‖u_j − u_i‖ ≤ S_i. Its weak and strong components, its cut vertices, and
//! the choice of the robots a scheduled failure destroys.
//!
//! Everything is by index (id − 1), pure, and iterative: a depth-first
//! search over 1000 robots must not depend on the thread's stack size.
//! Every function takes `alive` and ignores dead robots and any edge that
//! touches one, so a caller may pass an adjacency built before a death.

use rand::RngExt;
use rand::seq::SliceRandom;

use crate::Body;
use crate::sensing::seen_by;
use crate::streams::{Purpose, stream};

/// Marks a vertex the depth-first search has not reached.
const UNSEEN: usize = usize::MAX;

fn live(alive: &[bool], v: usize) -> bool {
    alive.get(v).copied().unwrap_or(false)
}

/// Adjacency of the true graph ([`seen_by`]): out-neighbours of each robot
/// by index; dead robots have none and are nobody's neighbour.
pub fn adjacency(bodies: &[Body]) -> Vec<Vec<usize>> {
    (0..bodies.len())
        .map(|i| seen_by(bodies, i).map(|(j, _)| j).collect())
        .collect()
}

/// The weak (undirected) graph among live robots: each directed edge both
/// ways. Duplicates (i→j and j→i) are harmless to every search below.
fn undirected(adj: &[Vec<usize>], alive: &[bool]) -> Vec<Vec<usize>> {
    let mut und = vec![Vec::new(); adj.len()];
    for (i, out) in adj.iter().enumerate() {
        if !live(alive, i) {
            continue;
        }
        for &j in out {
            if j != i && j < adj.len() && live(alive, j) {
                und[i].push(j);
                und[j].push(i);
            }
        }
    }
    und
}

/// Connected components of an undirected graph among live vertices.
fn count_components(und: &[Vec<usize>], alive: &[bool]) -> usize {
    let mut seen = vec![false; und.len()];
    let mut queue = Vec::new();
    let mut count = 0;
    for root in 0..und.len() {
        if seen[root] || !live(alive, root) {
            continue;
        }
        count += 1;
        seen[root] = true;
        queue.push(root);
        while let Some(v) = queue.pop() {
            for &w in &und[v] {
                if !seen[w] && live(alive, w) {
                    seen[w] = true;
                    queue.push(w);
                }
            }
        }
    }
    count
}

/// Each live robot's weak component, as the smallest index in it (None
/// for a dead robot). Union-find over the directed edges: the
/// orchestrator labels them every tick, and at N = 1,000 building the
/// undirected graph first cost more than the labelling.
pub fn weak_labels(adj: &[Vec<usize>], alive: &[bool]) -> Vec<Option<usize>> {
    let n = adj.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(parent: &mut [usize], mut v: usize) -> usize {
        while parent[v] != v {
            parent[v] = parent[parent[v]];
            v = parent[v];
        }
        v
    }
    for (i, out) in adj.iter().enumerate() {
        if !live(alive, i) {
            continue;
        }
        for &j in out {
            if j < n && live(alive, j) {
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                if a != b {
                    parent[a.max(b)] = a.min(b);
                }
            }
        }
    }
    (0..n)
        .map(|v| live(alive, v).then(|| root(&mut parent, v)))
        .collect()
}

/// How many components `labels` ([`weak_labels`]) name: each is named by
/// its smallest index, which is its own label.
pub fn component_count(labels: &[Option<usize>]) -> usize {
    (0..labels.len()).filter(|&v| labels[v] == Some(v)).count()
}

/// Number of weakly connected components among LIVE robots (0 when none
/// alive).
pub fn weak_components(adj: &[Vec<usize>], alive: &[bool]) -> usize {
    component_count(&weak_labels(adj, alive))
}

/// The largest weak component's share of the live robots (0 when none is
/// alive).
pub fn largest_component_share(labels: &[Option<usize>]) -> f64 {
    let mut sizes = vec![0usize; labels.len()];
    let mut alive = 0;
    for label in labels.iter().flatten() {
        sizes[*label] += 1;
        alive += 1;
    }
    match sizes.iter().max() {
        Some(&largest) if alive > 0 => largest as f64 / alive as f64,
        _ => 0.0,
    }
}

/// Number of strongly connected components among live robots: Tarjan's
/// algorithm with an explicit call stack.
pub fn strong_components(adj: &[Vec<usize>], alive: &[bool]) -> usize {
    let n = adj.len();
    let mut index = vec![UNSEEN; n];
    let mut low = vec![0; n];
    let mut on_stack = vec![false; n];
    let mut stack = Vec::new();
    // (vertex, position of the next out-edge to follow)
    let mut call: Vec<(usize, usize)> = Vec::new();
    let mut next = 0;
    let mut count = 0;
    for root in 0..n {
        if index[root] != UNSEEN || !live(alive, root) {
            continue;
        }
        index[root] = next;
        low[root] = next;
        next += 1;
        stack.push(root);
        on_stack[root] = true;
        call.push((root, 0));
        while let Some(&(v, pos)) = call.last() {
            if let Some(&w) = adj[v].get(pos) {
                let top = call.len() - 1;
                call[top].1 += 1;
                if w >= n || !live(alive, w) {
                    continue;
                }
                if index[w] == UNSEEN {
                    index[w] = next;
                    low[w] = next;
                    next += 1;
                    stack.push(w);
                    on_stack[w] = true;
                    call.push((w, 0));
                } else if on_stack[w] {
                    low[v] = low[v].min(index[w]);
                }
            } else {
                call.pop();
                if let Some(&(parent, _)) = call.last() {
                    low[parent] = low[parent].min(low[v]);
                }
                if low[v] == index[v] {
                    count += 1;
                    while let Some(w) = stack.pop() {
                        on_stack[w] = false;
                        if w == v {
                            break;
                        }
                    }
                }
            }
        }
    }
    count
}

/// Articulation points of the undirected (weak) graph among live robots:
/// indices whose removal increases the number of weak components, sorted.
/// Hopcroft–Tarjan low-links with an explicit call stack.
pub fn articulation_points(adj: &[Vec<usize>], alive: &[bool]) -> Vec<usize> {
    let und = undirected(adj, alive);
    let n = und.len();
    let mut disc = vec![UNSEEN; n];
    let mut low = vec![0; n];
    let mut is_cut = vec![false; n];
    // (vertex, its DFS parent or UNSEEN, position of the next edge)
    let mut call: Vec<(usize, usize, usize)> = Vec::new();
    let mut next = 0;
    for root in 0..n {
        if disc[root] != UNSEEN || !live(alive, root) {
            continue;
        }
        disc[root] = next;
        low[root] = next;
        next += 1;
        let mut root_children = 0;
        call.push((root, UNSEEN, 0));
        while let Some(&(v, parent, pos)) = call.last() {
            if let Some(&w) = und[v].get(pos) {
                let top = call.len() - 1;
                call[top].2 += 1;
                if w == parent {
                    // Parallel edges to the parent do not matter for cut
                    // vertices (they would for bridges).
                    continue;
                }
                if disc[w] == UNSEEN {
                    disc[w] = next;
                    low[w] = next;
                    next += 1;
                    if v == root {
                        root_children += 1;
                    }
                    call.push((w, v, 0));
                } else {
                    low[v] = low[v].min(disc[w]);
                }
            } else {
                call.pop();
                if parent != UNSEEN {
                    low[parent] = low[parent].min(low[v]);
                    // A non-root parent is a cut vertex when some child's
                    // subtree cannot reach above it.
                    if parent != root && low[v] >= disc[parent] {
                        is_cut[parent] = true;
                    }
                }
            }
        }
        // The root is one when it has two or more DFS subtrees.
        is_cut[root] = root_children >= 2;
    }
    (0..n).filter(|&v| is_cut[v]).collect()
}

/// The cut-vertex victim at a tick: among live robots, the one whose
/// removal most increases the number of weak components; ties broken by
/// the seed with stream(seed, Victim, 0, 0, tick); None when no robot
/// splits the graph. Returns the index.
///
/// Only articulation points can increase the count, so only they are
/// removed and recounted: O(N·E) at worst, fine for N ≤ 1000.
pub fn choose_cut_vertex(bodies: &[Body], seed: u64, tick: u64) -> Option<usize> {
    let adj = adjacency(bodies);
    let mut alive: Vec<bool> = bodies.iter().map(Body::is_alive).collect();
    let und = undirected(&adj, &alive);
    let base = count_components(&und, &alive);
    let mut best = 0;
    let mut tied = Vec::new();
    for v in articulation_points(&adj, &alive) {
        alive[v] = false;
        let increase = count_components(&und, &alive).saturating_sub(base);
        alive[v] = true;
        if increase > best {
            best = increase;
            tied.clear();
        }
        if increase == best && increase > 0 {
            tied.push(v);
        }
    }
    match tied.len() {
        0 => None,
        1 => Some(tied[0]),
        len => {
            let pick = stream(seed, Purpose::Victim, 0, 0, tick).random_range(0..len);
            Some(tied[pick])
        }
    }
}

/// The max-degree victim at a tick: the live robot with the most in- plus
/// out-links of the true graph among live robots; ties broken by the seed
/// with stream(seed, Victim, 2, 0, tick); None when none is alive.
pub fn choose_max_degree(bodies: &[Body], seed: u64, tick: u64) -> Option<usize> {
    let adj = adjacency(bodies);
    let mut degree = vec![0usize; bodies.len()];
    for (i, out) in adj.iter().enumerate() {
        for &j in out {
            degree[i] += 1;
            degree[j] += 1;
        }
    }
    let live: Vec<usize> = (0..bodies.len())
        .filter(|&v| bodies[v].is_alive())
        .collect();
    let best = live.iter().map(|&v| degree[v]).max()?;
    let tied: Vec<usize> = live.into_iter().filter(|&v| degree[v] == best).collect();
    match tied.len() {
        1 => Some(tied[0]),
        len => Some(tied[stream(seed, Purpose::Victim, 2, 0, tick).random_range(0..len)]),
    }
}

/// `count` distinct random live robots (fewer if fewer are alive), drawn
/// with stream(seed, Victim, 1, 0, tick); sorted by index. `exclude` lists
/// indices not to pick (the anchor is NOT excluded by default: the caller
/// passes what it wants).
pub fn choose_random(
    alive: &[bool],
    count: usize,
    seed: u64,
    tick: u64,
    exclude: &[usize],
) -> Vec<usize> {
    let mut candidates: Vec<usize> = (0..alive.len())
        .filter(|&v| alive[v] && !exclude.contains(&v))
        .collect();
    candidates.shuffle(&mut stream(seed, Purpose::Victim, 1, 0, tick));
    candidates.truncate(count);
    candidates.sort_unstable();
    candidates
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;
    use proptest::prelude::*;

    /// Adjacency from undirected edges (both ways).
    fn both_ways(n: usize, edges: &[(usize, usize)]) -> Vec<Vec<usize>> {
        let mut adj = vec![Vec::new(); n];
        for &(a, b) in edges {
            adj[a].push(b);
            adj[b].push(a);
        }
        adj
    }

    #[test]
    fn the_max_degree_victim_has_the_most_links_ties_by_the_seed() {
        // A star around robot 2 (range 5): it sees and is seen by all.
        let star = on_x(&[0.0, 4.0, 8.0], 5.0);
        assert_eq!(choose_max_degree(&star, 1, 0), Some(1));
        // Two robots that see each other: a tie, the same pick for a seed.
        let pair = on_x(&[0.0, 1.0], 5.0);
        let pick = choose_max_degree(&pair, 7, 3);
        assert!(matches!(pick, Some(0 | 1)));
        assert_eq!(pick, choose_max_degree(&pair, 7, 3));
        let picks: std::collections::BTreeSet<_> = (0..40)
            .map(|seed| choose_max_degree(&pair, seed, 3))
            .collect();
        assert_eq!(picks.len(), 2, "ties go either way across seeds");
        assert_eq!(choose_max_degree(&[], 1, 0), None);
    }

    #[test]
    fn labels_name_each_live_robots_component_and_the_largest_share() {
        // 0-1-2 and 3-4, robot 5 alone, robot 6 dead.
        let adj = both_ways(7, &[(0, 1), (1, 2), (3, 4), (5, 6)]);
        let alive = [true, true, true, true, true, true, false];
        let labels = weak_labels(&adj, &alive);
        assert_eq!(
            labels,
            [Some(0), Some(0), Some(0), Some(3), Some(3), Some(5), None]
        );
        assert_eq!(largest_component_share(&labels), 0.5);
        assert_eq!(largest_component_share(&[None, None]), 0.0);
    }

    fn on_x(xs: &[f64], range_km: f64) -> Vec<Body> {
        xs.iter()
            .map(|&x| Body::new(DVec3::new(x, 0.0, 0.0), range_km))
            .collect()
    }

    fn dead(mut body: Body) -> Body {
        body.destroy(crate::DeathCause::Random);
        body
    }

    #[test]
    fn path_of_three_has_the_middle_as_cut_vertex() {
        let adj = both_ways(3, &[(0, 1), (1, 2)]);
        let alive = [true; 3];
        assert_eq!(weak_components(&adj, &alive), 1);
        assert_eq!(strong_components(&adj, &alive), 1);
        assert_eq!(articulation_points(&adj, &alive), vec![1]);
        let bodies = on_x(&[0.0, 4.0, 8.0], 5.0);
        assert_eq!(adjacency(&bodies), adj);
        assert_eq!(choose_cut_vertex(&bodies, 1, 0), Some(1));
    }

    #[test]
    fn a_star_is_cut_at_its_centre() {
        let adj = both_ways(5, &[(0, 1), (0, 2), (0, 3), (0, 4)]);
        let alive = [true; 5];
        assert_eq!(articulation_points(&adj, &alive), vec![0]);
        let mut without = alive;
        without[0] = false;
        assert_eq!(weak_components(&adj, &without), 4);
        // Centre at the origin, leaves 4 km out on ±x, ±y, 8 km from each other.
        let bodies: Vec<Body> = [
            DVec3::ZERO,
            DVec3::X * 4.0,
            DVec3::X * -4.0,
            DVec3::Y * 4.0,
            DVec3::Y * -4.0,
        ]
        .into_iter()
        .map(|p| Body::new(p, 5.0))
        .collect();
        assert_eq!(adjacency(&bodies), adj);
        assert_eq!(choose_cut_vertex(&bodies, 7, 3), Some(0));
    }

    #[test]
    fn one_way_edge_joins_weakly_but_not_strongly() {
        let adj = vec![vec![1], vec![]];
        let alive = [true; 2];
        assert_eq!(weak_components(&adj, &alive), 1);
        assert_eq!(strong_components(&adj, &alive), 2);
    }

    #[test]
    fn edges_both_ways_form_one_strong_component() {
        let adj = vec![vec![1], vec![0]];
        assert_eq!(strong_components(&adj, &[true; 2]), 1);
        // A directed cycle is strong too; a tail into it is its own component.
        let adj = vec![vec![1], vec![2], vec![0], vec![0]];
        assert_eq!(strong_components(&adj, &[true; 4]), 2);
        assert_eq!(weak_components(&adj, &[true; 4]), 1);
    }

    #[test]
    fn dead_robots_are_excluded_everywhere() {
        let mut bodies = on_x(&[0.0, 4.0, 8.0], 5.0);
        bodies[1] = dead(bodies[1]);
        let adj = adjacency(&bodies);
        assert_eq!(adj, vec![Vec::<usize>::new(), vec![], vec![]]);
        let alive = [true, false, true];
        assert_eq!(weak_components(&adj, &alive), 2);
        assert_eq!(strong_components(&adj, &alive), 2);
        assert_eq!(choose_cut_vertex(&bodies, 1, 0), None);
        // An adjacency built while robot 2 lived: `alive` still removes it.
        let stale = both_ways(3, &[(0, 1), (1, 2)]);
        assert_eq!(weak_components(&stale, &alive), 2);
        assert_eq!(strong_components(&stale, &alive), 2);
        assert!(articulation_points(&stale, &alive).is_empty());
        assert_eq!(weak_components(&stale, &[false; 3]), 0);
        assert_eq!(strong_components(&stale, &[false; 3]), 0);
        assert_eq!(choose_random(&alive, 5, 1, 0, &[]), vec![0, 2]);
    }

    #[test]
    fn a_triangle_has_no_cut_vertex() {
        let bodies: Vec<Body> = [DVec3::ZERO, DVec3::X * 4.0, DVec3::new(2.0, 3.0, 0.0)]
            .into_iter()
            .map(|p| Body::new(p, 5.0))
            .collect();
        let adj = adjacency(&bodies);
        assert!(articulation_points(&adj, &[true; 3]).is_empty());
        assert_eq!(choose_cut_vertex(&bodies, 1, 0), None);
    }

    #[test]
    fn ties_are_broken_by_the_seed() {
        // Path 0-1-2-3: removing 1 or 2 each leaves two components.
        let bodies = on_x(&[0.0, 4.0, 8.0, 12.0], 5.0);
        let picks: Vec<usize> = (0..64)
            .map(|seed| choose_cut_vertex(&bodies, seed, 9).expect("a path has cut vertices"))
            .collect();
        for (seed, &pick) in picks.iter().enumerate() {
            assert_eq!(choose_cut_vertex(&bodies, seed as u64, 9), Some(pick));
        }
        assert!(picks.contains(&1) && picks.contains(&2), "{picks:?}");
        assert!(picks.iter().all(|&p| p == 1 || p == 2));
    }

    #[test]
    fn the_largest_increase_wins_over_a_tie() {
        // 0-1-2 path whose 2 is also the centre of a star with leaves 3, 4.
        let mut bodies = on_x(&[0.0, 4.0, 8.0, 12.0], 5.0);
        bodies.push(Body::new(DVec3::new(8.0, 4.0, 0.0), 5.0));
        // Removing 2 leaves {0,1}, {3}, {4}; removing 1 leaves {0}, {2,3,4}.
        for seed in 0..16 {
            assert_eq!(choose_cut_vertex(&bodies, seed, 0), Some(2));
        }
    }

    #[test]
    fn adjacency_follows_each_robots_own_range() {
        // 3 km apart: robot 0 (range 5) sees robot 1 (range 2), not back.
        let mut bodies = on_x(&[0.0, 3.0], 5.0);
        bodies[1].range_km = 2.0;
        assert_eq!(adjacency(&bodies), vec![vec![1], vec![]]);
        // Exactly at the range is an edge; just beyond is not.
        bodies[1].range_km = 3.0;
        assert_eq!(adjacency(&bodies), vec![vec![1], vec![0]]);
        bodies[1].range_km = 3.0 - 1e-9;
        assert_eq!(adjacency(&bodies), vec![vec![1], vec![]]);
    }

    #[test]
    fn random_victims_are_distinct_live_sorted_and_reproducible() {
        let mut alive = vec![true; 20];
        alive[3] = false;
        let a = choose_random(&alive, 5, 42, 7, &[0]);
        assert_eq!(a, choose_random(&alive, 5, 42, 7, &[0]));
        assert_eq!(a.len(), 5);
        assert!(a.windows(2).all(|w| w[0] < w[1]));
        assert!(a.iter().all(|&v| alive[v] && v != 0));
        assert_ne!(a, choose_random(&alive, 5, 42, 8, &[0]));
        assert_eq!(choose_random(&alive, 0, 42, 7, &[]), Vec::<usize>::new());
        assert_eq!(choose_random(&[false, true], 3, 1, 0, &[]), vec![1]);
    }

    /// scenarios/figure1.toml's deployment (keep the two in step): the
    /// anchor's cluster A (ids 1–4), the bridge (id 5), cluster B (ids 6–9).
    const FIGURE1: [[f64; 3]; 9] = [
        [5.10, 10.00, 10.00],
        [5.17, 10.00, 10.85],
        [5.17, 9.26, 9.57],
        [5.17, 10.74, 9.57],
        [10.00, 10.00, 10.00],
        [14.90, 10.00, 10.00],
        [14.83, 10.74, 10.43],
        [14.83, 9.26, 10.43],
        [14.83, 10.00, 9.15],
    ];

    #[test]
    fn figure1_is_split_by_its_bridge_alone() {
        let mut bodies: Vec<Body> = FIGURE1
            .iter()
            .map(|&p| Body::new(DVec3::from_array(p), 5.0))
            .collect();
        let adj = adjacency(&bodies);
        assert_eq!(weak_components(&adj, &[true; 9]), 1);
        assert_eq!(articulation_points(&adj, &[true; 9]), vec![4]);
        assert_eq!(choose_cut_vertex(&bodies, 1, 10), Some(4));
        let (a, b) = (&FIGURE1[0..4], &FIGURE1[5..9]);
        for p in a {
            for q in b {
                let d = DVec3::from_array(*p).distance(DVec3::from_array(*q));
                assert!(d > 9.2, "{p:?} to {q:?}: {d} km");
            }
        }
        // Each cluster robot sees its 3 mates and the bridge: N_min = 4 holds.
        for (i, out) in adj.iter().enumerate() {
            let expected = if i == 4 { 8 } else { 4 };
            assert_eq!(out.len(), expected, "robot {}", i + 1);
        }
        bodies[4] = dead(bodies[4]);
        let alive: Vec<bool> = bodies.iter().map(Body::is_alive).collect();
        assert_eq!(weak_components(&adjacency(&bodies), &alive), 2);
        assert_eq!(weak_components(&adj, &alive), 2);
    }

    /// Weak and strong components by brute force: reachability closure.
    fn brute_reach(adj: &[Vec<usize>], alive: &[bool]) -> Vec<Vec<bool>> {
        let n = adj.len();
        let mut reach = vec![vec![false; n]; n];
        for (i, row) in reach.iter_mut().enumerate() {
            if !alive[i] {
                continue;
            }
            row[i] = true;
            let mut todo = vec![i];
            while let Some(v) = todo.pop() {
                for &w in &adj[v] {
                    if alive[w] && !row[w] {
                        row[w] = true;
                        todo.push(w);
                    }
                }
            }
        }
        reach
    }

    fn arb_graph() -> impl Strategy<Value = (Vec<Vec<usize>>, Vec<bool>)> {
        (1usize..9).prop_flat_map(|n| {
            (
                proptest::collection::vec(proptest::bool::weighted(0.3), n * n),
                proptest::collection::vec(proptest::bool::weighted(0.85), n),
            )
                .prop_map(move |(edges, alive)| {
                    let adj = (0..n)
                        .map(|i| (0..n).filter(|&j| j != i && edges[i * n + j]).collect())
                        .collect();
                    (adj, alive)
                })
        })
    }

    proptest! {
        #[test]
        fn articulation_points_match_the_definition((adj, alive) in arb_graph()) {
            let base = weak_components(&adj, &alive);
            let brute: Vec<usize> = (0..adj.len())
                .filter(|&v| alive[v])
                .filter(|&v| {
                    let mut without = alive.clone();
                    without[v] = false;
                    weak_components(&adj, &without) > base
                })
                .collect();
            prop_assert_eq!(articulation_points(&adj, &alive), brute);
        }

        #[test]
        fn components_match_reachability((adj, alive) in arb_graph()) {
            let reach = brute_reach(&adj, &alive);
            let n = adj.len();
            let live: Vec<usize> = (0..n).filter(|&v| alive[v]).collect();
            // A component's representative is its smallest member.
            let strong = live
                .iter()
                .filter(|&&v| (0..v).all(|u| !(reach[u][v] && reach[v][u])))
                .count();
            prop_assert_eq!(strong_components(&adj, &alive), strong);
            let sym: Vec<Vec<usize>> = (0..n)
                .map(|i| (0..n).filter(|&j| adj[i].contains(&j) || adj[j].contains(&i)).collect())
                .collect();
            let weak_reach = brute_reach(&sym, &alive);
            let weak = live
                .iter()
                .filter(|&&v| (0..v).all(|u| !weak_reach[u][v]))
                .count();
            prop_assert_eq!(weak_components(&adj, &alive), weak);
        }
    }

    #[test]
    fn deep_graphs_do_not_overflow_the_stack() {
        // A 1000-robot directed cycle and path: depth 1000 for every search.
        let n = 1000;
        let cycle: Vec<Vec<usize>> = (0..n).map(|i| vec![(i + 1) % n]).collect();
        let alive = vec![true; n];
        assert_eq!(strong_components(&cycle, &alive), 1);
        assert!(articulation_points(&cycle, &alive).is_empty());
        let path: Vec<Vec<usize>> = (0..n)
            .map(|i| if i + 1 < n { vec![i + 1] } else { vec![] })
            .collect();
        assert_eq!(strong_components(&path, &alive), n);
        assert_eq!(
            articulation_points(&path, &alive),
            (1..n - 1).collect::<Vec<_>>()
        );
    }
}
