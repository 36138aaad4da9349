//! `[dynamics] planar = true`: every robot keeps the z it starts at, in
//! real runs (MODEL.md "Planar mode").

use std::collections::BTreeMap;
use std::path::Path;

use crate::harness::*;

/// trajectory.csv's rows as (tick, robot, [x, y, z] as written).
fn rows(dir: &Path) -> Vec<(u64, u32, [String; 3])> {
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|line| {
            let f: Vec<&str> = line.split(',').collect();
            let at = |i: usize| f[i].to_owned();
            (
                f[0].parse().unwrap(),
                f[1].parse().unwrap(),
                [at(2), at(3), at(4)],
            )
        })
        .collect()
}

/// A run of `scenario` (text, written beside the outputs) with `sets`,
/// its folder and its summary.
fn run(dir: &Path, name: &str, scenario: &str, sets: &[&str]) -> serde_json::Value {
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, scenario).unwrap();
    let out = dir.join(name);
    let mut args = vec![
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    for set in sets {
        args.extend(["--set", set]);
    }
    let o = run_swarm("planar", &args);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn a_planar_run_keeps_every_z_and_starts_at_the_x_and_y_of_the_3d_run() {
    let dir = TempDir::new("planar");
    // Robot 4 placed above the plane; noise and a long enough run that
    // every robot moves.
    let scenario =
        "robots = 8\nmax_time_s = 60.0\n[[robot]]\nid = 4\nposition_km = [3.0, 4.0, 7.5]\n";
    let flat = run(dir.path(), "flat", scenario, &["dynamics.planar=true"]);
    let solid = run(dir.path(), "solid", scenario, &[]);
    assert_eq!(flat["planar"], true, "{flat}");
    assert!(solid.get("planar").is_none(), "{solid}");

    let (flat_rows, solid_rows) = (
        rows(&dir.path().join("flat")),
        rows(&dir.path().join("solid")),
    );
    let start: BTreeMap<u32, [String; 3]> = flat_rows
        .iter()
        .filter(|(tick, ..)| *tick == 0)
        .map(|(_, robot, p)| (*robot, p.clone()))
        .collect();
    assert_eq!(start.len(), 8);
    for (robot, p) in &start {
        let z = if *robot == 4 {
            "7.500000000"
        } else {
            "0.000000000"
        };
        assert_eq!(p[2], z, "robot {robot} starts at z = {}", p[2]);
    }
    let ticks = flat_rows.iter().map(|(tick, ..)| *tick).max().unwrap();
    assert!(ticks >= 10, "the run lasted {ticks} ticks");
    for (tick, robot, p) in &flat_rows {
        assert_eq!(p[2], start[robot][2], "robot {robot}'s z at tick {tick}");
    }
    // Everyone but the anchor moved in the plane.
    let last: BTreeMap<u32, &[String; 3]> = flat_rows
        .iter()
        .filter(|(tick, ..)| *tick == ticks)
        .map(|(_, robot, p)| (*robot, p))
        .collect();
    assert!((2..=8).all(|r| last[&r][..2] != start[&r][..2]), "{last:?}");
    // The same seed: the same x and y at tick 0 as in 3D.
    for ((_, robot, a), (_, _, b)) in flat_rows
        .iter()
        .zip(&solid_rows)
        .filter(|((tick, ..), _)| *tick == 0)
    {
        assert_eq!(a[..2], b[..2], "robot {robot}");
    }
}

#[test]
fn a_planar_chain_lies_in_the_plane_and_planar_must_be_a_boolean() {
    let dir = TempDir::new("planarchain");
    let chain = "robots = 10\nmax_time_s = 5.0\n[workspace]\nsize_km = 60.0\n\
                 [deployment]\nkind = \"chain\"\n[dynamics]\nplanar = true\n";
    let summary = run(dir.path(), "chain", chain, &[]);
    assert_eq!(summary["planar"], true);
    let chain_rows = rows(&dir.path().join("chain"));
    assert!(chain_rows.iter().all(|(.., p)| p[2] == "0.000000000"));
    // The run's scenario.toml keeps the key, and runs the same run again.
    let kept = std::fs::read_to_string(dir.path().join("chain/scenario.toml")).unwrap();
    assert!(kept.contains("planar = true"), "{kept}");

    for (args, shown) in [
        (vec!["run", "--set", "dynamics.planar=yes"], "yes"),
        (vec!["run", "--set", "dynamics.planar=1"], "1"),
    ] {
        let out = run_swarm("planarbad", &args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        let err = stderr(&out);
        assert!(err.contains("planar") && err.contains("boolean"), "{err}");
        assert!(err.contains(shown), "{err}");
        assert!(out.stdout.is_empty());
    }
}
