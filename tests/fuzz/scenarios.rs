//! Scenarios: `--set` overrides (structured: real keys, wild values) and
//! scenario files (byte-level garbage). A refusal must name the file or
//! the option; a scenario accepted must deploy, and (when small) run in
//! process without a non-finite position.

use std::path::Path;

use proptest::prelude::*;
use swarm_engine::scenario::{Scenario, ScenarioError, load};
use swarm_engine::wire;

use crate::budget::cases;
use crate::garbage::{mangled, seeds_in};

/// Every dotted key of the scenario (from its defaults), and the lists
/// of tables a file may hold.
fn keys() -> Vec<String> {
    fn flatten(prefix: &str, value: &serde_json::Value, out: &mut Vec<String>) {
        if let serde_json::Value::Object(map) = value {
            for (k, v) in map {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, v, out);
            }
        } else {
            out.push(prefix.to_owned());
        }
    }
    let mut out = Vec::new();
    flatten(
        "",
        &serde_json::to_value(Scenario::default()).unwrap(),
        &mut out,
    );
    for extra in [
        "jam",
        "deployment.kind",
        "deployment.clusters",
        "deployment.cluster_radius_km",
        "deployment.bridges",
        "deployment.spacing_km",
    ] {
        out.push(extra.to_owned());
    }
    out.sort();
    out.dedup();
    out
}

/// The fields of the scenario's tables in lists (`[[failure]]` and the
/// others), for inline tables.
const FIELDS: &[&str] = &[
    "id",
    "at_s",
    "until_s",
    "kill",
    "count",
    "fallback",
    "repeat",
    "radius_km",
    "center_km",
    "center",
    "position_km",
    "command",
    "program",
    "args",
    "how",
    "fixed_ms",
    "distribution",
    "mean_ms",
    "std_ms",
    "median_ms",
    "sigma",
    "spike_probability",
    "spike_ms",
    "from_s",
];

const WORDS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "+inf",
    "1e308",
    "-1e308",
    "1e-308",
    "5e-324",
    "-0.0",
    "0",
    "0.0",
    "1e999",
    "18446744073709551616",
    "-9223372036854775808",
    "4294967296",
    "10000",
    "10001",
    "true",
    "false",
    "\"\"",
    "[]",
    "{}",
    "P",
    "R",
    "static",
    "lockstep",
    "realtime",
    "hold",
    "zero",
    "random",
    "cut-vertex",
    "max-degree",
    "area",
    "random-robot",
    "none",
    "busy",
    "normal",
    "lognormal",
    "exponential",
    "clusters",
    "chain",
    "ring",
    "grid",
    "uniform",
    "[1.0, 2.0, 3.0]",
    "[1e308, -1e308, nan]",
    "[0.0, 0.0]",
    "[\"sh\"]",
    "\"unterminated",
    "[1, ",
    "{ id = ",
    "=",
    "a=b=c",
];

pub fn leaf() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => prop::sample::select(WORDS).prop_map(str::to_owned),
        2 => (0i64..25).prop_map(|v| v.to_string()),
        1 => any::<i64>().prop_map(|v| v.to_string()),
        2 => any::<f64>().prop_map(|v| format!("{v:?}")),
        1 => (-100.0f64..100.0).prop_map(|v| format!("{v:?}")),
        1 => "[ -~]{0,12}",
    ]
}

fn inline_table() -> impl Strategy<Value = String> {
    prop::collection::vec((prop::sample::select(FIELDS), leaf()), 0..6).prop_map(|fields| {
        let body: Vec<String> = fields.iter().map(|(k, v)| format!("{k} = {v}")).collect();
        format!("{{ {} }}", body.join(", "))
    })
}

pub fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        6 => leaf(),
        2 => prop::collection::vec(inline_table(), 0..4).prop_map(|t| format!("[{}]", t.join(", "))),
        1 => inline_table(),
    ]
}

pub fn key() -> impl Strategy<Value = String> {
    prop_oneof![
        8 => prop::sample::select(keys()),
        1 => "[a-z_]{1,10}(\\.[a-z_]{1,10}){0,2}",
        1 => "[ -~]{0,12}",
    ]
}

/// A key a refusal may name: dotted, maybe indexed (`robot[2].id`).
fn is_key_path(key: &str) -> bool {
    !key.is_empty()
        && key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "_.[]-".contains(c))
}

/// What an accepted scenario must survive: its deployment, its wiring
/// into samples, and, when small, a whole run in process.
fn exercise(s: &Scenario) -> Result<(), TestCaseError> {
    let positions = s.deployed_positions();
    prop_assert!(positions.is_ok(), "validated, yet: {positions:?}");
    let config = wire::run_config(s, 1);
    let setups = wire::robot_setups(s);
    let failures = wire::failure_specs(s);
    let _ = wire::jams(s);
    let _ = s.warnings();
    if s.robots <= 12 && s.horizon_ticks() <= 400 && s.agent.is_empty() {
        for frame in orchestrator::in_process::simulate(&config, &setups, &failures) {
            for body in &frame.states {
                prop_assert!(
                    body.position_km.iter().all(|x| x.is_finite()),
                    "tick {}: a non-finite position {body:?} from a validated scenario",
                    frame.tick
                );
            }
        }
    }
    Ok(())
}

/// Checks a refusal: `names` must appear in it, and a value out of range
/// must name its key.
fn refusal(e: &ScenarioError, names: &str) -> Result<(), TestCaseError> {
    let text = e.to_string();
    prop_assert!(
        text.contains(names),
        "the refusal does not name {names:?}: {text}"
    );
    if let ScenarioError::Invalid { key, .. } = e {
        prop_assert!(is_key_path(key), "names no key: {text}");
    }
    Ok(())
}

proptest! {
    #![proptest_config(cases(600))]

    #[test]
    fn set_overrides_never_panic_and_refusals_name_the_option(
        sets in prop::collection::vec((key(), value()), 1..6),
        seed in prop::option::of(any::<u64>()),
        malformed in prop::option::of("[ -~]{0,12}"),
    ) {
        let mut args: Vec<String> = sets.iter().map(|(k, v)| format!("{k}={v}")).collect();
        // Now and then an argument with no `=` at all.
        args.extend(malformed.filter(|m| !m.contains('=')));
        match load(None, &args, seed) {
            Ok(s) => exercise(&s)?,
            Err(e) => refusal(&e, "--set")?,
        }
    }
}

fn scenario_seeds() -> Vec<Vec<u8>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut seeds = seeds_in(&root.join("scenarios"), ".toml");
    seeds.extend(seeds_in(&root.join("tests/fixtures"), ".toml"));
    seeds.extend(seeds_in(&root.join("tests/fuzz/seeds"), ".toml"));
    seeds
}

proptest! {
    #![proptest_config(cases(600))]

    #[test]
    fn scenario_files_never_panic_and_refusals_name_the_file(
        text in mangled(scenario_seeds()),
        sets in prop::collection::vec((key(), leaf()), 0..2),
    ) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("fuzzed.toml");
        std::fs::write(&path, &text).unwrap();
        let args: Vec<String> = sets.iter().map(|(k, v)| format!("{k}={v}")).collect();
        match load(Some(&path), &args, None) {
            Ok(s) => exercise(&s)?,
            Err(e) => {
                let text = e.to_string();
                prop_assert!(
                    text.contains(&path.display().to_string()) || text.contains("--set"),
                    "the refusal names neither the file nor --set: {text}"
                );
                refusal(&e, "")?;
            }
        }
    }
}
