//! runs.jsonl and shard folders: mangled records given to the resume's
//! reader and to `merge` in process, and to `swarm campaign --resume` and
//! `swarm campaign merge` for a few cases. Nothing may panic, a refusal
//! names its file or folder, and what is accepted loses no run and
//! records none twice.

use std::collections::BTreeMap;
use std::path::Path;

use proptest::prelude::*;
use proptest::sample::Index;
use swarm_campaign::folder::parse_records;
use swarm_campaign::resume::read_records;
use swarm_campaign::{MergeOptions, merge};

use crate::budget::cases;
use crate::garbage::{Edit, apply, edit};
use crate::harness::{self, SWARM};
use crate::made::{LIMIT, copy_folder, made, run_bounded, snapshot};

/// One edit of a runs.jsonl by whole lines (what a crash or a bad copy
/// does), or of its bytes.
#[derive(Debug, Clone)]
enum LineEdit {
    Drop(Index),
    Duplicate(Index),
    Swap(Index, Index),
    /// The last line cut short, as by a crash while writing it.
    Tear(Index),
    Bytes(Edit),
}

fn line_edit() -> impl Strategy<Value = LineEdit> {
    prop_oneof![
        1 => any::<Index>().prop_map(LineEdit::Drop),
        1 => any::<Index>().prop_map(LineEdit::Duplicate),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| LineEdit::Swap(a, b)),
        1 => any::<Index>().prop_map(LineEdit::Tear),
        2 => edit().prop_map(LineEdit::Bytes),
    ]
}

fn apply_lines(text: &[u8], edits: &[LineEdit]) -> Vec<u8> {
    let mut lines: Vec<Vec<u8>> = text
        .split_inclusive(|&b| b == b'\n')
        .map(<[u8]>::to_vec)
        .collect();
    for e in edits {
        let n = lines.len();
        match e {
            _ if n == 0 => {}
            LineEdit::Drop(i) => {
                lines.remove(i.index(n));
            }
            LineEdit::Duplicate(i) => {
                let line = lines[i.index(n)].clone();
                lines.insert(i.index(n), line);
            }
            LineEdit::Swap(a, b) => lines.swap(a.index(n), b.index(n)),
            // A line torn to nothing has nothing left to tear.
            LineEdit::Tear(i) => {
                if let Some(last) = lines.last_mut().filter(|l| !l.is_empty()) {
                    last.truncate(i.index(last.len()));
                }
            }
            LineEdit::Bytes(edit) => {
                let joined = lines.concat();
                lines = apply(&joined, std::slice::from_ref(edit))
                    .split_inclusive(|&b| b == b'\n')
                    .map(<[u8]>::to_vec)
                    .collect();
            }
        }
    }
    lines.concat()
}

/// (cell, run) of each line of a runs.jsonl that parses as one.
fn keys_of(text: &[u8]) -> BTreeMap<(u64, u64), usize> {
    let mut keys = BTreeMap::new();
    for line in text.split(|&b| b == b'\n') {
        if let Ok(v) = serde_json::from_slice::<serde_json::Value>(line)
            && let (Some(c), Some(r)) = (v["cell_index"].as_u64(), v["run"].as_u64())
        {
            *keys.entry((c, r)).or_default() += 1;
        }
    }
    keys
}

fn campaign_of(dir: &Path) -> swarm_campaign::Campaign {
    swarm_campaign::config::load(&dir.join("campaign.toml"), None).unwrap()
}

/// Every (cell, run) of the fuzz campaign: 2 cells of 3 runs.
fn all_keys() -> Vec<(u64, u64)> {
    (0..2).flat_map(|c| (0..3).map(move |r| (c, r))).collect()
}

proptest! {
    #![proptest_config(cases(400))]

    #[test]
    fn mangled_records_are_read_or_refused_naming_the_file(
        edits in prop::collection::vec(line_edit(), 1..6),
    ) {
        let made = made();
        let campaign = campaign_of(&made.whole);
        let original = std::fs::read(made.whole.join("runs.jsonl")).unwrap();
        let text = apply_lines(&original, &edits);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("runs.jsonl");
        std::fs::write(&path, &text).unwrap();
        match parse_records(&path, &campaign) {
            Err(e) => prop_assert!(e.contains(&path.display().to_string()), "{e}"),
            Ok(file) => {
                prop_assert!(file.good_len <= text.len());
                for (r, _) in &file.records {
                    prop_assert!(r.cell_index < campaign.cells.len() && r.run < campaign.runs);
                }
                // A resume cuts a torn line off and drops repeated lines,
                // or refuses a run recorded twice differently, changing
                // nothing.
                match read_records(&path, &campaign) {
                    Err(e) => {
                        prop_assert!(e.contains("differ"), "{e}");
                        prop_assert_eq!(std::fs::read(&path).unwrap(), text.clone());
                    }
                    Ok(resumed) => {
                        let mut runs: Vec<_> =
                            resumed.records.iter().map(|r| (r.cell_index, r.run)).collect();
                        let count = runs.len();
                        runs.sort();
                        runs.dedup();
                        prop_assert_eq!(runs.len(), count, "a run kept twice");
                        prop_assert!(count <= file.records.len());
                        let again = parse_records(&path, &campaign).unwrap();
                        prop_assert!(!again.torn);
                        prop_assert!(again.records.len() >= count);
                    }
                }
            }
        }
    }
}

/// What a merge case does to the shards before merging them.
#[derive(Debug, Clone)]
enum ShardDamage {
    Edit {
        shard: usize,
        file: &'static str,
        edits: Vec<Edit>,
    },
    Lines {
        shard: usize,
        edits: Vec<LineEdit>,
    },
    Remove {
        shard: usize,
        file: &'static str,
    },
    GivenTwice,
    OnlyOne {
        partial: bool,
    },
}

const SHARD_FILES: &[&str] = &[
    "runs.jsonl",
    "campaign.toml",
    "shard.toml",
    "table.csv",
    "table.md",
];

fn damage() -> impl Strategy<Value = ShardDamage> {
    prop_oneof![
        4 => (0usize..2, prop::sample::select(SHARD_FILES), prop::collection::vec(edit(), 1..5))
            .prop_map(|(shard, file, edits)| ShardDamage::Edit { shard, file, edits }),
        3 => (0usize..2, prop::collection::vec(line_edit(), 1..4))
            .prop_map(|(shard, edits)| ShardDamage::Lines { shard, edits }),
        1 => (0usize..2, prop::sample::select(SHARD_FILES))
            .prop_map(|(shard, file)| ShardDamage::Remove { shard, file }),
        1 => Just(ShardDamage::GivenTwice),
        1 => any::<bool>().prop_map(|partial| ShardDamage::OnlyOne { partial }),
    ]
}

/// Copies the shards into `root` and damages them; the folders to merge
/// and whether the merge is partial.
fn damaged_shards(root: &Path, damage: &ShardDamage) -> (Vec<std::path::PathBuf>, bool) {
    let made = made();
    let shards: Vec<_> = (0..2)
        .map(|i| {
            let dir = root.join(format!("shard{}", i + 1));
            copy_folder(&made.shards[i], &dir);
            dir
        })
        .collect();
    let mut given = shards.clone();
    let mut partial = false;
    match damage {
        ShardDamage::Edit { shard, file, edits } => {
            let path = shards[*shard].join(file);
            std::fs::write(&path, apply(&std::fs::read(&path).unwrap(), edits)).unwrap();
        }
        ShardDamage::Lines { shard, edits } => {
            let path = shards[*shard].join("runs.jsonl");
            std::fs::write(&path, apply_lines(&std::fs::read(&path).unwrap(), edits)).unwrap();
        }
        ShardDamage::Remove { shard, file } => {
            std::fs::remove_file(shards[*shard].join(file)).unwrap()
        }
        ShardDamage::GivenTwice => given.push(shards[0].clone()),
        ShardDamage::OnlyOne { partial: p } => {
            given.pop();
            partial = *p;
        }
    }
    (given, partial)
}

proptest! {
    #![proptest_config(cases(200))]

    #[test]
    fn merging_damaged_shards_refuses_naming_the_folder_or_loses_nothing(damage in damage()) {
        let root = tempfile::tempdir().unwrap();
        let (given, partial) = damaged_shards(root.path(), &damage);
        let before: Vec<_> = given.iter().map(|d| snapshot(d)).collect();
        let out = root.path().join("merged");
        let result = merge(&MergeOptions { out: out.clone(), shards: given.clone(), partial });
        let after: Vec<_> = given.iter().map(|d| snapshot(d)).collect();
        prop_assert!(before == after, "the merge changed a shard's folder");
        match result {
            Ok(merged) => {
                let keys = keys_of(&std::fs::read(out.join("runs.jsonl")).unwrap());
                prop_assert!(keys.values().all(|&n| n == 1), "a run merged twice: {keys:?}");
                let expected = if merged.missing.is_empty() { all_keys().len() } else { merged.runs };
                prop_assert_eq!(keys.len(), expected, "runs lost: {:?}", keys);
                prop_assert!(keys.keys().all(|k| all_keys().contains(k)));
            }
            Err(e) => {
                let text = e.to_string();
                prop_assert!(e.is_bad_input(), "not a refusal of the input: {text}");
                let named = given.iter().chain([&out]).any(|d| text.contains(&d.display().to_string()))
                    || text.contains("missing");
                prop_assert!(named, "names no folder: {text}");
                let empty = std::fs::read_dir(&out).map_or(true, |mut d| d.next().is_none());
                prop_assert!(empty, "a refused merge wrote into {}", out.display());
            }
        }
    }
}

proptest! {
    #![proptest_config(cases(6))]

    #[test]
    fn resuming_over_mangled_records_refuses_naming_them_or_finishes_the_campaign(
        edits in prop::collection::vec(line_edit(), 1..4),
    ) {
        let made = made();
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("campaign");
        copy_folder(&made.whole, &dir);
        let jsonl = dir.join("runs.jsonl");
        let text = apply_lines(&std::fs::read(&jsonl).unwrap(), &edits);
        std::fs::write(&jsonl, &text).unwrap();
        let before = keys_of(&text);
        let mut c = harness::command(SWARM);
        c.arg("campaign").arg(dir.join("campaign.toml")).arg("--out").arg(&dir).args(["--resume", "--jobs", "1"]);
        let out = run_bounded(c, LIMIT);
        let stderr = harness::stderr(&out);
        prop_assert!(!stderr.contains("panicked"), "{stderr}");
        match out.status.code() {
            Some(0) => {
                let after = keys_of(&std::fs::read(&jsonl).unwrap());
                let keys: Vec<_> = after.keys().copied().collect();
                prop_assert_eq!(keys, all_keys(), "a run lost or foreign after the resume");
                for (key, n) in &after {
                    let had = before.get(key).copied().unwrap_or(0).max(1);
                    prop_assert!(*n <= had, "{key:?} recorded {n} times, {had} before the resume");
                }
                harness::assert_clean(&crate::campaigns::campaign_tag(&stderr));
            }
            Some(2) => prop_assert!(
                stderr.contains(&jsonl.display().to_string()),
                "the refusal does not name {}: {stderr}", jsonl.display()
            ),
            other => prop_assert!(false, "exit {other:?}: {stderr}"),
        }
    }

    #[test]
    fn swarm_campaign_merge_of_damaged_shards_exits_2_naming_the_folder_or_0(damage in damage()) {
        let root = tempfile::tempdir().unwrap();
        let (given, partial) = damaged_shards(root.path(), &damage);
        let merged = root.path().join("merged");
        let mut c = harness::command(SWARM);
        c.args(["campaign", "merge"]).arg(&merged).args(&given);
        if partial {
            c.arg("--partial");
        }
        let out = run_bounded(c, LIMIT);
        let stderr = harness::stderr(&out);
        prop_assert!(!stderr.contains("panicked"), "{stderr}");
        match out.status.code() {
            Some(0) => prop_assert!(merged.join("runs.jsonl").is_file()),
            Some(2) => prop_assert!(
                given.iter().chain([&merged]).any(|d| stderr.contains(&d.display().to_string()))
                    || stderr.contains("missing"),
                "names no folder: {stderr}"
            ),
            other => prop_assert!(false, "exit {other:?}: {stderr}"),
        }
    }
}
