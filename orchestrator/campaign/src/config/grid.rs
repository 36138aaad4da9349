//! The grid: its axes, each value checked against the base, and their
//! product, the campaign's cells, each with its scenario built and
//! validated.

use swarm_engine::scenario::{self, Scenario, ScenarioError};
use toml::{Table, Value};

use super::{CampaignError, Cell, MAX_CELLS};
use swarm_results::shown::cut;

pub(super) type Invalid<'a> = dyn Fn(&str, &dyn std::fmt::Display, String) -> CampaignError + 'a;
pub(super) type ScenarioFault<'a> = dyn Fn(ScenarioError) -> CampaignError + 'a;

/// Refuses only what deserialization refuses (unknown key, wrong type).
pub(super) fn deserializes(table: &Table, origin: &str) -> Result<(), ScenarioError> {
    match scenario::from_table(table.clone(), origin) {
        Err(error @ ScenarioError::Parse { .. }) => Err(error),
        _ => Ok(()),
    }
}

/// The grid's axes, each value checked on its own against the base.
pub(super) fn axes(
    grid: &Table,
    base: &Table,
    invalid: &Invalid,
    scenario_error: &ScenarioFault,
) -> Result<Vec<(String, Vec<Value>)>, CampaignError> {
    let mut flat = Vec::new();
    flatten("", grid, &mut flat);
    let mut axes: Vec<(String, Vec<Value>)> = Vec::new();
    for (key, list) in flat {
        let shown_key = format!("[grid] {key}");
        if axes.iter().any(|(other, _)| *other == key) {
            return Err(invalid(&shown_key, &list, "the key is given twice".into()));
        }
        if key == "seed" {
            return Err(invalid(
                &shown_key,
                &list,
                "every run gets its own seed from the campaign's `seed`".into(),
            ));
        }
        let Value::Array(values) = list else {
            return Err(invalid(
                &shown_key,
                &list,
                "a grid key takes a list of values, e.g. [5, 10]".into(),
            ));
        };
        if values.is_empty() {
            return Err(invalid(
                &shown_key,
                &"[]",
                "an empty list gives no cells".into(),
            ));
        }
        let cases = values.iter().any(Value::is_table);
        for (index, value) in values.iter().enumerate() {
            let refusal = match value {
                _ if cases != value.is_table() => Some(
                    "an axis of cases gives a table of keys for every value, e.g. [{ \"controller.kind\" = \"P\" }, { \"controller.kind\" = \"R\" }]",
                ),
                Value::Table(t) if t.is_empty() => Some("a case sets at least one key"),
                Value::Datetime(_) => Some("a grid value is a number, string, boolean or list"),
                _ => None,
            };
            if let Some(reason) = refusal {
                return Err(invalid(&shown_key, value, reason.into()));
            }
            if values[..index].iter().any(|other| same_value(other, value)) {
                return Err(invalid(&shown_key, value, "listed twice".into()));
            }
            let mut table = base.clone();
            apply(&mut table, &key, value).map_err(|e| match e {
                ScenarioError::Set { reason, .. } => invalid(&shown_key, value, reason),
                other => scenario_error(other),
            })?;
            deserializes(
                &table,
                &format!("{shown_key} = {}", cut(&value.to_string())),
            )
            .map_err(scenario_error)?;
        }
        axes.push((key, values));
    }
    Ok(axes)
}

/// Sets one axis's value in a scenario table: the key itself, or, for an
/// axis of cases (its values tables), every key the case gives, from the
/// scenario's root; the axis's own name is then only a label.
pub(super) fn apply(table: &mut Table, key: &str, value: &Value) -> Result<(), ScenarioError> {
    match value {
        Value::Table(case) => {
            let mut pairs = Vec::new();
            flatten("", case, &mut pairs);
            for (inner, v) in pairs {
                scenario::set_key(table, &inner, v)?;
            }
            Ok(())
        }
        other => scenario::set_key(table, key, other.clone()),
    }
}

/// Dotted keys for nested tables, so `[grid] radar.noise_km = [...]` means
/// the same as `"radar.noise_km" = [...]` (a grid value inside the list
/// may be a table: a case, see [`apply`]).
pub(super) fn flatten(prefix: &str, table: &Table, out: &mut Vec<(String, Value)>) {
    for (key, value) in table {
        let key = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        match value {
            Value::Table(inner) if !inner.is_empty() => flatten(&key, inner, out),
            other => out.push((key, other.clone())),
        }
    }
}

/// Equal as settings: an integer equals the float of the same value, since
/// a float key takes both.
pub(super) fn same_value(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Integer(i), Value::Float(f)) | (Value::Float(f), Value::Integer(i)) => {
            *i as f64 == *f
        }
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(a, b)| same_value(a, b))
        }
        _ => a == b,
    }
}

/// The product of the axes, every cell's scenario built and validated.
pub(super) fn cells(
    axes: &[(String, Vec<Value>)],
    base: &Table,
    base_origin: &str,
    invalid: &Invalid,
    scenario_error: &ScenarioFault,
) -> Result<Vec<Cell>, CampaignError> {
    let count = axes
        .iter()
        .try_fold(1usize, |product, (_, values)| {
            product.checked_mul(values.len())
        })
        .filter(|count| *count <= MAX_CELLS)
        .ok_or_else(|| {
            let sizes: Vec<String> = axes.iter().map(|(_, v)| v.len().to_string()).collect();
            invalid(
                "[grid]",
                &sizes.join(" × "),
                format!("more than {MAX_CELLS} cells"),
            )
        })?;
    (0..count)
        .map(|index| {
            // Mixed radix, the last axis varying fastest.
            let mut rest = index;
            let mut settings = vec![(String::new(), Value::Boolean(false)); axes.len()];
            for (slot, (key, values)) in settings.iter_mut().zip(axes).rev() {
                *slot = (key.clone(), values[rest % values.len()].clone());
                rest /= values.len();
            }
            let mut table = base.clone();
            for (key, value) in &settings {
                apply(&mut table, key, value).map_err(scenario_error)?;
            }
            let mut cell = Cell {
                index,
                shown: Vec::new(),
                settings,
                scenario: Scenario::default(),
                paper: None,
            };
            let origin = if axes.is_empty() {
                base_origin.to_owned()
            } else {
                format!("[grid] cell {}", cut(&cell.label()))
            };
            cell.scenario = scenario::from_table(table, &origin).map_err(scenario_error)?;
            Ok(cell)
        })
        .collect()
}
