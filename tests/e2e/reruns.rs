//! `swarm run --out D` keeps the run's scenario, resolved, as
//! `D/scenario.toml`: `swarm run D/scenario.toml` runs it again, byte for
//! byte, from any folder.

use std::path::{Path, PathBuf};

use crate::harness::*;

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn summary_in(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&read(&dir.join("summary.json"))).unwrap()
}

/// Both folders hold the same run: trajectory and connectivity byte for
/// byte, the summary but for its wall-clock fields, the scenario itself.
fn assert_same_run(first: &Path, second: &Path) {
    for file in ["trajectory.csv", "connectivity.csv", "scenario.toml"] {
        assert!(
            read(&first.join(file)) == read(&second.join(file)),
            "{file} differs between {} and {}",
            first.display(),
            second.display()
        );
    }
    assert_eq!(
        deterministic_part(&summary_in(first)),
        deterministic_part(&summary_in(second))
    );
}

#[test]
fn a_run_folders_scenario_runs_it_again_byte_for_byte() {
    let dir = TempDir::new("rerun");
    let first = dir.path().join("first");
    let second = dir.path().join("second");
    // Every kind of key, from the command line only: a deployment,
    // placements over it, failures, a jam, floats that need all their digits.
    let sets = [
        "robots=12",
        "dt_s=0.1",
        "max_time_s=40",
        "radar.noise_km=0.123456789012345",
        "dynamics.noise_km=3e-7",
        "controller.kind=R",
        "deployment={kind = \"clusters\", clusters = 3, cluster_radius_km = 1.25}",
        "robot=[{id = 4, position_km = [0.1, 0.2, 0.30000000000000004]}]",
        "failure=[{at_s = 1.5, kill = 5}, {at_s = 2.0, until_s = 3.0, kill = \"random\"}]",
        "jam=[{at_s = 0.5, until_s = 2.5, center_km = [10.0, 10.0, 10.0], radius_km = 4.0}]",
    ];
    let mut args = vec!["run", "--seed", "4242", "--out", first.to_str().unwrap()];
    for set in &sets {
        args.extend(["--set", set]);
    }
    let out = run_swarm("rerun", &args);
    assert!(out.status.success(), "{}", stderr(&out));
    let summary = summary_in(&first);
    // The sets took effect, so the rerun has something to reproduce.
    assert_eq!(summary["seed"], 4242, "{summary}");
    assert_eq!(summary["robots"], 12, "{summary}");
    assert!(
        summary["deaths"].as_array().unwrap().len() >= 2,
        "{summary}"
    );
    assert!(!summary["jams"].as_array().unwrap().is_empty(), "{summary}");

    let scenario = first.join("scenario.toml");
    let out = run_swarm(
        "rerun",
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            second.to_str().unwrap(),
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert_same_run(&first, &second);
}

/// A fixture agent built by `cargo test` (tests/fixtures/agents/).
fn fixture_agent(name: &str) -> PathBuf {
    PathBuf::from(SWARM)
        .parent()
        .unwrap()
        .join("examples")
        .join(name)
}

#[test]
fn a_run_folders_scenario_runs_its_agents_where_they_ran() {
    let dir = TempDir::new("rerunagent");
    let root = dir.path();
    // The agent is `./agent` beside the scenario file, in a folder of its own.
    let folder = root.join("scenarios");
    std::fs::create_dir(&folder).unwrap();
    std::os::unix::fs::symlink(fixture_agent("hang-agent"), folder.join("agent")).unwrap();
    std::fs::write(
        folder.join("s.toml"),
        "robots = 5\n[clock]\nrobot_timeout_ms = 300\n\
         [[agent]]\nid = 3\ncommand = [\"./agent\", \"--from-tick\", \"4\"]\n",
    )
    .unwrap();
    let tag = fresh_tag("rerunagent");
    let out = swarm(&tag, &["run", "scenarios/s.toml", "--out", "first"])
        .current_dir(root)
        .output()
        .unwrap();
    assert_clean(&tag);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        summary_in(&root.join("first"))["deaths"][0]["cause"],
        "timeout"
    );

    // From inside the run folder, where there is no `./agent`.
    let tag = fresh_tag("rerunagent");
    let out = swarm(&tag, &["run", "scenario.toml", "--out", "../second"])
        .current_dir(root.join("first"))
        .output()
        .unwrap();
    assert_clean(&tag);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_same_run(&root.join("first"), &root.join("second"));
    let log = String::from_utf8(read(&root.join("second/agents/3.log"))).unwrap();
    assert!(log.contains("hang-agent: robot 3 of 5"), "{log:?}");
}
