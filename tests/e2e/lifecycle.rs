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
fn sigterm_sighup_and_sigquit_to_the_orchestrator_stop_the_run_cleanly() {
    // SIGHUP is a closed terminal, SIGQUIT Ctrl-\: neither may leave debris.
    for signal in ["TERM", "HUP", "QUIT"] {
        let tag = fresh_tag("term");
        let long = fixture_path("long.toml");
        let child = spawn(swarm(&tag, &["run", long.to_str().unwrap()]));
        robot_pid(&tag, 3);
        std::thread::sleep(Duration::from_millis(200));
        send(signal, child.id());
        let out = wait_with_deadline(child, Duration::from_secs(30));
        assert_eq!(
            out.status.code(),
            Some(130),
            "SIG{signal}: {}",
            stderr(&out)
        );
        assert!(stderr(&out).contains("interrupted"), "{}", stderr(&out));
        assert_clean(&tag);
    }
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
    // The domain's files stay until the next run finds nobody holds their
    // lock and removes them: this test's next run, or any other test's
    // run meanwhile (every run removes every stale domain of its user), so
    // whether they are still there now is not this test's to say.
    let next = run_swarm("orphannext", &["run", "--set", "robots=2"]);
    assert_eq!(next.status.code(), Some(0), "{}", stderr(&next));
    assert_eq!(leftovers_of(&tag), Vec::<std::path::PathBuf>::new());
}

#[test]
fn a_run_in_another_pid_namespace_leaves_a_live_runs_domain_alone() {
    // Liveness was once read from /proc/<pid>: in another PID namespace the
    // owner's pid is not there, and a run there removed live domains.
    let probe = std::process::Command::new("unshare")
        .args(["-p", "-f", "--mount-proc", "true"])
        .output();
    match probe {
        Ok(o) if o.status.success() => {}
        other => {
            eprintln!("skipped: this kernel refuses `unshare -p -f --mount-proc` ({other:?})");
            return;
        }
    }
    let tag = fresh_tag("pidns");
    let medium = fixture_path("medium.toml");
    let child = spawn(swarm(&tag, &["run", medium.to_str().unwrap(), "--json"]));
    robot_pid(&tag, 3);
    let inner_tag = fresh_tag("pidnsin");
    let inner = command("unshare")
        .args([
            "-p",
            "-f",
            "--mount-proc",
            SWARM,
            "run",
            "--set",
            "robots=2",
        ])
        .args(["--domain-tag", &inner_tag])
        .output()
        .unwrap();
    assert_eq!(inner.status.code(), Some(0), "{}", stderr(&inner));
    // The outer run was live throughout (it lasts 100,000 ticks); end it now
    // rather than wait for them, which a loaded machine took over 60 s for.
    // Exit 3 means it had already ended by itself, which is as good.
    let stop = command(SWARM)
        .args(["control", &tag, "stop"])
        .output()
        .unwrap();
    assert!(
        matches!(stop.status.code(), Some(0 | 3)),
        "swarm control stop: {}",
        stderr(&stop)
    );
    let out = wait_with_deadline(child, Duration::from_secs(60));
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_clean(&tag);
    assert_clean(&inner_tag);
}
