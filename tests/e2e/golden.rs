//! Golden results: one seed's summaries, pinned. A dependency update or a
//! change that moves any number of a run (and so RESULTS.md) fails here,
//! naming the field. If the change is meant, regenerate the files with
//! `swarm run [figure1.toml] --json` without `wall_s` and `startup_s`, and
//! say why in the commit.

use crate::harness::*;

fn golden(name: &str) -> serde_json::Value {
    let path = fixture_path(&format!("../golden/{name}"));
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

fn check(run: serde_json::Value, expected: serde_json::Value) {
    let run = deterministic_part(&run);
    let (run, expected) = (run.as_object().unwrap(), expected.as_object().unwrap());
    for (key, value) in expected {
        assert_eq!(
            run.get(key),
            Some(value),
            "`{key}` moved from its golden value"
        );
    }
    let extra: Vec<&String> = run.keys().filter(|k| !expected.contains_key(*k)).collect();
    assert!(extra.is_empty(), "fields not in the golden file: {extra:?}");
}

#[test]
fn the_default_run_of_seed_1_gives_its_golden_summary() {
    let out = run_swarm("golden", &["run", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    check(json_of(&out), golden("default-seed1.summary.json"));
}

#[test]
fn figure1_gives_its_golden_summary() {
    let figure1 = scenario_path("figure1.toml");
    let out = run_swarm("golden", &["run", figure1.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    check(json_of(&out), golden("figure1-seed1.summary.json"));
}
