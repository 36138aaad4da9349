//! Bad input is refused before anything starts: exit 2, and a message that
//! names what is wrong.

use crate::harness::*;

#[test]
fn bad_scenarios_exit_2_naming_the_key() {
    let dir = TempDir::new("badscn");
    // (file contents, text the error must contain)
    let cases = [
        ("robots = 0\n", "robots"),
        ("dt_s = -1.0\n", "dt_s"),
        ("[radar]\ninitial_range_km = 60.0\n", "initial_range_km"),
        ("[radar]\nrnage_km = 3.0\n", "rnage_km"),
        ("robots = \"ten\"\n", "robots"),
        (
            "robots = 3\n[[robot]]\nid = 4\nposition_km = [1.0, 1.0, 1.0]\n",
            "robot[0].id",
        ),
        (
            "[[robot]]\nid = 2\nposition_km = [1.0, 1.0, 99.0]\n",
            "position_km",
        ),
        ("[clock]\nmode = \"wallclock\"\n", "wallclock"),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("case{i}.toml"));
        std::fs::write(&path, text).unwrap();
        let tag = fresh_tag("badscn");
        let out = swarm(&tag, &["run", path.to_str().unwrap()])
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(2),
            "case {text:?}: {}",
            stderr(&out)
        );
        let err = stderr(&out);
        assert!(
            err.contains(needle),
            "case {text:?}: error {err:?} lacks {needle:?}"
        );
        assert!(out.stdout.is_empty(), "case {text:?} printed a result");
        // Nothing was started.
        assert!(leftovers_of(&tag).is_empty());
    }
}

#[test]
fn bad_overrides_and_paths_exit_2() {
    let cases: [(&[&str], &str); 4] = [
        (&["run", "--set", "robots=abc"], "robots"),
        (&["run", "--set", "nokey=1"], "nokey"),
        (&["run", "/no/such/scenario.toml"], "/no/such/scenario.toml"),
        (
            &["run", "--out", "/proc/swarm-cannot-write-here"],
            "/proc/swarm-cannot-write-here",
        ),
    ];
    for (args, needle) in cases {
        let out = run_swarm("badarg", args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(needle), "{args:?}: {}", stderr(&out));
    }
}

#[test]
fn the_shipped_paper_scenario_runs_as_the_default() {
    let a = json_of(&run_swarm(
        "paper",
        &[
            "run",
            scenario_path("paper.toml").to_str().unwrap(),
            "--json",
        ],
    ));
    let b = json_of(&run_swarm("paper", &["run", "--json"]));
    assert_eq!(deterministic_part(&a), deterministic_part(&b));
    assert_eq!(a["robots"], 10);
}
