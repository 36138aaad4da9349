//! A campaign's own metrics, `metrics = ["task.score", "split", ...]` at
//! the top of its file: summary fields named by dotted paths, tabulated per
//! cell beside the built-in columns as a mean with its 95 % interval. Any
//! number in a run's `summary.json` can be one (a boolean counts 0 or 1,
//! so its mean is a share); a path that only some tasks or score commands
//! give is known only once runs have it, so a name no run of a cell has is
//! shown as missing there, not refused. Pure: summaries in, cells out.

use swarm_results::{MetricCell, Summary};

use crate::stats::{Z95, mean_interval, wilson_interval};

/// At most this many metrics: each is a column in table.md and three in
/// table.csv.
pub const MAX_METRICS: usize = 32;

/// Refuses names that cannot be a summary field's dotted path: empty
/// parts, characters other than letters, digits, `_` and `-`, a name
/// given twice, or more than [`MAX_METRICS`]: (the key, `metrics[2]`, its
/// value, and why).
pub fn check(names: &[String]) -> Result<(), (String, String, String)> {
    if names.len() > MAX_METRICS {
        return Err((
            "metrics".to_owned(),
            format!("{} names", names.len()),
            format!("at most {MAX_METRICS}"),
        ));
    }
    for (i, name) in names.iter().enumerate() {
        let refuse = |reason: &str| {
            (
                format!("metrics[{i}]"),
                format!("{name:?}"),
                reason.to_owned(),
            )
        };
        let part_ok = |part: &str| {
            !part.is_empty()
                && part
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        };
        if name.len() > 200 || !name.split('.').all(part_ok) {
            return Err(refuse(
                "a metric is a summary field's dotted path (`task.score`, \
                 `resilience.largest_share_mean`): parts of letters, digits, `_` and `-`",
            ));
        }
        if names[..i].contains(name) {
            return Err(refuse("given twice"));
        }
    }
    Ok(())
}

/// The number at `path` in a summary as JSON: a number, or a boolean as 0
/// or 1; anything else (absent, null, text, a list, a table) is none.
pub fn value_at(summary: &serde_json::Value, path: &str) -> Option<f64> {
    let mut at = summary;
    for part in path.split('.') {
        at = at.as_object()?.get(part)?;
    }
    match at {
        serde_json::Value::Number(n) => n.as_f64().filter(|v| v.is_finite()),
        serde_json::Value::Bool(b) => Some(f64::from(u8::from(*b))),
        _ => None,
    }
}

/// Which metrics are shares: every value of every completed run of the
/// campaign is 0 or 1 (a boolean, or a score's own 0-or-1). Decided over
/// the whole campaign, so that a fraction that happens to be 1 in every
/// run of one cell is not taken for a share there.
pub fn shares(names: &[String], completed: &[&Summary]) -> Vec<bool> {
    let summaries = as_json(completed);
    names
        .iter()
        .map(|name| {
            summaries
                .iter()
                .filter_map(|s| value_at(s, name))
                .all(|v| v == 0.0 || v == 1.0)
        })
        .collect()
}

fn as_json(completed: &[&Summary]) -> Vec<serde_json::Value> {
    completed
        .iter()
        .map(|s| serde_json::to_value(s).expect("a summary serializes"))
        .collect()
}

/// Each metric over a cell's completed runs: the mean of the runs that
/// have it, with its 95 % interval: for a share ([`shares`]) the Wilson
/// interval, as m(S) has, within [0, 1]; else mean ± 1.96·sd/√n, n those
/// runs.
pub fn cell_metrics(names: &[String], shares: &[bool], completed: &[&Summary]) -> Vec<MetricCell> {
    if names.is_empty() {
        return Vec::new();
    }
    let summaries = as_json(completed);
    names
        .iter()
        .zip(shares)
        .map(|(name, &share)| {
            let values: Vec<f64> = summaries.iter().filter_map(|s| value_at(s, name)).collect();
            let m = mean_interval(&values, Z95);
            let known = (!values.is_empty()).then_some(m.mean);
            let (lo, hi) = match share {
                true => {
                    let ones = values.iter().filter(|v| **v == 1.0).count();
                    wilson_interval(ones as u64, values.len() as u64, Z95)
                }
                false => (m.mean - m.half_width, m.mean + m.half_width),
            };
            MetricCell {
                name: name.clone(),
                runs: values.len(),
                mean: known,
                lo: known.map(|_| lo),
                hi: known.map(|_| hi),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_dotted_paths_given_once() {
        let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        assert!(check(&names(&["task.score", "split", "resilience.time_split_s"])).is_ok());
        for (bad, why) in [
            (vec!["a..b"], "metrics[0] = \"a..b\""),
            (vec!["ok", ""], "metrics[1] = \"\""),
            (vec!["task score"], "metrics[0]"),
            (vec!["x", "x"], "given twice"),
        ] {
            let (key, value, reason) = check(&names(&bad)).unwrap_err();
            let shown = format!("{key} = {value}: {reason}");
            assert!(shown.contains(why), "{shown}");
        }
        let many: Vec<String> = (0..=MAX_METRICS).map(|i| format!("m{i}")).collect();
        assert!(check(&many).unwrap_err().2.contains("at most 32"));
    }

    #[test]
    fn a_metric_is_a_share_when_every_value_of_the_campaign_is_0_or_1() {
        let with = |split: bool, ticks: u64| Summary {
            split,
            ticks,
            ..crate::table::tests::summary(true, None, 0.1)
        };
        let runs = [with(true, 1), with(false, 1), with(true, 1), with(false, 7)];
        let all: Vec<&Summary> = runs.iter().collect();
        let names = vec!["split".to_owned(), "ticks".to_owned()];
        assert_eq!(shares(&names, &all), [true, false]);
        // In the cell of the first three, ticks is 1 in every run, yet not
        // a share: the campaign decides.
        let cells = cell_metrics(&names, &shares(&names, &all), &all[..3]);
        let (lo, hi) = wilson_interval(2, 3, Z95);
        assert_eq!((cells[0].lo, cells[0].hi), (Some(lo), Some(hi)));
        assert_eq!((cells[1].lo, cells[1].hi), (Some(1.0), Some(1.0)));
    }

    #[test]
    fn a_value_is_a_number_or_a_boolean_at_the_path() {
        let s = serde_json::json!({
            "split": true, "ticks": 42, "task": {"score": 0.5, "name": "x", "none": null},
        });
        assert_eq!(value_at(&s, "split"), Some(1.0));
        assert_eq!(value_at(&s, "ticks"), Some(42.0));
        assert_eq!(value_at(&s, "task.score"), Some(0.5));
        for none in ["task.name", "task.none", "task.missing", "ticks.x", "task"] {
            assert_eq!(value_at(&s, none), None, "{none}");
        }
    }
}
