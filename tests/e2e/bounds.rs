//! Physical quantities beyond what the model's arithmetic carries are
//! refused before anything starts (exit 2), naming the key, the value and
//! the bound.

use crate::harness::*;

#[test]
fn values_whose_arithmetic_would_overflow_are_refused_naming_key_value_and_bound() {
    let cases = [
        (
            "dynamics.noise_km=1e308",
            "dynamics.noise_km = 1e308",
            "1000000 km",
        ),
        (
            "workspace.size_km=1e308",
            "workspace.size_km = 1e308",
            "1000000 km",
        ),
        (
            "dynamics.max_speed_km_s=1e9",
            "dynamics.max_speed_km_s = 1e9",
            "1000000 km/s",
        ),
        ("max_time_s=1e12", "max_time_s = 1e12", "1000000000 s"),
    ];
    let dir = TempDir::new("bounds");
    for (set, key_value, bound) in cases {
        let out_dir = dir.path().join("out");
        let out = run_swarm(
            "bounds",
            &["run", "--set", set, "--out", out_dir.to_str().unwrap()],
        );
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{set}: {err}");
        assert!(err.contains(key_value), "{set}: {err}");
        assert!(err.contains(&format!("at most {bound}")), "{set}: {err}");
        assert!(
            !out_dir.exists(),
            "{set}: nothing is written for a refused run"
        );
    }
}
