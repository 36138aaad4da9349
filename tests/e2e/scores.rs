//! A score of the user's own (`[task] score`, README "Your own task"):
//! each way a score command can fail keeps the run's files and says what
//! it printed, a Python score is tabulated by a campaign (a failing one
//! counted as a failed score, not a failed run), and a campaign SIGKILLed
//! mid-way resumes to the same tables.

use std::path::Path;
use std::time::Duration;

use serde_json::Value;

use crate::campaigns::{campaign_tag, table_without_wall_time};
use crate::harness::*;

/// A short run that completes: four robots, five simulated seconds.
const SMALL: &str = "robots = 4\nmax_time_s = 5.0\n";

fn toml_list(words: &[&str]) -> String {
    let quoted: Vec<String> = words.iter().map(|w| format!("{w:?}")).collect();
    format!("[{}]", quoted.join(", "))
}

/// No live process's command line holds `needle` (a zombie aside), within
/// a moment for the kernel to finish a kill.
fn assert_none_running(needle: &str) {
    let left = wait_for(Duration::from_secs(5), || {
        let found: Vec<String> = swarm_engine::procs::processes()
            .into_iter()
            .map(|p| p.cmdline)
            .filter(|c| c.contains(needle))
            .collect();
        found.is_empty().then_some(()).ok_or(found)
    });
    assert!(left.is_ok(), "still running: {left:?}");
}

#[test]
fn a_score_that_fails_keeps_the_runs_files_and_says_what_it_printed() {
    let dir = TempDir::new("score-bad");
    // The same run unscored: the files every scored run must still have.
    let plain = dir.path().join("plain");
    let scenario = dir.path().join("plain.toml");
    std::fs::write(&scenario, SMALL).unwrap();
    let r = run_swarm(
        "scorebad",
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            plain.to_str().unwrap(),
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let expected_files = names_in(&plain);
    assert!(expected_files.contains(&"trajectory.csv".to_owned()));

    // (the shell's script, the score's time limit, what stderr must name)
    let cases: [(&str, f64, &[&str]); 5] = [
        (
            "echo 'no detections in this run' >&2; exit 1",
            10.0,
            &["exited with exit status: 1", "no detections in this run"],
        ),
        ("sleep 37", 1.0, &["ran past its limit of 1 s"]),
        (
            "echo '{\"spread\": NaN}'",
            10.0,
            &["printed {\"spread\": NaN}", "not JSON"],
        ),
        (
            "head -c 10000000 /dev/zero | tr '\\000' 7",
            10.0,
            &["printed more than 1048576 bytes"],
        ),
        (
            "echo '[1, 2, 3]'",
            10.0,
            &["printed [1, 2, 3]", "not a JSON object of numbers"],
        ),
    ];
    for (i, (script, limit, named)) in cases.iter().enumerate() {
        let scenario = dir.path().join(format!("s{i}.toml"));
        std::fs::write(
            &scenario,
            format!(
                "{SMALL}[task]\nscore = {}\nscore_timeout_s = {limit}\n",
                toml_list(&["sh", "-c", script, "score"])
            ),
        )
        .unwrap();
        let out = dir.path().join(format!("out{i}"));
        let r = run_swarm(
            "scorebad",
            &[
                "run",
                scenario.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--json",
            ],
        );
        let err = stderr(&r);
        assert_eq!(r.status.code(), Some(4), "{script}: {err}");
        assert!(err.contains("the score command `sh -c"), "{script}: {err}");
        for needle in *named {
            assert!(err.contains(needle), "{script}: lacks {needle:?}: {err}");
        }
        assert!(
            err.contains(&format!("its files are kept in {}", out.display())),
            "{script}: {err}"
        );
        // Every file of the run is there, its ticks those of the unscored run.
        assert_eq!(names_in(&out), expected_files, "{script}");
        assert_eq!(
            std::fs::read(out.join("trajectory.csv")).unwrap(),
            std::fs::read(plain.join("trajectory.csv")).unwrap(),
            "{script}"
        );
        let summary: Value =
            serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
        let error = summary["task"]["score_error"].as_str().unwrap_or_else(|| {
            panic!("{script}: no task.score_error in {summary}");
        });
        assert!(err.contains(error), "{script}: {error} not in {err}");
        // --json printed the summary that says so, and nothing after it.
        assert_eq!(json_of(&r)["task"]["score_error"], error);
        if *limit == 1.0 {
            // Killed at its limit with what it started: nothing sleeps on.
            assert_none_running("sleep 37");
        }
    }
}

/// A score in Python of what a run wrote: how many ticks trajectory.csv
/// holds and the share of robots alive. It refuses runs of odd seeds, so
/// that a campaign has failed scores among good ones.
const PYTHON_SCORE: &str = r#"import csv, json, sys, time
from pathlib import Path

run = Path(sys.argv[1])
summary = json.loads((run / "summary.json").read_text())
if summary["seed"] % 2 == 1:
    sys.exit(f"odd seed {summary['seed']}: this score refuses it")
with open(run / "trajectory.csv") as f:
    ticks = {row["tick"] for row in csv.DictReader(f)}
time.sleep(float(Path("pause_s").read_text()))
print(json.dumps({"ticks_seen": len(ticks), "alive_share": summary["alive"] / summary["robots"]}))
"#;

/// A campaign folder's scenario, score and campaign file: split.toml's two
/// clusters, [P] and [R], the score above tabulated as two metrics.
fn write_scored_campaign(dir: &Path, runs: u32, pause_s: f64) -> std::path::PathBuf {
    let split = std::fs::read_to_string(fixture_path("split.toml")).unwrap();
    std::fs::write(
        dir.join("scored.toml"),
        format!("{split}\n[task]\nscore = [\"python3\", \"score.py\"]\n"),
    )
    .unwrap();
    std::fs::write(dir.join("score.py"), PYTHON_SCORE).unwrap();
    std::fs::write(dir.join("pause_s"), pause_s.to_string()).unwrap();
    let file = dir.join("campaign.toml");
    std::fs::write(
        &file,
        format!(
            "name = \"scored\"\nruns = {runs}\nseed = 11\nscenario = \"scored.toml\"\n\
             metrics = [\"task.ticks_seen\", \"task.alive_share\"]\n\
             [grid]\n\"controller.kind\" = [\"P\", \"R\"]\n"
        ),
    )
    .unwrap();
    file
}

fn campaign_of(file: &Path, out: &Path, extra: &[&str]) -> std::process::Command {
    let mut c = command(SWARM);
    c.args(["campaign", file.to_str().unwrap(), "--out"])
        .arg(out)
        .args(["--jobs", "1"])
        .args(extra);
    c
}

fn records(out: &Path) -> Vec<Value> {
    std::fs::read_to_string(out.join("runs.jsonl"))
        .unwrap_or_default()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

#[test]
fn a_python_score_is_tabulated_by_a_campaign_and_a_failing_one_is_a_failed_score() {
    let dir = TempDir::new("score-camp");
    let file = write_scored_campaign(dir.path(), 3, 0.0);
    let out = dir.path().join("out");
    // From another folder: the score runs in the scenario's.
    let r = campaign_of(&file, &out, &[])
        .current_dir("/")
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    assert_clean(&campaign_tag(&stderr(&r)));
    let records = records(&out);
    assert_eq!(records.len(), 6);
    let (mut good, mut refused) = (0, 0);
    for r in &records {
        // A failed score is a completed run.
        assert_eq!(r["status"], "completed", "{r}");
        let seed = r["seed"].as_u64().unwrap();
        if seed % 2 == 1 {
            refused += 1;
            let error = r["task"]["score_error"].as_str().unwrap();
            assert!(
                error.contains("python3 score.py") && error.contains(&format!("odd seed {seed}")),
                "{error}"
            );
            assert!(r["task"].get("ticks_seen").is_none(), "{r}");
        } else {
            good += 1;
            // The score read this run's own trajectory: one row per tick.
            let ticks = r["ticks"].as_u64().unwrap();
            assert_eq!(
                r["task"]["ticks_seen"].as_f64(),
                Some(ticks as f64 + 1.0),
                "{r}"
            );
            assert_eq!(r["task"]["alive_share"], 1.0, "{r}");
        }
    }
    assert!(
        good > 0 && refused > 0,
        "seed 11 must give runs of both parities: {good} good, {refused} refused"
    );
    // A run's folder is kept until its score is good: only the refused stay.
    let kept = names_in(&out.join("runs"));
    assert_eq!(kept.len(), refused, "{kept:?}");

    let csv = std::fs::read_to_string(out.join("table.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let column = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no column {name}: {header:?}"))
    };
    let (kind, failed_runs, failed_scores, ticks_mean) = (
        column("controller.kind"),
        column("failed"),
        column("failed_scores"),
        column("task.ticks_seen mean"),
    );
    for row in csv.lines().skip(1) {
        let cols: Vec<&str> = row.split(',').collect();
        let of_cell: Vec<&Value> = records
            .iter()
            .filter(|r| r["cell"]["controller.kind"] == cols[kind])
            .collect();
        let scored: Vec<f64> = of_cell
            .iter()
            .filter_map(|r| r["task"]["ticks_seen"].as_f64())
            .collect();
        assert_eq!(cols[failed_runs], "0", "{row}");
        assert_eq!(
            cols[failed_scores],
            (of_cell.len() - scored.len()).to_string(),
            "{row}"
        );
        if scored.is_empty() {
            assert_eq!(cols[ticks_mean], "", "{row}");
        } else {
            let mean = scored.iter().sum::<f64>() / scored.len() as f64;
            let shown: f64 = cols[ticks_mean].parse().unwrap();
            assert!((shown - mean).abs() < 1e-6, "{row}: mean {mean}");
        }
    }
    let md = std::fs::read_to_string(out.join("table.md")).unwrap();
    assert!(
        md.contains("| task.ticks_seen [95 % CI] | task.alive_share [95 % CI] |")
            && md.contains("failed scores"),
        "{md}"
    );
}

#[test]
fn a_scored_campaign_sigkilled_mid_way_resumes_to_the_tables_of_a_whole_one() {
    let dir = TempDir::new("score-resume");
    let (whole_dir, cut_dir) = (dir.path().join("whole"), dir.path().join("cut"));
    std::fs::create_dir_all(&whole_dir).unwrap();
    std::fs::create_dir_all(&cut_dir).unwrap();
    // The score pauses, so that the kill may land while one runs.
    let whole_file = write_scored_campaign(&whole_dir, 4, 0.0);
    let cut_file = write_scored_campaign(&cut_dir, 4, 0.3);
    let (whole, cut) = (whole_dir.join("out"), cut_dir.join("out"));
    let r = campaign_of(&whole_file, &whole, &[]).output().unwrap();
    assert!(r.status.success(), "{}", stderr(&r));

    let child = spawn(campaign_of(&cut_file, &cut, &[]));
    let recorded = wait_for(Duration::from_secs(120), || {
        let n = records(&cut).len();
        if n >= 3 { Ok(n) } else { Err(n) }
    });
    send("KILL", child.id());
    let _ = wait_with_deadline(child, Duration::from_secs(10));
    recorded.expect("the campaign recorded runs");
    let before = records(&cut).len();
    assert!(
        before < 8,
        "killed too late to test a resume: {before} runs"
    );
    // Its score died with it: nothing of the campaign runs on.
    assert_none_running(&cut.display().to_string());

    let r = campaign_of(&cut_file, &cut, &["--resume"])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    assert_clean(&campaign_tag(&stderr(&r)));
    assert_eq!(records(&cut).len(), 8, "every run once");
    assert_eq!(
        table_without_wall_time(&whole),
        table_without_wall_time(&cut)
    );
    assert_eq!(names_in(&whole.join("runs")), names_in(&cut.join("runs")));
}

/// README "Your own task", as a newcomer runs it: examples/own-task's
/// Python controller and score, one run, then its campaign tabulating the
/// score (one run per cell here).
#[test]
fn the_own_task_recipe_runs_scores_and_tabulates() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let dir = TempDir::new("own-task");
    let out = dir.path().join("run");
    let tag = fresh_tag("owntask");
    let scenario = repo.join("examples/own-task/spacing.toml");
    let r = crate::python::with_python_on_path(swarm(
        &tag,
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--json",
        ],
    ))
    .output()
    .unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    assert_clean(&tag);
    let summary = json_of(&r);
    assert_eq!(summary["alive"], 12, "{summary}");
    let error = summary["task"]["spacing_error_km"].as_f64().unwrap();
    let nearest = summary["task"]["nearest_mean_km"].as_f64().unwrap();
    // The controller did its job: nearest neighbours end near 3 km.
    assert!(error < 1.0 && (nearest - 3.0).abs() < 1.0, "{summary}");
    let values = std::fs::read_to_string(out.join("agent_values.csv")).unwrap();
    assert!(
        values.contains(",nearest_km,"),
        "the controller's own values"
    );

    let table = dir.path().join("own");
    let r = crate::python::with_python_on_path(command(SWARM))
        .args(["campaign"])
        .arg(repo.join("examples/own-task/campaign.toml"))
        .args(["--runs", "1", "--out"])
        .arg(&table)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    assert_clean(&campaign_tag(&stderr(&r)));
    let md = std::fs::read_to_string(table.join("table.md")).unwrap();
    assert!(md.contains("| task.spacing_error_km [95 % CI] |"), "{md}");
    let rows: Vec<&str> = md.lines().filter(|l| l.starts_with("| 0.")).collect();
    assert_eq!(rows.len(), 2, "{md}");
    for row in rows {
        assert!(!row.contains("missing"), "every score given: {row}");
    }
}
