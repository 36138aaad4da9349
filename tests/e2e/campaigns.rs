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
pub(crate) fn table_without_wall_time(dir: &Path) -> String {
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
    // iceoryx2 warns of ports left to dead nodes or outliving the domain.
    assert!(!stderr(&result).contains("[W]"), "{}", stderr(&result));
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
pub fn campaign_tag(stderr: &str) -> String {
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
    // The same file with another J: the key and both values are named, and
    // the command it gives resumes what the folder holds.
    let r = campaign("split-campaign.toml", other.path(), &["--resume"])
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    let recorded = other.path().join("campaign.toml");
    let named = format!(
        "runs = 1 in {}, 3 in {}",
        recorded.display(),
        fixture_path("split-campaign.toml").display()
    );
    assert!(
        stderr(&r).contains(&named),
        "lacks {named:?}: {}",
        stderr(&r)
    );
    let given = stderr(&r)
        .split_once("to resume the campaign it holds: ")
        .map(|(_, command)| command.trim().to_owned())
        .unwrap_or_else(|| panic!("no command to resume: {}", stderr(&r)));
    assert_eq!(
        given,
        format!(
            "swarm campaign {} --out {} --resume",
            recorded.display(),
            other.path().display()
        )
    );
    let words: Vec<&str> = given.split(' ').collect();
    let r = command(SWARM).args(&words[1..]).output().unwrap();
    assert!(r.status.success(), "{given}: {}", stderr(&r));
    assert!(
        String::from_utf8_lossy(&r.stdout).contains("J = 1 runs per cell"),
        "{}",
        String::from_utf8_lossy(&r.stdout)
    );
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
    // Its tables are written, and a scheduler sees that a run failed
    // outside the robots: exit 3, how many, why, and how to run it again.
    let err = stderr(&result);
    assert_eq!(result.status.code(), Some(3), "{err}");
    assert!(
        err.contains("1 run failed: 1 outside the robots (the first: ")
            && err.contains("run them again with: swarm campaign ")
            && err.contains("--jobs 1 --out ")
            && err.contains("--resume"),
        "{err}"
    );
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
    // Outside the robots: a resume would run it again.
    assert_eq!(failed[0]["fault"], "infrastructure", "{:?}", failed[0]);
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

/// runs.jsonl's records in file order, each without the fields that
/// measure the machine rather than the run (`wall_s`, `startup_s`,
/// `timing`), as one line of JSON with sorted keys.
fn records_without_wall_time(dir: &Path) -> Vec<String> {
    lines(&dir.join("runs.jsonl"))
        .iter()
        .map(|r| serde_json::to_string(&deterministic_part(r)).unwrap())
        .collect()
}

/// table.md without its m(Tc) column, the only one that measures the
/// machine.
fn markdown_without_wall_time(dir: &Path) -> String {
    let md = std::fs::read_to_string(dir.join("table.md")).unwrap();
    let header = md.lines().find(|l| l.starts_with('|')).unwrap();
    let cells = |l: &str| -> Vec<String> {
        let inner = l.strip_prefix("| ").and_then(|l| l.strip_suffix(" |"));
        inner.unwrap().split(" | ").map(str::to_owned).collect()
    };
    let tc = cells(header)
        .iter()
        .position(|c| c == "m(Tc) s")
        .expect("an m(Tc) column");
    md.lines()
        .map(|l| {
            if l.starts_with('|') {
                let mut cols = cells(l);
                cols.remove(tc);
                format!("| {} |", cols.join(" | "))
            } else {
                l.to_owned()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// (cell, run) of each record of runs.jsonl, in file order.
fn run_keys(dir: &Path) -> Vec<(u64, u64)> {
    lines(&dir.join("runs.jsonl"))
        .iter()
        .map(|r| {
            (
                r["cell_index"].as_u64().unwrap(),
                r["run"].as_u64().unwrap(),
            )
        })
        .collect()
}

fn file_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

fn merge(out: &Path, dirs: &[&Path], extra: &[&str]) -> std::process::Output {
    command(SWARM)
        .args(["campaign", "merge"])
        .arg(out)
        .args(dirs)
        .args(extra)
        .output()
        .unwrap()
}

/// A copy of a campaign folder's files.
fn copy_folder(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for name in file_names(from) {
        if from.join(&name).is_file() {
            std::fs::copy(from.join(&name), to.join(&name)).unwrap();
        }
    }
}

#[test]
fn a_campaign_run_as_three_shards_and_merged_equals_the_whole_campaign() {
    let root = TempDir::new("shards");
    let whole = root.path().join("whole");
    let r = campaign(
        "shard-campaign.toml",
        &whole,
        &["--jobs", "2", "--record-cells", "0"],
    )
    .output()
    .unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    // In table order once finished, whatever order two jobs finished in.
    let all: Vec<(u64, u64)> = (0..4).flat_map(|c| (0..4).map(move |j| (c, j))).collect();
    assert_eq!(run_keys(&whole), all);

    let shards: Vec<_> = (1..=3)
        .map(|i| root.path().join(format!("shard{i}")))
        .collect();
    for (i, dir) in (1..).zip(&shards) {
        let shard = format!("{i}/3");
        let jobs = if i == 2 { "2" } else { "1" };
        let r = campaign(
            "shard-campaign.toml",
            dir,
            &["--shard", &shard, "--jobs", jobs, "--record-cells", "0"],
        )
        .output()
        .unwrap();
        assert!(r.status.success(), "{shard}: {}", stderr(&r));
        assert_clean(&campaign_tag(&stderr(&r)));
        // Run j of cell c is at p = 4c + j of the run list: shard p mod 3 + 1's.
        let keys = run_keys(dir);
        let mine: Vec<(u64, u64)> = all
            .iter()
            .copied()
            .filter(|(c, j)| (4 * c + j) % 3 == i - 1)
            .collect();
        assert_eq!(keys, mine, "shard {shard}");
        let md = std::fs::read_to_string(dir.join("table.md")).unwrap();
        assert!(
            md.contains(&format!("Shard {shard}: this table counts this shard's")),
            "{md}"
        );
    }
    assert_eq!(
        shards.iter().map(|d| run_keys(d).len()).collect::<Vec<_>>(),
        [6, 5, 5]
    );

    // Shard 2 killed after two runs (its records as a SIGKILL leaves
    // them) resumes its own three runs and no other.
    let jsonl = shards[1].join("runs.jsonl");
    let text = std::fs::read_to_string(&jsonl).unwrap();
    let kept: String = text.split_inclusive('\n').take(2).collect();
    std::fs::write(&jsonl, kept).unwrap();
    let r = campaign(
        "shard-campaign.toml",
        &shards[1],
        &["--shard", "2/3", "--resume", "--jobs", "2"],
    )
    .output()
    .unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(
        stderr(&r).contains("2 recorded, 3 to run"),
        "{}",
        stderr(&r)
    );
    assert_eq!(
        run_keys(&shards[1]),
        [(0, 1), (1, 0), (1, 3), (2, 2), (3, 1)]
    );

    // Merged, the shards given in any order, they are the whole campaign:
    // byte for byte but the wall-clock time.
    let merged = root.path().join("merged");
    let dirs: Vec<&Path> = shards.iter().rev().map(|d| d.as_path()).collect();
    let r = merge(&merged, &dirs, &[]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(
        stderr(&r).contains("shards 1/3, 2/3, 3/3 of shards (16 runs)"),
        "{}",
        stderr(&r)
    );
    assert_eq!(
        String::from_utf8_lossy(&r.stdout),
        std::fs::read_to_string(merged.join("table.md")).unwrap()
    );
    assert_eq!(
        std::fs::read(merged.join("campaign.toml")).unwrap(),
        std::fs::read(whole.join("campaign.toml")).unwrap()
    );
    assert_eq!(run_keys(&merged), all);
    assert_eq!(
        records_without_wall_time(&merged),
        records_without_wall_time(&whole)
    );
    assert_eq!(
        table_without_wall_time(&merged),
        table_without_wall_time(&whole)
    );
    assert_eq!(
        markdown_without_wall_time(&merged),
        markdown_without_wall_time(&whole)
    );
    // The wall-clock columns are there, only their values differ.
    assert!(
        std::fs::read_to_string(merged.join("table.csv"))
            .unwrap()
            .contains(",tc_mean,")
    );
    assert_eq!(
        file_names(&merged.join("recordings")),
        file_names(&whole.join("recordings"))
    );
    assert_eq!(file_names(&merged.join("recordings")).len(), 4);
    assert_eq!(
        file_names(&merged),
        [
            "campaign.toml",
            "recordings",
            "runs.jsonl",
            "table.csv",
            "table.md"
        ]
    );
}

#[test]
fn merges_of_other_campaigns_overlapping_missing_or_unfinished_shards_are_refused() {
    let root = TempDir::new("merges");
    let at = |name: &str| root.path().join(name);
    // Shards 1/2 and 2/2 of a campaign of two runs, and shard 2/2 of the
    // same file with J = 2, another campaign.
    for (dir, runs, shard) in [
        ("a1", "1", "1/2"),
        ("a2", "1", "2/2"),
        ("other", "2", "2/2"),
    ] {
        let r = campaign(
            "split-campaign.toml",
            &at(dir),
            &["--runs", runs, "--shard", shard, "--jobs", "1"],
        )
        .output()
        .unwrap();
        assert!(r.status.success(), "{dir}: {}", stderr(&r));
    }
    let (a1, a2) = (at("a1"), at("a2"));
    let a1_records = std::fs::read_to_string(a1.join("runs.jsonl")).unwrap();
    let refused = |out: &Path, dirs: &[&Path], needles: &[&str]| {
        let r = merge(out, dirs, &[]);
        assert_eq!(r.status.code(), Some(2), "{dirs:?}: {}", stderr(&r));
        for needle in needles {
            assert!(
                stderr(&r).contains(needle),
                "{dirs:?}: lacks {needle:?}: {}",
                stderr(&r)
            );
        }
        assert!(!out.exists(), "{dirs:?}: {} was written", out.display());
    };
    let out = at("out");
    let show = |p: &Path| p.display().to_string();

    refused(
        &out,
        &[&a1, &at("other")],
        &[
            &show(&at("other")),
            "different campaign",
            &format!("runs = 1 in {}, 2 in {}", show(&a1), show(&at("other"))),
        ],
    );
    // The same shard twice, or a run claimed by two shards.
    copy_folder(&a1, &at("a1copy"));
    refused(
        &out,
        &[&a1, &at("a1copy"), &a2],
        &[&show(&at("a1copy")), "shard 1/2, and so is"],
    );
    copy_folder(&a2, &at("a2more"));
    let a2_records = std::fs::read_to_string(a2.join("runs.jsonl")).unwrap();
    std::fs::write(
        at("a2more").join("runs.jsonl"),
        format!("{a2_records}{a1_records}"),
    )
    .unwrap();
    refused(
        &out,
        &[&a1, &at("a2more")],
        &[
            &show(&at("a2more")),
            "cell 0 run 0",
            "shard 1/2's, not shard 2/2's",
        ],
    );
    // Another K.
    let r = campaign(
        "split-campaign.toml",
        &at("k3"),
        &["--runs", "1", "--shard", "2/3"],
    )
    .output()
    .unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    refused(
        &out,
        &[&a1, &at("k3")],
        &[&show(&at("k3")), "shard 2/3", "one K"],
    );
    // Not a campaign's folder, a whole campaign.
    std::fs::create_dir(at("empty")).unwrap();
    refused(
        &out,
        &[&a1, &at("empty")],
        &[&show(&at("empty")), "not a campaign folder"],
    );
    // An interrupted shard: its run not recorded yet.
    copy_folder(&a2, &at("a2cut"));
    std::fs::write(at("a2cut").join("runs.jsonl"), "").unwrap();
    refused(
        &out,
        &[&a1, &at("a2cut")],
        &[
            &show(&at("a2cut")),
            "unfinished",
            "0 of its 1 runs",
            "--shard 2/2",
            "--resume",
        ],
    );
    // A missing shard.
    refused(
        &out,
        &[&a1],
        &["shard 2/2 of campaign split missing", "--partial"],
    );
    // Into a folder that holds a campaign: refused, and it is unchanged.
    let before: Vec<Vec<u8>> = file_names(&a1)
        .iter()
        .map(|n| std::fs::read(a1.join(n)).unwrap())
        .collect();
    let r = merge(&a1, &[&a1, &a2], &[]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(
        stderr(&r).contains("already holds a campaign"),
        "{}",
        stderr(&r)
    );
    let after: Vec<Vec<u8>> = file_names(&a1)
        .iter()
        .map(|n| std::fs::read(a1.join(n)).unwrap())
        .collect();
    assert_eq!(before, after);

    // A shard resumes as itself only.
    for (extra, needle) in [
        (
            &["--shard", "2/2"][..],
            "holds shard 1/2 of its campaign, not --shard 2/2",
        ),
        (&[][..], "resume it with --shard 1/2"),
    ] {
        let r = campaign(
            "split-campaign.toml",
            &a1,
            &[&["--runs", "1", "--resume"], extra].concat(),
        )
        .output()
        .unwrap();
        assert_eq!(r.status.code(), Some(2), "{extra:?}: {}", stderr(&r));
        assert!(stderr(&r).contains(needle), "{extra:?}: {}", stderr(&r));
    }
    assert_eq!(
        std::fs::read_to_string(a1.join("runs.jsonl")).unwrap(),
        a1_records
    );

    // Partial on request; the result finishes as a whole campaign.
    let r = merge(&out, &[&a1], &["--partial"]);
    assert!(r.status.success(), "{}", stderr(&r));
    let finish = format!(
        "swarm campaign {} --out {} --resume",
        out.join("campaign.toml").display(),
        out.display()
    );
    assert!(
        stderr(&r).contains("shard 2/2 missing, 1 of the campaign's 2 runs"),
        "{}",
        stderr(&r)
    );
    assert!(stderr(&r).contains(&finish), "{}", stderr(&r));
    let r = command(SWARM)
        .args(["campaign"])
        .arg(out.join("campaign.toml"))
        .args(["--out"])
        .arg(&out)
        .args(["--resume", "--jobs", "1"])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    assert_eq!(run_keys(&out), [(0, 0), (1, 0)]);
    let whole = at("whole");
    let r = campaign(
        "split-campaign.toml",
        &whole,
        &["--runs", "1", "--jobs", "1"],
    )
    .output()
    .unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    assert_eq!(
        records_without_wall_time(&out),
        records_without_wall_time(&whole)
    );
    assert_eq!(
        table_without_wall_time(&out),
        table_without_wall_time(&whole)
    );
}

#[test]
fn bad_shards_are_refused_with_exit_2_naming_the_option_and_its_form() {
    let dir = TempDir::new("badshard");
    for bad in ["0/3", "4/3", "1/0", "x", "", "1/3/4", "-1/3", "2"] {
        let out = dir.path().join("out");
        let r = campaign("split-campaign.toml", &out, &[&format!("--shard={bad}")])
            .output()
            .unwrap();
        assert_eq!(r.status.code(), Some(2), "{bad:?}: {}", stderr(&r));
        let err = stderr(&r);
        assert!(
            err.contains("--shard") && err.contains("I/K") && err.contains("1 ≤ I ≤ K"),
            "{bad:?}: {err}"
        );
        assert!(!out.exists(), "{bad:?}: the campaign started");
    }
    // merge needs OUT and at least one folder.
    let r = command(SWARM)
        .args(["campaign", "merge"])
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("<DIR>"), "{}", stderr(&r));
}

/// `swarm campaign FILE --out DIR --jobs 1 --resume`, run to its end.
fn resume(file: &str, out: &Path) -> std::process::Output {
    campaign(file, out, &["--jobs", "1", "--resume"])
        .output()
        .unwrap()
}

/// A failed run's record for the run of `line`, as a campaign writes it
/// (`fault` as given, or none: an older binary's).
fn failed_record(line: &serde_json::Value, fault: Option<&str>) -> String {
    let mut failed = serde_json::json!({
        "cell": line["cell"],
        "cell_index": line["cell_index"],
        "run": line["run"],
        "seed": line["seed"],
        "status": "failed",
        "reason": "radar-emulator (pid 1) was killed by signal 9 (SIGKILL) at tick 3; the run was stopped",
    });
    if let Some(fault) = fault {
        failed["fault"] = fault.into();
    }
    failed.to_string()
}

#[test]
fn a_resume_drops_a_repeated_run_refuses_a_differing_one_and_runs_infrastructure_failures_again() {
    let out = TempDir::new("repeat");
    let r = campaign("split-campaign.toml", out.path(), &["--jobs", "1"])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    let jsonl = out.path().join("runs.jsonl");
    let text = std::fs::read_to_string(&jsonl).unwrap();
    let records = lines(&jsonl);
    let expected = records_without_wall_time(out.path());
    let table = table_without_wall_time(out.path());

    // Run 1 of cell 0 again, with another outcome: which would count?
    let mut other = records[1].clone();
    other["success"] = (!other["success"].as_bool().unwrap()).into();
    let differing = format!("{text}{other}\n");
    std::fs::write(&jsonl, &differing).unwrap();
    let r = resume("split-campaign.toml", out.path());
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    let was = records[1]["success"].to_string();
    let needle = format!(
        "records cell 0 run 1 twice, differently: lines 2 and 7 differ in success ({was} against {})",
        other["success"]
    );
    assert!(stderr(&r).contains(&needle), "{}", stderr(&r));
    assert_eq!(std::fs::read_to_string(&jsonl).unwrap(), differing);

    // The same line twice: the repeat is dropped, with a warning.
    let repeated = text.lines().nth(1).unwrap();
    std::fs::write(&jsonl, format!("{text}{repeated}\n")).unwrap();
    let r = resume("split-campaign.toml", out.path());
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(
        stderr(&r).contains("line 7 repeats line 2 (cell 0 run 1): dropped"),
        "{}",
        stderr(&r)
    );
    assert_eq!(std::fs::read_to_string(&jsonl).unwrap(), text);
    assert_eq!(table_without_wall_time(out.path()), table);

    // A run that failed outside the robots runs again; an older binary's
    // failure (no fault) is kept; a dead writer's temporary is removed.
    let mut edited: Vec<String> = text.lines().map(str::to_owned).collect();
    edited[1] = failed_record(&records[1], Some("infrastructure"));
    edited[4] = failed_record(&records[4], None);
    std::fs::write(&jsonl, edited.join("\n") + "\n").unwrap();
    let mut writer = std::process::Command::new("true").spawn().unwrap();
    let dead = writer.id();
    writer.wait().unwrap();
    let stale = out.path().join(format!(".table.md.{dead}.tmp"));
    std::fs::write(&stale, "half a table").unwrap();
    let r = resume("split-campaign.toml", out.path());
    assert!(r.status.success(), "{}", stderr(&r));
    let err = stderr(&r);
    assert!(
        err.contains(
            "1 run that failed outside the robots runs again (cell 0 run 1: radar-emulator"
        ) && err.contains("5 recorded, 1 to run"),
        "{err}"
    );
    assert!(
        err.contains(&format!("removed {}", stale.display())),
        "{err}"
    );
    assert!(!stale.exists());
    let after = records_without_wall_time(out.path());
    assert_eq!(after[1], expected[1], "run again, as it ran first");
    assert_eq!(lines(&jsonl)[4]["status"], "failed");
    assert!(lines(&jsonl)[4].get("fault").is_none());
    assert_eq!(after.len(), 6);
}

#[test]
fn a_campaign_on_a_full_disk_leaves_no_temporary_nor_half_its_outputs_and_resumes() {
    // A genuinely full file system: a small tmpfs, mounted in a mount
    // namespace of its own.
    let probe = std::process::Command::new("unshare")
        .args(["-m", "true"])
        .output();
    match probe {
        Ok(o) if o.status.success() => {}
        Ok(o) => {
            eprintln!("skipped: unshare -m is refused: {}", stderr(&o));
            return;
        }
        Err(e) => {
            eprintln!("skipped: cannot run unshare: {e}");
            return;
        }
    }
    let whole = TempDir::new("fulldisk");
    let r = campaign("split-campaign.toml", whole.path(), &["--jobs", "1"])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    // Fill, then make room and resume, in one namespace (the tmpfs ends
    // with it): each step's code, stderr and folder copied out.
    let script = r#"
        mount -t tmpfs -o "size=$5" tmpfs "$1" || exit 97
        "$2" campaign "$3" --out "$1/c" --jobs 1 2>"$4/fail.err"; echo $? >"$4/fail.rc"
        cp -a "$1/c" "$4/after-fail"
        mount -o remount,size=1m "$1" || exit 98
        "$2" campaign "$3" --out "$1/c" --jobs 1 --resume 2>"$4/resume.err"; echo $? >"$4/resume.rc"
        cp -a "$1/c" "$4/after-resume"
    "#;
    let scratch = TempDir::new("fulldisk");
    let read = |path: &Path| std::fs::read_to_string(path).unwrap_or_default();
    let mut failed = 0;
    // From full before the first record to room for everything.
    for kb in (8..=32).step_by(4) {
        let host = scratch.path().join(format!("{kb}k"));
        let mnt = host.join("mnt");
        std::fs::create_dir_all(&mnt).unwrap();
        let r = command("unshare")
            .args(["-m", "sh", "-c", script, "sh"])
            .args([
                &mnt,
                Path::new(SWARM),
                &fixture_path("split-campaign.toml"),
                &host,
            ])
            .arg(format!("{kb}k"))
            .output()
            .unwrap();
        assert!(r.status.success(), "{kb}k: {}", stderr(&r));
        let (code, err) = (read(&host.join("fail.rc")), read(&host.join("fail.err")));
        let at = format!("{kb}k, exit {}: {err}", code.trim());
        match code.trim() {
            "0" => {}
            "3" => {
                failed += 1;
                assert!(err.contains("No space left on device"), "{at}");
            }
            _ => panic!("{at}"),
        }
        for step in ["after-fail", "after-resume"] {
            let dir = host.join(step);
            let names = file_names(&dir);
            assert!(
                !names.iter().any(|n| n.ends_with(".tmp")),
                "{at}: {step} {names:?}"
            );
            let records = read(&dir.join("runs.jsonl"));
            assert!(
                records.is_empty() || records.ends_with('\n'),
                "{at}: torn: {records}"
            );
            assert_eq!(
                dir.join("table.md").exists(),
                dir.join("table.csv").exists(),
                "{at}: {step} {names:?}"
            );
        }
        assert_eq!(
            host.join("after-fail/table.csv").exists(),
            code.trim() == "0",
            "{at}"
        );
        let resumed = read(&host.join("resume.err"));
        assert_eq!(
            read(&host.join("resume.rc")).trim(),
            "0",
            "{at}\nresume: {resumed}"
        );
        assert_eq!(
            table_without_wall_time(&host.join("after-resume")),
            table_without_wall_time(whole.path()),
            "{at}"
        );
        assert_eq!(lines_count(&host.join("after-resume/runs.jsonl")), 6);
    }
    assert!(
        failed >= 3,
        "the disk was full in only {failed} of the sizes"
    );
}

#[test]
fn a_resume_names_a_garbled_campaign_toml_and_a_line_of_runs_jsonl_that_is_not_text() {
    let out = TempDir::new("garbled");
    let r = campaign("split-campaign.toml", out.path(), &["--jobs", "1"])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    let toml = out.path().join("campaign.toml");
    let recorded = std::fs::read_to_string(&toml).unwrap();
    std::fs::write(&toml, recorded.replace("[grid]", "[grid")).unwrap();
    let r = resume("split-campaign.toml", out.path());
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    let line = recorded.lines().position(|l| l == "[grid]").unwrap() + 1;
    let err = stderr(&r);
    assert!(
        err.contains("campaign.toml is not a campaign")
            && err.contains(&format!("TOML parse error at line {line}"))
            && !err.contains("different campaign"),
        "{err}"
    );
    std::fs::write(&toml, &recorded).unwrap();
    let jsonl = out.path().join("runs.jsonl");
    let mut bytes = std::fs::read(&jsonl).unwrap();
    let third = bytes
        .iter()
        .enumerate()
        .filter(|(_, b)| **b == b'\n')
        .nth(1)
        .unwrap()
        .0
        + 1;
    bytes.splice(third..third, b"\xff\xfe binary\n".iter().copied());
    std::fs::write(&jsonl, &bytes).unwrap();
    let r = resume("split-campaign.toml", out.path());
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(
        stderr(&r).contains(&format!("{} line 3: not UTF-8", jsonl.display())),
        "{}",
        stderr(&r)
    );
    assert_eq!(std::fs::read(&jsonl).unwrap(), bytes, "nothing changed");
}

/// The mean of `values` and its 95 % interval, as the table gives it.
fn mean_and_interval(values: &[f64]) -> String {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let sd = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let half = 1.959963984540054 * sd / n.sqrt();
    format!("{mean:.3} [{:.3}, {:.3}]", mean - half, mean + half)
}

/// The share of ones among `values` (each 0 or 1) and its 95 % Wilson
/// interval, as the table gives a share.
fn share_and_interval(values: &[f64]) -> String {
    let (n, z) = (values.len() as f64, 1.959963984540054_f64);
    let p = values.iter().sum::<f64>() / n;
    let centre = (p + z * z / (2.0 * n)) / (1.0 + z * z / n);
    let half = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / (1.0 + z * z / n);
    let lo = if p == 0.0 { 0.0 } else { centre - half };
    let hi = if p == 1.0 { 1.0 } else { centre + half };
    format!("{p:.3} [{:.3}, {:.3}]", lo.max(0.0), hi.min(1.0))
}

#[test]
fn a_campaigns_own_metrics_are_tabulated_from_its_runs_and_come_back_on_resume() {
    let out = TempDir::new("metrics");
    let result = campaign("metrics-campaign.toml", out.path(), &["--jobs", "1"])
        .output()
        .unwrap();
    assert!(result.status.success(), "{}", stderr(&result));
    let records = lines(&out.path().join("runs.jsonl"));
    let md = std::fs::read_to_string(out.path().join("table.md")).unwrap();
    assert!(
        md.contains(
            "| alive [95 % CI] | split [95 % CI] | resilience.largest_share_mean [95 % CI] \
             | task.nothing [95 % CI] |"
        ),
        "{md}"
    );
    for kind in ["P", "R"] {
        let of_cell: Vec<&serde_json::Value> = records
            .iter()
            .filter(|r| r["cell"]["controller.kind"] == kind)
            .collect();
        assert_eq!(of_cell.len(), 3);
        let column = |f: &dyn Fn(&serde_json::Value) -> f64| {
            mean_and_interval(&of_cell.iter().map(|r| f(r)).collect::<Vec<_>>())
        };
        let alive = column(&|r| r["alive"].as_f64().unwrap());
        // A boolean is a share: its Wilson interval.
        let split = share_and_interval(
            &of_cell
                .iter()
                .map(|r| f64::from(u8::from(r["split"].as_bool().unwrap())))
                .collect::<Vec<_>>(),
        );
        let share = column(&|r| r["resilience"]["largest_share_mean"].as_f64().unwrap());
        let row = format!("| {alive} | {split} | {share} | missing |");
        assert!(
            md.lines()
                .any(|l| l.starts_with(&format!("| {kind} |")) && l.ends_with(&row)),
            "{kind}: no row ending {row}:\n{md}"
        );
    }
    let csv = std::fs::read_to_string(out.path().join("table.csv")).unwrap();
    assert!(
        csv.lines().next().unwrap().ends_with(
            ",alive mean,alive lo,alive hi,split mean,split lo,split hi,\
             resilience.largest_share_mean mean,resilience.largest_share_mean lo,\
             resilience.largest_share_mean hi,task.nothing mean,task.nothing lo,task.nothing hi"
        ),
        "{csv}"
    );
    // The tables are the records': a resume makes them again.
    let (md_before, csv_before) = (
        markdown_without_wall_time(out.path()),
        table_without_wall_time(out.path()),
    );
    std::fs::remove_file(out.path().join("table.md")).unwrap();
    std::fs::remove_file(out.path().join("table.csv")).unwrap();
    let again = resume("metrics-campaign.toml", out.path());
    assert!(again.status.success(), "{}", stderr(&again));
    assert_eq!(markdown_without_wall_time(out.path()), md_before);
    assert_eq!(table_without_wall_time(out.path()), csv_before);

    // A name that cannot be a summary field's path is refused before
    // anything runs, naming it.
    let dir = TempDir::new("metrics-bad");
    let file = dir.path().join("bad.toml");
    std::fs::write(
        &file,
        "runs = 1\nmetrics = [\"alive\", \"task..score\"]\n[base]\nrobots = 3\n",
    )
    .unwrap();
    let bad = command(SWARM)
        .args(["campaign", file.to_str().unwrap(), "--out"])
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2), "{}", stderr(&bad));
    let err = stderr(&bad);
    assert!(
        err.contains("metrics[1]") && err.contains("task..score"),
        "{err}"
    );
    assert!(!dir.path().join("out").exists());
}

#[test]
fn resume_or_start_starts_a_campaign_then_finishes_it_when_run_again_as_a_requeue_would() {
    let out = TempDir::new("requeue");
    let args = ["--jobs", "1", "--resume-or-start"];
    let first = campaign("split-campaign.toml", out.path(), &args)
        .output()
        .unwrap();
    assert!(first.status.success(), "{}", stderr(&first));
    let jsonl = out.path().join("runs.jsonl");
    let whole = records_without_wall_time(out.path());
    let table = table_without_wall_time(out.path());
    // A task killed after two runs, requeued: the same command again.
    let text = std::fs::read_to_string(&jsonl).unwrap();
    let kept: String = text.lines().take(2).map(|l| format!("{l}\n")).collect();
    std::fs::write(&jsonl, kept).unwrap();
    let again = campaign("split-campaign.toml", out.path(), &args)
        .output()
        .unwrap();
    assert!(again.status.success(), "{}", stderr(&again));
    assert!(
        stderr(&again).contains("2 recorded, 4 to run"),
        "{}",
        stderr(&again)
    );
    assert_eq!(records_without_wall_time(out.path()), whole);
    assert_eq!(table_without_wall_time(out.path()), table);
    // Without it, a second start into the folder is refused.
    let plain = campaign("split-campaign.toml", out.path(), &["--jobs", "1"])
        .output()
        .unwrap();
    assert_eq!(plain.status.code(), Some(2), "{}", stderr(&plain));
}

#[test]
fn a_merge_of_shards_with_runs_failed_outside_the_robots_writes_its_tables_and_exits_3() {
    let root = TempDir::new("mergefailed");
    let shards: Vec<std::path::PathBuf> = (1..=2)
        .map(|i| {
            let dir = root.path().join(format!("shard{i}"));
            let shard = format!("{i}/2");
            let r = campaign(
                "split-campaign.toml",
                &dir,
                &["--jobs", "1", "--shard", &shard],
            )
            .output()
            .unwrap();
            assert!(r.status.success(), "{}", stderr(&r));
            dir
        })
        .collect();
    // Shard 1's first run failed with its radar, as a campaign records it.
    let jsonl = shards[0].join("runs.jsonl");
    let records = lines(&jsonl);
    let mut text: Vec<String> = std::fs::read_to_string(&jsonl)
        .unwrap()
        .lines()
        .map(str::to_owned)
        .collect();
    text[0] = failed_record(&records[0], Some("infrastructure"));
    std::fs::write(&jsonl, text.join("\n") + "\n").unwrap();
    let out = root.path().join("merged");
    let r = merge(&out, &[&shards[0], &shards[1]], &[]);
    let err = stderr(&r);
    assert_eq!(r.status.code(), Some(3), "{err}");
    assert!(
        err.contains("1 run failed: 1 outside the robots (the first: radar-emulator"),
        "{err}"
    );
    assert!(out.join("table.md").exists(), "the tables are written");
}
