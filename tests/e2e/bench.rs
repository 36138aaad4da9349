//! `swarm bench`'s floors, run tiny: they run, print positive figures and
//! leave nothing behind. No figure is compared with a target here.

use std::time::Duration;

use crate::harness::*;

/// The number in column `column` (from 0) of a table row.
fn cell(row: &str, column: usize) -> f64 {
    let cell = row.split('|').nth(column + 1).expect("enough columns");
    cell.trim()
        .parse()
        .unwrap_or_else(|_| panic!("{cell:?} of {row:?} is not a number"))
}

/// The number in column `column` of the table row that starts with
/// `label`.
fn figure(stdout: &str, label: &str, column: usize) -> f64 {
    let row = stdout
        .lines()
        .find(|l| l.starts_with(&format!("| {label} |")))
        .unwrap_or_else(|| panic!("no row {label:?} in {stdout}"));
    cell(row, column)
}

#[test]
fn the_ipc_floor_prints_positive_hops_and_leaves_nothing() {
    let tag = fresh_tag("floor");
    let out = swarm(
        &tag,
        &[
            "bench",
            "--floor",
            "--round-trips",
            "50",
            "--warm-up",
            "5",
            "--floor-detections",
            "3",
        ],
    )
    .output()
    .expect("swarm starts");
    assert!(out.status.success(), "{}", stderr(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let rows: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("| event wake") || l.starts_with("| busy poll"))
        .collect();
    // Each way of receiving at least once (a pinned row needs the cores).
    for how in ["(poll + drain)", "(iceoryx2 timed_wait)", "busy poll"] {
        assert!(rows.iter().any(|r| r.contains(how)), "{how}: {stdout}");
    }
    for row in rows {
        for column in [2, 3] {
            let us = cell(row, column);
            assert!(us > 0.0 && us.is_finite(), "{row}");
        }
    }
    let floor = stdout
        .lines()
        .find_map(|l| l.strip_prefix("IPC floor: "))
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|us| us.parse::<f64>().ok())
        .unwrap_or_else(|| panic!("no IPC floor in {stdout}"));
    assert!(floor > 0.0 && floor.is_finite(), "{stdout}");
    assert!(
        !stdout.contains("lockstep"),
        "--floor alone prints only its own section: {stdout}"
    );
    assert_clean(&tag);
}

#[test]
fn the_echo_dies_with_its_parent() {
    let tag = fresh_tag("echo");
    let parent = spawn(swarm(
        &tag,
        &["bench", "--floor", "--round-trips", "100000000"],
    ));
    let echo = wait_for(Duration::from_secs(20), || {
        processes_with(&tag)
            .into_iter()
            .find(|(_, cmd)| cmd.starts_with("swarm-floor-echo "))
            .ok_or(())
    });
    assert!(echo.is_ok(), "the echo never appeared");
    send("KILL", parent.id());
    let _ = wait_with_deadline(parent, Duration::from_secs(10));
    let gone = wait_for(Duration::from_secs(5), || {
        let p = processes_with(&tag);
        p.is_empty().then_some(()).ok_or(p)
    });
    // A SIGKILLed orchestrator cannot remove its domain: the test does.
    for path in leftovers_of(&tag) {
        let _ = std::fs::remove_file(&path).or_else(|_| std::fs::remove_dir_all(&path));
    }
    assert!(
        gone.is_ok(),
        "the echo outlived its parent: {:?}",
        gone.err()
    );
}

#[test]
fn the_compute_floor_prints_each_n() {
    let out = command(SWARM)
        .args([
            "bench",
            "--in-process",
            "--robots",
            "3,130",
            "--ticks",
            "4",
            "--repeats",
            "1",
        ])
        .output()
        .expect("swarm starts");
    assert!(out.status.success(), "{}", stderr(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    for n in ["3", "130"] {
        let us = figure(&stdout, n, 1);
        assert!(us > 0.0 && us.is_finite(), "N = {n}: {us} in {stdout}");
        assert!(figure(&stdout, n, 6) > 0.0, "detections at N = {n}");
    }
    assert!(!stdout.contains("IPC floor"), "{stdout}");
}

#[test]
fn a_bench_beyond_the_robot_limit_is_bad_input() {
    let out = command(SWARM)
        .args(["bench", "--in-process", "--robots", "5,10001"])
        .output()
        .expect("swarm starts");
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(out.stdout.is_empty(), "nothing measured");
}
