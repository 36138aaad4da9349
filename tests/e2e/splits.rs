//! Area kills, the repeated cut-vertex adversary and jams, in real runs:
//! real SIGKILLs, and a radar that really stops seeing.

use std::path::Path;

use crate::harness::*;

/// Robot `id`'s radar range at `tick`, from `trajectory.csv`.
fn range_of(dir: &Path, id: u32, tick: u64) -> f64 {
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let prefix = format!("{tick},{id},");
    let line = text
        .lines()
        .find(|l| l.starts_with(&prefix))
        .unwrap_or_else(|| panic!("no row for robot {id} at tick {tick}"));
    line.split(',').nth(5).unwrap().parse().unwrap()
}

/// Robots on the line y = z = 10 km at these x, no noise; `extra` (its
/// top-level keys first) goes before the tables.
fn line_scenario(xs: &[f64], extra: &str) -> String {
    let mut text = format!(
        "robots = {}\n{extra}\n[dynamics]\nnoise_km = 0.0\n[radar]\nnoise_km = 0.0\n",
        xs.len()
    );
    for (i, x) in xs.iter().enumerate() {
        text.push_str(&format!(
            "[[robot]]\nid = {}\nposition_km = [{x}, 10.0, 10.0]\n",
            i + 1
        ));
    }
    text
}

/// `swarm run FILE --out OUT --json`, which must succeed: its summary.
fn run_into(test: &str, file: &Path, out: &Path) -> serde_json::Value {
    let r = run_swarm(
        test,
        &[
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--json",
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    json_of(&r)
}

fn deaths(summary: &serde_json::Value) -> Vec<(u64, u64, String)> {
    summary["deaths"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| {
            (
                d["tick"].as_u64().unwrap(),
                d["robot"].as_u64().unwrap(),
                d["cause"].as_str().unwrap().to_owned(),
            )
        })
        .collect()
}

#[test]
fn an_area_kill_destroys_every_robot_in_its_sphere_at_once() {
    let dir = TempDir::new("area");
    let file = dir.path().join("area.toml");
    let xs = [1.0, 4.0, 7.0, 10.0, 13.0, 16.0, 19.0];
    std::fs::write(
        &file,
        line_scenario(
            &xs,
            "max_time_s = 5.0\n[controller]\nkind = \"R\"\n[[failure]]\nat_s = 2.0\nkill = \"area\"\nradius_km = 3.5\ncenter_km = [10.0, 10.0, 10.0]\n",
        ),
    )
    .unwrap();
    let out = dir.path().join("out");
    let summary = run_into("area", &file, &out);
    let area = |robot| (2, robot, "area".to_owned());
    assert_eq!(deaths(&summary), [area(3), area(4), area(5)]);
    for d in summary["deaths"].as_array().unwrap() {
        assert!(d["how"].as_str().unwrap().contains("SIGKILL"), "{d}");
    }
    let rows = connectivity_rows(&out);
    // One line of 7 until tick 1; at tick 2 the middle is gone: {1, 2} and
    // {6, 7} are left apart.
    assert_eq!(rows[1][..3], [1.0, 7.0, 1.0]);
    assert_eq!(rows[2][..3], [2.0, 4.0, 2.0]);
    assert!(summary["split"].as_bool().unwrap());

    // Centred on a robot drawn from the seed: the same robots for the same
    // seed, and a neighbourhood of one robot (at most three in a row).
    let random = dir.path().join("random.toml");
    let text = std::fs::read_to_string(&file).unwrap().replace(
        "center_km = [10.0, 10.0, 10.0]",
        "center = \"random-robot\"",
    );
    std::fs::write(&random, text).unwrap();
    let runs: Vec<_> = (0..2)
        .map(|_| {
            let r = run_swarm("arearand", &["run", random.to_str().unwrap(), "--json"]);
            assert!(r.status.success(), "{}", stderr(&r));
            deaths(&json_of(&r))
        })
        .collect();
    assert_eq!(runs[0], runs[1]);
    let ids: Vec<u64> = runs[0].iter().map(|d| d.1).collect();
    assert!((1..=3).contains(&ids.len()), "{ids:?}");
    assert!(ids.windows(2).all(|w| w[1] == w[0] + 1), "{ids:?}");
    assert!(runs[0].iter().all(|d| d.0 == 2 && d.2 == "area"));
}

#[test]
fn the_repeated_adversary_destroys_a_cut_vertex_a_tick_until_its_count() {
    let r = run_swarm(
        "adversary",
        &[
            "run",
            "--set",
            "robots=10",
            "--set",
            "workspace.size_km=60",
            "--set",
            "deployment.kind=chain",
            "--set",
            "controller.kind=R",
            "--set",
            "max_time_s=10",
            "--set",
            "failure=[{at_s = 1.0, kill = \"cut-vertex\", repeat = true, count = 3}]",
            "--json",
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let summary = json_of(&r);
    let dead = deaths(&summary);
    assert_eq!(dead.len(), 3, "{dead:?}");
    let ticks: Vec<u64> = dead.iter().map(|d| d.0).collect();
    assert!(
        ticks[0] >= 1 && ticks.windows(2).all(|w| w[0] < w[1]),
        "{ticks:?}"
    );
    for (_, robot, cause) in &dead {
        assert_eq!(cause, "cut-vertex");
        // A chain's ends are never cut vertices.
        assert!((2..=9).contains(robot), "{dead:?}");
    }
    assert!(summary["splits"].as_array().unwrap().len() >= 3);
    assert!(
        summary["no_cut_vertex_ticks"]
            .as_array()
            .unwrap()
            .is_empty()
    );
}

#[test]
fn a_jam_silences_the_robots_inside_and_kills_nobody() {
    // Five robots 4 km apart under [P] with N_min = 2: the inner ones see
    // two neighbours and keep their range, unless they see nobody.
    let xs = [2.0, 6.0, 10.0, 14.0, 18.0];
    let base = "max_time_s = 8.0\n[controller]\nkind = \"P\"\nn_min = 2\nrange_step_km = 0.5\n";
    let jam =
        "[[jam]]\nat_s = 2.0\nuntil_s = 6.0\ncenter_km = [10.0, 10.0, 10.0]\nradius_km = 1.0\n";
    let dir = TempDir::new("jam");
    let run = |name: &str, extra: &str| {
        let file = dir.path().join(format!("{name}.toml"));
        std::fs::write(&file, line_scenario(&xs, &format!("{base}{extra}"))).unwrap();
        let out = dir.path().join(name);
        let summary = run_into("jam", &file, &out);
        (out, summary)
    };
    let (jammed, summary) = run("jammed", jam);
    let (free, free_summary) = run("free", "");

    assert!(deaths(&summary).is_empty());
    let rows = connectivity_rows(&jammed);
    let jammed_by_tick: Vec<f64> = rows.iter().map(|r| r[5]).collect();
    assert_eq!(
        jammed_by_tick[..8],
        [0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0]
    );
    // Robot 3 neither sees nor is seen: the line falls into three pieces.
    for row in &rows[2..6] {
        assert_eq!(row[2], 3.0, "{row:?}");
    }
    assert_eq!(rows[1][2], 1.0);
    assert!(
        connectivity_rows(&free)
            .iter()
            .all(|r| r[2] == 1.0 && r[5] == 0.0)
    );
    let j = &summary["jams"][0];
    assert_eq!(
        (j["tick"].as_u64(), j["until_tick"].as_u64()),
        (Some(2), Some(6))
    );
    assert_eq!(j["robots"], serde_json::json!([3]));
    assert!(free_summary.get("jams").is_none());

    // The radar told robot 3 of nobody for four ticks, so [P] grew its
    // range four times; without the jam it saw its two neighbours.
    assert_eq!(range_of(&jammed, 3, 6) - range_of(&jammed, 3, 2), 4.0 * 0.5);
    assert_eq!(range_of(&free, 3, 6), range_of(&free, 3, 2));
    // Its radar still cost energy, more than without the jam.
    let energy = |s: &serde_json::Value| s["radar_energy"]["3"].as_f64().unwrap();
    assert!(energy(&summary) > energy(&free_summary));
    let after = summary["resilience"]["energy_after_failure"].as_f64();
    assert!(after.is_some_and(|e| e > 0.0), "{after:?}");
    assert!(free_summary["resilience"]["energy_after_failure"].is_null());
}

#[test]
fn bad_area_adversary_and_jam_keys_are_refused_before_anything_starts() {
    let dir = TempDir::new("splitbad");
    let cases = [
        (
            "[[failure]]\nat_s = 5.0\nkill = \"area\"\nradius_km = 2.0\ncenter_km = [10.0, 10.0, 25.0]\n",
            "failure[0].center_km = [10.0, 10.0, 25.0]",
        ),
        (
            "[[failure]]\nat_s = 5.0\nkill = \"area\"\nradius_km = 0.0\ncenter = \"random-robot\"\n",
            "failure[0].radius_km = 0",
        ),
        (
            "[[failure]]\nat_s = 5.0\nkill = \"cut-vertex\"\nrepeat = true\n",
            "failure[0].repeat = true",
        ),
        (
            "[[failure]]\nat_s = 5.0\nkill = \"meteor\"\n",
            "kill = \"meteor\": expected a robot id or one of",
        ),
        (
            "[[jam]]\nat_s = 5.0\nuntil_s = 35.0\ncenter_km = [-1.0, 10.0, 10.0]\nradius_km = 5.0\n",
            "jam[0].center_km = [-1.0, 10.0, 10.0]",
        ),
        (
            "[[jam]]\nat_s = 5.0\nuntil_s = 35.0\ncenter_km = [1.0, 10.0, 10.0]\nradius_km = -5.0\n",
            "jam[0].radius_km = -5",
        ),
    ];
    for (i, (text, needle)) in cases.into_iter().enumerate() {
        let file = dir.path().join(format!("bad{i}.toml"));
        std::fs::write(&file, text).unwrap();
        let out_dir = dir.path().join(format!("out{i}"));
        let r = run_swarm(
            "splitbad",
            &[
                "run",
                file.to_str().unwrap(),
                "--out",
                out_dir.to_str().unwrap(),
            ],
        );
        assert_eq!(r.status.code(), Some(2), "{text}: {}", stderr(&r));
        assert!(
            stderr(&r).contains(needle),
            "{needle:?} not in {}",
            stderr(&r)
        );
        assert!(!out_dir.exists(), "nothing may be written for bad input");
    }
}

#[test]
fn robots_killed_tick_after_tick_are_replaced_as_fresh_processes_would_be() {
    let runs = |dir: &Path, extra: &[&str]| -> Vec<serde_json::Value> {
        let out = command(SWARM)
            .args([
                "campaign",
                fixture_path("adversary-campaign.toml").to_str().unwrap(),
            ])
            .args(["--jobs", "2", "--out"])
            .arg(dir)
            .args(extra)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", stderr(&out));
        assert!(!stderr(&out).contains("[W]"), "{}", stderr(&out));
        std::fs::read_to_string(dir.join("runs.jsonl"))
            .unwrap()
            .lines()
            .map(|l| {
                let r: serde_json::Value = serde_json::from_str(l).unwrap();
                assert_eq!(r["status"], "completed", "{r}");
                deterministic_part(&r)
            })
            .collect()
    };
    let reused = TempDir::new("advpool");
    let fresh = TempDir::new("advfresh");
    let a = runs(reused.path(), &[]);
    assert_eq!(a.len(), 12);
    assert_eq!(a, runs(fresh.path(), &["--fresh-processes"]));
}

#[test]
fn a_recording_shows_the_jam_on_robots_and_its_start_and_end_on_events() {
    use foxglove::messages::{Log, SceneUpdate};
    use prost::Message as _;

    let dir = TempDir::new("jamrec");
    let file = dir.path().join("jam.toml");
    let xs = [2.0, 6.0, 10.0, 14.0, 18.0];
    let jam = "max_time_s = 6.0\n[controller]\nkind = \"R\"\n[[jam]]\nat_s = 2.0\nuntil_s = 4.0\ncenter_km = [10.0, 10.0, 10.0]\nradius_km = 1.0\n";
    std::fs::write(&file, line_scenario(&xs, jam)).unwrap();
    let mcap = dir.path().join("jam.mcap");
    let r = run_swarm(
        "jamrec",
        &[
            "run",
            file.to_str().unwrap(),
            "--record",
            mcap.to_str().unwrap(),
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let bytes = std::fs::read(&mcap).unwrap();
    let mut jam_spheres_by_tick = Vec::new();
    let mut events = Vec::new();
    for m in mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
    {
        let tick = m.log_time / 1_000_000_000;
        match m.channel.topic.as_str() {
            "/robots" => {
                let scene = SceneUpdate::decode(&m.data[..]).unwrap();
                let jams = scene
                    .entities
                    .iter()
                    .find(|e| e.id == "jams")
                    .expect("a jams entity");
                let robots = scene.entities.iter().find(|e| e.id == "robots").unwrap();
                // The jammed robot is drawn grey, the others not.
                let grey = robots
                    .spheres
                    .iter()
                    .filter(|s| s.color.as_ref().is_some_and(|c| c.r == c.g && c.g == c.b))
                    .count();
                jam_spheres_by_tick.push((tick, jams.spheres.len(), grey));
            }
            "/events" => events.push(Log::decode(&m.data[..]).unwrap().message),
            _ => {}
        }
    }
    let expected: Vec<(u64, usize, usize)> = (0..=6)
        .map(|t| {
            if (2..4).contains(&t) {
                (t, 1, 1)
            } else {
                (t, 0, 0)
            }
        })
        .collect();
    assert_eq!(jam_spheres_by_tick, expected);
    assert!(
        events
            .iter()
            .any(|e| e.starts_with("jam 0 starts at tick 2: 1 robots silenced")),
        "{events:?}"
    );
    assert!(
        events.iter().any(|e| e == "jam 0 ends at tick 4"),
        "{events:?}"
    );
}

/// A chain of 10 under [R] hit by all three: an area kill, the adversary
/// and a jam.
const ALL_THREE: &str = "\
robots = 10
max_time_s = 12.0
workspace.size_km = 60.0
[deployment]
kind = \"chain\"
[controller]
kind = \"R\"
[[failure]]
at_s = 2.0
kill = \"area\"
center = \"random-robot\"
radius_km = 3.0
[[failure]]
at_s = 4.0
kill = \"cut-vertex\"
repeat = true
count = 2
[[jam]]
at_s = 1.0
until_s = 6.0
center_km = [30.0, 30.0, 30.0]
radius_km = 5.0
";

#[test]
fn area_kills_adversaries_and_jams_give_the_same_bytes_every_time() {
    let dir = TempDir::new("splitsame");
    let file = dir.path().join("all.toml");
    std::fs::write(&file, ALL_THREE).unwrap();
    let outputs: Vec<(String, String, serde_json::Value)> = (0..2)
        .map(|i| {
            let out = dir.path().join(format!("out{i}"));
            let summary = run_into("splitsame", &file, &out);
            let read = |f: &str| std::fs::read_to_string(out.join(f)).unwrap();
            (
                read("trajectory.csv"),
                read("connectivity.csv"),
                deterministic_part(&summary),
            )
        })
        .collect();
    assert_eq!(outputs[0], outputs[1]);
    let summary = &outputs[0].2;
    let causes: Vec<&str> = summary["deaths"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["cause"].as_str().unwrap())
        .collect();
    assert!(
        causes.contains(&"area") && causes.contains(&"cut-vertex"),
        "{causes:?}"
    );
    assert!(!summary["jams"][0]["robots"].as_array().unwrap().is_empty());
}

#[test]
fn the_same_failures_and_jam_strike_a_realtime_run() {
    let _machine = machine_lock();
    let dir = TempDir::new("splitrt");
    let file = dir.path().join("all.toml");
    std::fs::write(&file, ALL_THREE).unwrap();
    let lockstep = run_swarm("splitrt", &["run", file.to_str().unwrap(), "--json"]);
    let realtime = run_swarm(
        "splitrt",
        &[
            "run",
            file.to_str().unwrap(),
            "--set",
            "clock.mode=realtime",
            "--set",
            "clock.time_scale=20",
            "--json",
        ],
    );
    for r in [&lockstep, &realtime] {
        assert!(r.status.success(), "{}", stderr(r));
    }
    // The world decides at the tick, from the true state, in both modes:
    // the same victims at the same ticks, and the jam over the same ticks
    // (positions may differ by a late command, so only who and when).
    let who = |r: &std::process::Output| {
        let s = json_of(r);
        let deaths: Vec<(u64, String)> = s["deaths"]
            .as_array()
            .unwrap()
            .iter()
            .map(|d| {
                (
                    d["tick"].as_u64().unwrap(),
                    d["cause"].as_str().unwrap().to_owned(),
                )
            })
            .collect();
        (
            deaths,
            s["jams"][0]["tick"].clone(),
            s["jams"][0]["until_tick"].clone(),
        )
    };
    let (dl, jl_from, jl_until) = who(&lockstep);
    let (dr, jr_from, jr_until) = who(&realtime);
    assert_eq!((jl_from, jl_until), (jr_from, jr_until));
    assert_eq!(dl.len(), dr.len(), "{dl:?} / {dr:?}");
    let ticks = |d: &[(u64, String)]| d.iter().map(|(t, c)| (*t, c.clone())).collect::<Vec<_>>();
    assert_eq!(ticks(&dl), ticks(&dr));
}
