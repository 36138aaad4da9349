//! A campaign cut into K disjoint parts to run on K machines (`--shard
//! I/K`), and how a shard's folder says which part it holds.
//!
//! The partition depends on the resolved campaign alone (its cells and J):
//! the run list is every (cell, run) in table order, cell by cell, so that
//! run j of cell c is at position p = c·J + j, and shard I of K holds the
//! runs whose position is I − 1 modulo K. Any J consecutive positions hold
//! ⌊J/K⌋ or ⌈J/K⌉ of a shard's, so every shard gets as many runs as any
//! other, give or take one, in every cell and in all. A shard's folder is
//! an ordinary campaign folder plus [`SHARD_FILE`], which names I and K.

use std::fmt;
use std::path::Path;
use std::str::FromStr;

use swarm_results::ResultsError;

use crate::config::Campaign;
use crate::outputs::write_all_or_none;

/// The file of a shard's folder that names the shard.
pub const SHARD_FILE: &str = "shard.toml";

/// Shard I of K (1 ≤ I ≤ K): a part of a campaign's runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Shard {
    index: u32,
    count: u32,
}

/// The accepted form of `--shard`, for messages.
pub const FORM: &str = "I/K with whole numbers 1 ≤ I ≤ K (e.g. 2/3: the second of three shards)";

impl Shard {
    /// Shard `index` (from 1) of `count`.
    pub fn new(index: u32, count: u32) -> Result<Self, String> {
        if count == 0 {
            return Err(format!("K must be at least 1; use {FORM}"));
        }
        if index == 0 || index > count {
            return Err(format!(
                "I = {index} is not between 1 and K = {count}; use {FORM}"
            ));
        }
        Ok(Self { index, count })
    }

    /// I, from 1.
    pub fn index(self) -> u32 {
        self.index
    }

    /// K.
    pub fn count(self) -> u32 {
        self.count
    }

    /// Every shard of K, in order.
    pub fn all(count: u32) -> impl Iterator<Item = Shard> {
        (1..=count).map(move |index| Shard { index, count })
    }

    /// The shard of K that holds run `run` of cell `cell` of a campaign of
    /// J = `runs` runs per cell.
    pub fn of_run(count: u32, runs: u32, cell: usize, run: u32) -> Shard {
        let position = cell as u64 * u64::from(runs) + u64::from(run);
        Shard {
            index: (position % u64::from(count)) as u32 + 1,
            count,
        }
    }

    /// Whether this shard holds run `run` of cell `cell` of `campaign`.
    pub fn holds(self, campaign: &Campaign, cell: usize, run: u32) -> bool {
        cell < campaign.cells.len()
            && run < campaign.runs
            && Self::of_run(self.count, campaign.runs, cell, run) == self
    }

    /// This shard's runs of `campaign`, as (cell, run) in table order.
    pub fn runs(self, campaign: &Campaign) -> Vec<(usize, u32)> {
        (0..campaign.cells.len())
            .flat_map(|cell| (0..campaign.runs).map(move |run| (cell, run)))
            .filter(|&(cell, run)| Self::of_run(self.count, campaign.runs, cell, run) == self)
            .collect()
    }

    /// The shard a campaign folder holds: `None` for a whole campaign (no
    /// [`SHARD_FILE`]).
    pub fn read(dir: &Path) -> Result<Option<Shard>, String> {
        let path = dir.join(SHARD_FILE);
        let text = match std::fs::read_to_string(&path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(format!("cannot read {}: {e}", path.display())),
        };
        #[derive(serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        struct File {
            shard: u32,
            of: u32,
        }
        let file: File = toml::from_str(&text)
            .map_err(|e| format!("{}: {}", path.display(), e.to_string().trim_end()))?;
        Shard::new(file.shard, file.of)
            .map(Some)
            .map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Records in `dir` that it holds this shard.
    pub fn write(self, dir: &Path) -> Result<(), ResultsError> {
        let text = format!(
            "# This folder holds shard {self} of the campaign in campaign.toml\n\
             # (swarm campaign --shard {self}); swarm campaign merge joins the shards.\n\
             shard = {}\nof = {}\n",
            self.index, self.count
        );
        write_all_or_none(&[(dir.join(SHARD_FILE), text.as_bytes())])
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;

    /// `I/K`, e.g. `2/3`.
    fn from_str(text: &str) -> Result<Self, String> {
        let whole = |part: &str| -> Option<u32> {
            // u32's parser takes a leading '+'; the form has none.
            (!part.is_empty() && part.bytes().all(|b| b.is_ascii_digit()))
                .then(|| part.parse().ok())
                .flatten()
        };
        match text.split_once('/') {
            Some((i, k)) => match (whole(i), whole(k)) {
                (Some(i), Some(k)) => Shard::new(i, k),
                _ => Err(format!("use {FORM}")),
            },
            None => Err(format!("use {FORM}")),
        }
    }
}

/// Shards listed for a message: `1/3, 3/3`.
pub fn list(shards: &[Shard]) -> String {
    shards
        .iter()
        .map(Shard::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;

    use super::*;
    use crate::config;

    fn campaign(cells: usize, runs: u32) -> Campaign {
        let robots: Vec<String> = (0..cells).map(|i| (3 + i).to_string()).collect();
        let text = format!("runs = {runs}\n[grid]\nrobots = [{}]\n", robots.join(", "));
        config::from_toml_str(&text, Path::new("t.toml"), None).expect("valid")
    }

    #[test]
    fn shards_are_disjoint_cover_the_campaign_and_are_balanced() {
        for (cells, runs) in [(1, 1), (1, 7), (3, 4), (4, 3), (5, 10), (2, 200)] {
            let campaign = campaign(cells, runs);
            for count in 1..=12 {
                let mut owner: BTreeMap<(usize, u32), Shard> = BTreeMap::new();
                for shard in Shard::all(count) {
                    let mine = shard.runs(&campaign);
                    for &(cell, run) in &mine {
                        assert!(shard.holds(&campaign, cell, run));
                        if let Some(other) = owner.insert((cell, run), shard) {
                            panic!("{cells}x{runs}: cell {cell} run {run} in {other} and {shard}");
                        }
                    }
                    // Balanced in all and in every cell: ⌊n/K⌋ or ⌈n/K⌉.
                    let total = campaign.total_runs();
                    let k = count as usize;
                    assert!(
                        (total / k..=total.div_ceil(k)).contains(&mine.len()),
                        "{cells}x{runs} {shard}: {} runs",
                        mine.len()
                    );
                    for cell in 0..cells {
                        let n = mine.iter().filter(|(c, _)| *c == cell).count();
                        let j = runs as usize;
                        assert!(
                            (j / k..=j.div_ceil(k)).contains(&n),
                            "{cells}x{runs} {shard} cell {cell}: {n} runs"
                        );
                    }
                    // In table order.
                    assert!(mine.windows(2).all(|w| w[0] < w[1]));
                }
                assert_eq!(owner.len(), campaign.total_runs(), "{cells}x{runs}/{count}");
            }
        }
    }

    #[test]
    fn the_partition_depends_on_the_resolved_campaign_alone() {
        let campaign = campaign(3, 4);
        // Pinned: a shard must hold the same runs on every machine and in
        // every version, or a resume or a merge would mix partitions.
        let two_of_three = Shard::new(2, 3).unwrap();
        assert_eq!(
            two_of_three.runs(&campaign),
            [(0, 1), (1, 0), (1, 3), (2, 2)]
        );
        assert_eq!(two_of_three.runs(&campaign), two_of_three.runs(&campaign));
        // The same campaign loaded again, from its resolved text elsewhere.
        let again = config::from_toml_str(
            &campaign.resolved_toml(),
            Path::new("/elsewhere/campaign.toml"),
            None,
        )
        .unwrap();
        for shard in Shard::all(3) {
            assert_eq!(shard.runs(&again), shard.runs(&campaign));
        }
        assert!(!two_of_three.holds(&campaign, 3, 0), "no such cell");
        assert!(!two_of_three.holds(&campaign, 0, 4), "no such run");
    }

    #[test]
    fn shards_parse_as_i_of_k_and_nothing_else() {
        assert_eq!("2/3".parse::<Shard>(), Ok(Shard::new(2, 3).unwrap()));
        assert_eq!("1/1".parse::<Shard>().unwrap().to_string(), "1/1");
        for bad in [
            "0/3",
            "4/3",
            "1/0",
            "0/0",
            "x",
            "",
            "3",
            "1/",
            "/3",
            "1/3/4",
            "-1/3",
            "+1/3",
            " 1/3",
            "1 /3",
            "a/b",
            "1.0/3",
            "99999999999/3",
        ] {
            let err = bad.parse::<Shard>().expect_err(bad);
            assert!(
                err.contains("I/K") && err.contains("1 ≤ I ≤ K"),
                "{bad}: {err}"
            );
        }
        assert!("4/3".parse::<Shard>().unwrap_err().contains("K = 3"));
        assert!("1/0".parse::<Shard>().unwrap_err().contains("at least 1"));
    }

    #[test]
    fn a_folder_says_which_shard_it_holds() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(Shard::read(dir.path()), Ok(None));
        let shard = Shard::new(3, 5).unwrap();
        shard.write(dir.path()).unwrap();
        assert_eq!(Shard::read(dir.path()), Ok(Some(shard)));
        for bad in [
            "shard = 0\nof = 5\n",
            "shard = 1\n",
            "shard = 1\nof = 2\nx = 1\n",
        ] {
            std::fs::write(dir.path().join(SHARD_FILE), bad).unwrap();
            let err = Shard::read(dir.path()).expect_err(bad);
            assert!(err.contains(SHARD_FILE), "{bad}: {err}");
        }
    }
}
