//! Realtime runs: a world on the wall clock, late commands under the two
//! late policies, injected controller delays, timing reports, bad input.

use std::path::Path;

use crate::harness::*;

fn read(dir: &Path, file: &str) -> String {
    std::fs::read_to_string(dir.join(file)).unwrap()
}

fn summary_of(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&read(dir, "summary.json")).unwrap()
}

/// Which robots were late or missed ticks, and at which ticks: what a
/// realtime run that differs from its lockstep twin must say.
fn lateness_report(dir: &Path) -> String {
    let s = summary_of(dir);
    let late: Vec<String> = s["timing"]["robots"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["late"] != 0 || r["missed"] != 0)
        .map(|r| {
            format!(
                "robot {}: {} late, {} missed",
                r["id"], r["late"], r["missed"]
            )
        })
        .collect();
    let ticks: Vec<String> = read(dir, "timing.csv")
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(4) != Some("0"))
        .map(|l| l.split(',').next().unwrap().to_owned())
        .collect();
    format!("{late:?}; ticks after which a command missed its cutoff: {ticks:?}")
}

#[test]
fn with_ample_slack_a_realtime_run_gives_the_lockstep_trajectory() {
    let _machine = machine_lock();
    let (lockstep, realtime) = (TempDir::new("rteq"), TempDir::new("rteq"));
    let base = ["run", "--set", "robots=5", "--seed", "4", "--out"];
    let out = run_swarm(
        "rteq",
        &[&base[..], &[lockstep.path().to_str().unwrap()]].concat(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    // 100 ms a tick, for robots that decide in well under one.
    let rt = [
        "--set",
        "clock.mode=realtime",
        "--set",
        "clock.time_scale=10",
    ];
    let out = run_swarm(
        "rteq",
        &[&base[..], &[realtime.path().to_str().unwrap()], &rt[..]].concat(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let s = summary_of(realtime.path());
    assert_eq!(s["timing"]["mode"], "realtime");
    assert_eq!(s["timing"]["time_scale"], 10.0);
    let achieved = s["timing"]["achieved_time_scale"].as_f64().unwrap();
    assert!(
        (achieved - 10.0).abs() < 0.5,
        "achieved time scale {achieved}"
    );
    assert!(s["timing"]["tick_start_late_us"]["count"].as_u64().unwrap() > 10);
    assert!(s["timing"]["lost_wakeups"].is_u64(), "{s}");
    assert!(
        read(lockstep.path(), "trajectory.csv") == read(realtime.path(), "trajectory.csv"),
        "the realtime run differs from the lockstep one; {}",
        lateness_report(realtime.path())
    );
    assert_eq!(
        deterministic_part(&summary_of(lockstep.path())),
        deterministic_part(&s)
    );
    // timing.csv: a row per tick.
    let timing = read(realtime.path(), "timing.csv");
    let rows: Vec<&str> = timing.lines().skip(1).collect();
    assert_eq!(rows.len() as u64, s["ticks"].as_u64().unwrap() + 1);
    let due: Vec<f64> = rows
        .iter()
        .map(|r| r.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    // Tick 0 warms up off the clock; from tick 1 the ticks are a period apart.
    assert!(due[1] > 1.0, "tick 1 is due after the warm-up: {due:?}");
    assert!(
        due[1..]
            .windows(2)
            .all(|w| (w[1] - w[0] - 100.0).abs() < 1e-6),
        "{due:?}"
    );
}

/// Robot 3 answers in 80 ms from t = 5 s on, where a tick lasts 50 ms.
fn slow_robot(dir: &TempDir, late: &str) -> std::path::PathBuf {
    let path = dir.path().join(format!("slow-{late}.toml"));
    std::fs::write(
        &path,
        format!(
            "robots = 5\nmax_time_s = 40.0\n[dynamics]\nnoise_km = 0.0\n\
             [clock]\nmode = \"realtime\"\ntime_scale = 20.0\nlate = \"{late}\"\n\
             [[robot_delay]]\nid = 3\nfixed_ms = 80.0\nfrom_s = 5.0\n"
        ),
    )
    .unwrap();
    path
}

/// Robot 3's positions by tick, from trajectory.csv.
fn track(dir: &Path, robot: &str) -> Vec<[f64; 3]> {
    read(dir, "trajectory.csv")
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(1) == Some(robot))
        .map(|l| {
            let f: Vec<f64> = l
                .split(',')
                .skip(2)
                .take(3)
                .map(|x| x.parse().unwrap())
                .collect();
            [f[0], f[1], f[2]]
        })
        .collect()
}

#[test]
fn a_robot_slower_than_the_tick_is_late_every_tick_under_either_policy() {
    let _machine = machine_lock();
    let dir = TempDir::new("rtlate");
    for late in ["zero", "hold"] {
        let out_dir = TempDir::new("rtlate");
        let out = run_swarm(
            "rtlate",
            &[
                "run",
                slow_robot(&dir, late).to_str().unwrap(),
                "--json",
                "--out",
                out_dir.path().to_str().unwrap(),
            ],
        );
        assert!(out.status.success(), "{late}: {}", stderr(&out));
        let s = json_of(&out);
        let ticks = s["ticks"].as_u64().unwrap();
        let robots = &s["timing"]["robots"];
        assert_eq!(robots[2]["id"], 3);
        // Every tick from 5 on went without robot 3's command, and every
        // command it sent then came too late to be applied.
        assert_eq!(robots[2]["missed"], ticks - 5, "{late}: {s}");
        let late_commands = robots[2]["late"].as_u64().unwrap();
        assert!(
            late_commands > 0 && late_commands <= ticks - 5,
            "{late}: {s}"
        );
        assert!(
            robots[2]["latency_us"]["p50"].as_u64().unwrap() > 50_000,
            "{late}: its commands take longer than a tick: {s}"
        );
        for index in [0, 1, 3, 4] {
            let robot = &robots[index];
            assert_eq!(robot["missed"], 0, "{late}: robot {}: {s}", robot["id"]);
            assert_eq!(robot["late"], 0, "{late}: robot {}: {s}", robot["id"]);
        }
        assert_eq!(s["timing"]["missed"], ticks - 5);
        assert!(
            s["deaths"].as_array().unwrap().is_empty(),
            "slow, not dead: {s}"
        );
        let p = track(out_dir.path(), "3");
        let step = |k: usize| [0, 1, 2].map(|i| p[k + 1][i] - p[k][i]);
        // trajectory.csv keeps 1e-9 km: differences of its rows agree to 2e-9.
        let close = |a: [f64; 3], b: [f64; 3]| (0..3).all(|i| (a[i] - b[i]).abs() < 1e-8);
        match late {
            // No noise: under `zero` it stays where tick 5 found it.
            "zero" => {
                assert!((5..p.len()).all(|k| close(p[k], p[5])), "{late}: {p:?}");
            }
            // Under `hold` it goes on as its tick-4 command sent it.
            _ => {
                assert!(step(4).iter().any(|d| d.abs() > 1e-6), "it was moving");
                assert!(
                    (5..p.len() - 1).all(|k| close(step(k), step(4))),
                    "{late}: {p:?}"
                );
            }
        }
    }
}

#[test]
fn bad_clock_and_delay_settings_are_refused_before_anything_starts() {
    for (set, needle) in [
        ("clock.time_scale=0", "clock.time_scale = 0"),
        ("clock.time_scale=nan", "clock.time_scale = NaN"),
        ("clock.late=sometimes", "sometimes"),
        ("delay.distribution=gamma", "gamma"),
        ("delay.mean_ms=-5", "delay.mean_ms = -5"),
        ("delay.spike_probability=2", "delay.spike_probability = 2"),
    ] {
        let out = run_swarm("rtbad", &["run", "--set", set]);
        assert_eq!(out.status.code(), Some(2), "{set}: {}", stderr(&out));
        assert!(stderr(&out).contains(needle), "{set}: {}", stderr(&out));
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn a_tick_shorter_than_the_machine_serves_is_warned_about_once_and_run() {
    let _machine = machine_lock();
    let out = run_swarm(
        "rtwarn",
        &[
            "run",
            "--set",
            "robots=4",
            "--set",
            "max_time_s=20",
            "--set",
            "clock.mode=realtime",
            "--set",
            "clock.time_scale=100000",
            "--json",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    assert_eq!(
        err.matches("warning: clock.time_scale = 100000").count(),
        1,
        "{err}"
    );
    let s = json_of(&out);
    assert_eq!(s["timing"]["mode"], "realtime");
}

#[test]
fn kills_deadlines_and_misbehaving_robots_work_on_the_wall_clock_too() {
    let _machine = machine_lock();
    // The scheduled kills of kills.toml, at 25 ticks a second.
    let kills = fixture_path("kills.toml");
    let out = run_swarm(
        "rtkill",
        &[
            "run",
            kills.to_str().unwrap(),
            "--set",
            "clock.mode=realtime",
            "--set",
            "clock.time_scale=25",
            "--json",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let s = json_of(&out);
    let deaths = s["deaths"].as_array().unwrap();
    assert_eq!(deaths.len(), 5, "{s}");
    assert_eq!(
        (deaths[0]["robot"].clone(), deaths[0]["tick"].clone()),
        (3.into(), 5.into())
    );

    // A robot that hangs is destroyed at its deadline, a flooding one is
    // counted, and the run goes on.
    let dir = TempDir::new("rtbad");
    for (agent_name, check) in [("hang-agent", "timeout"), ("flood-agent", "flood")] {
        let path = dir.path().join(format!("{agent_name}.toml"));
        let program = std::path::PathBuf::from(SWARM)
            .parent()
            .unwrap()
            .join("examples")
            .join(agent_name);
        std::fs::write(
            &path,
            format!(
                "robots = 6\nmax_time_s = 60.0\n[clock]\nmode = \"realtime\"\ntime_scale = 25\n\
                 robot_timeout_ms = 300\n[[agent]]\nid = 3\nprogram = {:?}\nargs = [\"--from-tick\", \"4\"]\n",
                program.display().to_string()
            ),
        )
        .unwrap();
        let out = run_swarm("rtbad", &["run", path.to_str().unwrap(), "--json"]);
        assert!(out.status.success(), "{agent_name}: {}", stderr(&out));
        let s = json_of(&out);
        if check == "timeout" {
            assert_eq!(s["deaths"][0]["robot"], 3, "{s}");
            assert_eq!(s["deaths"][0]["cause"], "timeout", "{s}");
            assert_eq!(s["alive"], 5);
        } else {
            assert!(
                s["corrected_commands_by_robot"]["3"]["flood"]
                    .as_u64()
                    .unwrap()
                    > 0,
                "{s}"
            );
            assert!(s["deaths"].as_array().unwrap().is_empty(), "{s}");
        }
    }
}

#[test]
fn a_stopped_orchestrator_stall_is_reported_as_the_emulators_not_the_robots() {
    let _machine = machine_lock();
    let dir = TempDir::new("rtstall");
    let tag = fresh_tag("rtstall");
    // 4 ms ticks, 10 s of them; robots that stay put and answer at once.
    let child = spawn(swarm(
        &tag,
        &[
            "run",
            "--json",
            "--out",
            dir.path().to_str().unwrap(),
            "--set",
            "robots=3",
            "--set",
            "controller.kind=static",
            "--set",
            "clock.mode=realtime",
            "--set",
            "clock.time_scale=250",
            "--set",
            "max_time_s=2500",
        ],
    ));
    robot_pid(&tag, 1);
    std::thread::sleep(std::time::Duration::from_millis(500));
    // Stopped, the orchestrator drains no frames: after 512 of them (about
    // 2 s) the world blocks on its full buffer, and owes ~500 ticks more
    // when it may go on.
    send("STOP", child.id());
    std::thread::sleep(std::time::Duration::from_secs(4));
    send("CONT", child.id());
    let out = wait_with_deadline(child, std::time::Duration::from_secs(60));
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_clean(&tag);
    let timing = &json_of(&out)["timing"];
    let count = |v: &serde_json::Value| v.as_u64().unwrap_or_else(|| panic!("{timing}"));
    let stalled = count(&timing["stalled_ticks"]);
    assert!(stalled >= 100, "the stall is the emulator's: {timing}");
    let stalled_rows = read(dir.path(), "timing.csv")
        .lines()
        .skip(1)
        .filter(|l| l.rsplit(',').next() == Some("1"))
        .count() as u64;
    assert_eq!(stalled_rows, stalled, "timing.csv marks the same ticks");
    // The anchor (robot 1) runs no controller and misses nothing; the two
    // others missed the stalled ticks, which are not charged to them: what
    // they missed on their own (a loaded machine makes a 4 ms tick miss
    // now and then) is far less.
    let all_missed: u64 = read(dir.path(), "timing.csv")
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(4).unwrap().parse::<u64>().unwrap())
        .sum();
    let mut charged = 0;
    for robot in &timing["robots"].as_array().unwrap()[1..] {
        let in_stalls = count(&robot["missed_during_stalls"]);
        assert!(in_stalls >= stalled, "{robot}");
        assert!(
            count(&robot["missed"]) < in_stalls,
            "the robot's own misses are not the stall's: {robot}"
        );
        charged += count(&robot["missed"]) + in_stalls;
    }
    assert_eq!(
        charged, all_missed,
        "every miss is the robot's or the stall's"
    );
    assert_eq!(
        count(&timing["missed_during_stalls"]),
        timing["robots"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| count(&r["missed_during_stalls"]))
            .sum::<u64>()
    );
}
