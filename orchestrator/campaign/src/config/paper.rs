//! The paper's values: each `[[paper]]` row given to the one cell whose
//! settings it names.

use toml::Value;

use super::file::PaperRow;
use super::grid::{Invalid, flatten, same_value};
use super::{CampaignError, Cell, PaperValues};

/// Gives each `[[paper]]` row to the one cell whose settings it names.
pub(super) fn attach(
    rows: &[PaperRow],
    cells: &mut [Cell],
    invalid: &Invalid,
) -> Result<(), CampaignError> {
    let mut owner: Vec<Option<usize>> = vec![None; cells.len()];
    for (row_index, row) in rows.iter().enumerate() {
        let values = [
            ("success", row.success),
            ("rendezvous_time_s", row.rendezvous_time_s),
            ("wall_s", row.wall_s),
        ];
        for (field, value) in values {
            let Some(value) = value else { continue };
            let key = format!("paper[{row_index}].{field}");
            if !value.is_finite() {
                return Err(invalid(&key, &value, "must be a finite number".into()));
            }
            if field == "success" && !(0.0..=1.0).contains(&value) {
                return Err(invalid(
                    &key,
                    &value,
                    "a success rate is within [0, 1]".into(),
                ));
            }
        }
        let mut wanted = Vec::new();
        flatten("", &row.cell, &mut wanted);
        let matches = |cell: &Cell| {
            cell.settings.len() == wanted.len()
                && wanted.iter().all(|(key, value)| {
                    cell.settings
                        .iter()
                        .any(|(k, v)| k == key && same_value(v, value))
                })
        };
        let key = format!("paper[{row_index}].cell");
        let shown = inline(&wanted);
        let Some(cell) = cells.iter().position(matches) else {
            let keys: Vec<&str> = cells[0].settings.iter().map(|(k, _)| k.as_str()).collect();
            return Err(invalid(
                &key,
                &shown,
                format!(
                    "matches no cell: name each grid key ({}) once, with one of its values",
                    keys.join(", ")
                ),
            ));
        };
        if let Some(first) = owner[cell] {
            return Err(invalid(
                &key,
                &shown,
                format!("paper[{first}] already gives this cell's values"),
            ));
        }
        owner[cell] = Some(row_index);
        cells[cell].paper = Some(PaperValues {
            success: row.success,
            rendezvous_time_s: row.rendezvous_time_s,
            wall_s: row.wall_s,
        });
    }
    Ok(())
}

/// `{ "a.b" = 1, c = "x" }`, as the user would write it.
fn inline(pairs: &[(String, Value)]) -> String {
    let items: Vec<String> = pairs
        .iter()
        .map(|(key, value)| format!("{} = {value}", Value::from(key.as_str())))
        .collect();
    format!("{{ {} }}", items.join(", "))
}
