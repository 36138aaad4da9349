//! MODEL.md's "The arithmetic, to the bit", computed line by line as
//! written (plain f64, no glam), against robot-agent's controller: the same
//! bits over random inputs. Each line is quoted from MODEL.md, and the
//! test fails if the document no longer says it.

use proptest::prelude::*;
use robot_agent::controllers::{ControllerKind, ControllerParams, DVec3, decide};

/// The lines of MODEL.md this file implements, in its order.
const LINES: [&str; 11] = [
    "|a|     = sqrt((a.x * a.x + a.y * a.y) + a.z * a.z)",
    "lo.c    = min(lo.c, R.c) for each detection R in turn, from lo.c = 0",
    "hi.c    = max(hi.c, R.c) for each detection R in turn, from hi.c = 0",
    "T.c     = (lo.c + hi.c) * 0.5",
    "d       = |T|, and v = 0 if there is no detection, d == 0 or d is not finite",
    "s       = Ms * dt",
    "Q.c     = T.c * (s / d), or Q = T when clamping and d < s",
    "lam     = f64(i) / f64(M) for i = M, M - 1, ..., 1: the first feasible, else v = 0",
    "feasible: |D - R| < S(k) for every detection R, where D.c = Q.c * lam and (D - R).c = D.c - R.c",
    "v.c     = (Q.c * lam) / dt",
    "S(k+1)  = min(S(k) + beta, S_u) if the detections are fewer than N_min, else S(k)",
];

#[test]
fn model_md_states_the_lines_implemented_here() {
    let model = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../MODEL.md"))
        .expect("MODEL.md is readable");
    let stated: Vec<&str> = model.lines().collect();
    for line in LINES {
        assert!(stated.contains(&line), "MODEL.md no longer says: {line}");
    }
}

type V = [f64; 3];

/// |a|
fn norm(a: V) -> f64 {
    ((a[0] * a[0] + a[1] * a[1]) + a[2] * a[2]).sqrt()
}

/// v and S(k+1), as MODEL.md's lines say.
#[allow(clippy::too_many_arguments)]
fn as_documented(
    detections: &[V],
    range: f64,
    ms: f64,
    dt: f64,
    m: u32,
    clamp: bool,
    n_min: u32,
    beta: f64,
    s_u: f64,
    adaptive: bool,
) -> (V, f64) {
    let next = if !adaptive || detections.len() as u64 >= u64::from(n_min) {
        range
    } else {
        (range + beta).min(s_u)
    };
    let velocity = || -> V {
        if detections.is_empty() {
            return [0.0; 3];
        }
        let (mut lo, mut hi) = ([0.0f64; 3], [0.0f64; 3]);
        for r in detections {
            lo = std::array::from_fn(|c| lo[c].min(r[c]));
            hi = std::array::from_fn(|c| hi[c].max(r[c]));
        }
        let t: V = std::array::from_fn(|c| (lo[c] + hi[c]) * 0.5);
        let d = norm(t);
        if d == 0.0 || !d.is_finite() {
            return [0.0; 3];
        }
        let s = ms * dt;
        let q: V = if clamp && d < s {
            t
        } else {
            std::array::from_fn(|c| t[c] * (s / d))
        };
        for i in (1..=m).rev() {
            let lam = f64::from(i) / f64::from(m);
            let displacement: V = std::array::from_fn(|c| q[c] * lam);
            let feasible = detections.iter().all(|r| {
                let apart: V = std::array::from_fn(|c| displacement[c] - r[c]);
                norm(apart) < range
            });
            if feasible {
                return std::array::from_fn(|c| (q[c] * lam) / dt);
            }
        }
        [0.0; 3]
    };
    (velocity(), next)
}

fn bits(v: V) -> [u64; 3] {
    v.map(f64::to_bits)
}

/// Detections as a run gives them: noisy relative positions, mostly inside
/// the range, some beyond it (a neighbour that drifted out of the range it
/// was sensed with).
fn case() -> impl Strategy<Value = (Vec<V>, f64, f64, f64, u32)> {
    (0.1f64..60.0, 0.0f64..2.0, 0.01f64..5.0, 1u32..40).prop_flat_map(|(range, ms, dt, m)| {
        let spread = range * 1.2;
        (
            prop::collection::vec(prop::array::uniform3(-spread..spread), 0..16),
            Just(range),
            Just(ms),
            Just(dt),
            Just(m),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    #[test]
    fn robot_agent_computes_model_md_to_the_bit(
        (detections, range, ms, dt, m) in case(),
        clamp in any::<bool>(),
        adaptive in any::<bool>(),
        n_min in 0u32..20,
        beta in 0.0f64..10.0,
        s_u in 0.0f64..100.0,
    ) {
        let params = ControllerParams {
            kind: if adaptive { ControllerKind::P } else { ControllerKind::R },
            max_speed_km_s: ms,
            dt_s: dt,
            lambda_steps: m,
            clamp_to_target: clamp,
            n_min,
            range_step_km: beta,
            max_range_km: s_u,
        };
        let given: Vec<DVec3> = detections.iter().map(|&r| DVec3::from_array(r)).collect();
        let decision = decide(&params, &given, range);
        let (velocity, next) =
            as_documented(&detections, range, ms, dt, m, clamp, n_min, beta, s_u, adaptive);
        prop_assert_eq!(bits(decision.velocity_km_s.to_array()), bits(velocity));
        prop_assert_eq!(decision.next_range_km.to_bits(), next.to_bits());
    }
}

#[test]
fn the_papers_order_differs_in_the_last_bit_somewhere() {
    // A fixed sweep: how often (Ms·dt·T)/‖T‖ and T·(Ms·dt/‖T‖) differ.
    let mut differ = 0;
    for i in 1..2000u32 {
        let t = [
            f64::from(i) * 0.37 - 300.0,
            f64::from(i % 17) - 8.5,
            1.0 / f64::from(i),
        ];
        let d = norm(t);
        let s = 0.2 * 1.0;
        differ += t
            .iter()
            .filter(|&&tc| (tc * (s / d)).to_bits() != ((s * tc) / d).to_bits())
            .count();
    }
    assert!(
        differ > 0,
        "the two orders never differed: the doc's order would not matter"
    );
}
