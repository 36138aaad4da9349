//! The radio (`[radio]`, MODEL.md "The radio"): messages between robots
//! over the radar emulator as the medium, in real runs of real processes;
//! the consensus task over it.

use std::path::Path;

use crate::harness::{
    TempDir, assert_clean, deterministic_part, fresh_tag, json_of, stderr, swarm,
};

/// Runs the scenario `text` to `dir/NAME` and returns its summary.
fn run(dir: &Path, name: &str, text: &str) -> serde_json::Value {
    let scenario = dir.join(format!("{name}.toml"));
    std::fs::write(&scenario, text).unwrap();
    let out_dir = dir.join(name);
    let tag = fresh_tag("radio");
    let out = swarm(
        &tag,
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
            "--json",
        ],
    )
    .output()
    .unwrap();
    assert!(out.status.success(), "{name}: {}", stderr(&out));
    assert_clean(&tag);
    json_of(&out)
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `agent_values.csv`'s `heard` rows: (tick, robot) → messages heard.
fn heard(dir: &Path) -> std::collections::BTreeMap<(u64, u32), f64> {
    read(&dir.join("agent_values.csv"))
        .lines()
        .skip(1)
        .filter_map(|line| {
            let f: Vec<&str> = line.split(',').collect();
            (f[2] == "heard").then(|| {
                (
                    (f[0].parse().unwrap(), f[1].parse().unwrap()),
                    f[3].parse().unwrap(),
                )
            })
        })
        .collect()
}

/// Six robots 2 km apart on a line, all in one another's radio range.
const LINE: &str = r#"
robots = 6
max_time_s = 20
workspace.size_km = 20.0
dynamics.noise_km = 0.0
[task]
kind = "consensus"
range_km = 15.0
[radio]
"#;

fn placed(n: u32) -> String {
    (1..=n)
        .map(|id| {
            format!(
                "[[robot]]\nid = {id}\nposition_km = [{}.0, 5.0, 5.0]\n",
                2 * id
            )
        })
        .collect()
}

#[test]
fn loss_and_delay_give_the_same_bytes_twice_and_the_loss_is_seen() {
    let dir = TempDir::new("radio-det");
    let text = r#"
robots = 12
max_time_s = 40
[task]
kind = "consensus"
range_km = 12.0
[radio]
loss_probability = 0.3
delay_ticks = 2
position_noise_km = 0.1
"#;
    let a = run(dir.path(), "a", text);
    let b = run(dir.path(), "b", text);
    for file in [
        "radio.csv",
        "task.csv",
        "agent_values.csv",
        "trajectory.csv",
    ] {
        assert_eq!(
            read(&dir.path().join("a").join(file)),
            read(&dir.path().join("b").join(file)),
            "{file}"
        );
    }
    assert_eq!(deterministic_part(&a), deterministic_part(&b));
    let messages = &a["radio"]["messages"];
    let (sent, heard, lost) = (
        messages["sent"].as_u64().unwrap(),
        messages["heard"].as_u64().unwrap(),
        messages["lost"].as_u64().unwrap(),
    );
    // About 30 % of what could be heard is lost.
    let share = lost as f64 / (heard + lost) as f64;
    assert!(
        (0.2..0.4).contains(&share),
        "{lost} lost of {}",
        heard + lost
    );
    assert_eq!(
        sent,
        12 * 40,
        "every robot sends every tick but the final one"
    );
    // Nothing is heard before the delay has passed: sent at 0, heard at 3.
    let rows: Vec<Vec<String>> = read(&dir.path().join("a/radio.csv"))
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect();
    let heard_at = |tick: usize| rows[tick][8].parse::<u32>().unwrap();
    assert_eq!((heard_at(0), heard_at(1), heard_at(2)), (0, 0, 0));
    assert!(heard_at(3) > 0);
}

#[test]
fn a_dead_robots_messages_stop_the_tick_it_dies() {
    let dir = TempDir::new("radio-dead");
    let text = format!("{LINE}{}[[failure]]\nat_s = 5.0\nkill = 3\n", placed(6));
    run(dir.path(), "dead", &text);
    let heard = heard(&dir.path().join("dead"));
    for tick in 1..20u64 {
        for robot in [1, 2, 4, 5, 6] {
            // Each hears the other five until tick 5, the four then.
            let expected = if tick < 5 { 5.0 } else { 4.0 };
            assert_eq!(heard[&(tick, robot)], expected, "robot {robot} at {tick}");
        }
    }
    assert!(
        !heard.contains_key(&(5, 3)),
        "the dead robot decides no more"
    );
}

#[test]
fn a_jam_stops_delivery_exactly_over_its_ticks() {
    let dir = TempDir::new("radio-jam");
    // Robot 6 alone inside the jam, from tick 5 up to tick 10.
    let text = format!(
        "{LINE}{}[[jam]]\nat_s = 5.0\nuntil_s = 10.0\ncenter_km = [12.0, 5.0, 5.0]\nradius_km = 0.5\n",
        placed(6)
    );
    run(dir.path(), "jam", &text);
    let heard = heard(&dir.path().join("jam"));
    for tick in 1..20u64 {
        let jammed = (5..10).contains(&tick);
        assert_eq!(
            heard[&(tick, 6)],
            if jammed { 0.0 } else { 5.0 },
            "tick {tick}"
        );
        for robot in 1..=5 {
            assert_eq!(
                heard[&(tick, robot)],
                if jammed { 4.0 } else { 5.0 },
                "robot {robot} at {tick}"
            );
        }
    }
    let rows = read(&dir.path().join("jam/radio.csv"));
    let silenced: Vec<&str> = rows
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(6).unwrap())
        .collect();
    assert_eq!(silenced[4..11], ["0", "1", "1", "1", "1", "1", "0"]);
}

#[test]
fn a_cut_vertex_kill_splits_the_radio_graph_and_each_side_agrees_on_its_own() {
    let dir = TempDir::new("radio-split");
    let text = r#"
robots = 7
max_time_s = 150
workspace.size_km = 40.0
dynamics.noise_km = 0.0
deployment.kind = "chain"
deployment.spacing_km = 4.5
[task]
kind = "consensus"
range_km = 5.0
epsilon = 0.001
[radio]
[[failure]]
at_s = 2.0
kill = "cut-vertex"
"#;
    let summary = run(dir.path(), "split", text);
    let radio = &summary["radio"];
    assert_eq!(radio["split"], true, "{radio}");
    assert_eq!(radio["splits"][0]["tick"], 2);
    let task = &summary["task"];
    assert_eq!(task["radio_components"], 2, "{task}");
    assert_eq!(task["agreeing_components"], 2, "{task}");
    assert_eq!(task["success_at_end"], false, "the two sides disagree");
    let means: Vec<f64> = task["component_means"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(means.len(), 2);
    assert!((means[0] - means[1]).abs() > 0.001, "{means:?}");
    assert!(task["spread"].as_f64().unwrap() > 0.001);
}

#[test]
fn bad_radio_keys_exit_2_naming_them() {
    let cases = [
        ("radio.loss_probability=1.5", "radio.loss_probability"),
        ("radio.max_bytes=0", "radio.max_bytes"),
        ("radio.max_bytes=\"many\"", "max_bytes"),
        ("radio.range=\"sonar\"", "radio.range"),
        ("radio.delay_ticks=-1", "delay_ticks"),
        ("radio.colour=1", "colour"),
        ("radio.latency.fixed_ms=-3", "radio.latency.fixed_ms"),
        ("radio.latency.how=\"busy\"", "radio.latency.how"),
        ("radio.latency.distribution=\"pareto\"", "distribution"),
        ("radio.latency.sigma=11", "radio.latency.sigma"),
    ];
    for (set, key) in cases {
        let tag = fresh_tag("radio-bad");
        let out = swarm(&tag, &["run", "--set", set]).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{set}: {}", stderr(&out));
        assert!(stderr(&out).contains(key), "{set}: {}", stderr(&out));
        assert_clean(&tag);
    }
    // Consensus talks: without a radio it is refused, naming what is missing.
    let tag = fresh_tag("radio-bad");
    let out = swarm(&tag, &["run", "--set", "task.kind=\"consensus\""])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("[radio]"), "{}", stderr(&out));
}

/// Runs `text` with the Python environment on PATH (its agents import the
/// package).
fn run_with_python(dir: &Path, name: &str, text: &str) -> serde_json::Value {
    let scenario = dir.join(format!("{name}.toml"));
    std::fs::write(&scenario, text).unwrap();
    let out_dir = dir.join(name);
    let tag = fresh_tag("radio-py");
    let args = [
        "run",
        scenario.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--json",
    ];
    let out = crate::python::with_python_on_path(swarm(&tag, &args))
        .output()
        .unwrap();
    assert!(out.status.success(), "{name}: {}", stderr(&out));
    assert_clean(&tag);
    json_of(&out)
}

#[test]
fn python_and_rust_agents_exchange_messages_in_one_run_as_robot_agent_alone() {
    let dir = TempDir::new("radio-mixed");
    let base = r#"
robots = 10
max_time_s = 30
[task]
kind = "consensus"
range_km = 12.0
[radio]
loss_probability = 0.2
delay_ticks = 1
"#;
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/python/consensus.py");
    let mixed = format!(
        "{base}[[agent]]\nrobots = [\"1-5\"]\ncommand = [\"python3\", {:?}]\n",
        script.display().to_string()
    );
    let rust = run(dir.path(), "rust", base);
    let both = run_with_python(dir.path(), "both", &mixed);
    for file in [
        "task.csv",
        "radio.csv",
        "agent_values.csv",
        "trajectory.csv",
    ] {
        assert_eq!(
            read(&dir.path().join("rust").join(file)),
            read(&dir.path().join("both").join(file)),
            "{file}"
        );
    }
    // Python robots heard Rust ones and the other way round.
    let heard = heard(&dir.path().join("both"));
    assert!(heard[&(10, 1)] > 0.0 && heard[&(10, 10)] > 0.0);
    assert_eq!(rust["task"], both["task"]);
}

#[test]
fn a_payload_over_the_limit_is_refused_and_counted_and_a_deaf_robot_slows_nobody() {
    let dir = TempDir::new("radio-rogue");
    let rogue = crate::harness::fixture_path("python/radio_rogue.py");
    let text = format!(
        r#"{LINE}{}
[radio]
max_bytes = 32
[[agent]]
robots = [2]
command = ["python3", {:?}]
"#,
        placed(6),
        rogue.display().to_string()
    )
    .replacen("[radio]\n", "", 1);
    let summary = run_with_python(dir.path(), "rogue", &text);
    let by_robot = &summary["radio"]["by_robot"];
    // 20 ticks: every tick one refused (33 bytes) and one sent.
    assert_eq!(by_robot["2"]["refused"], 20, "{by_robot}");
    assert_eq!(by_robot["2"]["sent"], 20, "{by_robot}");
    assert_eq!(by_robot["1"]["refused"], 0, "{by_robot}");
    // Nobody timed out or died: the rogue never reads its inbox, and the
    // radar never waits for it.
    assert_eq!(summary["alive"], 6, "{summary}");
    let heard = heard(&dir.path().join("rogue"));
    for tick in 1..20u64 {
        for robot in [1, 3, 4, 5, 6] {
            assert_eq!(heard[&(tick, robot)], 5.0, "robot {robot} at {tick}");
        }
    }
}

#[test]
fn the_robots_that_talk_recipe_elects_two_leaders_under_the_jam_and_one_after() {
    let dir = TempDir::new("radio-recipe");
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/radio/talk.toml");
    let out = dir.path().join("talk");
    let tag = fresh_tag("radio-recipe");
    let args = [
        "run",
        example.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--json",
    ];
    let o = crate::python::with_python_on_path(swarm(&tag, &args))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_clean(&tag);
    let summary = json_of(&o);
    assert_eq!(summary["radio"]["split"], true);
    assert_eq!(summary["radio"]["recovered"], true);
    let leaders = |tick: u64| -> std::collections::BTreeSet<String> {
        read(&out.join("agent_values.csv"))
            .lines()
            .filter_map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                (f[0] == tick.to_string() && f[2] == "leader" && !["6", "7"].contains(&f[1]))
                    .then(|| f[3].to_string())
            })
            .collect()
    };
    // Mid-jam (robots 6 and 7 silenced) the two sides know two leaders;
    // at the end everyone knows robot 1.
    assert_eq!(leaders(25).len(), 2, "{:?}", leaders(25));
    assert_eq!(leaders(59).into_iter().collect::<Vec<_>>(), ["1.0"]);
}

#[test]
fn a_rust_agent_on_run_agent_sends_full_messages_and_hears_everyone() {
    let dir = TempDir::new("radio-chatter");
    let chatter = crate::own_agents::example_binary("chatter-agent");
    let text = format!(
        "{LINE}{}[[agent]]\nrobots = [\"1-6\"]\ncommand = [{:?}]\nparams = {{ log = true }}\n",
        placed(6),
        chatter.display().to_string()
    );
    let summary = run(dir.path(), "chatter", &text);
    let heard = heard(&dir.path().join("chatter"));
    for tick in 1..20u64 {
        for robot in 1..=6 {
            assert_eq!(heard[&(tick, robot)], 5.0, "robot {robot} at {tick}");
        }
    }
    assert_eq!(summary["radio"]["messages"]["sent"], 6 * 20);
    assert_eq!(summary["radio"]["messages"]["refused"], 0);
}

#[test]
fn a_latency_delays_messages_by_the_ticks_it_spans_and_repeats_byte_for_byte() {
    let dir = TempDir::new("radio-latency");
    // A tick lasts dt_s / time_scale = 10 ms; every message takes 25 ms and
    // more: at least two whole ticks beyond the next.
    let text = format!(
        "{LINE}{}[clock]\ntime_scale = 100.0\n[radio.latency]\nfixed_ms = 25.0\n\
         distribution = \"exponential\"\nmean_ms = 10.0\n",
        placed(6)
    );
    let a = run(dir.path(), "a", &text);
    run(dir.path(), "b", &text);
    for file in ["radio.csv", "agent_values.csv", "task.csv"] {
        assert_eq!(
            read(&dir.path().join("a").join(file)),
            read(&dir.path().join("b").join(file)),
            "{file}"
        );
    }
    let heard = heard(&dir.path().join("a"));
    for robot in 1..=6 {
        for tick in 0..3 {
            assert_eq!(heard[&(tick, robot)], 0.0, "robot {robot} at {tick}");
        }
    }
    // Without a latency every robot hears its five neighbours every tick;
    // with one, a tick's messages spread over later ticks.
    let ticks: Vec<f64> = (3..20).map(|tick| heard[&(tick, 1)]).collect();
    assert!(ticks.iter().any(|&h| h != 5.0), "{ticks:?}");
    assert!(ticks.iter().all(|&h| h <= 15.0), "{ticks:?}");
    let messages = &a["radio"]["messages"];
    assert_eq!(messages["lost"], 0, "a latency loses nothing");
    assert!(
        messages["heard"].as_u64().unwrap() < 6 * 5 * 19,
        "the last ticks' messages are still in the air at the end: {messages}"
    );
}

#[test]
fn in_realtime_a_message_sent_late_goes_out_a_tick_later_counted_late() {
    let _machine = crate::harness::machine_lock();
    let dir = TempDir::new("radio-late");
    // 50 ms ticks; robot 6 answers 75 ms after its detections, every tick.
    let text = format!(
        "{LINE}{}[clock]\nmode = \"realtime\"\ntime_scale = 20.0\n\
         [[robot_delay]]\nid = 6\nfixed_ms = 75.0\n",
        placed(6)
    );
    let summary = run(dir.path(), "late", &text);
    let by_robot = &summary["radio"]["by_robot"];
    let late_of = |id: &str| by_robot[id]["late"].as_u64().unwrap_or(0);
    assert!(late_of("6") >= 5, "robot 6's messages late: {by_robot}");
    let others: u64 = ["1", "2", "3", "4", "5"].iter().map(|id| late_of(id)).sum();
    assert!(others < late_of("6"), "{by_robot}");
    // Late, its messages still go out, and are heard.
    assert!(by_robot["6"]["sent"].as_u64().unwrap() >= late_of("6"));
    let heard = heard(&dir.path().join("late"));
    assert!(
        (1..20).any(|tick| heard.get(&(tick, 1)) == Some(&5.0)),
        "robot 1 hears robot 6's late messages: {heard:?}"
    );
    let rows = read(&dir.path().join("late/radio.csv"));
    let late_column: u64 = rows
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(11).unwrap().parse::<u64>().unwrap())
        .sum();
    assert_eq!(
        late_column,
        summary["radio"]["messages"]["late"].as_u64().unwrap()
    );
}
