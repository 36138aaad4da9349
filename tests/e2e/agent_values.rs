//! An agent's own values (`context.log` in Python, swarm-protocol's
//! `AgentLog` in Rust): in `agent_values.csv`, on the recording's
//! `/agents/ID/values` (read back with the mcap crate alone), in a
//! campaign's `agent-values/` when kept; bad ones dropped and counted.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::harness::*;
use crate::python::{python, with_python_on_path};

/// A Python agent that runs [P] and logs, each tick, its tick, how many
/// robots it sees and the range it sensed with. Robot 4 also logs every
/// kind of bad value: a NaN, a name of 40 bytes, one not UTF-8 (a lone
/// surrogate), a new name each tick (`t0`, `t1`, ...: its 17th name comes
/// at tick 4) and `m0`..`m9` (of which `m9` is the 17th value of the tick,
/// beyond what a sample carries).
const LOGGING_AGENT: &str = r#"
import math
from swarm_agent import controllers, run_agent

def decide(detections, range_km, context):
    context.log("tick", context.tick)
    context.log("seen", len(detections))
    context.log("range", range_km)
    if context.id == 4:
        context.log("nan", math.nan)
        context.log("x" * 40, 1.0)
        context.log("\ud800", 1.0)
        context.log(f"t{context.tick}", 1.0)
        for i in range(10):
            context.log(f"m{i}", i)
    return controllers.p(detections, range_km, context)

run_agent(decide)
"#;

/// 6 robots, robots 2 to 4 the logging agent; with `--out` and `--record`.
fn logged_run(dir: &Path, name: &str) -> (PathBuf, PathBuf, serde_json::Value) {
    let agent = dir.join("logging_agent.py");
    std::fs::write(&agent, LOGGING_AGENT).unwrap();
    let mut text = String::from("robots = 6\nmax_time_s = 60.0\n");
    for id in 2..=4 {
        text += &format!(
            "[[agent]]\nid = {id}\ncommand = [{:?}, \"logging_agent.py\"]\n",
            python().display().to_string()
        );
    }
    let scenario = dir.join("logged.toml");
    std::fs::write(&scenario, text).unwrap();
    let (out, file) = (dir.join(name), dir.join(format!("{name}.mcap")));
    let tag = fresh_tag("values");
    let r = with_python_on_path(swarm(
        &tag,
        &[
            "run",
            scenario.to_str().unwrap(),
            "--json",
            "--out",
            out.to_str().unwrap(),
            "--record",
            file.to_str().unwrap(),
        ],
    ))
    .output()
    .unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    assert_clean(&tag);
    (out, file, json_of(&r))
}

type Row = (u64, u32, String, f64);

fn csv_rows(path: &Path) -> Vec<Row> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("tick,robot,name,value"));
    lines
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (
                c[0].parse().unwrap(),
                c[1].parse().unwrap(),
                c[2].to_string(),
                c[3].parse().unwrap(),
            )
        })
        .collect()
}

/// trajectory.csv's range by (tick, robot).
fn ranges(out: &Path) -> BTreeMap<(u64, u32), f64> {
    std::fs::read_to_string(out.join("trajectory.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            ((c[0] as u64, c[1] as u32), c[5])
        })
        .collect()
}

#[test]
fn python_agents_values_reach_the_csv_and_the_recording_and_bad_ones_are_counted() {
    let dir = TempDir::new("values");
    let (out, file, summary) = logged_run(dir.path(), "out");
    let ticks = summary["ticks"].as_u64().unwrap();
    let rows = csv_rows(&out.join("agent_values.csv"));
    // Every tick but the final one (no detections there), robots 2-4 in
    // order, each robot's values in the order logged: robot 4's first 16
    // names are tick, seen, range, m0..m8 and t0..t3.
    let mut expected_keys = Vec::new();
    for k in 0..ticks {
        for robot in 2..=4u32 {
            let mut names = vec!["tick".to_string(), "seen".into(), "range".into()];
            if robot == 4 {
                if k < 4 {
                    names.push(format!("t{k}"));
                }
                names.extend((0..9).map(|i| format!("m{i}")));
            }
            expected_keys.extend(names.into_iter().map(|n| (k, robot, n)));
        }
    }
    let keys: Vec<(u64, u32, String)> = rows
        .iter()
        .map(|(t, r, n, _)| (*t, *r, n.clone()))
        .collect();
    assert_eq!(keys, expected_keys);
    let ranges = ranges(&out);
    for (tick, robot, name, value) in &rows {
        match name.as_str() {
            "tick" => assert_eq!(*value, *tick as f64),
            "range" => assert_eq!(*value, ranges[&(*tick, *robot)], "the range it sensed with"),
            "seen" => assert!(value.fract() == 0.0 && (0.0..6.0).contains(value)),
            t if t.starts_with('t') => assert_eq!(*value, 1.0),
            m => assert_eq!(*value, m[1..].parse::<f64>().unwrap()),
        }
    }
    // Robot 4's bad values, each tick: the NaN, two bad names, m9 (unsent)
    // and, from tick 4, its new name.
    let dropped = &summary["dropped_agent_values"];
    assert_eq!(dropped.as_object().unwrap().len(), 1, "{dropped}");
    assert_eq!(dropped["4"]["nonfinite"], ticks, "{dropped}");
    assert_eq!(dropped["4"]["bad_name"], 2 * ticks, "{dropped}");
    assert_eq!(dropped["4"]["too_many_names"], 2 * ticks - 4, "{dropped}");
    assert_eq!(dropped["4"]["repeated_name"], 0);

    // The recording, read with the mcap crate alone: a topic per robot
    // that logged, a JSON object a tick at tick·dt, the same values.
    let bytes = std::fs::read(&file).unwrap();
    let mut recorded: Vec<Row> = Vec::new();
    let mut topics = std::collections::BTreeSet::new();
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        let Some(robot) = message
            .channel
            .topic
            .strip_prefix("/agents/")
            .and_then(|t| t.strip_suffix("/values"))
        else {
            continue;
        };
        topics.insert(message.channel.topic.clone());
        assert_eq!(message.channel.message_encoding, "json");
        let tick = message.log_time / 1_000_000_000;
        assert_eq!(message.log_time % 1_000_000_000, 0, "dt = 1 s");
        let object: serde_json::Map<String, serde_json::Value> =
            serde_json::from_slice(&message.data).unwrap();
        for (name, value) in object {
            recorded.push((tick, robot.parse().unwrap(), name, value.as_f64().unwrap()));
        }
    }
    assert_eq!(
        topics.into_iter().collect::<Vec<_>>(),
        ["/agents/2/values", "/agents/3/values", "/agents/4/values"]
    );
    // (JSON objects come back by name here; the file's order is checked by
    // the replay below.)
    let mut sorted = rows.clone();
    sorted.sort_by(|a, b| (a.0, a.1, &a.2).cmp(&(b.0, b.1, &b.2)));
    recorded.sort_by(|a, b| (a.0, a.1, &a.2).cmp(&(b.0, b.1, &b.2)));
    assert_eq!(recorded, sorted);
    let replayed = dir.path().join("replayed.csv");
    let replay = command(SWARM)
        .args(["replay", file.to_str().unwrap(), "--agent-values"])
        .arg(&replayed)
        .output()
        .unwrap();
    assert!(replay.status.success(), "{}", stderr(&replay));
    assert_eq!(
        std::fs::read(&replayed).unwrap(),
        std::fs::read(out.join("agent_values.csv")).unwrap()
    );
}

#[test]
fn a_lockstep_runs_agent_values_are_the_same_bytes_run_after_run() {
    let dir = TempDir::new("valsame");
    let (first, _, a) = logged_run(dir.path(), "first");
    let (second, _, b) = logged_run(dir.path(), "second");
    for file in ["agent_values.csv", "velocity.csv", "trajectory.csv"] {
        assert_eq!(
            std::fs::read(first.join(file)).unwrap(),
            std::fs::read(second.join(file)).unwrap(),
            "{file}"
        );
    }
    assert_eq!(deterministic_part(&a), deterministic_part(&b));
}

fn values_agent() -> PathBuf {
    PathBuf::from(SWARM)
        .parent()
        .unwrap()
        .join("examples/values-agent")
}

/// The raw Rust fixture's values, as `values-agent` logs them each tick
/// from `from`: its kept names and what it drops.
fn fixture_names() -> Vec<String> {
    let mut names = vec!["tick".to_string(), "vx".into()];
    names.extend((0..10).map(|m| format!("m{m}")));
    names
}

#[test]
fn a_raw_rust_agents_bad_values_are_dropped_and_counted_and_the_run_goes_on() {
    let dir = TempDir::new("valraw");
    let scenario = dir.path().join("raw.toml");
    std::fs::write(
        &scenario,
        format!(
            "robots = 5\n[[agent]]\nid = 2\nprogram = {:?}\nargs = [\"--from-tick\", \"3\"]\n",
            values_agent().display().to_string()
        ),
    )
    .unwrap();
    let out = dir.path().join("out");
    let r = run_swarm(
        "valraw",
        &[
            "run",
            scenario.to_str().unwrap(),
            "--json",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let summary = json_of(&r);
    // It runs robot-agent's [P] underneath: the same run as without it.
    let plain = json_of(&run_swarm(
        "valraw",
        &["run", "--set", "robots=5", "--json"],
    ));
    assert_eq!(summary["ticks"], plain["ticks"]);
    assert_eq!(summary["success"], plain["success"]);
    let ticks = summary["ticks"].as_u64().unwrap();
    let logged = ticks - 3;
    let rows = csv_rows(&out.join("agent_values.csv"));
    let expected: Vec<(u64, u32, String)> = (3..ticks)
        .flat_map(|k| fixture_names().into_iter().map(move |n| (k, 2, n)))
        .collect();
    let keys: Vec<(u64, u32, String)> = rows
        .iter()
        .map(|(t, r, n, _)| (*t, *r, n.clone()))
        .collect();
    assert_eq!(keys, expected);
    let dropped = &summary["dropped_agent_values"]["2"];
    // Each tick: the NaN; 40 bytes, not UTF-8, empty; m10..m19 unsent.
    assert_eq!(dropped["nonfinite"], logged, "{dropped}");
    assert_eq!(dropped["bad_name"], 3 * logged, "{dropped}");
    assert_eq!(dropped["too_many_names"], 10 * logged, "{dropped}");
    for other in ["repeated_name", "late", "wrong_tick"] {
        assert_eq!(dropped[other], 0, "{other}: {dropped}");
    }
    // The text summary says so too.
    let text = run_swarm("valraw", &["run", scenario.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&text.stdout);
    assert!(text.contains("agent values"), "{text}");
}

#[test]
fn without_agents_that_log_the_files_are_there_with_their_header_only() {
    let dir = TempDir::new("valnone");
    let out = dir.path().join("out");
    let r = run_swarm(
        "valnone",
        &["run", "--out", out.to_str().unwrap(), "--json"],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    assert_eq!(
        std::fs::read_to_string(out.join("agent_values.csv")).unwrap(),
        "tick,robot,name,value\n"
    );
    assert!(json_of(&r).get("dropped_agent_values").is_none());
}

#[test]
fn a_campaign_keeps_each_runs_agent_values_when_asked_and_a_resume_writes_them_again() {
    let dir = TempDir::new("valcamp");
    let campaign = dir.path().join("values-campaign.toml");
    std::fs::write(
        &campaign,
        format!(
            "name = \"values\"\nruns = 2\nseed = 5\n[base]\nrobots = 5\nmax_time_s = 40.0\n\
             [[base.agent]]\nid = 2\nprogram = {:?}\nargs = [\"--from-tick\", \"0\"]\n\
             [grid]\n\"controller.kind\" = [\"P\", \"R\"]\n",
            values_agent().display().to_string()
        ),
    )
    .unwrap();
    let out = dir.path().join("out");
    let run = |extra: &[&str]| {
        let mut c = command(SWARM);
        c.args([
            "campaign",
            campaign.to_str().unwrap(),
            "--jobs",
            "1",
            "--out",
        ])
        .arg(&out)
        .args(extra);
        let r = c.output().unwrap();
        assert!(r.status.success(), "{}", stderr(&r));
        assert_clean(&crate::campaigns::campaign_tag(&stderr(&r)));
    };
    run(&["--keep-agent-values"]);
    let kept = out.join("agent-values");
    let records: Vec<serde_json::Value> = std::fs::read_to_string(out.join("runs.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(records.len(), 4);
    let mut files = BTreeMap::new();
    for r in &records {
        let name = format!("cell{}-run{}.csv", r["cell_index"], r["run"]);
        let path = kept.join(&name);
        let rows = csv_rows(&path);
        let ticks = r["ticks"].as_u64().unwrap();
        assert_eq!(
            rows.len() as u64,
            ticks * fixture_names().len() as u64,
            "{name}"
        );
        assert_eq!(r["dropped_agent_values"]["2"]["nonfinite"], ticks, "{name}");
        files.insert(name, std::fs::read(&path).unwrap());
    }
    // The last run forgotten (its record and its file): a resume runs it
    // again and keeps its values, the same bytes (lockstep).
    let jsonl = out.join("runs.jsonl");
    let text = std::fs::read_to_string(&jsonl).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    let last = lines.pop().unwrap();
    let last: serde_json::Value = serde_json::from_str(last).unwrap();
    let name = format!("cell{}-run{}.csv", last["cell_index"], last["run"]);
    std::fs::write(&jsonl, lines.join("\n") + "\n").unwrap();
    std::fs::remove_file(kept.join(&name)).unwrap();
    run(&["--keep-agent-values", "--resume"]);
    assert_eq!(std::fs::read(kept.join(&name)).unwrap(), files[&name]);
    let names: Vec<String> = std::fs::read_dir(&kept)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 4, "{names:?}: no temporary left");
}
