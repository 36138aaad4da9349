//! Steering a running run with `swarm control TAG …` (real processes, the
//! run's real control socket): interventions applied at ticks the world
//! chose, recorded, refused when they cannot be done, and written into
//! `--out`'s scenario.toml so that it gives the same run again.

use std::time::{Duration, Instant};

use serde_json::Value;

use crate::harness::{
    Running, TempDir, assert_clean, command, fresh_tag, json_of, machine_lock, spawn, stderr,
    swarm, wait_with_deadline,
};

/// `swarm control TAG WORDS…`: its exit code, stdout and stderr.
fn control(tag: &str, words: &str) -> (i32, String, String) {
    let out = command(env!("CARGO_BIN_EXE_swarm"))
        .arg("control")
        .arg(tag)
        .args(words.split_whitespace())
        .output()
        .expect("swarm control starts");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr(&out),
    )
}

/// Asks until the run's control socket answers (it exists once the run's
/// folder does); the answer must be a success.
fn control_ok(tag: &str, words: &str) -> String {
    let end = Instant::now() + Duration::from_secs(30);
    loop {
        let (code, out, err) = control(tag, words);
        if code == 0 {
            return out;
        }
        assert!(
            err.contains("no running run") && Instant::now() < end,
            "{words}: exit {code}: {err}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// A lockstep run paced by the world (so that a request lands mid-run),
/// its summary on stdout and its files in `out`.
fn start(tag: &str, out: &TempDir, sets: &[&str]) -> Running {
    let mut args = vec![
        "run",
        "--json",
        "--live",
        "0",
        "--live-rate",
        "20",
        "--out",
        out.path().to_str().unwrap(),
    ];
    for set in sets {
        args.extend(["--set", set]);
    }
    spawn(swarm(tag, &args))
}

pub(crate) fn whats(summary: &Value) -> Vec<(u64, String)> {
    summary["interventions"]
        .as_array()
        .unwrap_or_else(|| panic!("no interventions: {summary}"))
        .iter()
        .map(|i| {
            (
                i["tick"].as_u64().unwrap(),
                i["what"].as_str().unwrap().to_string(),
            )
        })
        .collect()
}

/// `swarm run DIR/scenario.toml` gives DIR's trajectory, connectivity and
/// deaths, byte for byte.
pub(crate) fn assert_replays(dir: &TempDir, summary: &Value) {
    let again = TempDir::new("again");
    let tag = fresh_tag("steeragain");
    let scenario = dir.path().join("scenario.toml");
    let out = swarm(
        &tag,
        &[
            "run",
            scenario.to_str().unwrap(),
            "--json",
            "--out",
            again.path().to_str().unwrap(),
        ],
    )
    .output()
    .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let replayed = json_of(&out);
    for file in ["trajectory.csv", "connectivity.csv"] {
        let (a, b) = (
            std::fs::read(dir.path().join(file)).unwrap(),
            std::fs::read(again.path().join(file)).unwrap(),
        );
        assert!(a == b, "{file} differs when scenario.toml is run again");
    }
    assert_eq!(replayed["deaths"], summary["deaths"]);
    assert_eq!(replayed["ticks"], summary["ticks"]);
    assert!(replayed.get("interventions").is_none());
    assert_clean(&tag);
}

#[test]
fn pause_step_a_cut_vertex_kill_a_jam_and_resume_are_recorded_and_replayed() {
    let _machine = machine_lock();
    let dir = TempDir::new("steer");
    let tag = fresh_tag("steer");
    let run = start(&tag, &dir, &["robots=10", "max_time_s=400"]);
    let paused = control_ok(&tag, "pause");
    assert!(paused.starts_with("paused before tick"), "{paused}");
    // Held: nothing moves while paused.
    std::thread::sleep(Duration::from_millis(300));
    let stepped = control_ok(&tag, "step 3");
    assert!(stepped.contains("stepping 3 ticks"), "{stepped}");
    // Three ticks at 20 a second, then held again.
    std::thread::sleep(Duration::from_millis(800));
    let killed = control_ok(&tag, "kill cut-vertex");
    assert!(killed.contains("takes effect at tick"), "{killed}");
    let jammed = control_ok(&tag, "jam 10,10,10 5");
    assert!(jammed.starts_with("jam 1 started at tick"), "{jammed}");
    control_ok(&tag, "resume");
    control_ok(&tag, "rate 0");
    let out = wait_with_deadline(run, Duration::from_secs(60));
    assert!(out.status.success(), "{}", stderr(&out));
    let summary = json_of(&out);
    let steps = whats(&summary);
    let names: Vec<&str> = steps.iter().map(|(_, w)| w.as_str()).collect();
    assert_eq!(
        names,
        [
            "pause",
            "step 3",
            "kill cut-vertex",
            "jam 10,10,10 5",
            "resume",
            "rate 0"
        ]
    );
    // The world decided the ticks: the step from where it held, the rest
    // where the step left it.
    let held = steps[0].0;
    assert_eq!(steps[1].0, held);
    for (tick, what) in &steps[2..5] {
        assert_eq!(*tick, held + 3, "{what}");
    }
    assert!(
        summary["interventions"][0]["by"]
            .as_str()
            .unwrap()
            .starts_with("swarm control (pid")
    );
    assert_eq!(summary["jams"][0]["tick"], held + 3);
    assert_replays(&dir, &summary);
    assert_clean(&tag);
}

#[test]
fn a_stop_every_kind_of_kill_and_an_ended_jam_are_replayed() {
    let _machine = machine_lock();
    let dir = TempDir::new("steerstop");
    let tag = fresh_tag("steerstop");
    let run = start(
        &tag,
        &dir,
        &["robots=20", "max_time_s=400", "controller.kind=static"],
    );
    control_ok(&tag, "jam 5,5,5 8");
    let killed = control_ok(&tag, "kill 3");
    assert!(killed.contains("robot 3 destroyed"), "{killed}");
    control_ok(&tag, "kill area robot 4 2");
    control_ok(&tag, "kill random");
    control_ok(&tag, "kill max-degree");
    control_ok(&tag, "kill area 10,10,10 2");
    control_ok(&tag, "kill area random-robot 1");
    control_ok(&tag, "unjam 1");
    let stopped = control_ok(&tag, "stop");
    assert!(stopped.contains("is the run's last"), "{stopped}");
    let out = wait_with_deadline(run, Duration::from_secs(60));
    assert!(out.status.success(), "{}", stderr(&out));
    let summary = json_of(&out);
    let steps = whats(&summary);
    let stop = steps.last().unwrap();
    assert_eq!(stop.1, "stop");
    assert_eq!(summary["ticks"], stop.0, "the stop's tick is the last");
    assert!(summary["interventions"][2]["center_km"].is_array());
    let deaths = summary["deaths"].as_array().unwrap();
    assert!(
        deaths
            .iter()
            .any(|d| d["robot"] == 3 && d["cause"] == "scheduled")
    );
    let toml = std::fs::read_to_string(dir.path().join("scenario.toml")).unwrap();
    assert!(
        toml.contains("[[jam]]") && toml.contains("kill = 3"),
        "{toml}"
    );
    assert_replays(&dir, &summary);
    assert_clean(&tag);
}

#[test]
fn bad_requests_are_refused_naming_what_is_wrong_and_the_run_goes_on() {
    let _machine = machine_lock();
    let dir = TempDir::new("steerbad");
    let tag = fresh_tag("steerbad");
    let run = start(
        &tag,
        &dir,
        &["robots=6", "max_time_s=400", "controller.kind=static"],
    );
    control_ok(&tag, "kill 2");
    for (words, named) in [
        ("kill 9", "no robot 9: this run's robots are 1 to 6"),
        ("kill 2", "robot 2 is already destroyed"),
        ("jam 30,1,1 2", "outside the workspace"),
        ("step 2", "pause it first"),
        ("unjam 1", "steering has started no jam"),
        ("fly away", "\"fly away\" is not a request"),
        // What the run's replay would refuse, refused before it is done.
        ("kill random 50", "failure[1].count = 50: must be 1..=6"),
        ("jam 10,10,10 5000000", "jam[0].radius_km"),
        ("kill area 10,10,10 2000000", "failure[1].radius_km"),
        ("kill area robot 3 2000000", "failure[1].radius_km"),
    ] {
        let (code, _, err) = control(&tag, words);
        assert_eq!(code, 2, "{words}: {err}");
        assert!(err.contains(named), "{words}: {err}");
    }
    // Held, a jam cannot end at the tick it started: its record would be
    // a jam of no tick.
    control_ok(&tag, "pause");
    control_ok(&tag, "jam 10,10,10 5");
    let (code, _, err) = control(&tag, "unjam 1");
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("would not replay") && err.contains("until_s"),
        "{err}"
    );
    control_ok(&tag, "step 1");
    std::thread::sleep(Duration::from_millis(300));
    control_ok(&tag, "unjam 1");
    let (code, _, err) = control("Bad!", "pause");
    assert_eq!(code, 2, "{err}");
    control_ok(&tag, "stop");
    let out = wait_with_deadline(run, Duration::from_secs(60));
    assert!(out.status.success(), "{}", stderr(&out));
    let summary = json_of(&out);
    let names: Vec<String> = whats(&summary).into_iter().map(|(_, w)| w).collect();
    assert_eq!(
        names,
        [
            "kill 2",
            "pause",
            "jam 10,10,10 5",
            "step 1",
            "unjam 1",
            "stop"
        ],
        "refusals change nothing"
    );
    assert_replays(&dir, &summary);
    // After the end: nobody to ask.
    let (code, _, err) = control(&tag, "kill 1");
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("no running run"), "{err}");
    assert_clean(&tag);
}

#[test]
fn a_realtime_pause_shifts_the_clock_and_is_not_charged_as_misses() {
    let _machine = machine_lock();
    let dir = TempDir::new("steerrt");
    let tag = fresh_tag("steerrt");
    // 100 ms ticks for 60 s of simulated time: 6 s of wall time.
    let run = spawn(swarm(
        &tag,
        &[
            "run",
            "--json",
            "--set",
            "robots=5",
            "--set",
            "max_time_s=60",
            "--set",
            "controller.kind=static",
            "--set",
            "clock.mode=realtime",
            "--set",
            "clock.time_scale=10",
            "--out",
            dir.path().to_str().unwrap(),
        ],
    ));
    control_ok(&tag, "kill 5");
    // On the clock (past the warm-up) before the pause.
    std::thread::sleep(Duration::from_millis(1000));
    control_ok(&tag, "pause");
    let (code, _, err) = control(&tag, "step 1");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("lockstep"), "{err}");
    let jammed = control_ok(&tag, "jam 10,10,10 30");
    assert!(jammed.starts_with("jam 1 started"), "{jammed}");
    std::thread::sleep(Duration::from_millis(1500));
    control_ok(&tag, "resume");
    let out = wait_with_deadline(run, Duration::from_secs(60));
    assert!(out.status.success(), "{}", stderr(&out));
    let summary = json_of(&out);
    let timing = &summary["timing"];
    assert_eq!(timing["pauses"], 1, "{timing}");
    let paused = timing["paused_s"].as_f64().unwrap();
    assert!((1.4..10.0).contains(&paused), "paused {paused} s");
    assert_eq!(timing["missed"], 0, "{timing}");
    assert_eq!(timing["late"], 0, "{timing}");
    // The clock's speed is the run's, without the pause.
    let scale = timing["achieved_time_scale"].as_f64().unwrap();
    assert!((8.0..12.0).contains(&scale), "achieved {scale}");
    assert_eq!(summary["ticks"], 60);
    let names: Vec<String> = whats(&summary).into_iter().map(|(_, w)| w).collect();
    assert_eq!(names, ["kill 5", "pause", "jam 10,10,10 30", "resume"]);
    assert_eq!(summary["deaths"][0]["robot"], 5);
    assert_clean(&tag);
}

#[test]
fn a_steered_jam_silences_the_radio_too_and_is_replayed() {
    let _machine = machine_lock();
    let dir = TempDir::new("steerradio");
    let tag = fresh_tag("steerradio");
    let run = start(
        &tag,
        &dir,
        &[
            "robots=8",
            "max_time_s=400",
            "task.kind=consensus",
            "task.range_km=30",
            "radio.range_km=40",
        ],
    );
    // A jam over the whole workspace, ended a few ticks later.
    std::thread::sleep(Duration::from_millis(300));
    control_ok(&tag, "jam 10,10,10 30");
    std::thread::sleep(Duration::from_millis(300));
    control_ok(&tag, "unjam 1");
    std::thread::sleep(Duration::from_millis(300));
    control_ok(&tag, "stop");
    let out = wait_with_deadline(run, Duration::from_secs(60));
    assert!(out.status.success(), "{}", stderr(&out));
    let summary = json_of(&out);
    let steps = whats(&summary);
    let (jam, unjam) = (steps[0].0, steps[1].0);
    assert!(unjam > jam, "{steps:?}");
    // radio.csv: tick, alive, links, …, silenced (6), sent, heard (8).
    let rows: Vec<Vec<u64>> = std::fs::read_to_string(dir.path().join("radio.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| *i != 5)
                .map(|(_, f)| f.parse().unwrap())
                .collect()
        })
        .collect();
    // (without the largest share: silenced is 5, sent 6, heard 7 here)
    let last = rows.len() as u64 - 1;

    for row in &rows {
        let (tick, silenced, sent, heard) = (row[0], row[5], row[6], row[7]);
        let jammed = (jam..unjam).contains(&tick);
        assert_eq!(silenced, if jammed { 8 } else { 0 }, "tick {tick}: {row:?}");
        // Every robot sends every tick but the last (a jam cuts links, not
        // what a robot asks of its radio), and a message is judged when it
        // arrives: none over the jam's ticks, every one after (the final
        // tick, where no robot decides, has no inbox).
        if tick < last {
            assert_eq!(sent, 8, "tick {tick}: {row:?}");
        }
        let expected = match tick {
            0 => 0,
            t if t == last => 0,
            _ if jammed => 0,
            _ => 8 * 7,
        };
        assert_eq!(heard, expected, "tick {tick}: {row:?}");
    }
    assert_replays(&dir, &summary);
    let replayed = TempDir::new("steerradioagain");
    let again = swarm(
        &fresh_tag("steerradioagain"),
        &[
            "run",
            dir.path().join("scenario.toml").to_str().unwrap(),
            "--out",
            replayed.path().to_str().unwrap(),
        ],
    )
    .output()
    .unwrap();
    assert!(again.status.success(), "{}", stderr(&again));
    assert!(
        std::fs::read(dir.path().join("radio.csv")).unwrap()
            == std::fs::read(replayed.path().join("radio.csv")).unwrap(),
        "radio.csv differs when scenario.toml is run again"
    );
    assert_clean(&tag);
}

/// The control socket of the run tagged `tag`, once it exists.
fn control_socket(tag: &str) -> std::path::PathBuf {
    let roots = swarm_protocol::domain::roots_dir(None);
    let end = Instant::now() + Duration::from_secs(30);
    loop {
        let found = std::fs::read_dir(&roots)
            .into_iter()
            .flatten()
            .flatten()
            .filter(|e| swarm_protocol::domain::has_tag(&e.file_name().to_string_lossy(), tag))
            .map(|e| e.path().join("control.sock"))
            .find(|p| p.exists());
        if let Some(path) = found {
            return path;
        }
        assert!(Instant::now() < end, "no control socket for {tag}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn a_silent_client_delays_no_request_and_an_overlong_line_is_refused() {
    use std::io::{BufRead, Read, Write};
    use std::os::unix::net::UnixStream;
    let _machine = machine_lock();
    let dir = TempDir::new("steersilent");
    let tag = fresh_tag("steersilent");
    let run = start(&tag, &dir, &["robots=4", "max_time_s=400"]);
    let socket = control_socket(&tag);
    // A client that connects, says half a word and nothing more.
    let mut silent = UnixStream::connect(&socket).unwrap();
    silent.write_all(b"pau").unwrap();
    // Asked meanwhile, a request is answered while the silent one still
    // waits for its line (it would be refused 5 s after it connected).
    let paused = control_ok(&tag, "pause");
    assert!(paused.starts_with("paused before tick"), "{paused}");
    silent.set_nonblocking(true).unwrap();
    let mut byte = [0u8; 1];
    match silent.read(&mut byte) {
        Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {}
        other => panic!("the silent client was answered first: {other:?}"),
    }
    drop(silent);
    // A line longer than the bound is refused, read no further.
    let mut long = UnixStream::connect(&socket).unwrap();
    let line = vec![b'x'; 1 << 20];
    let _ = long.write_all(&line);
    let mut answer = String::new();
    std::io::BufReader::new(&long)
        .read_line(&mut answer)
        .unwrap();
    assert!(
        answer.contains("a request is a line of at most 4096 bytes"),
        "{answer}"
    );
    control_ok(&tag, "stop");
    let out = wait_with_deadline(run, Duration::from_secs(60));
    assert!(out.status.success(), "{}", stderr(&out));
    assert_clean(&tag);
}
