//! Tasks other than the rendezvous (`[task]`, MODEL.md "Tasks"): flocking
//! and dispersion runs of robot-agent and of the Python examples, bit for
//! bit alike, and bad task keys refused naming them.

use std::path::{Path, PathBuf};

use crate::harness::{TempDir, assert_clean, fresh_tag, json_of, run_swarm, stderr, swarm};
use crate::python::with_python_on_path;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The stated scenarios that reach their task's success (robot-agent's
/// task_laws and the model's defaults): 20 robots in a 10 km cube for
/// flocking, in a 5 km cube for dispersion.
fn task_sets(kind: &str) -> [String; 3] {
    let size = if kind == "flocking" { 10 } else { 5 };
    [
        format!("task.kind={kind}"),
        "robots=20".to_owned(),
        format!("workspace.size_km={size}"),
    ]
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `swarm run --out DIR` of `kind`'s stated scenario, every robot
/// robot-agent's, or with `python` the example agent of the task.
fn run_task(kind: &str, out: &Path, python: bool, scratch: &Path) -> serde_json::Value {
    let sets = task_sets(kind);
    let mut args: Vec<String> = vec!["run".into()];
    if python {
        let scenario = scratch.join(format!("{kind}.toml"));
        let script = repo().join(format!("examples/python/{kind}.py"));
        std::fs::write(
            &scenario,
            format!(
                "[[agent]]\nrobots = [\"1-20\"]\ncommand = [\"python3\", {:?}]\n",
                script.display().to_string()
            ),
        )
        .unwrap();
        args.push(scenario.display().to_string());
    }
    for set in &sets {
        args.extend(["--set".into(), set.clone()]);
    }
    args.extend(["--out".into(), out.display().to_string(), "--json".into()]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let tag = fresh_tag("task");
    let command = swarm(&tag, &args);
    let command = if python {
        with_python_on_path(command)
    } else {
        command
    };
    let mut command = command;
    let output = command.output().unwrap();
    assert!(output.status.success(), "{kind}: {}", stderr(&output));
    assert_clean(&tag);
    json_of(&output)
}

#[test]
fn flocking_and_dispersion_in_python_equal_robot_agent_bit_for_bit() {
    for kind in ["flocking", "dispersion"] {
        let dir = TempDir::new("taskpy");
        let (rs, py) = (dir.path().join("rs"), dir.path().join("py"));
        let rust = run_task(kind, &rs, false, dir.path());
        let python = run_task(kind, &py, true, dir.path());
        // Another task runs to the horizon, on the task's own range, with no anchor.
        assert_eq!(rust["ticks"], 300, "{kind}: {rust}");
        let trajectory = read(&rs.join("trajectory.csv"));
        let range = if kind == "flocking" {
            "6.000000000"
        } else {
            "10.000000000"
        };
        let first_tick: Vec<&str> = trajectory
            .lines()
            .skip(1)
            .take(20)
            .map(|l| l.split(',').nth(5).unwrap())
            .collect();
        assert_eq!(first_tick, vec![range; 20], "{kind}");
        let scenario = read(&rs.join("scenario.toml"));
        assert!(
            scenario.contains(&format!("[task]\nkind = \"{kind}\"")),
            "{scenario}"
        );
        assert!(scenario.contains("anchor = 0"), "{scenario}");
        // Every robot moved, robot 1 too.
        let robot_1: Vec<&str> = trajectory
            .lines()
            .filter(|l| l.split(',').nth(1) == Some("1"))
            .map(|l| l.split(',').nth(2).unwrap())
            .collect();
        assert_ne!(robot_1.first(), robot_1.last(), "{kind}");
        // The task's success, in the summary's own `task` and in words.
        let task = &rust["task"];
        assert_eq!(task["kind"], kind, "{rust}");
        assert_eq!(task["success"], true, "{kind}: {task}");
        assert!(task["time_to_success_s"].as_f64().unwrap() > 0.0, "{task}");
        assert_eq!(rust["controller"], kind, "{rust}");
        // task.csv: tick, then the task's metrics, a row per tick.
        let csv = read(&rs.join("task.csv"));
        let header = csv.lines().next().unwrap();
        let names = match kind {
            "flocking" => {
                "cohesion_radius_km,min_distance_km,collisions,deviation_energy,relative_connectivity,order"
            }
            _ => "hull_volume,components,algebraic_connectivity,min_neighbours",
        };
        assert_eq!(header, format!("tick,{names}"), "{kind}");
        let rows: Vec<&str> = csv.lines().skip(1).collect();
        assert_eq!(rows.len(), 301, "{kind}");
        for (tick, row) in rows.iter().enumerate() {
            let values: Vec<&str> = row.split(',').collect();
            assert_eq!(values[0], tick.to_string(), "{kind}");
            assert_eq!(values.len(), header.split(',').count(), "{kind}: {row}");
            assert!(
                values[1..]
                    .iter()
                    .all(|v| v.parse::<f64>().unwrap().is_finite()),
                "{kind}: {row}"
            );
        }
        assert_eq!(python["ticks"], rust["ticks"], "{kind}");
        assert_eq!(python["task"], rust["task"], "{kind}");
        assert_eq!(read(&py.join("task.csv")), csv, "{kind}");
        // swarm plot draws the task's figure beside the others.
        let plotted = crate::harness::command(crate::harness::SWARM)
            .args(["plot", rs.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(plotted.status.success(), "{}", stderr(&plotted));
        for file in ["task.svg", "task.png", "connectivity.svg"] {
            assert!(rs.join(file).is_file(), "{kind}: no {file}");
        }
        assert!(read(&rs.join("task.svg")).contains("deviation_energy") || kind != "flocking");
        assert_eq!(
            read(&py.join("trajectory.csv")),
            trajectory,
            "{kind}: Python against robot-agent"
        );
        assert_eq!(
            read(&py.join("connectivity.csv")),
            read(&rs.join("connectivity.csv")),
            "{kind}"
        );
    }
}

#[test]
fn bad_task_keys_exit_2_naming_them() {
    let cases: &[(&[&str], &[&str])] = &[
        (&["task.kind=swarming"], &["swarming", "flocking"]),
        (
            &["task.kind=flocking", "task.gian=1"],
            &["unknown field `gian`"],
        ),
        (&["task.spacing_km=4"], &["kind"]),
        (
            &["task.kind=flocking", "task.spacing_km=-1"],
            &["task.spacing_km = -1"],
        ),
        (
            &["task.kind=dispersion", "task.range_km=60"],
            &["task.range_km = 60"],
        ),
    ];
    for (sets, needles) in cases {
        let mut args = vec!["run"];
        for set in *sets {
            args.extend(["--set", set]);
        }
        let out = run_swarm("taskbad", &args);
        assert_eq!(out.status.code(), Some(2), "{sets:?}: {}", stderr(&out));
        let err = stderr(&out);
        for needle in *needles {
            assert!(err.contains(needle), "{sets:?}: lacks {needle:?}:\n{err}");
        }
    }
}

#[test]
fn naming_the_rendezvous_changes_nothing() {
    let dir = TempDir::new("taskdef");
    let (named, plain) = (dir.path().join("named"), dir.path().join("plain"));
    for (out, sets) in [
        (&named, vec!["--set", "task.kind=rendezvous"]),
        (&plain, vec![]),
    ] {
        let mut args = vec!["run", "--out", out.to_str().unwrap()];
        args.extend(sets);
        let output = run_swarm("taskdef", &args);
        assert!(output.status.success(), "{}", stderr(&output));
    }
    for file in ["trajectory.csv", "connectivity.csv", "scenario.toml"] {
        assert_eq!(read(&named.join(file)), read(&plain.join(file)), "{file}");
    }
    assert!(!read(&plain.join("scenario.toml")).contains("task"));
    // The rendezvous's scores are the summary's own: no `task`, no task.csv.
    assert!(!read(&plain.join("summary.json")).contains("\"task\""));
    assert!(!plain.join("task.csv").exists() && !named.join("task.csv").exists());
}
