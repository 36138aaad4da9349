//! Processes, signals and cleanup.

use std::time::Duration;

use crate::harness::*;

#[test]
fn every_robot_is_its_own_named_process() {
    let tag = fresh_tag("ps");
    let long = fixture_path("long.toml");
    let child = spawn(swarm(&tag, &["run", long.to_str().unwrap(), "--json"]));
    robot_pid(&tag, 4);
    let procs = processes_with(&tag);
    let robots: Vec<_> = procs
        .iter()
        .filter(|(_, c)| c.starts_with("robot-agent "))
        .collect();
    assert_eq!(robots.len(), 4, "{procs:?}");
    for id in 1..=4 {
        assert!(
            robots
                .iter()
                .any(|(_, c)| c.contains(&format!(" --id {id} ")))
        );
    }
    assert_eq!(
        procs
            .iter()
            .filter(|(_, c)| c.starts_with("world-server "))
            .count(),
        1
    );
    assert_eq!(
        procs
            .iter()
            .filter(|(_, c)| c.starts_with("radar-emulator "))
            .count(),
        1
    );
    // `ps -e` (the kernel's comm) names the role too, once the process has
    // named itself (right after exec the kernel's comm is still `swarm`).
    let (pid, _) = robots[0];
    let comm = wait_for(Duration::from_secs(10), || {
        let comm = std::fs::read_to_string(format!("/proc/{pid}/comm")).unwrap();
        (comm.trim() == "robot-agent").then_some(()).ok_or(comm)
    });
    assert!(comm.is_ok(), "comm stays {:?}", comm.err());
    send("INT", child.id());
    let out = wait_with_deadline(child, Duration::from_secs(30));
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    assert_clean(&tag);
}

#[test]
fn the_world_dying_ends_the_run_naming_it() {
    let tag = fresh_tag("world");
    let long = fixture_path("long.toml");
    let child = spawn(swarm(&tag, &["run", long.to_str().unwrap()]));
    robot_pid(&tag, 1);
    let world = wait_for(Duration::from_secs(20), || {
        processes_with(&tag)
            .into_iter()
            .find(|(_, c)| c.starts_with("world-server "))
            .map(|(p, _)| p)
            .ok_or(())
    })
    .unwrap();
    std::thread::sleep(Duration::from_millis(200));
    send("TERM", world);
    let out = wait_with_deadline(child, Duration::from_secs(30));
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("world-server") && err.contains("SIGTERM"),
        "{err}"
    );
    assert_clean(&tag);
}

#[test]
fn sigterm_to_the_orchestrator_stops_the_run_cleanly() {
    let tag = fresh_tag("term");
    let long = fixture_path("long.toml");
    let child = spawn(swarm(&tag, &["run", long.to_str().unwrap()]));
    robot_pid(&tag, 3);
    std::thread::sleep(Duration::from_millis(200));
    send("TERM", child.id());
    let out = wait_with_deadline(child, Duration::from_secs(30));
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    assert!(stderr(&out).contains("interrupted"), "{}", stderr(&out));
    assert_clean(&tag);
}

#[test]
fn a_sigkilled_orchestrator_takes_its_children_with_it() {
    let tag = fresh_tag("orphan");
    let long = fixture_path("long.toml");
    let child = spawn(swarm(&tag, &["run", long.to_str().unwrap()]));
    robot_pid(&tag, 4);
    send("KILL", child.id());
    let _ = wait_with_deadline(child, Duration::from_secs(10));
    // The parent-death signal kills every child; the domain's files are
    // the next run's (or a resume's) to remove, and we remove them here.
    let gone = wait_for(Duration::from_secs(10), || {
        let p = processes_with(&tag);
        p.is_empty().then_some(()).ok_or(p)
    });
    assert!(gone.is_ok(), "orphans: {:?}", gone.err());
    for path in leftovers_of(&tag) {
        if path.is_dir() {
            let _ = std::fs::remove_dir_all(&path);
        } else {
            let _ = std::fs::remove_file(&path);
        }
    }
}
