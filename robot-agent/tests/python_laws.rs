//! The tasks' laws in Python (`python/swarm_agent/controllers.py`) give
//! robot-agent's bits: this test draws random cases (detections within
//! and beyond the range, coincident ones, random keys within their
//! bounds), writes them and robot-agent's decisions to a file, every f64
//! as its bit pattern, and has `python/tests/rust_cases.py` recompute each
//! with the Python functions and compare the bits. A case whose expected
//! bits are changed by one ulp must be reported, so the comparison could
//! fail. Python is `$SWARM_PYTHON_ENV/bin/python3` when set, else
//! `python3`; the script needs only the standard library. Without Python
//! the test fails: it is never skipped.

use std::path::{Path, PathBuf};
use std::process::Command;

use rand::{RngExt, SeedableRng};
use robot_agent::controllers::{DVec3, Decision, dispersion, flocking};
use serde_json::{Value, json};
use swarm_model::task::{Dispersion, Flocking};

const CASES: usize = 400;

/// MODEL.md's lines of the order both languages follow ("Tasks").
const LINES: [&str; 8] = [
    "s       = sqrt(1 + eps * |R|^2), |R|^2 = (R.x * R.x + R.y * R.y) + R.z * R.z, for each detection R in turn",
    "phi     = ((a + b) * (y / sqrt(1 + y * y)) + (a - b)) / 2",
    "u.c     = u.c + (R.c / s) * (bump * phi), from u.c = 0",
    "w.c     = u.c * gain + migration.c",
    "u.c     = u.c + R.c * ((|R| - range_km) / |R|) for each R with 0 < |R| < range_km, if close >= k",
    "u.c     = (the sum of R.c over the detections, in turn) / f64(count), if close < k",
    "lam     = f64(i) / f64(M) for i = M, ..., 1: the first with min(close, k) detections R at |D - R| <= t, D.c = (w.c * lam) * dt",
    "v.c     = w.c * lam, or v = 0 without detections or without such a lam; S(k+1) = min(range_km, S_u)",
];

#[test]
fn model_md_states_the_order_both_follow() {
    let model = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../MODEL.md"))
        .expect("MODEL.md is readable");
    let stated: Vec<&str> = model.lines().collect();
    for line in LINES {
        assert!(stated.contains(&line), "MODEL.md no longer says: {line}");
    }
}

fn bits(x: f64) -> Value {
    json!(x.to_bits())
}

fn vector(v: DVec3) -> Value {
    json!([v.x.to_bits(), v.y.to_bits(), v.z.to_bits()])
}

fn decision(d: Decision) -> Value {
    json!({"velocity": vector(d.velocity_km_s), "next_range": bits(d.next_range_km)})
}

/// Detections around the robot out to `reach`, some coincident with it.
fn detections(rng: &mut impl RngExt, reach: f64) -> Vec<DVec3> {
    let count = rng.random_range(0..25);
    (0..count)
        .map(|_| {
            if rng.random_range(0..20) == 0 {
                return DVec3::ZERO;
            }
            DVec3::new(
                rng.random_range(-reach..reach),
                rng.random_range(-reach..reach),
                rng.random_range(-reach..reach),
            )
        })
        .collect()
}

fn flocking_case(rng: &mut impl RngExt) -> Value {
    let a = rng.random_range(0.1..10.0);
    let ms = rng.random_range(0.01..1.0);
    let direction = DVec3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    );
    let migration = direction.normalize_or_zero() * rng.random_range(0.0..ms);
    let p = Flocking {
        spacing_km: rng.random_range(0.5..20.0),
        range_ratio: rng.random_range(1.01..3.0),
        epsilon: rng.random_range(0.01..1.0),
        bump_h: rng.random_range(0.05..0.95),
        a,
        b: a * rng.random_range(1.0..4.0),
        gain: 10f64.powf(rng.random_range(-4.0..0.0)),
        migration_km_s: migration.to_array(),
        ..Flocking::default()
    };
    let dets = detections(rng, 1.5 * p.interaction_range_km());
    let max_range = rng.random_range(1.0..60.0);
    json!({
        "params": {
            "spacing_km": bits(p.spacing_km), "range_ratio": bits(p.range_ratio),
            "epsilon": bits(p.epsilon), "bump_h": bits(p.bump_h), "a": bits(p.a), "b": bits(p.b),
            "gain": bits(p.gain), "migration_km_s": vector(migration),
        },
        "detections": dets.iter().map(|&d| vector(d)).collect::<Vec<_>>(),
        "max_speed_km_s": bits(ms),
        "max_range_km": bits(max_range),
        "decision": decision(flocking::decide(&p, &dets, ms, max_range)),
    })
}

fn dispersion_case(rng: &mut impl RngExt) -> Value {
    let p = Dispersion {
        k: rng.random_range(0..6),
        range_km: rng.random_range(0.5..50.0),
        gain: 10f64.powf(rng.random_range(-3.0..0.0)),
        safety: rng.random_range(0.05..1.0),
        ..Dispersion::default()
    };
    let dets = detections(rng, 1.3 * p.range_km);
    let (ms, dt, steps) = (
        rng.random_range(0.01..1.0),
        rng.random_range(0.01..5.0),
        rng.random_range(1..40u32),
    );
    let max_range = rng.random_range(1.0..60.0);
    json!({
        "params": {
            "k": p.k, "range_km": bits(p.range_km), "gain": bits(p.gain), "safety": bits(p.safety),
        },
        "detections": dets.iter().map(|&d| vector(d)).collect::<Vec<_>>(),
        "max_speed_km_s": bits(ms),
        "dt_s": bits(dt),
        "steps": steps,
        "max_range_km": bits(max_range),
        "decision": decision(dispersion::decide(&p, &dets, ms, dt, steps, max_range)),
    })
}

fn python() -> PathBuf {
    match std::env::var_os("SWARM_PYTHON_ENV") {
        Some(env) => Path::new(&env).join("bin/python3"),
        None => PathBuf::from("python3"),
    }
}

/// Runs the checker on `cases`; its exit status and its output.
fn check(name: &str, cases: &Value) -> (bool, String) {
    // The process id keeps two runs of this test (two checkouts' cargo
    // test at once) from sharing a file.
    let file =
        Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("{}-{name}", std::process::id()));
    std::fs::write(&file, cases.to_string()).expect("the cases are written");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../python/tests/rust_cases.py");
    let out = Command::new(python())
        .arg(&script)
        .arg(&file)
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "{} cannot start ({e}): this test needs Python 3",
                python().display()
            )
        });
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_file(&file);
    (out.status.success(), text)
}

#[test]
fn python_computes_robot_agents_task_laws_to_the_bit() {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(28);
    let mut cases = json!({
        "flocking": (0..CASES).map(|_| flocking_case(&mut rng)).collect::<Vec<_>>(),
        "dispersion": (0..CASES).map(|_| dispersion_case(&mut rng)).collect::<Vec<_>>(),
    });
    let moving = |law: &str, cases: &Value| {
        cases[law]
            .as_array()
            .unwrap()
            .iter()
            .filter(|c| c["decision"]["velocity"] != json!([0, 0, 0]))
            .count()
    };
    // Most cases move, so the velocity's arithmetic is what is compared.
    assert!(moving("flocking", &cases) > CASES / 2);
    assert!(moving("dispersion", &cases) > CASES / 4);
    let (ok, out) = check("task_laws_cases.json", &cases);
    assert!(ok, "{out}");
    assert!(
        out.contains(&format!(
            "{CASES} flocking and {CASES} dispersion cases, 0 differ"
        )),
        "{out}"
    );

    // One ulp off in one velocity component of each law: both reported.
    for law in ["flocking", "dispersion"] {
        let case = cases[law]
            .as_array_mut()
            .unwrap()
            .iter_mut()
            .find(|c| c["decision"]["velocity"] != json!([0, 0, 0]))
            .unwrap();
        let x = &mut case["decision"]["velocity"][0];
        *x = json!(x.as_u64().unwrap() ^ 1);
    }
    let (ok, out) = check("task_laws_cases_off_by_one_ulp.json", &cases);
    assert!(!ok, "{out}");
    assert!(out.contains(", 2 differ"), "{out}");
}
