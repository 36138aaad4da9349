//! Campaign files: structured grids of real keys and wild values, and
//! byte-level garbage of the repository's campaign files. A refusal names
//! the file; a campaign accepted resolves to a campaign.toml that loads
//! back to the same cells (what `--resume` relies on).

use std::path::Path;

use proptest::prelude::*;
use swarm_campaign::config::load;

use crate::budget::cases;
use crate::garbage::{mangled, seeds_in};
use crate::scenarios::{key, leaf, value};

/// The domain tag a campaign names on stderr, if it names one.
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

/// A folder holding the repository's scenario files (campaigns name
/// them by relative paths) and `text` as `fuzzed.toml`.
fn beside_scenarios(text: &[u8]) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let scenarios = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
    crate::made::copy_folder(&scenarios, dir.path());
    let path = dir.path().join("fuzzed.toml");
    std::fs::write(&path, text).unwrap();
    (dir, path)
}

fn check(path: &Path, runs: Option<u32>) -> Result<(), TestCaseError> {
    match load(path, runs) {
        Err(e) => {
            let text = e.to_string();
            prop_assert!(
                text.contains(&path.display().to_string()),
                "the refusal does not name {}: {text}",
                path.display()
            );
        }
        Ok(campaign) => {
            prop_assert_eq!(
                campaign.total_runs(),
                campaign.cells.len() * campaign.runs as usize
            );
            let resolved = path.with_file_name("resolved.toml");
            std::fs::write(&resolved, campaign.resolved_toml()).unwrap();
            let again = load(&resolved, None);
            prop_assert!(
                again.is_ok(),
                "its resolved file is refused: {:?}",
                again.err()
            );
            let again = again.unwrap();
            prop_assert_eq!(again.cells, campaign.cells);
            prop_assert_eq!((again.runs, again.seed), (campaign.runs, campaign.seed));
        }
    }
    Ok(())
}

fn grid_axis() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => (key(), prop::collection::vec(leaf(), 0..4))
            .prop_map(|(k, vs)| format!("{k:?} = [{}]", vs.join(", "))),
        1 => ("[a-z]{1,8}", prop::collection::vec(prop::collection::vec((key(), leaf()), 0..3), 0..3))
            .prop_map(|(name, cases)| {
                let cases: Vec<String> = cases
                    .iter()
                    .map(|kv| {
                        let body: Vec<String> = kv.iter().map(|(k, v)| format!("{k:?} = {v}")).collect();
                        format!("{{ {} }}", body.join(", "))
                    })
                    .collect();
                format!("{name} = [{}]", cases.join(", "))
            }),
    ]
}

fn campaign_text() -> impl Strategy<Value = String> {
    (
        prop::option::of(leaf()),
        prop::option::of(leaf()),
        prop::collection::vec((key(), value()), 0..3),
        prop::collection::vec(grid_axis(), 0..4),
        prop::option::of(prop::sample::select(vec![
            "paper.toml",
            "figure1.toml",
            "nothing.toml",
            "",
        ])),
    )
        .prop_map(|(runs, seed, base, grid, scenario)| {
            let mut text = String::from("name = \"fuzz\"\n");
            if let Some(runs) = runs {
                text += &format!("runs = {runs}\n");
            }
            if let Some(seed) = seed {
                text += &format!("seed = {seed}\n");
            }
            if let Some(scenario) = scenario {
                text += &format!("scenario = {scenario:?}\n");
            }
            if !base.is_empty() {
                text += "[base]\n";
                for (k, v) in base {
                    text += &format!("{k:?} = {v}\n");
                }
            }
            text += "[grid]\n";
            for axis in grid {
                text += &axis;
                text += "\n";
            }
            text
        })
}

fn campaign_seeds() -> Vec<Vec<u8>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let is_campaign = |t: &Vec<u8>| String::from_utf8_lossy(t).contains("[grid]");
    let mut seeds: Vec<_> = seeds_in(&root.join("scenarios"), ".toml");
    seeds.extend(seeds_in(&root.join("tests/fixtures"), "-campaign.toml"));
    seeds.extend(seeds_in(&root.join("tests/fuzz/seeds"), ".toml"));
    seeds.retain(is_campaign);
    seeds
}

proptest! {
    #![proptest_config(cases(300))]

    #[test]
    fn structured_campaigns_never_panic_and_refusals_name_the_file(
        text in campaign_text(),
        runs in prop::option::of(prop_oneof![0u32..5, any::<u32>()]),
    ) {
        let (_dir, path) = beside_scenarios(text.as_bytes());
        check(&path, runs)?;
    }

    #[test]
    fn campaign_files_never_panic_and_refusals_name_the_file(text in mangled(campaign_seeds())) {
        let (_dir, path) = beside_scenarios(&text);
        check(&path, None)?;
    }
}
