//! Runs of hundreds of robot processes.

use crate::harness::*;

#[test]
fn three_hundred_robots_meet_under_p_and_leave_nothing_behind() {
    let _machine = machine_lock();
    let out = run_swarm("n300", &["run", "--set", "robots=300", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let s = json_of(&out);
    assert_eq!(s["robots"], 300);
    assert_eq!(s["alive"], 300);
    assert_eq!(s["success"], true, "[P] did not meet at N = 300");
    // iceoryx2 warns when a port outlives its domain's files.
    assert!(!stderr(&out).contains("[W]"), "{}", stderr(&out));
}

/// The radar sweeps a tick of 128 robots or more on its threads: the
/// detections, so the whole run, must not depend on how many.
#[test]
fn the_radar_gives_the_same_run_on_one_thread_and_on_two() {
    let _machine = machine_lock();
    let dirs = [TempDir::new("thr1"), TempDir::new("thr2")];
    for (dir, threads) in dirs.iter().zip(["1", "2"]) {
        let out = run_swarm(
            "threads",
            &[
                "run",
                "--set",
                "robots=160",
                "--set",
                "max_time_s=40",
                "--set",
                "radar.noise_km=0.2",
                "--radar-threads",
                threads,
                "--out",
                dir.path().to_str().unwrap(),
            ],
        );
        assert!(out.status.success(), "{}", stderr(&out));
    }
    let lines = |bytes: &[u8]| bytes.iter().filter(|&&b| b == b'\n').count();
    for file in ["trajectory.csv", "connectivity.csv"] {
        let [one, two] = dirs
            .each_ref()
            .map(|d| std::fs::read(d.path().join(file)).unwrap());
        assert!(lines(&one) > 40, "{file} is too short to tell");
        assert!(one == two, "{file} differs between 1 and 2 radar threads");
    }
}
