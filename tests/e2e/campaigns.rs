//! `swarm campaign`: records, tables, resume after a real SIGKILL, jobs,
//! process reuse, bad input.

use std::path::Path;
use std::time::Duration;

use crate::harness::*;

fn campaign(file: &str, out: &Path, extra: &[&str]) -> std::process::Command {
    let mut c = command(SWARM);
    c.args(["campaign", fixture_path(file).to_str().unwrap(), "--out"])
        .arg(out)
        .args(extra);
    c
}

fn lines(path: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// table.csv without the m(Tc) columns, the only ones that measure the
/// machine rather than the runs.
fn table_without_wall_time(dir: &Path) -> String {
    let csv = std::fs::read_to_string(dir.join("table.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let keep: Vec<usize> = (0..header.len())
        .filter(|i| !header[*i].starts_with("tc_") && header[*i] != "paper_tc")
        .collect();
    csv.lines()
        .map(|l| {
            let cols: Vec<&str> = l.split(',').collect();
            keep.iter().map(|i| cols[*i]).collect::<Vec<_>>().join(",")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn a_small_campaign_records_every_run_and_tabulates_p_meeting_and_r_not() {
    let out = TempDir::new("camp");
    let result = campaign("split-campaign.toml", out.path(), &["--jobs", "1"])
        .output()
        .unwrap();
    assert!(result.status.success(), "{}", stderr(&result));
    assert_clean(&campaign_tag(&stderr(&result)));
    let records = lines(&out.path().join("runs.jsonl"));
    assert_eq!(records.len(), 6);
    for r in &records {
        assert_eq!(r["status"], "completed", "{r}");
        let p = r["cell"]["controller.kind"] == "P";
        assert_eq!(r["success"], p, "{r}");
        assert_eq!(r["controller"], r["cell"]["controller.kind"]);
        for key in [
            "ticks",
            "robots",
            "seed",
            "run",
            "radar_energy",
            "final_ranges_km",
        ] {
            assert!(r.get(key).is_some(), "record lacks {key}: {r}");
        }
    }
    // Common random numbers: run j has the same seed in every cell.
    for j in 0..3 {
        let seeds: Vec<_> = records
            .iter()
            .filter(|r| r["run"] == j)
            .map(|r| r["seed"].clone())
            .collect();
        assert_eq!(seeds.len(), 2);
        assert_eq!(seeds[0], seeds[1]);
    }
    let csv = std::fs::read_to_string(out.path().join("table.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 2, "{csv}");
    let md = std::fs::read_to_string(out.path().join("table.md")).unwrap();
    assert!(md.contains("| P |") && md.contains("| R |"), "{md}");
    assert!(out.path().join("campaign.toml").exists());
    // m(S) is 1 for [P] and 0 for [R].
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "success").unwrap();
    let success: Vec<f64> = rows
        .iter()
        .map(|r| r.split(',').nth(col).unwrap().parse().unwrap())
        .collect();
    assert_eq!(success, vec![1.0, 0.0]);
}

#[test]
fn a_reused_process_gives_the_same_run_as_a_fresh_one() {
    let out = TempDir::new("reuse");
    let result = campaign("split-campaign.toml", out.path(), &["--jobs", "1"])
        .output()
        .unwrap();
    assert!(result.status.success(), "{}", stderr(&result));
    // With one job, every run after the first of a cell ran in processes
    // that had already served another run.
    for r in lines(&out.path().join("runs.jsonl"))
        .iter()
        .filter(|r| r["run"] != 0)
    {
        let kind = r["cell"]["controller.kind"].as_str().unwrap();
        let seed = r["seed"].to_string();
        let fresh = run_swarm(
            "reuse",
            &[
                "run",
                fixture_path("split.toml").to_str().unwrap(),
                "--set",
                &format!("controller.kind={kind}"),
                "--seed",
                &seed,
                "--json",
            ],
        );
        assert!(fresh.status.success(), "{}", stderr(&fresh));
        let mut reused = r.clone();
        for key in ["cell", "cell_index", "run", "status"] {
            reused.as_object_mut().unwrap().remove(key);
        }
        assert_eq!(
            deterministic_part(&reused),
            deterministic_part(&json_of(&fresh))
        );
    }
}

#[test]
fn a_pool_whose_robots_were_killed_serves_on_with_new_ones_as_fresh_processes_would() {
    // Every run kills robots; with one job the pool replaces only those.
    let reused = TempDir::new("respawn");
    let result = campaign("kills-campaign.toml", reused.path(), &["--jobs", "1"])
        .output()
        .unwrap();
    assert!(result.status.success(), "{}", stderr(&result));
    let fresh = TempDir::new("respawnf");
    let result = campaign(
        "kills-campaign.toml",
        fresh.path(),
        &["--jobs", "1", "--fresh-processes"],
    )
    .output()
    .unwrap();
    assert!(result.status.success(), "{}", stderr(&result));
    let records = |dir: &Path| -> Vec<serde_json::Value> {
        lines(&dir.join("runs.jsonl"))
            .iter()
            .map(|r| {
                assert_eq!(r["status"], "completed", "{r}");
                let deaths = r["deaths"].as_array().map_or(0, Vec::len);
                assert!(deaths >= 4, "every run loses robots: {r}");
                deterministic_part(r)
            })
            .collect()
    };
    assert_eq!(records(reused.path()), records(fresh.path()));
    assert_eq!(
        table_without_wall_time(reused.path()),
        table_without_wall_time(fresh.path())
    );
}

#[test]
fn two_jobs_give_the_same_tables_as_one() {
    let one = TempDir::new("jobs");
    let two = TempDir::new("jobs");
    for (dir, jobs) in [(&one, "1"), (&two, "2")] {
        let r = campaign("split-campaign.toml", dir.path(), &["--jobs", jobs])
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", stderr(&r));
    }
    assert_eq!(
        table_without_wall_time(one.path()),
        table_without_wall_time(two.path())
    );
}

#[test]
fn a_sigkilled_campaign_resumes_to_the_tables_of_an_uninterrupted_one() {
    let whole = TempDir::new("resume");
    let r = campaign("two-n-campaign.toml", whole.path(), &["--jobs", "2"])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", stderr(&r));

    let cut = TempDir::new("resume");
    let child = spawn(campaign(
        "two-n-campaign.toml",
        cut.path(),
        &["--jobs", "2"],
    ));
    let jsonl = cut.path().join("runs.jsonl");
    let recorded = wait_for(Duration::from_secs(60), || {
        let n = lines_count(&jsonl);
        if n >= 10 { Ok(n) } else { Err(n) }
    });
    send("KILL", child.id());
    let _ = wait_with_deadline(child, Duration::from_secs(10));
    let recorded = recorded.expect("the campaign recorded runs");
    let before = lines_count(&jsonl);
    assert!(
        before >= recorded && before < 48,
        "killed too late to test a resume: {before} runs"
    );

    let r = campaign(
        "two-n-campaign.toml",
        cut.path(),
        &["--jobs", "2", "--resume"],
    )
    .output()
    .unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    let records = lines(&jsonl);
    assert_eq!(records.len(), 48, "every run once");
    let mut keys: Vec<(u64, u64)> = records
        .iter()
        .map(|r| {
            (
                r["cell_index"].as_u64().unwrap(),
                r["run"].as_u64().unwrap(),
            )
        })
        .collect();
    keys.sort();
    keys.dedup();
    assert_eq!(keys.len(), 48, "no run recorded twice");
    assert_eq!(
        table_without_wall_time(whole.path()),
        table_without_wall_time(cut.path())
    );
    // Nothing of the dead campaign's processes or domains is left.
    assert_clean(&campaign_tag(&stderr(&r)));
}

/// The domain tag a campaign announces on stderr.
fn campaign_tag(stderr: &str) -> String {
    let at = stderr
        .find("domain tag ")
        .expect("the campaign names its domain tag");
    stderr[at + "domain tag ".len()..]
        .split(|c: char| !c.is_ascii_alphanumeric() && c != '_')
        .next()
        .unwrap()
        .to_string()
}

fn lines_count(path: &Path) -> usize {
    std::fs::read_to_string(path).map_or(0, |t| t.lines().count())
}

#[test]
fn bad_campaigns_are_refused_with_exit_2() {
    let dir = TempDir::new("badcamp");
    let cases = [
        ("[grid]\nrobotz = [3]\n", "robotz"),
        ("[grid]\nrobots = []\n", "robots"),
        ("[grid]\nrobots = [\"ten\"]\n", "robots"),
        ("runs = 0\n", "runs"),
        ("nonsense = 1\n", "nonsense"),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let file = dir.path().join(format!("c{i}.toml"));
        std::fs::write(&file, text).unwrap();
        let out = dir.path().join(format!("out{i}"));
        let r = command(SWARM)
            .args([
                "campaign",
                file.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        assert_eq!(r.status.code(), Some(2), "{text:?}: {}", stderr(&r));
        assert!(stderr(&r).contains(needle), "{text:?}: {}", stderr(&r));
        assert!(!out.join("runs.jsonl").exists());
    }
    // An output folder that cannot be written.
    let r = command(SWARM)
        .args([
            "campaign",
            fixture_path("split-campaign.toml").to_str().unwrap(),
            "--out",
            "/proc/swarm-campaign-here",
        ])
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(
        stderr(&r).contains("/proc/swarm-campaign-here"),
        "{}",
        stderr(&r)
    );
    // --resume against a folder of another campaign.
    let other = TempDir::new("badcamp");
    let r = campaign("split-campaign.toml", other.path(), &["--runs", "1"])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    let r = campaign("two-n-campaign.toml", other.path(), &["--resume"])
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("different campaign"), "{}", stderr(&r));
}

#[test]
fn a_run_whose_radar_dies_is_recorded_as_failed_and_the_campaign_goes_on() {
    let out = TempDir::new("death");
    let child = spawn(campaign(
        "two-n-campaign.toml",
        out.path(),
        &["--jobs", "1"],
    ));
    let victim = wait_for(Duration::from_secs(30), || {
        children_of(child.id())
            .into_iter()
            .find(|(_, c)| c.starts_with("radar-emulator "))
            .map(|(p, _)| p)
            .ok_or(())
    })
    .expect("a radar of the campaign appeared");
    send("KILL", victim);
    let result = wait_with_deadline(child, Duration::from_secs(120));
    assert!(result.status.success(), "{}", stderr(&result));
    let records = lines(&out.path().join("runs.jsonl"));
    assert_eq!(records.len(), 48, "every run recorded once");
    let failed: Vec<_> = records.iter().filter(|r| r["status"] == "failed").collect();
    assert_eq!(
        failed.len(),
        1,
        "exactly the run that lost its radar: {failed:?}"
    );
    let reason = failed[0]["reason"].as_str().unwrap();
    assert!(
        reason.contains("radar-emulator") && reason.contains("SIGKILL"),
        "{reason}"
    );
    let csv = std::fs::read_to_string(out.path().join("table.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "failed").unwrap();
    let total_failed: u32 = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(col).unwrap().parse::<u32>().unwrap())
        .sum();
    assert_eq!(total_failed, 1);
    assert_clean(&campaign_tag(&stderr(&result)));
}

#[test]
fn two_campaigns_into_one_fresh_folder_cannot_both_run() {
    for _ in 0..3 {
        let out = TempDir::new("twice");
        let dir = out.path().join("fresh");
        let both: Vec<Running> = (0..2)
            .map(|_| spawn(campaign("split-campaign.toml", &dir, &["--jobs", "1"])))
            .collect();
        let results: Vec<_> = both
            .into_iter()
            .map(|c| wait_with_deadline(c, Duration::from_secs(120)))
            .collect();
        let codes: Vec<Option<i32>> = results.iter().map(|r| r.status.code()).collect();
        let recorded = lines(&dir.join("runs.jsonl")).len();
        let all = format!(
            "{codes:?}, {recorded} runs recorded:\n{}\n---\n{}",
            stderr(&results[0]),
            stderr(&results[1])
        );
        let mut sorted = codes.clone();
        sorted.sort();
        assert_eq!(sorted, [Some(0), Some(2)], "exactly one runs: {all}");
        let loser = codes.iter().position(|c| *c == Some(2)).unwrap();
        // Refused for the lock if the two overlapped, for the finished
        // campaign if the second started late: a refusal either way.
        let err = stderr(&results[loser]);
        assert!(
            err.contains("in use by another campaign") || err.contains("already holds a campaign"),
            "{all}"
        );
        assert_eq!(recorded, 6, "one campaign's runs: {all}");
        assert_clean(&campaign_tag(&stderr(&results[1 - loser])));
    }
}

#[test]
fn a_campaign_into_a_folder_in_use_is_refused_naming_the_holder() {
    let out = TempDir::new("inuse");
    let first = spawn(campaign(
        "two-n-campaign.toml",
        out.path(),
        &["--jobs", "1"],
    ));
    // It holds the folder once its lock names it.
    let lock = out.path().join(".lock");
    let held = wait_for(Duration::from_secs(30), || {
        let pid = std::fs::read_to_string(&lock).unwrap_or_default();
        (pid.trim() == first.id().to_string())
            .then_some(())
            .ok_or(pid)
    });
    assert!(held.is_ok(), "{held:?}");
    let second = campaign("two-n-campaign.toml", out.path(), &["--jobs", "1"])
        .output()
        .unwrap();
    assert_eq!(second.status.code(), Some(2), "{}", stderr(&second));
    let err = stderr(&second);
    assert!(
        err.contains("in use by another campaign") && err.contains(&format!("pid {}", first.id())),
        "{err}"
    );
    // A resume is refused alike while the first still runs.
    let resume = campaign(
        "two-n-campaign.toml",
        out.path(),
        &["--jobs", "1", "--resume"],
    )
    .output()
    .unwrap();
    assert_eq!(resume.status.code(), Some(2), "{}", stderr(&resume));
    assert!(
        stderr(&resume).contains("in use by another campaign"),
        "{}",
        stderr(&resume)
    );
    let first = wait_with_deadline(first, Duration::from_secs(300));
    assert!(first.status.success(), "{}", stderr(&first));
    assert_eq!(lines(&out.path().join("runs.jsonl")).len(), 48);
    assert_clean(&campaign_tag(&stderr(&first)));
}
