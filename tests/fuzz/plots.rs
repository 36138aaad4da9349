//! `swarm plot`'s inputs: a run's `--out` folder and a campaign's folder
//! with one file mangled or removed, plotted in process. Nothing panics;
//! a refusal names the folder or the file.

use std::path::Path;

use proptest::prelude::*;
use swarm_reports::plot::{plot_campaign, plot_run};

use crate::budget::cases;
use crate::garbage::{Edit, apply, edit};
use crate::made::{copy_folder, made};

const RUN_FILES: &[&str] = &[
    "summary.json",
    "trajectory.csv",
    "connectivity.csv",
    "timing.csv",
];
const CAMPAIGN_FILES: &[&str] = &["runs.jsonl", "table.csv", "campaign.toml"];

/// A copy of `from` in a fresh folder with `file` edited (or removed when
/// there are no edits).
fn damaged(from: &Path, file: &str, edits: &[Edit]) -> (tempfile::TempDir, std::path::PathBuf) {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("input");
    copy_folder(from, &dir);
    let path = dir.join(file);
    if edits.is_empty() {
        let _ = std::fs::remove_file(&path);
    } else {
        std::fs::write(&path, apply(&std::fs::read(&path).unwrap(), edits)).unwrap();
    }
    (root, dir)
}

fn refusal_names(text: &str, dir: &Path) -> Result<(), TestCaseError> {
    prop_assert!(
        text.contains(&dir.display().to_string()),
        "names no folder or file: {text}"
    );
    Ok(())
}

proptest! {
    #![proptest_config(cases(12))]

    #[test]
    fn a_damaged_run_folder_is_plotted_or_refused_naming_it(
        file in prop::sample::select(RUN_FILES),
        edits in prop::collection::vec(edit(), 0..4),
    ) {
        let (root, dir) = damaged(&made().run, file, &edits);
        if let Err(e) = plot_run(&dir, Some(&root.path().join("figures"))) {
            refusal_names(&e.to_string(), &dir)?;
        }
    }

    #[test]
    fn a_damaged_campaign_folder_is_plotted_or_refused_naming_it(
        file in prop::sample::select(CAMPAIGN_FILES),
        edits in prop::collection::vec(edit(), 0..4),
    ) {
        let (root, dir) = damaged(&made().whole, file, &edits);
        if let Err(e) = plot_campaign(&dir, Some(&root.path().join("figures"))) {
            refusal_names(&e.to_string(), &dir)?;
        }
    }
}
