//! `[deployment]`: deployments built to split, in real runs.

use crate::harness::*;

#[test]
fn killing_an_inner_robot_of_a_chain_splits_an_r_swarm_in_two() {
    let dir = TempDir::new("chain");
    let out = dir.path().join("out");
    let r = run_swarm(
        "chain",
        &[
            "run",
            "--set",
            "robots=10",
            "--set",
            "workspace.size_km=60",
            "--set",
            "deployment.kind=chain",
            "--set",
            "controller.kind=R",
            "--set",
            "max_time_s=5",
            "--set",
            "failure=[{at_s = 1.0, kill = 5}]",
            "--out",
            out.to_str().unwrap(),
            "--json",
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let rows = connectivity_rows(&out);
    // tick, alive, weak, strong: one path at S(0), two pieces once robot 5 is gone.
    assert_eq!(rows[0], [0.0, 10.0, 1.0, 1.0, 1.0, 0.0]);
    assert_eq!(rows[1][..3], [1.0, 9.0, 2.0]);
    // The larger piece, robots 6 to 10: 5 of the 9 alive.
    assert_eq!(rows[1][4], 5.0 / 9.0);
    let summary = json_of(&r);
    assert!(summary["split"].as_bool().unwrap());
    // [R] never joins again: split from t = 1 s to the end of the run
    // (t = 5 s), and the five beyond the gap are stranded away from the
    // anchor.
    let resilience = &summary["resilience"];
    assert_eq!(resilience["largest_share_min"], 5.0 / 9.0);
    assert_eq!(resilience["time_split_s"], 4.0);
    assert_eq!(resilience["stranded"], 5);
    assert!(resilience["energy_after_failure"].as_f64().unwrap() > 0.0);
    // The anchor starts at the chain's end: its only neighbour is robot 2.
    let trajectory = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let at0: Vec<[f64; 3]> = trajectory
        .lines()
        .skip(1)
        .filter(|l| l.starts_with("0,"))
        .map(|l| {
            let c: Vec<f64> = l
                .split(',')
                .skip(2)
                .take(3)
                .map(|v| v.parse().unwrap())
                .collect();
            [c[0], c[1], c[2]]
        })
        .collect();
    let d = |a: [f64; 3], b: [f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    assert!(d(at0[0], at0[1]) <= 5.0 && d(at0[0], at0[2]) > 5.0);
}

#[test]
fn the_same_deployment_and_seed_give_the_same_run_and_uniform_is_unchanged() {
    let args = |kind: &str| {
        vec![
            "run".to_string(),
            "--set".into(),
            "robots=12".into(),
            "--set".into(),
            "workspace.size_km=80".into(),
            "--set".into(),
            format!("deployment.kind={kind}"),
            "--set".into(),
            "max_time_s=30".into(),
            "--json".into(),
        ]
    };
    let run = |kind: &str| {
        let a = args(kind);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        let out = run_swarm("deploysame", &a);
        assert!(out.status.success(), "{}", stderr(&out));
        deterministic_part(&json_of(&out))
    };
    assert_eq!(run("clusters"), run("clusters"));
    // kind = "uniform" is the paper's cube: the same run as no table at all.
    let plain = run_swarm(
        "deployplain",
        &[
            "run",
            "--set",
            "robots=12",
            "--set",
            "workspace.size_km=80",
            "--set",
            "max_time_s=30",
            "--json",
        ],
    );
    assert_eq!(run("uniform"), deterministic_part(&json_of(&plain)));
}

#[test]
fn a_deployment_that_cannot_be_built_is_refused_before_anything_starts() {
    for (set, key) in [
        ("deployment.kind=spiral", "deployment.kind"),
        ("deployment.spacing_km=9", "deployment.spacing_km"),
    ] {
        let tag = fresh_tag("deploybad");
        let out = swarm(
            &tag,
            &["run", "--set", "deployment.kind=chain", "--set", set],
        )
        .output()
        .unwrap();
        assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
        assert!(stderr(&out).contains(key), "{}", stderr(&out));
        assert_clean(&tag);
    }
    // The paper's 20 km cube cannot hold a chain of 10 at 4.5 km.
    let tag = fresh_tag("deployfit");
    let out = swarm(&tag, &["run", "--set", "deployment.kind=chain"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("workspace.size_km"),
        "{}",
        stderr(&out)
    );
    assert_clean(&tag);
}

#[test]
fn a_max_degree_kill_destroys_the_grids_centre() {
    // A 3 x 3 grid: the centre, robot 5, has the most links (4 each way).
    let r = run_swarm(
        "maxdeg",
        &[
            "run",
            "--set",
            "robots=9",
            "--set",
            "workspace.size_km=40",
            "--set",
            "deployment.kind=grid",
            "--set",
            "controller.kind=R",
            "--set",
            "max_time_s=3",
            "--set",
            "failure=[{at_s = 1.0, kill = \"max-degree\"}]",
            "--json",
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let summary = json_of(&r);
    let deaths = summary["deaths"].as_array().unwrap();
    assert_eq!(deaths.len(), 1, "{summary}");
    assert_eq!(deaths[0]["robot"], 5);
    assert_eq!(deaths[0]["cause"], "max-degree");
    assert_eq!(deaths[0]["tick"], 1);
}
