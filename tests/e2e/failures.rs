//! Failures: scheduled kills (real SIGKILLs), deaths nobody scheduled,
//! misbehaving robots, splits and recovery. Every run must end, record the
//! right event, and leave nothing behind.

use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::harness::*;

/// A fixture agent built by `cargo test` (tests/fixtures/agents/).
fn agent(name: &str) -> PathBuf {
    let swarm = PathBuf::from(SWARM);
    swarm.parent().unwrap().join("examples").join(name)
}

/// A scenario of 6 robots where robot 3 runs `program`, misbehaving from
/// tick 4.
fn with_agent(dir: &TempDir, program: &str) -> PathBuf {
    let path = dir.path().join(format!("{program}.toml"));
    std::fs::write(
        &path,
        format!(
            "robots = 6\n[clock]\nrobot_timeout_ms = 300\n[[agent]]\nid = 3\nprogram = {:?}\nargs = [\"--from-tick\", \"4\"]\n",
            agent(program).display().to_string()
        ),
    )
    .unwrap();
    path
}

#[test]
fn figure1_splits_and_p_recovers_and_meets_while_r_stays_split() {
    let figure1 = scenario_path("figure1.toml");
    let figure1 = figure1.to_str().unwrap();
    let p = run_swarm("fig1", &["run", figure1, "--json"]);
    assert!(p.status.success(), "{}", stderr(&p));
    let p = json_of(&p);
    let kill = serde_json::json!([{"tick": 10, "robot": 5, "cause": "scheduled", "how": "killed by the orchestrator (SIGKILL)"}]);
    assert_eq!(p["deaths"], kill, "{p}");
    assert_eq!(p["split"], true, "{p}");
    assert_eq!(p["splits"][0]["tick"], 10);
    assert_eq!(p["recovered"], true, "{p}");
    assert_eq!(p["success"], true, "{p}");
    assert_eq!(p["alive"], 8);

    let r = run_swarm(
        "fig1",
        &["run", figure1, "--set", "controller.kind=R", "--json"],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let r = json_of(&r);
    assert_eq!(r["deaths"], kill, "{r}");
    assert_eq!(r["split"], true, "{r}");
    assert_eq!(r["recovered"], false, "{r}");
    assert_eq!(r["success"], false, "{r}");
}

#[test]
fn scheduled_kills_choose_the_same_victims_and_give_the_same_bytes() {
    let kills = fixture_path("kills.toml");
    let (a, b) = (TempDir::new("kills"), TempDir::new("kills"));
    for dir in [&a, &b] {
        let out = run_swarm(
            "kills",
            &[
                "run",
                kills.to_str().unwrap(),
                "--out",
                dir.path().to_str().unwrap(),
            ],
        );
        assert!(out.status.success(), "{}", stderr(&out));
    }
    for file in ["trajectory.csv", "connectivity.csv"] {
        assert_eq!(
            std::fs::read(a.path().join(file)).unwrap(),
            std::fs::read(b.path().join(file)).unwrap(),
            "{file} differs"
        );
    }
    let read = |d: &TempDir| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(d.path().join("summary.json")).unwrap()).unwrap()
    };
    let (sa, sb) = (read(&a), read(&b));
    assert_eq!(deterministic_part(&sa), deterministic_part(&sb));
    // Robot 3 at tick 5, then a cut vertex or a random fallback at 8, two at
    // 10 and one in [12, 40]: five robots, all really killed.
    let deaths = sa["deaths"].as_array().unwrap();
    assert_eq!(deaths.len(), 5, "{sa}");
    assert_eq!(deaths[0]["robot"], 3);
    assert_eq!(deaths[0]["tick"], 5);
    assert_eq!(sa["alive"], 5);
    let connectivity = std::fs::read_to_string(a.path().join("connectivity.csv")).unwrap();
    assert_eq!(
        connectivity.lines().next(),
        Some("tick,alive,weak_components,strong_components,largest_share,jammed")
    );
    assert!(
        connectivity.lines().any(|l| l.starts_with("6,9,")),
        "robot 3 is gone at tick 6"
    );
}

#[test]
fn a_robot_killed_from_outside_is_an_unscheduled_death_and_the_run_goes_on() {
    let tag = fresh_tag("outside");
    let medium = fixture_path("medium.toml");
    let child = spawn(swarm(&tag, &["run", medium.to_str().unwrap(), "--json"]));
    let pid = robot_pid(&tag, 4);
    std::thread::sleep(Duration::from_millis(300));
    send("KILL", pid);
    // Let the run go on a while, then end it (its 100,000 ticks took a
    // loaded machine over a minute): a stop is the run's last tick.
    std::thread::sleep(Duration::from_millis(500));
    let stop = command(SWARM)
        .args(["control", &tag, "stop"])
        .output()
        .unwrap();
    assert!(
        matches!(stop.status.code(), Some(0 | 3)),
        "swarm control stop: {}",
        stderr(&stop)
    );
    let out = wait_with_deadline(child, Duration::from_secs(120));
    assert!(out.status.success(), "{}", stderr(&out));
    let s = json_of(&out);
    let deaths = s["deaths"].as_array().unwrap();
    assert_eq!(deaths.len(), 1, "{s}");
    assert_eq!(deaths[0]["robot"], 4);
    assert_eq!(deaths[0]["cause"], "died");
    assert!(
        deaths[0]["how"].as_str().unwrap().contains("SIGKILL"),
        "{s}"
    );
    let death_tick = deaths[0]["tick"].as_u64().unwrap();
    assert!(death_tick > 0);
    assert_eq!(s["alive"], 4);
    assert!(
        s["ticks"].as_u64().unwrap() > death_tick,
        "the run went on after the death: {s}"
    );
    assert_eq!(s["success"], false, "{s}");
    assert_clean(&tag);
}

#[test]
fn a_hanging_robot_gets_its_deadline_then_is_killed() {
    let dir = TempDir::new("hang");
    let out = run_swarm(
        "hang",
        &[
            "run",
            with_agent(&dir, "hang-agent").to_str().unwrap(),
            "--json",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let s = json_of(&out);
    assert_eq!(s["deaths"][0]["robot"], 3, "{s}");
    assert_eq!(s["deaths"][0]["cause"], "timeout", "{s}");
    assert_eq!(
        s["deaths"][0]["tick"], 5,
        "destroyed after its silent tick 4"
    );
    assert_eq!(s["alive"], 5);
}

#[test]
fn a_panicking_robot_is_an_unscheduled_death_with_its_exit_status() {
    let dir = TempDir::new("panic");
    let out = run_swarm(
        "panic",
        &[
            "run",
            with_agent(&dir, "panic-agent").to_str().unwrap(),
            "--json",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let s = json_of(&out);
    assert_eq!(s["deaths"][0]["robot"], 3, "{s}");
    assert_eq!(s["deaths"][0]["cause"], "died", "{s}");
    assert_eq!(s["deaths"][0]["how"], "exited with status 101", "{s}");
    assert_eq!(s["alive"], 5);
}

#[test]
fn nan_commands_are_applied_as_zero_and_counted_and_never_reach_a_position() {
    let dir = TempDir::new("nan");
    let out_dir = TempDir::new("nan");
    let out = run_swarm(
        "nan",
        &[
            "run",
            with_agent(&dir, "nan-agent").to_str().unwrap(),
            "--json",
            "--out",
            out_dir.path().to_str().unwrap(),
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let s = json_of(&out);
    let ticks = s["ticks"].as_u64().unwrap();
    let by_robot = &s["corrected_commands_by_robot"]["3"];
    assert_eq!(by_robot["nonfinite"].as_u64().unwrap(), ticks - 4, "{s}");
    assert_eq!(
        by_robot["invalid_range"].as_u64().unwrap(),
        ticks - 4,
        "{s}"
    );
    assert!(s["deaths"].as_array().unwrap().is_empty());
    let csv = std::fs::read_to_string(out_dir.path().join("trajectory.csv")).unwrap();
    assert!(
        !csv.to_lowercase().contains("nan") && !csv.contains("inf"),
        "NaN reached a position"
    );
}

#[test]
fn a_flooding_robot_is_counted_and_disturbs_nobody() {
    let dir = TempDir::new("flood");
    let out = run_swarm(
        "flood",
        &[
            "run",
            with_agent(&dir, "flood-agent").to_str().unwrap(),
            "--json",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let s = json_of(&out);
    let c = &s["corrected_commands_by_robot"]["3"];
    assert!(c["flood"].as_u64().unwrap() > 0, "{s}");
    assert!(c["wrong_tick"].as_u64().unwrap() > 0, "{s}");
    assert!(s["deaths"].as_array().unwrap().is_empty(), "{s}");
    assert_eq!(
        s["corrected_commands_by_robot"].as_object().unwrap().len(),
        1,
        "only robot 3: {s}"
    );
    // Its commands are still its own: it moves like a robot that answers.
    assert_eq!(s["success"], true, "{s}");
}

#[test]
fn the_radar_dying_ends_the_run_naming_it() {
    let tag = fresh_tag("radar");
    let medium = fixture_path("medium.toml");
    let child = spawn(swarm(&tag, &["run", medium.to_str().unwrap()]));
    robot_pid(&tag, 1);
    let radar = wait_for(Duration::from_secs(20), || {
        processes_with(&tag)
            .into_iter()
            .find(|(_, c)| c.starts_with("radar-emulator "))
            .map(|(p, _)| p)
            .ok_or(())
    })
    .unwrap();
    std::thread::sleep(Duration::from_millis(200));
    send("KILL", radar);
    let out = wait_with_deadline(child, Duration::from_secs(30));
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("radar-emulator") && stderr(&out).contains("SIGKILL"),
        "{}",
        stderr(&out)
    );
    assert_clean(&tag);
}

/// 50 runs, each with a robot SIGKILLed from outside at a random moment
/// (before, while or after its ticks are in flight) on top of a scheduled
/// random kill: every run ends with a complete summary and no leak.
#[test]
fn chaos_fifty_runs_with_kills_at_random_moments() {
    let dir = TempDir::new("chaos");
    let scenario = dir.path().join("chaos.toml");
    std::fs::write(
        &scenario,
        "robots = 6\nmax_time_s = 400.0\n[controller]\nkind = \"R\"\n[[failure]]\nat_s = 1.0\nuntil_s = 300.0\nkill = \"random\"\n",
    )
    .unwrap();
    // A cheap, seeded sequence of delays and victims.
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    };
    for round in 0..25 {
        let tags = [fresh_tag("chaos"), fresh_tag("chaos")];
        let children: Vec<_> = tags
            .iter()
            .enumerate()
            .map(|(i, tag)| {
                let seed = (round * 2 + i + 1).to_string();
                spawn(swarm(
                    tag,
                    &["run", scenario.to_str().unwrap(), "--seed", &seed, "--json"],
                ))
            })
            .collect();
        for tag in &tags {
            let victim = (next() % 6 + 1) as u32;
            let delay = Duration::from_micros(next() % 40_000);
            let pid = wait_for(Duration::from_secs(20), || {
                processes_with(tag)
                    .into_iter()
                    .find(|(_, c)| {
                        c.starts_with("robot-agent ") && c.contains(&format!(" --id {victim} "))
                    })
                    .map(|(p, _)| p)
                    .ok_or(())
            });
            std::thread::sleep(delay);
            if let Ok(pid) = pid {
                let _ = std::process::Command::new("kill")
                    .args(["-KILL", &pid.to_string()])
                    .status();
            }
        }
        for (tag, child) in tags.iter().zip(children) {
            let out = wait_with_deadline(child, Duration::from_secs(120));
            assert!(out.status.success(), "round {round}: {}", stderr(&out));
            let s = json_of(&out);
            let deaths = s["deaths"].as_array().unwrap().len() as u64;
            assert!((1..=2).contains(&deaths), "round {round}: {s}");
            assert_eq!(
                s["alive"].as_u64().unwrap() + deaths,
                6,
                "round {round}: {s}"
            );
            assert_clean(tag);
        }
    }
}

/// Writes an executable shell script.
fn script(dir: &TempDir, name: &str, body: &str) -> PathBuf {
    use std::os::unix::fs::PermissionsExt;
    let path = dir.path().join(name);
    std::fs::write(&path, format!("#!/bin/sh\n{body}\n")).unwrap();
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    path
}

/// A scenario of 5 robots where robot 3 runs `program`.
fn with_program(dir: &TempDir, program: &Path, extra: &str) -> PathBuf {
    let path = dir.path().join("scenario.toml");
    std::fs::write(
        &path,
        format!(
            "robots = 5\n{extra}\n[[agent]]\nid = 3\nprogram = {:?}\n",
            program.display().to_string()
        ),
    )
    .unwrap();
    path
}

#[test]
fn a_launch_script_and_what_it_started_leave_nothing_behind() {
    let dir = TempDir::new("wrapper");
    // The real robot under its own name, started as a child of a script
    // that also leaves a helper running.
    std::os::unix::fs::symlink(SWARM, dir.path().join("robot-agent")).unwrap();
    let marker = format!("1000.{}", std::process::id());
    let wrapper = script(
        &dir,
        "launch.sh",
        &format!("sleep {marker} &\n\"$(dirname \"$0\")/robot-agent\" \"$@\""),
    );
    let out = run_swarm(
        "wrapper",
        &[
            "run",
            with_program(&dir, &wrapper, "").to_str().unwrap(),
            "--json",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let s = json_of(&out);
    assert!(s["deaths"].as_array().unwrap().is_empty(), "{s}");
    let helpers = || {
        swarm_engine::procs::processes()
            .into_iter()
            .filter(|p| p.cmdline.contains(&format!("sleep {marker}")))
            .collect::<Vec<_>>()
    };
    let gone = wait_for(Duration::from_secs(10), || {
        let left = helpers();
        left.is_empty().then_some(()).ok_or(left)
    });
    assert!(
        gone.is_ok(),
        "the script's helper outlived the run: {gone:?}"
    );
}

#[test]
fn a_robot_deadline_longer_than_the_stall_limit_is_waited_for() {
    let dir = TempDir::new("longdeadline");
    let path = dir.path().join("scenario.toml");
    std::fs::write(
        &path,
        format!(
            "robots = 6\n[clock]\nrobot_timeout_ms = 20000\n[[agent]]\nid = 3\nprogram = {:?}\nargs = [\"--from-tick\", \"4\"]\n",
            agent("hang-agent").display().to_string()
        ),
    )
    .unwrap();
    let out = run_swarm("longdeadline", &["run", path.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let s = json_of(&out);
    assert_eq!(s["deaths"][0]["robot"], 3, "{s}");
    assert_eq!(s["deaths"][0]["cause"], "timeout", "{s}");
    assert_eq!(s["deaths"][0]["tick"], 5, "{s}");
    assert!(
        s["deaths"][0]["how"].as_str().unwrap().contains("20000 ms"),
        "{s}"
    );
}

#[test]
fn an_agent_that_fails_before_it_is_ready_is_a_start_failure_showing_why() {
    let dir = TempDir::new("badagent");
    let failing = script(
        &dir,
        "agent.sh",
        "echo \"agent: cannot connect: protocol version mismatch\" >&2\nexit 7",
    );
    let out = run_swarm(
        "badagent",
        &[
            "run",
            with_program(&dir, &failing, "").to_str().unwrap(),
            "--json",
        ],
    );
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    // No summary for a run that never started: the error, as JSON.
    assert_eq!(json_of(&out)["exit_code"], 3);
    let err = stderr(&out);
    for needle in [
        "agent.sh 3 (pid",
        "exited with status 7",
        "before it was ready",
        "agent.sh",
        "protocol version mismatch",
    ] {
        assert!(err.contains(needle), "lacks {needle:?}: {err}");
    }

    // A program that cannot even be started is refused too, by name.
    let out = run_swarm(
        "badagent",
        &[
            "run",
            with_program(&dir, Path::new("/no/such/agent"), "")
                .to_str()
                .unwrap(),
        ],
    );
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    assert!(stderr(&out).contains("/no/such/agent"), "{}", stderr(&out));
}

#[test]
fn the_orchestrators_memory_does_not_grow_with_the_runs_length() {
    // The peak resident memory of `swarm` over a run, sampled from /proc.
    let peak_kib = |ticks: u32| -> u64 {
        let tag = fresh_tag("memory");
        let long = fixture_path("long.toml");
        let out_dir = TempDir::new("memory");
        let child = spawn(swarm(
            &tag,
            &[
                "run",
                long.to_str().unwrap(),
                "--set",
                &format!("max_time_s={ticks}"),
                "--out",
                out_dir.path().to_str().unwrap(),
            ],
        ));
        let pid = child.id();
        let mut peak = 0;
        let mut started = false;
        let status = format!("/proc/{pid}/status");
        loop {
            let rss = std::fs::read_to_string(&status).ok().and_then(|s| {
                s.lines()
                    .find(|l| l.starts_with("VmRSS:"))?
                    .split_whitespace()
                    .nth(1)?
                    .parse::<u64>()
                    .ok()
            });
            match rss {
                Some(kib) => peak = peak.max(kib),
                None => break,
            }
            let children = !processes_with(&tag).is_empty();
            if started && !children {
                // The children are gone: the run is over.
                break;
            }
            started |= children;
            std::thread::sleep(Duration::from_millis(20));
        }
        let out = wait_with_deadline(child, Duration::from_secs(300));
        assert!(out.status.success(), "{}", stderr(&out));
        assert_clean(&tag);
        peak
    };
    let short = peak_kib(5_000);
    let long = peak_kib(100_000);
    // Keeping every frame, as a run once did, grew it by ~330 bytes a
    // tick: 30 MiB more for the long run.
    assert!(
        long < short + 12 * 1024,
        "peak RSS {short} KiB for 5,000 ticks, {long} KiB for 100,000"
    );
}
