//! A campaign's results per cell (MODEL.md's m(S), m(Tr), m(Tc) with their
//! intervals), as `table.md` to read beside the paper and `table.csv` to
//! plot. Pure: records in, text out.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::config::{Campaign, PaperValues};
use super::record::RunRecord;
use super::stats::{Z95, mean_interval, wilson_interval};

/// The scores of one cell over its runs.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CellStats {
    /// The cell's label, e.g. `controller.kind=P robots=5`.
    pub cell: String,
    /// (grid key, value as text), one per axis.
    pub settings: Vec<(String, String)>,
    /// Runs that completed.
    pub runs: usize,
    /// Runs that could not complete (a process died, a stall): counted here
    /// and left out of every mean, since they say nothing about the model.
    pub failed: usize,
    /// m(S) and its 95 % Wilson interval; NaN, (0, 1) without completed runs.
    pub success: f64,
    pub success_lo: f64,
    pub success_hi: f64,
    /// m(Tr), a run that did not meet counting as its horizon T, ± 95 %.
    pub tr_mean: f64,
    pub tr_half_width: f64,
    /// m(Tc): mean wall-clock seconds of ticking.
    pub tc_mean: f64,
    /// Mean robots destroyed per completed run.
    pub deaths_mean: f64,
    /// m(split): share of completed runs whose true graph split.
    pub split: f64,
    /// m(recovered): share of the runs that split in which every split
    /// recovered (NaN when none split).
    pub recovered: f64,
    /// Mean time to recover (s) over the runs that split and recovered.
    pub ttr_mean: f64,
    pub paper: Option<PaperValues>,
}

impl CellStats {
    /// Whether the failure columns say anything (a run lost a robot or split).
    fn has_failures(&self) -> bool {
        self.deaths_mean > 0.0 || self.split > 0.0
    }
}

/// One [`CellStats`] per cell, in cell order. Records are matched to cells
/// by `cell_index` (others are ignored); of several records of one run (a
/// failed run retried on resume) the last counts.
pub fn cell_stats(campaign: &Campaign, records: &[RunRecord]) -> Vec<CellStats> {
    let mut latest: BTreeMap<(usize, u32), &RunRecord> = BTreeMap::new();
    for record in records {
        if record.cell_index < campaign.cells.len() {
            latest.insert((record.cell_index, record.run), record);
        }
    }
    campaign
        .cells
        .iter()
        .enumerate()
        .map(|(index, cell)| {
            let runs: Vec<&RunRecord> = latest
                .range((index, 0)..=(index, u32::MAX))
                .map(|(_, record)| *record)
                .collect();
            let completed: Vec<_> = runs.iter().filter_map(|r| r.completed()).collect();
            let n = completed.len();
            let successes = completed.iter().filter(|s| s.success).count();
            let (success_lo, success_hi) = wilson_interval(successes as u64, n as u64, Z95);
            let tr: Vec<f64> = completed
                .iter()
                .map(|s| match (s.success, s.rendezvous_time_s) {
                    (true, Some(t)) => t,
                    _ => s.horizon_s,
                })
                .collect();
            let tr = mean_interval(&tr, Z95);
            let tc: Vec<f64> = completed.iter().map(|s| s.wall_s).collect();
            let deaths: Vec<f64> = completed.iter().map(|s| s.deaths.len() as f64).collect();
            let split: Vec<f64> = completed
                .iter()
                .map(|s| f64::from(u8::from(s.split)))
                .collect();
            let recovered: Vec<f64> = completed
                .iter()
                .filter(|s| s.split)
                .map(|s| f64::from(u8::from(s.recovered)))
                .collect();
            let ttr: Vec<f64> = completed
                .iter()
                .filter(|s| s.split && s.recovered)
                .filter_map(|s| s.time_to_recover_s)
                .collect();
            CellStats {
                cell: cell.label(),
                settings: cell
                    .settings
                    .iter()
                    .zip(&cell.shown)
                    .map(|((key, _), shown)| (key.clone(), shown.clone()))
                    .collect(),
                runs: n,
                failed: runs.len() - n,
                success: if n == 0 {
                    f64::NAN
                } else {
                    successes as f64 / n as f64
                },
                success_lo,
                success_hi,
                tr_mean: tr.mean,
                tr_half_width: tr.half_width,
                tc_mean: mean_interval(&tc, Z95).mean,
                deaths_mean: mean_interval(&deaths, Z95).mean,
                split: mean_interval(&split, Z95).mean,
                recovered: mean_interval(&recovered, Z95).mean,
                ttr_mean: mean_interval(&ttr, Z95).mean,
                paper: cell.paper,
            }
        })
        .collect()
}

/// The table as Markdown: one row per cell, the paper's values beside ours
/// when the campaign has any.
pub fn table_markdown(campaign: &Campaign, stats: &[CellStats]) -> String {
    let with_paper = stats.iter().any(|s| s.paper.is_some());
    let with_failures = stats.iter().any(CellStats::has_failures);
    let mut header: Vec<String> = campaign.axes.iter().map(|(key, _)| key.clone()).collect();
    header.extend(
        [
            "runs",
            "failed",
            "m(S) [95 % CI]",
            "m(Tr) s ± 95 %",
            "m(Tc) s",
        ]
        .map(String::from),
    );
    if with_failures {
        header
            .extend(["deaths", "m(split)", "m(recovered)", "time to recover s"].map(String::from));
    }
    if with_paper {
        header.extend(["paper m(S)", "paper m(Tr) s", "paper m(Tc) s"].map(String::from));
    }
    let mut text = format!(
        "# {}: J = {} runs per cell, seed {}\n\n",
        campaign.name, campaign.runs, campaign.seed
    );
    let row = |cells: &[String]| format!("| {} |\n", cells.join(" | "));
    text += &row(&header);
    text += &row(&vec!["---".to_owned(); header.len()]);
    for s in stats {
        let mut cells: Vec<String> = s
            .settings
            .iter()
            .map(|(_, v)| v.replace('|', "\\|"))
            .collect();
        cells.push(s.runs.to_string());
        cells.push(s.failed.to_string());
        cells.push(if s.success.is_nan() {
            "—".to_owned()
        } else {
            format!(
                "{:.3} [{:.3}, {:.3}]",
                s.success, s.success_lo, s.success_hi
            )
        });
        cells.push(if s.tr_mean.is_nan() {
            "—".to_owned()
        } else {
            format!("{:.1} ± {:.1}", s.tr_mean, s.tr_half_width)
        });
        cells.push(fixed(s.tc_mean, 3));
        if with_failures {
            cells.push(fixed(s.deaths_mean, 2));
            cells.push(fixed(s.split, 3));
            cells.push(fixed(s.recovered, 3));
            cells.push(fixed(s.ttr_mean, 1));
        }
        if with_paper {
            let paper = s.paper.unwrap_or_default();
            for value in [paper.success, paper.rendezvous_time_s, paper.wall_s] {
                cells.push(value.map_or_else(|| "—".to_owned(), |v| v.to_string()));
            }
        }
        text += &row(&cells);
    }
    text += "\nm(S): share of completed runs that met, with its 95 % Wilson interval. \
             m(Tr): mean rendezvous time, a run that did not meet counting as the horizon T, \
             ± 1.96·sd/√n. m(Tc): mean wall-clock time of the ticking. \
             Runs that could not complete are counted under `failed` and left out of the means.\n";
    if with_failures {
        text += "deaths: mean robots destroyed per run. m(split): share of runs whose true graph's \
                 weak components grew at some tick. m(recovered): share of the runs that split \
                 in which every split was followed by one component again. Time to recover: the \
                 last split's, mean over the runs that recovered.\n";
    }
    text
}

/// The table as CSV, full precision, an empty field for a missing value.
pub fn table_csv(stats: &[CellStats]) -> String {
    let mut header = vec!["cell".to_owned()];
    if let Some(first) = stats.first() {
        header.extend(first.settings.iter().map(|(key, _)| key.clone()));
    }
    header.extend(
        [
            "runs",
            "failed",
            "success",
            "success_lo",
            "success_hi",
            "tr_mean",
            "tr_half_width",
            "tc_mean",
            "deaths_mean",
            "split",
            "recovered",
            "ttr_mean",
            "paper_success",
            "paper_tr",
            "paper_tc",
        ]
        .map(String::from),
    );
    let mut text = String::new();
    let line = |text: &mut String, fields: &[String]| {
        let quoted: Vec<String> = fields.iter().map(|f| csv_field(f)).collect();
        let _ = writeln!(text, "{}", quoted.join(","));
    };
    line(&mut text, &header);
    for s in stats {
        let mut fields = vec![s.cell.clone()];
        fields.extend(s.settings.iter().map(|(_, value)| value.clone()));
        fields.push(s.runs.to_string());
        fields.push(s.failed.to_string());
        let paper = s.paper.unwrap_or_default();
        let numbers = [
            Some(s.success),
            Some(s.success_lo),
            Some(s.success_hi),
            Some(s.tr_mean),
            Some(s.tr_half_width),
            Some(s.tc_mean),
            Some(s.deaths_mean),
            Some(s.split),
            Some(s.recovered),
            Some(s.ttr_mean),
            paper.success,
            paper.rendezvous_time_s,
            paper.wall_s,
        ];
        fields.extend(numbers.map(|v| {
            v.filter(|v| !v.is_nan())
                .map_or_else(String::new, |v| v.to_string())
        }));
        line(&mut text, &fields);
    }
    text
}

fn fixed(value: f64, decimals: usize) -> String {
    if value.is_nan() {
        "—".to_owned()
    } else {
        format!("{value:.decimals$}")
    }
}

/// RFC 4180: quote a field holding a comma, quote or line break.
fn csv_field(field: &str) -> String {
    if field.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", field.replace('"', "\"\""))
    } else {
        field.to_owned()
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::campaign::config;
    use crate::score::{Corrections, Summary};

    fn summary(success: bool, rendezvous_time_s: Option<f64>, wall_s: f64) -> Summary {
        Summary {
            success,
            rendezvous_time_s,
            ticks: 0,
            robots: 5,
            alive: 5,
            controller: "P".into(),
            seed: 1,
            wall_s,
            startup_s: 0.0,
            horizon_s: 300.0,
            final_ranges_km: BTreeMap::new(),
            radar_energy: BTreeMap::new(),
            corrected_commands: Corrections::default(),
            corrected_commands_by_robot: BTreeMap::new(),
            deaths: Vec::new(),
            no_cut_vertex_ticks: Vec::new(),
            split: false,
            recovered: false,
            time_to_recover_s: None,
            splits: Vec::new(),
        }
    }

    fn record(cell_index: usize, run: u32, outcome: Result<Summary, String>) -> RunRecord {
        RunRecord {
            cell: serde_json::Map::new(),
            cell_index,
            run,
            seed: config::run_seed(1, run),
            outcome,
        }
    }

    /// Two cells, [P] with the paper's values and [R] with no runs yet.
    fn campaign() -> Campaign {
        let text = "name = \"t\"\nruns = 5\n[grid]\n\"controller.kind\" = [\"P\", \"R\"]\n\
                    robots = [5]\n[[paper]]\ncell = { \"controller.kind\" = \"P\", robots = 5 }\n\
                    success = 1\nrendezvous_time_s = 70\nwall_s = 0.1\n";
        config::from_toml_str(text, Path::new("t.toml"), None).expect("valid")
    }

    fn records() -> Vec<RunRecord> {
        vec![
            record(0, 0, Ok(summary(true, Some(70.0), 0.1))),
            record(0, 1, Ok(summary(true, Some(80.0), 0.2))),
            // Did not meet: counts as the horizon, 300 s.
            record(0, 2, Ok(summary(false, None, 0.3))),
            record(0, 3, Err("robot 3 died".into())),
            // Failed, then completed on resume: the later record counts.
            record(0, 4, Err("stalled".into())),
            record(0, 4, Ok(summary(true, Some(90.0), 0.4))),
            // No such cell.
            record(7, 0, Ok(summary(true, Some(1.0), 9.0))),
        ]
    }

    #[test]
    fn cell_stats_match_hand_computed_values() {
        let stats = cell_stats(&campaign(), &records());
        assert_eq!(stats.len(), 2);
        let p = &stats[0];
        assert_eq!(p.cell, "controller.kind=P robots=5");
        assert_eq!(
            p.settings,
            [
                ("controller.kind".into(), "P".into()),
                ("robots".into(), "5".into())
            ]
        );
        // Completed: Tr = 70, 80, 300 (failure = T), 90; one run could not complete.
        assert_eq!((p.runs, p.failed), (4, 1));
        assert_eq!(p.success, 0.75);
        // Wilson(3, 4): z²/n = 0.960365, denominator = 1.960365,
        // centre = (0.75 + 0.480182)/1.960365 = 0.627527,
        // half = 1.959964·√(0.046875 + 0.060023)/1.960365 = 0.326885.
        assert!((p.success_lo - 0.300642).abs() < 1e-5, "{p:?}");
        assert!((p.success_hi - 0.954413).abs() < 1e-5, "{p:?}");
        // Tr: mean 540/4 = 135; squared deviations 4225 + 3025 + 27225 + 2025
        // = 36500, sd = √(36500/3) = 110.302614, half = 1.959964·110.302614/2.
        assert_eq!(p.tr_mean, 135.0);
        assert!((p.tr_half_width - 108.094575).abs() < 1e-5, "{p:?}");
        // Tc: (0.1 + 0.2 + 0.3 + 0.4)/4.
        assert!((p.tc_mean - 0.25).abs() < 1e-12, "{p:?}");
        assert_eq!(p.paper.and_then(|v| v.rendezvous_time_s), Some(70.0));

        let r = &stats[1];
        assert_eq!((r.runs, r.failed, r.paper), (0, 0, None));
        assert!(r.success.is_nan() && r.tr_mean.is_nan() && r.tc_mean.is_nan());
        assert_eq!((r.success_lo, r.success_hi), (0.0, 1.0));
    }

    #[test]
    fn markdown_has_a_title_and_one_row_per_cell() {
        let campaign = campaign();
        let md = table_markdown(&campaign, &cell_stats(&campaign, &records()));
        assert!(md.starts_with("# t: J = 5 runs per cell, seed 1\n"), "{md}");
        for expected in [
            "| controller.kind | robots | runs | failed | m(S) [95 % CI] | m(Tr) s ± 95 % \
             | m(Tc) s | paper m(S) | paper m(Tr) s | paper m(Tc) s |\n",
            "| P | 5 | 4 | 1 | 0.750 [0.301, 0.954] | 135.0 ± 108.1 | 0.250 | 1 | 70 | 0.1 |\n",
            "| R | 5 | 0 | 0 | — | — | — | — | — | — |\n",
        ] {
            assert!(md.contains(expected), "lacks {expected:?}:\n{md}");
        }
        assert_eq!(
            md,
            table_markdown(&campaign, &cell_stats(&campaign, &records()))
        );

        // No paper values: no paper columns.
        let plain = config::from_toml_str("[grid]\nrobots = [5]", Path::new("p.toml"), None)
            .expect("valid");
        let md = table_markdown(&plain, &cell_stats(&plain, &[]));
        assert!(
            md.contains("| robots | runs |") && !md.contains("paper"),
            "{md}"
        );
    }

    #[test]
    fn csv_has_a_header_and_one_row_per_cell() {
        let campaign = campaign();
        let csv = table_csv(&cell_stats(&campaign, &records()));
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(
            lines,
            [
                "cell,controller.kind,robots,runs,failed,success,success_lo,success_hi,\
                 tr_mean,tr_half_width,tc_mean,deaths_mean,split,recovered,ttr_mean,\
                 paper_success,paper_tr,paper_tc",
                &format!(
                    "controller.kind=P robots=5,P,5,4,1,0.75,{},{},135,{},0.25,0,0,,,1,70,0.1",
                    stats_of(&campaign).success_lo,
                    stats_of(&campaign).success_hi,
                    stats_of(&campaign).tr_half_width
                ),
                "controller.kind=R robots=5,R,5,0,0,,0,1,,,,,,,,,,",
            ]
        );
        assert_eq!(csv_field("plain"), "plain");
        assert_eq!(csv_field("[1, 2]"), "\"[1, 2]\"");
        assert_eq!(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
    }

    fn stats_of(campaign: &Campaign) -> CellStats {
        cell_stats(campaign, &records()).remove(0)
    }
}
