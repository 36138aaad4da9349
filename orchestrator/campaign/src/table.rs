//! A campaign's results per cell (m(S), m(Tr), m(Tc) with their
//! intervals, and the failure scores), as `table.md` to read beside the
//! paper and `table.csv` to plot. Pure: records in, rows and text out.

use std::collections::BTreeMap;

use swarm_results::{CellRow, RunRecord};

use crate::config::Campaign;
use crate::stats::{Z95, mean_interval, wilson_interval};

/// A NaN (a mean of nothing) is no value.
fn value(v: f64) -> Option<f64> {
    (!v.is_nan()).then_some(v)
}

/// One row per cell, in cell order. Records are matched to cells by
/// `cell_index` (others are ignored); of several records of one run (a
/// failed run retried on resume) the last counts. Runs that could not
/// complete are counted under `failed` and left out of every mean, since
/// they say nothing about the model.
pub fn cell_rows(campaign: &Campaign, records: &[RunRecord]) -> Vec<CellRow> {
    let mut latest: BTreeMap<(usize, u32), &RunRecord> = BTreeMap::new();
    for record in records {
        if record.cell_index < campaign.cells.len() {
            latest.insert((record.cell_index, record.run), record);
        }
    }
    let every_completed: Vec<_> = latest.values().filter_map(|r| r.completed()).collect();
    let shares = crate::metrics::shares(&campaign.metrics, &every_completed);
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
            // The task's criterion: the rendezvous's, or another task's own.
            let successes = completed.iter().filter(|s| s.task_success()).count();
            let (success_lo, success_hi) = wilson_interval(successes as u64, n as u64, Z95);
            // A run that did not meet counts as its horizon T.
            let tr: Vec<f64> = completed
                .iter()
                .map(|s| s.time_to_success_s().unwrap_or(s.horizon_s))
                .collect();
            // The mean lies in [0, T]: its interval cut to [0, T] covers it
            // as often, and shows no impossible time.
            let horizon = completed.iter().map(|s| s.horizon_s).fold(0.0, f64::max);
            let tr = mean_interval(&tr, Z95);
            let tr_bounds = value(tr.mean).map(|mean| {
                let half = tr.half_width;
                ((mean - half).max(0.0), (mean + half).min(horizon))
            });
            let mean = |values: Vec<f64>| value(mean_interval(&values, Z95).mean);
            let share = |flags: Vec<bool>| {
                mean(flags.into_iter().map(|f| f64::from(u8::from(f))).collect())
            };
            let paper = cell.paper.unwrap_or_default();
            CellRow {
                cell: cell.label(),
                settings: cell
                    .settings
                    .iter()
                    .zip(&cell.shown)
                    .map(|((key, _), shown)| (key.clone(), shown.clone()))
                    .collect(),
                controllers: completed
                    .iter()
                    .find(|s| !s.controllers.is_empty())
                    .map(|s| s.controllers_in_words()),
                runs: n,
                failed: runs.len() - n,
                success: (n > 0).then(|| successes as f64 / n as f64),
                success_lo: Some(success_lo),
                success_hi: Some(success_hi),
                tr_mean: value(tr.mean),
                tr_half_width: value(tr.half_width),
                tr_lo: tr_bounds.map(|(lo, _)| lo),
                tr_hi: tr_bounds.map(|(_, hi)| hi),
                tc_mean: mean(completed.iter().map(|s| s.wall_s).collect()),
                deaths_mean: mean(completed.iter().map(|s| s.deaths.len() as f64).collect()),
                split: share(completed.iter().map(|s| s.split).collect()),
                // Among the runs that split: did every split recover?
                recovered: share(
                    completed
                        .iter()
                        .filter(|s| s.split)
                        .map(|s| s.recovered)
                        .collect(),
                ),
                ttr_mean: mean(
                    completed
                        .iter()
                        .filter(|s| s.split && s.recovered)
                        .filter_map(|s| s.time_to_recover_s)
                        .collect(),
                ),
                late_mean: mean(
                    completed
                        .iter()
                        .filter_map(|s| s.timing.as_ref())
                        .map(|t| t.late as f64)
                        .collect(),
                ),
                missed_mean: mean(
                    completed
                        .iter()
                        .filter_map(|s| s.timing.as_ref())
                        .map(|t| t.missed as f64)
                        .collect(),
                ),
                share_min_mean: mean(
                    completed
                        .iter()
                        .map(|s| s.resilience.largest_share_min)
                        .collect(),
                ),
                time_split_mean: mean(
                    completed
                        .iter()
                        .map(|s| s.resilience.time_split_s)
                        .collect(),
                ),
                stranded_mean: mean(
                    completed
                        .iter()
                        .map(|s| f64::from(s.resilience.stranded))
                        .collect(),
                ),
                energy_after_mean: mean(
                    completed
                        .iter()
                        .filter_map(|s| s.resilience.energy_after_failure)
                        .collect(),
                ),
                paper_success: paper.success,
                paper_tr: paper.rendezvous_time_s,
                paper_tc: paper.wall_s,
                metrics: crate::metrics::cell_metrics(&campaign.metrics, &shares, &completed),
                failed_scores: (!cell.scenario.task_section.score.is_empty()).then(|| {
                    completed
                        .iter()
                        .filter(|s| s.task.as_ref().is_some_and(|t| t.score_error.is_some()))
                        .count()
                }),
            }
        })
        .collect()
}

/// Whether the failure columns say anything (a run lost a robot or split).
fn has_failures(row: &CellRow) -> bool {
    row.deaths_mean.is_some_and(|d| d > 0.0) || row.split.is_some_and(|s| s > 0.0)
}

/// Whether the timing columns say anything (a command was late).
fn has_lateness(row: &CellRow) -> bool {
    row.late_mean.is_some_and(|v| v > 0.0) || row.missed_mean.is_some_and(|v| v > 0.0)
}

fn has_paper(row: &CellRow) -> bool {
    row.paper_success.is_some() || row.paper_tr.is_some() || row.paper_tc.is_some()
}

fn fixed(value: Option<f64>, decimals: usize) -> String {
    value.map_or_else(|| "—".to_owned(), |v| format!("{v:.decimals$}"))
}

/// The table as Markdown: one row per cell, the paper's values beside ours
/// when the campaign has any.
pub fn table_markdown(campaign: &Campaign, rows: &[CellRow]) -> String {
    let with_paper = rows.iter().any(has_paper);
    let with_failures = rows.iter().any(has_failures);
    let with_lateness = rows.iter().any(has_lateness);
    // Only a campaign whose robots ran programs names what ran them.
    let with_programs = rows.iter().any(|r| r.controllers.is_some());
    let mut header: Vec<String> = campaign.axes.iter().map(|(key, _)| key.clone()).collect();
    if with_programs {
        header.push("controllers".to_owned());
    }
    let with_scores = rows.iter().any(|r| r.failed_scores.is_some());
    header.extend(["runs", "failed"].map(String::from));
    if with_scores {
        header.push("failed scores".to_owned());
    }
    header.extend(["m(S) [95 % CI]", "m(Tr) s [95 % CI]", "m(Tc) s"].map(String::from));
    if with_failures {
        header.extend(
            [
                "deaths",
                "m(split)",
                "m(recovered)",
                "time to recover s",
                "min largest share",
                "time split s",
                "stranded",
                "energy after failure",
            ]
            .map(String::from),
        );
    }
    if with_lateness {
        header.extend(["late", "missed"].map(String::from));
    }
    header.extend(campaign.metrics.iter().map(|m| format!("{m} [95 % CI]")));
    if with_paper {
        header.extend(["paper m(S)", "paper m(Tr) s", "paper m(Tc) s"].map(String::from));
    }
    let mut text = format!(
        "# {}: J = {} runs per cell, seed {}\n\n",
        campaign.name, campaign.runs, campaign.seed
    );
    let line = |cells: &[String]| format!("| {} |\n", cells.join(" | "));
    text += &line(&header);
    text += &line(&vec!["---".to_owned(); header.len()]);
    for row in rows {
        let mut cells: Vec<String> = row
            .settings
            .iter()
            .map(|(_, v)| v.replace('|', "\\|"))
            .collect();
        if with_programs {
            // A cell whose completed runs name no program ran robot-agent.
            let shown = match (&row.controllers, row.runs) {
                (Some(words), _) => words.as_str(),
                (None, 0) => "—",
                (None, _) => "robot-agent",
            };
            cells.push(shown.replace('|', "\\|"));
        }
        cells.push(row.runs.to_string());
        cells.push(row.failed.to_string());
        if with_scores {
            cells.push(
                row.failed_scores
                    .map_or_else(|| "—".to_owned(), |n| n.to_string()),
            );
        }
        cells.push(match (row.success, row.success_lo, row.success_hi) {
            (Some(s), Some(lo), Some(hi)) => format!("{s:.3} [{lo:.3}, {hi:.3}]"),
            _ => "—".to_owned(),
        });
        cells.push(match (row.tr_mean, row.tr_lo, row.tr_hi) {
            (Some(mean), Some(lo), Some(hi)) => format!("{mean:.1} [{lo:.1}, {hi:.1}]"),
            _ => "—".to_owned(),
        });
        cells.push(fixed(row.tc_mean, 3));
        if with_failures {
            cells.push(fixed(row.deaths_mean, 2));
            cells.push(fixed(row.split, 3));
            cells.push(fixed(row.recovered, 3));
            cells.push(fixed(row.ttr_mean, 1));
            cells.push(fixed(row.share_min_mean, 3));
            cells.push(fixed(row.time_split_mean, 1));
            cells.push(fixed(row.stranded_mean, 2));
            cells.push(fixed(row.energy_after_mean, 2));
        }
        if with_lateness {
            cells.push(fixed(row.late_mean, 1));
            cells.push(fixed(row.missed_mean, 1));
        }
        for metric in &row.metrics {
            cells.push(match (metric.mean, metric.lo, metric.hi) {
                (Some(mean), Some(lo), Some(hi)) => format!("{mean:.3} [{lo:.3}, {hi:.3}]"),
                // Runs completed, but none has the field.
                _ if row.runs > 0 => "missing".to_owned(),
                _ => "—".to_owned(),
            });
        }
        if with_paper {
            for value in [row.paper_success, row.paper_tr, row.paper_tc] {
                cells.push(value.map_or_else(|| "—".to_owned(), |v| v.to_string()));
            }
        }
        text += &line(&cells);
    }
    text += "\nm(S): share of completed runs that met, with its 95 % Wilson interval. \
             m(Tr): mean rendezvous time, a run that did not meet counting as the horizon T, \
             with its 95 % interval mean ± 1.96·sd/√n cut to [0, T] (the mean lies in [0, T], so \
             the cut interval covers it as often). m(Tc): mean wall-clock time of the ticking. \
             Runs that could not complete are counted under `failed` and left out of the means.\n";
    if campaign
        .cells
        .iter()
        .any(|c| !c.scenario.task().is_default())
    {
        text += "For a task other than the rendezvous (`[task] kind`), m(S) is the share of runs \
                 that met the task's own criterion at some tick and m(Tr) the mean time until \
                 they first did (MODEL.md \"Tasks\").\n";
    }
    if with_failures {
        text += "deaths: mean robots destroyed per run. m(split): share of runs whose true graph's \
                 weak components grew at some tick. m(recovered): share of the runs that split \
                 in which every split was followed by one component again. Time to recover: the \
                 last split's, mean over the runs that recovered. Min largest share: the largest \
                 weak component's smallest share of the live robots over a run, mean over the runs. \
                 Time split: the time from each split to its recovery or the end of the run, \
                 mean. Stranded: robots \
                 alive at the end outside the anchor's component, mean. Energy after failure: the \
                 radar energy spent from the first death or jam on, mean over the runs that had one.\n";
    }
    if with_scores {
        text += "failed scores: completed runs whose score command (`[task] score`) gave no \
                 score (each run's `task.score_error` in runs.jsonl says why; its files are kept \
                 in runs/cellC-runJ/), left out of the means of its metrics.\n";
    }
    if !campaign.metrics.is_empty() {
        text += "The campaign's own metrics (its `metrics`): each the mean of a summary field \
                 over the completed runs that have it (a boolean counts 0 or 1), with its 95 % \
                 interval: Wilson's for a share (every value in the campaign 0 or 1), as for \
                 m(S), else mean ± 1.96·sd/√n; missing: no completed run of the cell has it.\n";
    }
    if with_lateness {
        text += "late: mean commands per run that arrived after their tick had been applied \
                 (ignored). missed: mean ticks per run, over all robots, whose command missed \
                 its cutoff, the late policy applied instead.\n";
    }
    text
}

#[cfg(test)]
pub(crate) mod tests {
    use std::path::Path;

    use super::*;
    use crate::config;
    use swarm_results::{Corrections, RunOutcome, Summary};

    pub(crate) fn summary(success: bool, rendezvous_time_s: Option<f64>, wall_s: f64) -> Summary {
        Summary {
            success,
            interrupted: false,
            rendezvous_time_s,
            ticks: 0,
            robots: 5,
            alive: 5,
            controller: "P".into(),
            controllers: Vec::new(),
            planar: false,
            seed: 1,
            wall_s,
            startup_s: 0.0,
            horizon_s: 300.0,
            rendezvous_km: 3.0,
            anchor: 1,
            final_ranges_km: BTreeMap::new(),
            radar_energy: BTreeMap::new(),
            corrected_commands: Corrections::default(),
            corrected_commands_by_robot: BTreeMap::new(),
            dropped_agent_values: BTreeMap::new(),
            deaths: Vec::new(),
            no_cut_vertex_ticks: Vec::new(),
            split: false,
            recovered: false,
            time_to_recover_s: None,
            splits: Vec::new(),
            resilience: Default::default(),
            jams: Vec::new(),
            timing: None,
            interventions: Vec::new(),
            task: None,
            radio: None,
        }
    }

    fn record(cell_index: usize, run: u32, outcome: Result<Summary, &str>) -> RunRecord {
        RunRecord {
            cell: serde_json::Map::new(),
            cell_index,
            run,
            outcome: match outcome {
                Ok(summary) => RunOutcome::Completed(Box::new(summary)),
                Err(reason) => RunOutcome::Failed {
                    seed: config::run_seed(1, run),
                    reason: reason.into(),
                    fault: None,
                },
            },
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
            record(0, 3, Err("robot 3 died")),
            // Failed, then completed on resume: the later record counts.
            record(0, 4, Err("stalled")),
            record(0, 4, Ok(summary(true, Some(90.0), 0.4))),
            // No such cell.
            record(7, 0, Ok(summary(true, Some(1.0), 9.0))),
        ]
    }

    fn close(value: Option<f64>, expected: f64, tolerance: f64) -> bool {
        value.is_some_and(|v| (v - expected).abs() < tolerance)
    }

    #[test]
    fn cell_rows_match_hand_computed_values() {
        let rows = cell_rows(&campaign(), &records());
        assert_eq!(rows.len(), 2);
        let p = &rows[0];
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
        assert_eq!(p.success, Some(0.75));
        // Wilson(3, 4): z²/n = 0.960365, denominator = 1.960365,
        // centre = (0.75 + 0.480182)/1.960365 = 0.627527,
        // half = 1.959964·√(0.046875 + 0.060023)/1.960365 = 0.326885.
        assert!(close(p.success_lo, 0.300642, 1e-5), "{p:?}");
        assert!(close(p.success_hi, 0.954413, 1e-5), "{p:?}");
        // Tr: mean 540/4 = 135; squared deviations 4225 + 3025 + 27225 + 2025
        // = 36500, sd = √(36500/3) = 110.302614, half = 1.959964·110.302614/2.
        assert_eq!(p.tr_mean, Some(135.0));
        assert!(close(p.tr_half_width, 108.094575, 1e-5), "{p:?}");
        // Within [0, T = 300]: the normal interval itself.
        assert!(close(p.tr_lo, 135.0 - 108.094575, 1e-5), "{p:?}");
        assert!(close(p.tr_hi, 135.0 + 108.094575, 1e-5), "{p:?}");
        // Tc: (0.1 + 0.2 + 0.3 + 0.4)/4.
        assert!(close(p.tc_mean, 0.25, 1e-12), "{p:?}");
        assert_eq!(
            (p.deaths_mean, p.split, p.recovered),
            (Some(0.0), Some(0.0), None)
        );
        assert_eq!(p.paper_tr, Some(70.0));

        let r = &rows[1];
        assert_eq!((r.runs, r.failed, r.paper_tr), (0, 0, None));
        assert_eq!((r.success, r.tr_mean, r.tc_mean), (None, None, None));
        assert_eq!((r.success_lo, r.success_hi), (Some(0.0), Some(1.0)));
    }

    #[test]
    fn markdown_has_a_title_and_one_row_per_cell() {
        let campaign = campaign();
        let md = table_markdown(&campaign, &cell_rows(&campaign, &records()));
        assert!(md.starts_with("# t: J = 5 runs per cell, seed 1\n"), "{md}");
        for expected in [
            "| controller.kind | robots | runs | failed | m(S) [95 % CI] | m(Tr) s [95 % CI] \
             | m(Tc) s | paper m(S) | paper m(Tr) s | paper m(Tc) s |\n",
            "| P | 5 | 4 | 1 | 0.750 [0.301, 0.954] | 135.0 [26.9, 243.1] | 0.250 | 1 | 70 | 0.1 |\n",
            "| R | 5 | 0 | 0 | — | — | — | — | — | — |\n",
        ] {
            assert!(md.contains(expected), "lacks {expected:?}:\n{md}");
        }
        assert_eq!(
            md,
            table_markdown(&campaign, &cell_rows(&campaign, &records()))
        );

        // A cell whose robots ran a program names it; only then the column.
        let mut with_agents = records();
        for r in &mut with_agents {
            if let RunOutcome::Completed(s) = &mut r.outcome {
                s.controllers = swarm_results::controllers::group(s.robots, |id| match id {
                    1 => swarm_results::RanBy::RobotAgent(swarm_model::ControllerKind::Static),
                    _ => swarm_results::RanBy::Program("python3 flock.py".into()),
                });
            }
        }
        let md = table_markdown(&campaign, &cell_rows(&campaign, &with_agents));
        assert!(
            md.contains("| controller.kind | robots | controllers | runs |"),
            "{md}"
        );
        assert!(
            md.contains("| P | 5 | [static] robot 1 (anchor); python3 flock.py robots 2-5 | 4 |"),
            "{md}"
        );
        // A cell with no completed run cannot say what ran it.
        assert!(md.contains("| R | 5 | — | 0 |"), "{md}");

        // No paper values: no paper columns.
        let plain = config::from_toml_str("[grid]\nrobots = [5]", Path::new("p.toml"), None)
            .expect("valid");
        let md = table_markdown(&plain, &cell_rows(&plain, &[]));
        assert!(
            md.contains("| robots | runs |") && !md.contains("paper"),
            "{md}"
        );
    }

    #[test]
    fn the_csv_rows_are_the_cell_rows() {
        let campaign = campaign();
        let rows = cell_rows(&campaign, &records());
        let axes: Vec<String> = campaign.axes.iter().map(|(k, _)| k.clone()).collect();
        let mut csv = Vec::new();
        swarm_results::campaign::write_table(Path::new("t.csv"), &mut csv, &axes, &rows).unwrap();
        let csv = String::from_utf8(csv).unwrap();
        let p = &rows[0];
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(
            lines[1],
            format!(
                "controller.kind=P robots=5,P,5,4,1,0.75,{},{},135,{},{},{},0.25,0,0,,,,,1,0,0,,1,70,0.1",
                p.success_lo.unwrap(),
                p.success_hi.unwrap(),
                p.tr_half_width.unwrap(),
                p.tr_lo.unwrap(),
                p.tr_hi.unwrap()
            )
        );
        assert_eq!(
            lines[2],
            "controller.kind=R robots=5,R,5,0,0,,0,1,,,,,,,,,,,,,,,,,,"
        );
    }

    #[test]
    fn a_campaigns_own_metrics_are_tabulated_beside_the_scores() {
        let text =
            "runs = 5\nmetrics = [\"ticks\", \"split\", \"task.score\"]\n[grid]\nrobots = [5, 6]\n";
        let campaign = config::from_toml_str(text, Path::new("m.toml"), None).expect("valid");
        let with = |ticks, split| Summary {
            ticks,
            split,
            ..summary(true, Some(10.0), 0.1)
        };
        let records = vec![
            record(0, 0, Ok(with(10, true))),
            record(0, 1, Ok(with(20, false))),
            record(0, 2, Err("robot 3 died")),
        ];
        let rows = cell_rows(&campaign, &records);
        let ticks = &rows[0].metrics[0];
        // Mean 15, sd √50, half-width 1.959964·√50/√2 = 9.799820.
        assert_eq!(
            (ticks.name.as_str(), ticks.runs, ticks.mean),
            ("ticks", 2, Some(15.0))
        );
        assert!(close(ticks.lo, 15.0 - 9.799820, 1e-5), "{ticks:?}");
        assert_eq!(rows[0].metrics[1].mean, Some(0.5));
        // No summary has task.score: missing where runs completed, and
        // nothing where none did.
        assert_eq!(
            (rows[0].metrics[2].runs, rows[0].metrics[2].mean),
            (0, None)
        );
        let md = table_markdown(&campaign, &rows);
        assert!(
            md.contains("| energy after failure | ticks [95 % CI] | split [95 % CI] | task.score [95 % CI] |"),
            "{md}"
        );
        assert!(
            // A boolean is a share: Wilson's interval for 1 of 2, within [0, 1]
            // (mean ± 1.96·sd/√n would say [-0.480, 1.480]).
            md.contains("| 15.000 [5.200, 24.800] | 0.500 [0.095, 0.905] | missing |"),
            "{md}"
        );
        assert!(md.contains("| 6 | 0 | 0 | — | — | — | — | — | — |"), "{md}");
        let mut csv = Vec::new();
        swarm_results::campaign::write_table(
            Path::new("t.csv"),
            &mut csv,
            &["robots".into()],
            &rows,
        )
        .unwrap();
        let csv = String::from_utf8(csv).unwrap();
        let header = csv.lines().next().unwrap();
        assert!(
            header.ends_with(",ticks mean,ticks lo,ticks hi,split mean,split lo,split hi,task.score mean,task.score lo,task.score hi"),
            "{header}"
        );
        // table.csv reads back with its axes only.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("table.csv");
        std::fs::write(&path, &csv).unwrap();
        let (axes, read) = swarm_results::campaign::read_table(&path).unwrap();
        assert_eq!((axes, read.len()), (vec!["robots".to_string()], 2));
        // Bad names are refused before anything runs, naming the entry.
        let bad = config::from_toml_str("metrics = [\"a..b\"]\n", Path::new("b.toml"), None)
            .unwrap_err()
            .to_string();
        assert!(bad.contains("metrics[0]") && bad.contains("a..b"), "{bad}");
    }

    #[test]
    fn the_tr_interval_never_leaves_0_to_t() {
        // Two runs, 10 s and a failure (T = 300 s): mean 155, sd 205.06,
        // half-width 1.959964·205.06/√2 = 284.2, so mean ± half is
        // [-129.2, 439.2], cut to [0, 300].
        let campaign = campaign();
        let records = vec![
            record(0, 0, Ok(summary(true, Some(10.0), 0.1))),
            record(0, 1, Ok(summary(false, None, 0.1))),
        ];
        let rows = cell_rows(&campaign, &records);
        let p = &rows[0];
        assert!(close(p.tr_half_width, 284.2, 0.1), "{p:?}");
        assert_eq!((p.tr_lo, p.tr_hi), (Some(0.0), Some(300.0)));
        let md = table_markdown(&campaign, &rows);
        assert!(md.contains("| 155.0 [0.0, 300.0] |"), "{md}");
    }
}
