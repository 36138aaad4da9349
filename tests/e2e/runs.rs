//! Whole runs and what they produce.

use crate::harness::*;

#[test]
fn adaptive_range_meets_on_several_seeds() {
    for seed in ["1", "2", "3", "4"] {
        let out = run_swarm(
            "pmeets",
            &["run", "--set", "robots=5", "--seed", seed, "--json"],
        );
        assert!(out.status.success(), "seed {seed}: {}", stderr(&out));
        let s = json_of(&out);
        assert_eq!(s["success"], true, "seed {seed}: {s}");
        assert_eq!(s["robots"], 5);
        assert_eq!(s["alive"], 5);
        assert_eq!(s["controller"], "P");
        assert_eq!(s["seed"].as_u64().unwrap().to_string(), seed);
        let tr = s["rendezvous_time_s"].as_f64().unwrap();
        assert!(tr > 0.0 && tr < 300.0, "{s}");
        assert_eq!(s["ticks"].as_f64().unwrap(), tr);
    }
}

#[test]
fn fixed_range_fails_on_a_split_deployment_and_adaptive_range_meets() {
    let split = fixture_path("split.toml");
    let split = split.to_str().unwrap();
    let r = run_swarm(
        "rsplit",
        &["run", split, "--set", "controller.kind=R", "--json"],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let r = json_of(&r);
    assert_eq!(r["success"], false, "{r}");
    assert!(r["rendezvous_time_s"].is_null());
    assert_eq!(r["ticks"], 120);
    // [R] never changes a range.
    for range in r["final_ranges_km"].as_object().unwrap().values() {
        assert_eq!(range.as_f64(), Some(5.0));
    }

    let p = run_swarm("psplit", &["run", split, "--json"]);
    assert!(p.status.success(), "{}", stderr(&p));
    let p = json_of(&p);
    assert_eq!(p["success"], true, "{p}");
    let grown = p["final_ranges_km"]
        .as_object()
        .unwrap()
        .values()
        .filter(|v| v.as_f64().unwrap() > 5.0)
        .count();
    assert!(grown > 0, "[P] met without growing any range: {p}");
}

#[test]
fn one_seed_gives_identical_outputs() {
    let a = TempDir::new("same");
    let b = TempDir::new("same");
    for dir in [&a, &b] {
        let out = run_swarm(
            "same",
            &["run", "--seed", "7", "--out", dir.path().to_str().unwrap()],
        );
        assert!(out.status.success(), "{}", stderr(&out));
    }
    let read = |d: &TempDir, f: &str| std::fs::read(d.path().join(f)).unwrap();
    assert_eq!(read(&a, "trajectory.csv"), read(&b, "trajectory.csv"));
    let sa: serde_json::Value = serde_json::from_slice(&read(&a, "summary.json")).unwrap();
    let sb: serde_json::Value = serde_json::from_slice(&read(&b, "summary.json")).unwrap();
    assert_eq!(deterministic_part(&sa), deterministic_part(&sb));
    // Byte for byte, once the wall-clock figures are blanked: the two
    // times, and the timing object (the summary's last field).
    let blank = |bytes: Vec<u8>| -> String {
        String::from_utf8(bytes)
            .unwrap()
            .lines()
            .take_while(|l| !l.starts_with("  \"timing\""))
            .filter(|l| !l.contains("\"wall_s\"") && !l.contains("\"startup_s\""))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert!(blank(read(&a, "summary.json")).contains("\"splits\""));
    assert_eq!(
        blank(read(&a, "summary.json")),
        blank(read(&b, "summary.json"))
    );
}

#[test]
fn a_different_seed_gives_a_different_run() {
    let a = json_of(&run_swarm("seeds", &["run", "--seed", "1", "--json"]));
    let b = json_of(&run_swarm("seeds", &["run", "--seed", "2", "--json"]));
    assert_ne!(a["radar_energy"], b["radar_energy"]);
}

#[test]
fn out_dir_holds_the_summary_and_the_whole_trajectory() {
    let dir = TempDir::new("outdir");
    let out = run_swarm(
        "outdir",
        &[
            "run",
            "--set",
            "robots=5",
            "--json",
            "--out",
            dir.path().to_str().unwrap(),
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let printed = json_of(&out);
    let written: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("summary.json")).unwrap()).unwrap();
    assert_eq!(printed, written);
    for key in [
        "success",
        "rendezvous_time_s",
        "ticks",
        "robots",
        "alive",
        "controller",
        "seed",
        "wall_s",
        "final_ranges_km",
        "radar_energy",
    ] {
        assert!(written.get(key).is_some(), "summary lacks {key}: {written}");
    }
    let csv = std::fs::read_to_string(dir.path().join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("tick,robot,x_km,y_km,z_km,range_km,alive")
    );
    let ticks = written["ticks"].as_u64().unwrap();
    assert_eq!(lines.count() as u64, (ticks + 1) * 5);
    // The final ranges in the summary are the last tick's in the CSV.
    let last: Vec<&str> = csv.lines().last().unwrap().split(',').collect();
    assert_eq!(last[0], ticks.to_string());
    assert_eq!(last[1], "5");
    let range: f64 = last[5].parse().unwrap();
    assert_eq!(range, written["final_ranges_km"]["5"].as_f64().unwrap());
}

#[test]
fn two_runs_in_parallel_both_complete_and_agree() {
    let tags = [fresh_tag("par"), fresh_tag("par")];
    let children: Vec<_> = tags
        .iter()
        .map(|tag| {
            spawn(swarm(
                tag,
                &["run", "--set", "robots=8", "--seed", "5", "--json"],
            ))
        })
        .collect();
    let outs: Vec<_> = children
        .into_iter()
        .map(|c| wait_with_deadline(c, std::time::Duration::from_secs(120)))
        .collect();
    for (tag, out) in tags.iter().zip(&outs) {
        assert!(out.status.success(), "{}", stderr(out));
        assert_clean(tag);
    }
    let a = json_of(&outs[0]);
    let b = json_of(&outs[1]);
    assert_eq!(deterministic_part(&a), deterministic_part(&b));
    assert_eq!(a["success"], true, "{a}");
}

#[test]
fn readable_summary_by_default() {
    let out = run_swarm("human", &["run", "--set", "robots=5"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    for word in [
        "success",
        "rendezvous",
        "wall time",
        "final ranges",
        "radar energy",
    ] {
        assert!(text.contains(word), "summary lacks {word:?}: {text}");
    }
}
