//! Controllers of one's own, as a user writes them: one `[[agent]]` for
//! many robots, typed `params` (at spawn, swept by a campaign, set by
//! `--set`), the new-run hook of a reused process, and a Rust agent on the
//! `swarm-agent` library; bad input for each new key refused with exit 2.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::campaigns::campaign_tag;
use crate::harness::*;
use crate::python::{python, with_python_on_path};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The example Rust agent (`examples/rust/centroid.rs`), built by `cargo
/// test` as an example of the swarm-agent crate.
fn centroid_agent() -> PathBuf {
    example_binary("centroid-agent")
}

/// An example agent of the swarm-agent crate, built by `cargo test`.
pub(crate) fn example_binary(name: &str) -> PathBuf {
    let path = Path::new(SWARM)
        .parent()
        .unwrap()
        .join("examples")
        .join(name);
    assert!(
        path.exists(),
        "{} is missing: `cargo build --release --examples -p swarm-agent` builds it",
        path.display()
    );
    path
}

/// A Python fixture's command, with the test's interpreter.
fn python_fixture(script: &str, args: &[&str]) -> String {
    let mut words = vec![
        python().display().to_string(),
        fixture_path("python").join(script).display().to_string(),
    ];
    words.extend(args.iter().map(|s| s.to_string()));
    format!("{words:?}")
}

/// `swarm run FILE --json --out OUT EXTRA...`, checked to leave nothing.
fn run(test: &str, file: &Path, out: &Path, extra: &[&str]) -> Output {
    let tag = fresh_tag(test);
    let mut args = vec![
        "run",
        file.to_str().unwrap(),
        "--json",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(extra);
    let o = with_python_on_path(swarm(&tag, &args)).output().unwrap();
    assert_clean(&tag);
    o
}

/// `tick,robot,x,y,z,...` rows of robot `id`, as text.
fn positions_of(out: &Path, id: u32) -> Vec<String> {
    read(&out.join("trajectory.csv"))
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(1) == Some(&id.to_string()))
        .map(|l| l.split(',').skip(2).take(3).collect::<Vec<_>>().join(","))
        .collect()
}

#[test]
fn one_range_declaration_of_29_python_robots_is_29_single_ones() {
    let dir = TempDir::new("range29");
    let p = repo().join("examples/python/paper_p.py");
    let command = format!("[\"python3\", {:?}]", p.to_str().unwrap());
    let head = "robots = 30\nmax_time_s = 60.0\n";
    let range = dir.path().join("range.toml");
    std::fs::write(
        &range,
        format!("{head}[[agent]]\nrobots = [\"2-30\"]\ncommand = {command}\n"),
    )
    .unwrap();
    let singles = dir.path().join("singles.toml");
    let each: String = (2..=30)
        .map(|id| format!("[[agent]]\nid = {id}\ncommand = {command}\n"))
        .collect();
    std::fs::write(&singles, format!("{head}{each}")).unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let ra = run("range29", &range, &a, &[]);
    assert!(ra.status.success(), "{}", stderr(&ra));
    let rb = run("range29", &singles, &b, &[]);
    assert!(rb.status.success(), "{}", stderr(&rb));
    for file in ["trajectory.csv", "connectivity.csv"] {
        assert!(read(&a.join(file)) == read(&b.join(file)), "{file} differs");
    }
    let summary = |d: &Path| {
        deterministic_part(&serde_json::from_str(&read(&d.join("summary.json"))).unwrap())
    };
    assert_eq!(summary(&a), summary(&b));
    assert_eq!(summary(&a)["alive"], 30);
    // Every robot of the range ran the program, with a log of its own.
    for id in 2..=30 {
        let log = read(&a.join(format!("agents/{id}.log")));
        assert!(!log.contains("Traceback"), "agent {id}:\n{log}");
    }
    assert!(!a.join("agents/1.log").exists());
    // The range is written back as written, and runs again the same.
    let kept = read(&a.join("scenario.toml"));
    assert!(kept.contains("robots = [\"2-30\"]"), "{kept}");
    let again = dir.path().join("again");
    let rc = run("range29", &a.join("scenario.toml"), &again, &[]);
    assert!(rc.status.success(), "{}", stderr(&rc));
    assert!(read(&again.join("trajectory.csv")) == read(&a.join("trajectory.csv")));
}

#[test]
fn params_reach_python_and_rust_agents_typed_and_change_what_they_do() {
    let dir = TempDir::new("params");
    let file = dir.path().join("s.toml");
    let rust = format!("[{:?}]", centroid_agent().to_str().unwrap());
    std::fs::write(
        &file,
        format!(
            "robots = 6\nmax_time_s = 40.0\n[dynamics]\nnoise_km = 0.0\n\
             [[agent]]\nid = 2\ncommand = {py}\nparams = {{ gain = 0.0, k = 3, name = \"flock\", on = true }}\n\
             [[agent]]\nrobots = [3]\ncommand = {py}\nparams = {{ gain = 1.0 }}\n\
             [[agent]]\nid = 4\ncommand = {rust}\nparams = {{ gain = 0.0 }}\n\
             [[agent]]\nid = 5\ncommand = {rust}\nparams = {{ grow_km = 5.0, want = 1 }}\n",
            py = python_fixture("params.py", &[]),
        ),
    )
    .unwrap();
    let out = dir.path().join("out");
    // --set reaches into a declaration of the file: robot 3's gain.
    let o = run("params", &file, &out, &["--set", "agent.1.params.gain=0.5"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = json_of(&o);
    assert_eq!(summary["alive"], 6, "{summary}");
    let log = |id: u32| read(&out.join(format!("agents/{id}.log")));
    assert!(
        log(2).contains(
            r#"params: {"gain": 0.0, "k": 3, "name": "flock", "on": true} types: gain:float,k:int,name:str,on:bool run 1"#
        ),
        "{}",
        log(2)
    );
    assert!(
        log(3).contains(r#"params: {"gain": 0.5} types: gain:float run 1"#),
        "{}",
        log(3)
    );
    assert!(
        log(4).contains("centroid-agent 4: run 1 with params gain=0.0"),
        "{}",
        log(4)
    );
    assert!(
        log(5).contains("centroid-agent 5: run 1 with params grow_km=5.0 want=1"),
        "{}",
        log(5)
    );
    // Without noise, a gain of 0 keeps a robot where it started; the others
    // move.
    for (id, still) in [(2, true), (3, false), (4, true), (5, false)] {
        let rows = positions_of(&out, id);
        assert!(rows.len() > 3, "{id}: {rows:?}");
        assert_eq!(
            rows.iter().all(|r| *r == rows[0]),
            still,
            "robot {id}: {rows:?}"
        );
    }
    // The Rust agent's own values (context.log) reach agent_values.csv:
    // one `seen` a tick for each of its robots, the count it was given.
    let values = read(&out.join("agent_values.csv"));
    for id in [4, 5] {
        let seen: Vec<&str> = values
            .lines()
            .filter(|l| l.split(',').nth(1) == Some(&id.to_string()) && l.contains(",seen,"))
            .collect();
        assert_eq!(
            seen.len() + 1,
            positions_of(&out, id).len(),
            "robot {id}: {values}"
        );
        let counts = seen
            .iter()
            .map(|l| l.rsplit(',').next().unwrap().parse::<f64>());
        assert!(
            counts
                .into_iter()
                .all(|c| c.is_ok_and(|c| c.fract() == 0.0 && c < 6.0)),
            "{seen:?}"
        );
    }
    // The run's scenario keeps the params as the run had them.
    let kept = read(&out.join("scenario.toml"));
    assert!(kept.contains("[agent.params]\ngain = 0.5\n"), "{kept}");
    assert!(kept.contains("name = \"flock\""), "{kept}");
}

/// A campaign of `runs` runs per cell of `grid` over 5 robots, robots 2-5
/// run by `agent` (the rest of an `[[base.agent]]`), or by robot-agent.
fn agent_campaign(dir: &Path, name: &str, agent: Option<&str>, runs: u32, grid: &str) -> PathBuf {
    let file = dir.join(format!("{name}.toml"));
    let agent = agent.map_or_else(String::new, |rest| {
        format!("[[base.agent]]\nrobots = [\"2-5\"]\n{rest}\n")
    });
    std::fs::write(
        &file,
        format!(
            "name = \"{name}\"\nruns = {runs}\nseed = 5\n[base]\nrobots = 5\nmax_time_s = 200.0\n\
             {agent}[grid]\n{grid}\n"
        ),
    )
    .unwrap();
    file
}

/// Runs a campaign file into `out`; its records' deterministic parts.
fn run_campaign(file: &Path, out: &Path, extra: &[&str]) -> Vec<serde_json::Value> {
    let mut c = command(SWARM);
    c.args([
        "campaign",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
    .args(extra);
    let o = with_python_on_path(c).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_clean(&campaign_tag(&stderr(&o)));
    read(&out.join("runs.jsonl"))
        .lines()
        .map(|l| deterministic_part(&serde_json::from_str(l).unwrap()))
        .collect()
}

#[test]
fn a_campaign_sweeps_a_param_and_its_cells_differ_as_they_should() {
    let dir = TempDir::new("sweep");
    let agent = format!(
        "command = {}\nparams = {{ gain = 1.0 }}",
        python_fixture("params.py", &[])
    );
    let file = agent_campaign(
        dir.path(),
        "sweep",
        Some(&agent),
        2,
        "\"agent.0.params.gain\" = [0.0, 1.0]",
    );
    let records = run_campaign(&file, &dir.path().join("out"), &["--jobs", "1"]);
    assert_eq!(records.len(), 4);
    // gain 0: nobody moves, nobody meets. gain 1: [P] itself, which meets.
    for r in &records {
        assert_eq!(r["status"], "completed", "{r}");
        let gain = r["cell"]["agent.0.params.gain"]
            .as_f64()
            .expect("the cell names the axis");
        assert_eq!(r["success"], gain == 1.0, "{r}");
    }
    // ... as robot-agent's [P] does, run for run.
    let reference = agent_campaign(dir.path(), "ref", None, 2, "\"controller.kind\" = [\"P\"]");
    let p = run_campaign(&reference, &dir.path().join("ref"), &["--jobs", "1"]);
    // Only the summary's `controllers`, what ran the robots, tells them
    // apart.
    assert_eq!(
        records[0]["controllers"][1],
        serde_json::json!({"program": "python3 params.py", "robots": [2, 3, 4, 5]})
    );
    let strip = |r: &serde_json::Value| {
        let mut r = r.clone();
        for key in ["cell", "cell_index", "controllers"] {
            r.as_object_mut().unwrap().remove(key);
        }
        r
    };
    let with_gain_1: Vec<_> = records
        .iter()
        .filter(|r| r["cell"]["agent.0.params.gain"] == 1.0)
        .map(strip)
        .collect();
    assert_eq!(with_gain_1, p.iter().map(strip).collect::<Vec<_>>());
    // The table has a column for the axis like any other.
    let table = read(&dir.path().join("out/table.csv"));
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    assert_eq!(header[..2], ["cell", "agent.0.params.gain"], "{table}");
}

#[test]
fn a_stateful_agent_reset_in_on_run_gives_a_reused_process_the_runs_of_fresh_ones() {
    let dir = TempDir::new("onrun");
    let runs = |keep: bool, fresh: bool| {
        let args: &[&str] = if keep { &["--keep-state"] } else { &[] };
        let agent = format!("command = {}", python_fixture("stateful.py", args));
        let name = format!("s{keep}{fresh}");
        let file = agent_campaign(
            dir.path(),
            &name,
            Some(&agent),
            3,
            "\"controller.kind\" = [\"P\"]",
        );
        let out = dir.path().join(&name);
        let mut extra = vec!["--jobs", "1"];
        if fresh {
            extra.push("--fresh-processes");
        }
        let records = run_campaign(&file, &out, &extra);
        assert_eq!(records.len(), 3);
        for r in &records {
            assert_eq!(r["status"], "completed", "{r}");
            assert_eq!(r["deaths"].as_array().map_or(0, Vec::len), 0, "{r}");
            assert_eq!(r["success"], true, "{r}");
        }
        records
    };
    // Reset in on_run: one process for the three runs gives what three
    // fresh processes give.
    let reused = runs(false, false);
    assert_eq!(reused, runs(false, true));
    // The state does change the commands: kept across runs, the second and
    // third runs of a reused process (which no longer stand still at first)
    // differ from fresh ones' (the first is the same).
    let kept = runs(true, false);
    let kept_fresh = runs(true, true);
    assert_eq!(kept_fresh, reused);
    assert_eq!(kept[0], kept_fresh[0]);
    for run in [1, 2] {
        let time = |r: &serde_json::Value| r["rendezvous_time_s"].as_f64().unwrap();
        assert!(
            time(&kept[run]) < time(&kept_fresh[run]),
            "{} {}",
            kept[run],
            kept_fresh[run]
        );
    }
}

#[test]
fn bad_agents_params_and_indices_are_refused_with_exit_2_naming_the_key() {
    let dir = TempDir::new("badagents");
    let file = dir.path().join("s.toml");
    let cases: &[(&str, &[&str], &str)] = &[
        (
            "[[agent]]\nrobots = [\"2-8\"]\ncommand = [\"a\"]\n[[agent]]\nrobots = [7, 9]\ncommand = [\"b\"]\n",
            &[],
            "agent[1].robots = 7: robot 7 is also in agent[0].robots",
        ),
        (
            "[[agent]]\nrobots = [\"9-11\"]\ncommand = [\"a\"]\n",
            &[],
            "agent[0].robots = \"9-11\": no such robot: ids are 1..=10",
        ),
        (
            "[[agent]]\nid = 2\nrobots = [3]\ncommand = [\"a\"]\n",
            &[],
            "agent[0].robots",
        ),
        (
            "[[agent]]\nid = 2\ncommand = [\"a\"]\nparams = { k = [1, 3] }\n",
            &[],
            "agent[0].params.k",
        ),
        (
            "[[agent]]\nid = 2\ncommand = [\"a\"]\n",
            &["--set", "agent.1.params.k=3"],
            "--set `agent.1.params.k=3`: `agent` has no element 1: it has 1 (index 0)",
        ),
        (
            "[[agent]]\nid = 2\ncommand = [\"a\"]\n",
            &["--set", "agent.0.params.k={a = 1}"],
            "agent[0].params.k",
        ),
    ];
    for (text, extra, needle) in cases {
        std::fs::write(&file, text).unwrap();
        let out = dir.path().join("out");
        let o = run("badagents", &file, &out, extra);
        assert_eq!(o.status.code(), Some(2), "{text}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(needle),
            "{needle:?} not in: {}",
            stderr(&o)
        );
        assert!(!out.join("summary.json").exists());
    }
    // A campaign axis past the end of the base's agents, or of a bad value.
    for (grid, needle) in [
        (
            "\"agent.3.params.k\" = [1, 3]",
            "[grid] agent.3.params.k = 1: `agent` has no element 3",
        ),
        ("\"agent.0.params.k\" = [[1], [3]]", "agent[0].params.k"),
    ] {
        let file = agent_campaign(dir.path(), "bad", Some("command = [\"a\"]"), 1, grid);
        let out = dir.path().join("bad");
        let o = command(SWARM)
            .args([
                "campaign",
                file.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{grid}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(needle),
            "{needle:?} not in: {}",
            stderr(&o)
        );
        assert!(!out.join("runs.jsonl").exists());
    }
}
