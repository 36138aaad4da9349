//! An interrupted `swarm run` keeps what ran: `--out`'s files and the
//! `--record` file hold every tick up to the interrupt, the summary says
//! `"interrupted": true`, and the exit code is still 130.

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Duration;

use crate::harness::*;

/// The robots of tests/fixtures/long.toml.
const LONG_ROBOTS: u64 = 4;

/// The first column of a CSV file's rows (its tick), in order.
fn ticks_of(file: &Path) -> Vec<u64> {
    std::fs::read_to_string(file)
        .unwrap_or_else(|e| panic!("{}: {e}", file.display()))
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect()
}

/// Waits until `file` (a run's temporary) exists and holds at least
/// `bytes`.
fn wait_until_written(file: &Path, bytes: u64) {
    let grown = wait_for(Duration::from_secs(60), || {
        let len = std::fs::metadata(file).map(|m| m.len());
        len.as_ref()
            .is_ok_and(|&len| len >= bytes)
            .then_some(())
            .ok_or(len.ok())
    });
    assert!(
        grown.is_ok(),
        "{} never reached {bytes} bytes",
        file.display()
    );
}

/// Starts the long run with `--out` and `--record`, sends `signals` once
/// ticks are being written, and checks what it kept.
fn interrupted_run_keeps_its_ticks(test: &str, signals: &[&str]) {
    let tag = fresh_tag(test);
    let dir = TempDir::new(test);
    let out = dir.path().join("out");
    let record = dir.path().join("run.mcap");
    let long = fixture_path("long.toml");
    let child = spawn(swarm(
        &tag,
        &[
            "run",
            long.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--record",
            record.to_str().unwrap(),
        ],
    ));
    let pid = child.id();
    // Ticks are being written once the trajectory's temporary grows.
    wait_until_written(&out.join(format!(".trajectory.csv.{pid}.tmp")), 64 * 1024);
    for signal in signals {
        send(signal, pid);
    }
    let done = wait_with_deadline(child, Duration::from_secs(60));
    let err = stderr(&done);
    assert_eq!(done.status.code(), Some(130), "{err}");
    assert_clean(&tag);

    // The seven files, put in place, and no temporary.
    assert_eq!(
        names_in(&out),
        [
            "agent_values.csv",
            "connectivity.csv",
            "scenario.toml",
            "summary.json",
            "timing.csv",
            "trajectory.csv",
            "velocity.csv"
        ]
    );
    assert_eq!(names_in(dir.path()), ["out", "run.mcap"]);
    let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(summary["interrupted"], true, "{summary}");
    assert_eq!(summary["success"], false, "{summary}");
    let last = summary["ticks"].as_u64().unwrap();
    assert!(last > 0, "{summary}");
    assert!(
        err.contains(&format!("interrupted at tick {last};"))
            && err.contains(&out.display().to_string())
            && err.contains(&record.display().to_string()),
        "{err}"
    );

    // Whole ticks 0 to the last: every robot's row in each.
    let mut rows_per_tick = BTreeMap::new();
    for tick in ticks_of(&out.join("trajectory.csv")) {
        *rows_per_tick.entry(tick).or_insert(0) += 1;
    }
    let whole: BTreeMap<u64, u64> = (0..=last).map(|t| (t, LONG_ROBOTS)).collect();
    assert_eq!(rows_per_tick, whole);
    let every_tick: Vec<u64> = (0..=last).collect();
    assert_eq!(ticks_of(&out.join("connectivity.csv")), every_tick);
    assert_eq!(ticks_of(&out.join("timing.csv")), every_tick);

    // The recording reads back to the same ticks and the same summary.
    let again = dir.path().join("again.csv");
    let replay = command(SWARM)
        .args(["replay", "--json", "--trajectory"])
        .args([&again, &record])
        .output()
        .unwrap();
    assert!(replay.status.success(), "{}", stderr(&replay));
    assert_eq!(json_of(&replay), summary);
    assert_eq!(
        std::fs::read(&again).unwrap(),
        std::fs::read(out.join("trajectory.csv")).unwrap()
    );
}

#[test]
fn ctrl_c_keeps_the_ticks_that_ran_and_a_second_one_changes_nothing() {
    interrupted_run_keeps_its_ticks("keepint", &["INT", "INT"]);
}

#[test]
fn sigterm_keeps_the_ticks_that_ran() {
    interrupted_run_keeps_its_ticks("keepterm", &["TERM"]);
}

#[test]
fn an_interrupt_before_the_first_tick_keeps_nothing() {
    // `--live-wait` holds the start until a viewer connects: nothing ran.
    let tag = fresh_tag("keepnone");
    let dir = TempDir::new("keepnone");
    let out = dir.path().join("out");
    let record = dir.path().join("run.mcap");
    let child = spawn(swarm(
        &tag,
        &[
            "run",
            "--out",
            out.to_str().unwrap(),
            "--record",
            record.to_str().unwrap(),
            "--live",
            "127.0.0.1:0",
            "--live-wait",
        ],
    ));
    let pid = child.id();
    wait_until_written(&out.join(format!(".scenario.toml.{pid}.tmp")), 0);
    send("INT", pid);
    let done = wait_with_deadline(child, Duration::from_secs(30));
    let err = stderr(&done);
    assert_eq!(done.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted at tick 0;"), "{err}");
    assert!(!err.contains("kept"), "{err}");
    assert_clean(&tag);
    assert_eq!(names_in(&out), Vec::<String>::new());
    assert_eq!(names_in(dir.path()), ["out"]);
}
