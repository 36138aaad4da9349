//! The campaign file: a base scenario, a grid of settings whose product is
//! the campaign's cells, J runs per cell, and the paper's values to print
//! beside ours. Everything is checked at load, before any run starts: every
//! cell's scenario is built and validated here, so a typo in the grid cannot
//! surface hours into a campaign.
//!
//! A grid key is a dotted scenario key, set with [`scenario::set_key`], the
//! same code as `swarm run --set`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use swarm_engine::scenario::{self, Scenario, ScenarioError};
use swarm_model::streams::splitmix64;
use toml::{Table, Value};

use swarm_results::shown::{cut, cut_lines};

mod file;
mod grid;
mod paper;
mod resolve;

use file::CampaignFile;

/// J when the file does not say.
pub const DEFAULT_RUNS: u32 = 20;
/// Most cells in one campaign: a grid's product grows fast, and every cell
/// is built and validated at load.
pub const MAX_CELLS: usize = 100_000;

/// Why a campaign file was refused; every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    #[error("cannot read campaign file {}: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Bad TOML syntax, an unknown key or a wrong type of a campaign key;
    /// `detail` is the toml crate's message, which names the key and line.
    #[error("{}: {detail}", path.display())]
    Parse { path: PathBuf, detail: String },
    /// A campaign key with a value it cannot take; `key` is e.g. `runs`,
    /// `[grid] robots` or `paper[1].success`.
    #[error("{}: {key} = {value}: {reason}", path.display())]
    Invalid {
        path: PathBuf,
        key: String,
        value: String,
        reason: String,
    },
    /// The base scenario or a cell's scenario is not valid; the scenario
    /// error's origin says which (`[base]`, `[grid] robots = "ten"`, a cell).
    #[error("{}: {source}", path.display())]
    Scenario {
        path: PathBuf,
        #[source]
        source: ScenarioError,
    },
}

/// A loaded, fully validated campaign.
#[derive(Debug, Clone, PartialEq)]
pub struct Campaign {
    pub name: String,
    /// The campaign file.
    pub source: PathBuf,
    /// J: runs per cell.
    pub runs: u32,
    pub seed: u64,
    /// The grid's keys in file order, each with its values in file order.
    pub axes: Vec<(String, Vec<Value>)>,
    /// Names for some axes' values (`[labels]`).
    pub labels: BTreeMap<String, Vec<String>>,
    /// The grid's product, the first axis varying slowest.
    pub cells: Vec<Cell>,
    /// The base scenario table (the file's or the inline one) before any
    /// grid value.
    pub base: Table,
    /// Summary fields tabulated beside the built-in columns
    /// (`metrics = [...]`, [`crate::metrics`]).
    pub metrics: Vec<String>,
}

/// One combination of grid values.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// Position in [`Campaign::cells`].
    pub index: usize,
    /// One (key, value) per axis, in axis order.
    pub settings: Vec<(String, Value)>,
    /// Each setting as the tables show it (its `[labels]` name, or the value).
    pub shown: Vec<String>,
    /// Base + settings, validated; the runner replaces the seed per run.
    pub scenario: Scenario,
    pub paper: Option<PaperValues>,
}

/// The paper's Monte-Carlo scores for a cell, each optional.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct PaperValues {
    /// m(S).
    pub success: Option<f64>,
    /// m(Tr), s.
    pub rendezvous_time_s: Option<f64>,
    /// m(Tc), s.
    pub wall_s: Option<f64>,
}

impl Cell {
    /// `key=value` per axis, e.g. `controller.kind=P robots=5`.
    pub fn label(&self) -> String {
        self.settings
            .iter()
            .enumerate()
            .map(|(i, (key, value))| {
                let shown = self
                    .shown
                    .get(i)
                    .cloned()
                    .unwrap_or_else(|| value_text(value));
                format!("{key}={shown}")
            })
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// The cell's scenario with the run's seed.
    pub fn scenario_for_run(&self, seed: u64) -> Scenario {
        Scenario {
            seed,
            ..self.scenario.clone()
        }
    }
}

/// A grid value as shown in labels and tables: strings bare (`P`), anything
/// else as TOML (`5`, `0.01`, `[1, 2]`).
pub fn value_text(value: &Value) -> String {
    match value {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// The seed of run j of every cell: common random numbers, so that cells
/// differ only in their settings. SplitMix64's finalizer is a bijection, so
/// the mix of one campaign seed with distinct j is distinct; the top bit is
/// dropped so that a seed fits TOML's signed integers and a run can be
/// replayed from a scenario file.
pub fn run_seed(campaign_seed: u64, run: u32) -> u64 {
    splitmix64(splitmix64(campaign_seed) ^ u64::from(run)) >> 1
}

/// Reads and validates a campaign file; `runs_override` (`--runs`) replaces
/// its `runs`.
pub fn load(path: &Path, runs_override: Option<u32>) -> Result<Campaign, CampaignError> {
    let text = std::fs::read_to_string(path).map_err(|source| CampaignError::Read {
        path: path.to_owned(),
        source,
    })?;
    from_toml_str(&text, path, runs_override)
}

/// [`load`] of a text; `source` names the file in errors, gives the default
/// name (its stem) and the folder a `scenario` path is relative to.
pub fn from_toml_str(
    text: &str,
    source: &Path,
    runs_override: Option<u32>,
) -> Result<Campaign, CampaignError> {
    let invalid =
        |key: &str, value: &dyn std::fmt::Display, reason: String| CampaignError::Invalid {
            path: source.to_owned(),
            key: cut(key),
            value: cut(&value.to_string()),
            reason: cut_lines(&reason),
        };
    let scenario_error = |source_error| CampaignError::Scenario {
        path: source.to_owned(),
        source: source_error,
    };
    let file: CampaignFile = toml::from_str(text).map_err(|e| CampaignError::Parse {
        path: source.to_owned(),
        detail: cut_lines(e.to_string().trim_end()),
    })?;

    let name = file.name.unwrap_or_else(|| {
        source.file_stem().map_or_else(
            || "campaign".to_owned(),
            |s| s.to_string_lossy().into_owned(),
        )
    });
    let (runs_key, runs) = match runs_override {
        Some(runs) => ("--runs", runs),
        None => ("runs", file.runs.unwrap_or(DEFAULT_RUNS)),
    };
    if runs == 0 {
        return Err(invalid(
            runs_key,
            &runs,
            "a cell needs at least one run".into(),
        ));
    }

    let (base, base_origin, base_file) = match (file.scenario, file.base) {
        (Some(path), Some(_)) => {
            return Err(invalid(
                "scenario",
                &Value::from(path),
                "give a base scenario file or an inline [base], not both".into(),
            ));
        }
        (Some(path), None) => {
            let resolved = source.parent().unwrap_or(Path::new("")).join(&path);
            let table = scenario::read_table(&resolved)
                .map_err(|e| invalid("scenario", &Value::from(path.as_str()), e.to_string()))?;
            (
                table,
                format!("scenario = {}", Value::from(path)),
                Some(resolved),
            )
        }
        (None, Some(table)) => (table, "[base]".to_owned(), None),
        (None, None) => (Table::new(), "[base]".to_owned(), None),
    };
    // Unknown keys and wrong types of the base itself are its own fault; its
    // ranges are checked in every cell, where grid values may change them.
    grid::deserializes(&base, &base_origin).map_err(scenario_error)?;

    let axes = grid::axes(&file.grid, &base, &invalid, &scenario_error)?;
    let mut cells = grid::cells(&axes, &base, &base_origin, &invalid, &scenario_error)?;
    // `[[agent]]`s run in the folder of the file that names them: the base
    // scenario file's, unless the grid gives `agent` or one of its
    // elements (or the base is inline), the campaign file's.
    let agent_dir = match &base_file {
        Some(file) if !axes.iter().any(|(key, _)| scenario::gives_agents(key)) => {
            scenario::folder_of(file)
        }
        _ => scenario::folder_of(source),
    };
    for cell in &mut cells {
        cell.scenario.set_agent_dir(&agent_dir);
    }
    paper::attach(&file.paper, &mut cells, &invalid)?;
    for (key, names) in &file.labels {
        let Some((_, values)) = axes.iter().find(|(k, _)| k == key) else {
            return Err(invalid(
                &format!("labels.{key}"),
                &"…",
                "no such grid key".into(),
            ));
        };
        if names.len() != values.len() {
            return Err(invalid(
                &format!("labels.{key}"),
                &names.len(),
                format!("needs one name per grid value ({})", values.len()),
            ));
        }
    }
    for cell in &mut cells {
        cell.shown = cell
            .settings
            .iter()
            .map(|(key, value)| {
                let position = axes
                    .iter()
                    .find(|(k, _)| k == key)
                    .and_then(|(_, values)| values.iter().position(|v| v == value));
                match (file.labels.get(key), position) {
                    (Some(names), Some(i)) => names[i].clone(),
                    _ => value_text(value),
                }
            })
            .collect();
    }

    crate::metrics::check(&file.metrics)
        .map_err(|(key, value, reason)| invalid(&key, &value, reason))?;
    Ok(Campaign {
        name,
        source: source.to_owned(),
        runs,
        seed: file.seed.unwrap_or(1),
        axes,
        labels: file.labels,
        cells,
        base,
        metrics: file.metrics,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Names the campaign in tests; it need not exist, but its folder holds
    /// paper.toml for `scenario = "paper.toml"`.
    const SOURCE: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/test-campaign.toml"
    );

    fn parse(text: &str) -> Result<Campaign, CampaignError> {
        from_toml_str(text, Path::new(SOURCE), None)
    }

    fn labels(campaign: &Campaign) -> Vec<String> {
        campaign.cells.iter().map(Cell::label).collect()
    }

    #[test]
    fn shipped_campaign_files_load() {
        let cases = [
            ("table1.toml", 8, 200),
            ("table2.toml", 3, 200),
            ("study-nmin.toml", 5, 200),
            ("study-beta.toml", 4, 200),
            ("study-delay.toml", 18, 40),
        ];
        let folder = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios"));
        for (file, cells, runs) in cases {
            let campaign = load(&folder.join(file), None).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(campaign.cells.len(), cells, "{file}");
            assert_eq!(campaign.runs, runs, "{file}");
            assert_eq!(campaign.name, file.trim_end_matches(".toml"), "{file}");
        }
        let table1 = load(&folder.join("table1.toml"), None).expect("loads");
        assert!(table1.cells.iter().all(|cell| cell.paper.is_some()));
        assert_eq!(table1.cells[0].label(), "controller.kind=P robots=5");
        assert_eq!(
            table1.cells[0].paper,
            Some(PaperValues {
                success: Some(1.0),
                rendezvous_time_s: Some(70.0),
                wall_s: Some(0.1),
            })
        );
        assert_eq!(table1.cells[7].label(), "controller.kind=R robots=20");
        assert_eq!(table1.cells[7].paper.and_then(|p| p.wall_s), None);
    }

    #[test]
    fn defaults_are_one_cell_of_the_paper_scenario() {
        for text in ["", "[grid]", "[base]"] {
            let campaign = parse(text).unwrap_or_else(|e| panic!("{text:?}: {e}"));
            assert_eq!(campaign.name, "test-campaign");
            assert_eq!((campaign.runs, campaign.seed), (DEFAULT_RUNS, 1));
            assert_eq!(campaign.cells.len(), 1);
            let cell = &campaign.cells[0];
            assert_eq!((cell.index, cell.label()), (0, String::new()));
            assert_eq!(cell.scenario, Scenario::default());
            assert_eq!(campaign.total_runs(), 20);
        }
    }

    #[test]
    fn cells_are_the_product_first_axis_slowest() {
        let campaign = parse(
            "name = \"t\"\nruns = 3\nseed = 9\n[grid]\n\
             \"controller.kind\" = [\"P\", \"R\"]\nrobots = [5, 10, 15]",
        )
        .expect("valid");
        assert_eq!(
            labels(&campaign),
            [
                "controller.kind=P robots=5",
                "controller.kind=P robots=10",
                "controller.kind=P robots=15",
                "controller.kind=R robots=5",
                "controller.kind=R robots=10",
                "controller.kind=R robots=15",
            ]
        );
        assert_eq!(
            (campaign.name.as_str(), campaign.runs, campaign.seed),
            ("t", 3, 9)
        );
        assert_eq!(campaign.total_runs(), 18);
        let axis_keys: Vec<&str> = campaign.axes.iter().map(|(k, _)| k.as_str()).collect();
        assert_eq!(axis_keys, ["controller.kind", "robots"]);
        for (index, cell) in campaign.cells.iter().enumerate() {
            assert_eq!(cell.index, index);
        }
        let last = &campaign.cells[5].scenario;
        assert_eq!(last.controller.kind, scenario::ControllerKind::R);
        assert_eq!(last.robots, 15);
    }

    #[test]
    fn grid_base_and_overrides_combine() {
        // A dotted key unquoted means the same as quoted.
        let nested = parse("[grid]\nradar.noise_km = [0.1, 1]").expect("valid");
        let quoted = parse("[grid]\n\"radar.noise_km\" = [0.1, 1]").expect("valid");
        assert_eq!(nested.cells, quoted.cells);
        assert_eq!(nested.cells[1].scenario.radar.noise_km, 1.0);

        // Grid values override the inline base, which overrides the defaults.
        let campaign =
            parse("[base]\nrobots = 7\nradar.noise_km = 0.5\n[grid]\nrobots = [3]").expect("valid");
        let scenario = &campaign.cells[0].scenario;
        assert_eq!((scenario.robots, scenario.radar.noise_km), (3, 0.5));

        // A scenario file is relative to the campaign file.
        let campaign = parse("scenario = \"paper.toml\"").expect("valid");
        assert!(campaign.base.contains_key("controller"));
        assert_eq!(campaign.cells[0].scenario, Scenario::default());

        let campaign = from_toml_str("runs = 200", Path::new(SOURCE), Some(3)).expect("valid");
        assert_eq!(campaign.runs, 3);
    }

    #[test]
    fn an_axis_of_cases_sets_several_keys_per_value_and_reloads() {
        let campaign = parse(
            "[grid]\nvariant = [{ \"controller.kind\" = \"P\" }, \
             { controller.kind = \"P\", radar.max_range_km = 10.0 }, { \"controller.kind\" = \"R\" }]\n\
             failure = [[], [{ at_s = 0.0, kill = 2 }]]\n\
             [labels]\nvariant = [\"P\", \"P, S_u = 10\", \"R\"]\n",
        )
        .expect("valid");
        assert_eq!(campaign.cells.len(), 6);
        let s = |i: usize| &campaign.cells[i].scenario;
        assert_eq!(
            (s(0).controller.kind, s(0).radar.max_range_km),
            (scenario::ControllerKind::P, 50.0)
        );
        assert_eq!(
            (s(2).controller.kind, s(2).radar.max_range_km),
            (scenario::ControllerKind::P, 10.0)
        );
        assert_eq!(s(3).failure.len(), 1);
        assert_eq!(s(4).controller.kind, scenario::ControllerKind::R);
        assert!(
            labels(&campaign)[2].starts_with("variant=P, S_u = 10 "),
            "{:?}",
            labels(&campaign)
        );
        let again =
            from_toml_str(&campaign.resolved_toml(), Path::new(SOURCE), None).expect("reloads");
        assert_eq!(again.cells, campaign.cells);

        for (text, needle) in [
            (
                "[grid]\nvariant = [{ \"controller.kind\" = \"P\" }, \"R\"]",
                "an axis of cases",
            ),
            ("[grid]\nvariant = [{}]", "at least one key"),
            (
                "[grid]\nvariant = [{ \"controller.kidn\" = \"P\" }]",
                "kidn",
            ),
            ("[grid]\nvariant = [{ \"robots\" = 0 }]", "robots"),
        ] {
            let err = parse(text).expect_err(text).to_string();
            assert!(err.contains(needle), "{text}: {err}");
        }
    }

    #[test]
    fn clock_and_delay_keys_are_swept_like_any_other() {
        let campaign = parse(
            "[base]\nclock.mode = \"realtime\"\n[grid]\n\"clock.late\" = [\"zero\", \"hold\"]\n\
             \"clock.time_scale\" = [10, 100]\n\"delay.mean_ms\" = [0, 20]\n\
             robot_delay = [[], [{ id = 2, fixed_ms = 150.0 }]]\n\"delay.distribution\" = [\"exponential\"]\n",
        )
        .expect("valid");
        assert_eq!(campaign.cells.len(), 16);
        let last = &campaign.cells[15].scenario;
        assert_eq!(last.clock.late, scenario::LatePolicy::Hold);
        assert_eq!((last.clock.time_scale, last.delay.mean_ms), (100.0, 20.0));
        assert_eq!(last.delay_of(2).fixed_ms, 150.0);
        assert_eq!(last.clock.mode, scenario::ClockMode::Realtime);
        let bad = parse("[grid]\n\"clock.time_scale\" = [10, 0]")
            .unwrap_err()
            .to_string();
        assert!(bad.contains("clock.time_scale = 0"), "{bad}");
    }

    #[test]
    fn cell_helpers() {
        let campaign = parse(
            "[grid]\n\"controller.kind\" = [\"P\"]\n\"radar.noise_km\" = [0.01]\nrobots = [5]",
        )
        .expect("valid");
        let cell = &campaign.cells[0];
        assert_eq!(
            cell.label(),
            "controller.kind=P radar.noise_km=0.01 robots=5"
        );
        let json = serde_json::Value::Object(cell.settings_json());
        assert_eq!(
            json,
            serde_json::json!({"controller.kind": "P", "radar.noise_km": 0.01, "robots": 5})
        );
        let run = cell.scenario_for_run(42);
        assert_eq!(run.seed, 42);
        assert_eq!(Scenario { seed: 1, ..run }, cell.scenario);
    }

    #[test]
    fn run_seeds_are_distinct_and_stable() {
        for campaign_seed in [0, 1, 2, i64::MAX as u64] {
            let mut seeds: Vec<u64> = (0..10_000).map(|j| run_seed(campaign_seed, j)).collect();
            assert!(seeds.iter().all(|s| *s <= i64::MAX as u64));
            seeds.sort_unstable();
            seeds.dedup();
            assert_eq!(seeds.len(), 10_000, "campaign seed {campaign_seed}");
        }
        assert_ne!(run_seed(1, 0), run_seed(2, 0));
        // Pinned: a resumed campaign must give its runs the same seeds.
        assert_eq!(run_seed(1, 0), 3_395_948_882_924_712_079);
    }

    #[test]
    fn resolved_toml_reloads_to_the_same_cells() {
        let text = "name = \"t\"\nruns = 4\nseed = 3\nscenario = \"paper.toml\"\n\
                    [grid]\n\"controller.kind\" = [\"P\", \"R\"]\nradar.noise_km = [0.01, 1]\n\
                    [[paper]]\ncell = { \"controller.kind\" = \"P\", \"radar.noise_km\" = 1 }\n\
                    success = 0.9\nrendezvous_time_s = 113\n";
        let campaign = parse(text).expect("valid");
        let resolved = campaign.resolved_toml();
        assert_eq!(resolved, campaign.resolved_toml(), "deterministic");
        assert!(!resolved.contains("scenarios"), "no path in:\n{resolved}");
        let elsewhere = std::env::temp_dir().join("elsewhere/campaign.toml");
        let again = from_toml_str(&resolved, &elsewhere, None)
            .unwrap_or_else(|e| panic!("{e}\n{resolved}"));
        assert_eq!(again.cells, campaign.cells);
        assert_eq!(again.axes, campaign.axes);
        assert_eq!((again.name.as_str(), again.runs, again.seed), ("t", 4, 3));
        assert_eq!(again.resolved_toml(), resolved, "a fixed point");
        assert_eq!(
            campaign.cells[1].paper.and_then(|p| p.success),
            Some(0.9),
            "{resolved}"
        );

        // The base's key order does not matter; the grid's does.
        let a = parse("[base]\nrobots = 5\nseed = 2\n[base.radar]\nnoise_km = 1").expect("valid");
        let b = parse("[base]\nseed = 2\nrobots = 5\n[base.radar]\nnoise_km = 1").expect("valid");
        assert_eq!(a.resolved_toml(), b.resolved_toml());
        let runs_override = from_toml_str(text, Path::new(SOURCE), Some(7)).expect("valid");
        assert_ne!(runs_override.resolved_toml(), resolved);
    }

    #[test]
    fn invalid_campaigns_are_refused_naming_file_key_and_problem() {
        let cases: &[(&str, &[&str])] = &[
            ("foo = 1", &["foo", "unknown field"]),
            ("runs = 0", &["runs = 0", "at least one run"]),
            ("runs = -1", &["runs", "line 1"]),
            ("runs = \"many\"", &["runs", "invalid type"]),
            (
                "scenario = \"paper.toml\"\n[base]\nrobots = 5",
                &["scenario = \"paper.toml\"", "not both"],
            ),
            (
                "scenario = \"no-such.toml\"",
                &[
                    "scenario = \"no-such.toml\"",
                    "cannot read",
                    "scenarios/no-such.toml",
                ],
            ),
            ("[base]\nrobts = 5", &["[base]", "robts", "unknown field"]),
            (
                "[base]\nrobots = 0",
                &["[base]", "robots = 0", "at least one"],
            ),
            ("[grid]\nrobots = []", &["[grid] robots = []", "empty list"]),
            ("[grid]\nrobots = 5", &["[grid] robots = 5", "a list"]),
            (
                "[grid]\nrobts = [5]",
                &["[grid] robts = 5", "unknown field"],
            ),
            (
                "[grid]\n\"radar.rnage_km\" = [1]",
                &["[grid] radar.rnage_km = 1", "rnage_km", "unknown field"],
            ),
            (
                "[grid]\nrobots = [\"ten\"]",
                &["[grid] robots = \"ten\"", "invalid type"],
            ),
            (
                "[grid]\nrobots = [5, 0]",
                &["[grid] cell robots=0", "robots = 0", "at least one"],
            ),
            (
                "[grid]\nrobots = [5]\n\"dynamics.anchor\" = [6]",
                &[
                    "cell robots=5 dynamics.anchor=6",
                    "dynamics.anchor = 6",
                    "1..=5",
                ],
            ),
            (
                "[grid]\n\"robots.x\" = [1]",
                &["[grid] robots.x = 1", "`robots` is not a table"],
            ),
            (
                // A case's keys are set from the scenario's root.
                "[grid]\nradar = [{ noise_km = 1 }]",
                &["[grid] radar", "unknown field `noise_km`"],
            ),
            (
                "[grid]\nrobots = [1979-05-27]",
                &["[grid] robots", "a grid value is a number"],
            ),
            (
                "[grid]\nrobots = [[1, 2]]",
                &["[grid] robots = [1, 2]", "invalid type"],
            ),
            (
                "[grid]\n\"controller.kind\" = [\"P\", \"R\", \"P\"]",
                &["[grid] controller.kind = \"P\"", "listed twice"],
            ),
            ("[grid]\n\"radar.noise_km\" = [1, 1.0]", &["listed twice"]),
            ("[grid]\nseed = [1, 2]", &["[grid] seed", "own seed"]),
            (
                "[grid]\n\"radar.noise_km\" = [1]\nradar.noise_km = [2]",
                &["[grid] radar.noise_km", "given twice"],
            ),
            (
                "[grid]\nrobots = [5]\n[[paper]]\ncell = { robots = 7 }\nsuccess = 1",
                &["paper[0].cell", "robots", "7", "matches no cell"],
            ),
            (
                "[grid]\nrobots = [5]\n\"controller.kind\" = [\"P\"]\n\
                 [[paper]]\ncell = { robots = 5 }",
                &["paper[0].cell", "matches no cell"],
            ),
            (
                "[grid]\nrobots = [5]\n[[paper]]\ncell = { robots = 5 }\n\
                 [[paper]]\ncell = { robots = 5 }",
                &["paper[1].cell", "paper[0] already"],
            ),
            (
                "[[paper]]\nsuccess = nan",
                &["paper[0].success = NaN", "finite"],
            ),
            (
                "[[paper]]\nrendezvous_time_s = inf",
                &["paper[0].rendezvous_time_s = inf", "finite"],
            ),
            (
                "[[paper]]\nsuccess = 1.5",
                &["paper[0].success = 1.5", "[0, 1]"],
            ),
            ("[[paper]]\nsucces = 1", &["succes", "unknown field"]),
        ];
        for (text, needles) in cases {
            let message = match parse(text) {
                Ok(campaign) => panic!("{text:?}: accepted as {campaign:?}"),
                Err(error) => error.to_string(),
            };
            for needle in needles.iter().chain(&["test-campaign.toml"]) {
                assert!(
                    message.contains(needle),
                    "{text:?}: message lacks {needle:?}:\n{message}"
                );
            }
        }

        let zero = from_toml_str("runs = 5", Path::new(SOURCE), Some(0)).expect_err("refused");
        assert!(zero.to_string().contains("--runs = 0"), "{zero}");
        let missing = load(Path::new("/no/such/campaign.toml"), None).expect_err("refused");
        assert!(
            missing.to_string().contains("/no/such/campaign.toml"),
            "{missing}"
        );
    }

    #[test]
    fn agents_run_in_the_folder_of_the_file_that_names_them() {
        let dir = tempfile::tempdir().unwrap();
        let root = dir.path().canonicalize().unwrap();
        std::fs::create_dir(root.join("scenarios")).unwrap();
        std::fs::write(
            root.join("scenarios/base.toml"),
            "robots = 4\n[[agent]]\nid = 2\ncommand = [\"./agent\"]\n",
        )
        .unwrap();
        let campaign_file = root.join("campaigns/c.toml");
        let agent_dirs = |text: &str| -> Vec<PathBuf> {
            let campaign =
                from_toml_str(text, &campaign_file, None).unwrap_or_else(|e| panic!("{e}"));
            campaign
                .cells
                .iter()
                .flat_map(|c| c.scenario.agent.iter().map(|a| a.dir.clone()))
                .collect()
        };
        std::fs::create_dir(root.join("campaigns")).unwrap();
        // The base scenario file's agents: its folder.
        let from_file = agent_dirs(
            "scenario = \"../scenarios/base.toml\"\n[grid]\ncontroller.kind = [\"P\", \"R\"]\n",
        );
        assert_eq!(from_file, vec![root.join("scenarios"); 2]);
        // An inline base's, or the grid's: the campaign file's folder.
        let inline =
            agent_dirs("[base]\nrobots = 4\n[[base.agent]]\nid = 2\ncommand = [\"./agent\"]\n");
        assert_eq!(inline, vec![root.join("campaigns")]);
        let grid = agent_dirs(
            "scenario = \"../scenarios/base.toml\"\n[grid]\nagent = [[], [{ id = 3, command = [\"./other\"] }]]\n",
        );
        assert_eq!(grid, vec![root.join("campaigns")]);
        // An axis of one of the file's agents' params leaves them the
        // file's. (An axis whose values are tables is an axis of cases,
        // set from the root: it cannot give a whole element.)
        let param = agent_dirs(
            "scenario = \"../scenarios/base.toml\"\n[grid]\n\"agent.0.params.k\" = [1, 3]\n",
        );
        assert_eq!(param, vec![root.join("scenarios"); 2]);
        // The resolved campaign does not name the folder.
        let campaign = from_toml_str(
            "scenario = \"../scenarios/base.toml\"",
            &campaign_file,
            None,
        )
        .unwrap();
        let resolved = campaign.resolved_toml();
        assert!(!resolved.contains(&*root.to_string_lossy()), "{resolved}");
    }

    #[test]
    fn a_huge_value_is_echoed_cut_short_with_its_key_and_line() {
        let huge = "x".repeat(200_000);
        let cases = [
            // A TOML syntax error quotes its line.
            (format!("[grid]\nrobots = [3]\nname = \"{huge}\n"), "line 3"),
            // A value refused by the campaign.
            (format!("[grid]\nrobots = \"{huge}\"\n"), "[grid] robots"),
        ];
        for (text, needle) in cases {
            let err = parse(&text).unwrap_err().to_string();
            let shown = swarm_results::shown::cut(&err);
            assert!(err.contains(needle), "lacks {needle:?}: {shown}");
            assert!(err.len() < 4000, "{} bytes: {shown}", err.len());
        }
        // A value the scenario refuses: the origin the campaign gives it
        // names the key and the value cut (the scenario's own message is
        // the scenario's to cut).
        let err = parse(&format!("[grid]\nrobots = [\"{huge}\"]\n"))
            .unwrap_err()
            .to_string();
        let shown = swarm_results::shown::cut(&err);
        assert!(err.contains("[grid] robots = \"xxx"), "{shown}");
        assert!(
            err.len() < huge.len() + 4000,
            "{} bytes: {shown}",
            err.len()
        );
    }
}
