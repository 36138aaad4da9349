//! What differs between two resolved campaigns (`campaign.toml`), key by
//! key, with both values: a resume or a merge that refuses a folder of
//! another campaign says exactly what is not the same.

use swarm_results::shown;

/// One key whose values differ; `None` where a campaign lacks it.
#[derive(Debug, Clone, PartialEq)]
pub struct Difference {
    /// The dotted TOML key, e.g. `runs`, `base.robots`,
    /// `grid."controller.kind"`, `paper[0].success`.
    pub key: String,
    pub a: Option<String>,
    pub b: Option<String>,
}

/// The keys of two campaign texts whose values differ, in key order
/// (nothing if either is not TOML).
pub fn differences(a: &str, b: &str) -> Vec<Difference> {
    let (Ok(a), Ok(b)) = (a.parse::<toml::Table>(), b.parse::<toml::Table>()) else {
        return Vec::new();
    };
    let mut found = Vec::new();
    tables(&mut found, "", &a, &b);
    found
}

/// "`key` = A in `a_name`, B in `b_name`", each difference so, `; `
/// between them.
pub fn describe(differences: &[Difference], a_name: &str, b_name: &str) -> String {
    let shown = |v: &Option<String>| v.as_deref().map_or("no value".to_owned(), shown::cut);
    differences
        .iter()
        .map(|d| {
            format!(
                "{} = {} in {a_name}, {} in {b_name}",
                d.key,
                shown(&d.a),
                shown(&d.b)
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

fn tables(found: &mut Vec<Difference>, at: &str, a: &toml::Table, b: &toml::Table) {
    let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
    keys.sort();
    keys.dedup();
    for key in keys {
        let path = if at.is_empty() {
            toml_key(key)
        } else {
            format!("{at}.{}", toml_key(key))
        };
        values(found, path, a.get(key), b.get(key));
    }
}

fn values(
    found: &mut Vec<Difference>,
    at: String,
    a: Option<&toml::Value>,
    b: Option<&toml::Value>,
) {
    use toml::Value::{Array, Table};
    match (a, b) {
        _ if a == b => {}
        (Some(Table(a)), Some(Table(b))) => tables(found, &at, a, b),
        // Arrays of tables ([[paper]]) of one length: item by item.
        (Some(Array(a)), Some(Array(b)))
            if a.len() == b.len() && a.iter().chain(b).all(toml::Value::is_table) =>
        {
            for (i, (a, b)) in a.iter().zip(b).enumerate() {
                values(found, format!("{at}[{i}]"), Some(a), Some(b));
            }
        }
        _ => found.push(Difference {
            key: at,
            a: a.map(inline),
            b: b.map(inline),
        }),
    }
}

/// A key as TOML writes it: bare if it can be, else quoted.
fn toml_key(key: &str) -> String {
    let bare = !key.is_empty()
        && key
            .bytes()
            .all(|c| c.is_ascii_alphanumeric() || c == b'_' || c == b'-');
    if bare {
        key.to_owned()
    } else {
        toml::Value::String(key.to_owned()).to_string()
    }
}

/// A value on one line, as TOML writes it inline.
fn inline(value: &toml::Value) -> String {
    value.to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: &str = "name = \"t\"\nruns = 2\nseed = 1\n[base]\nrobots = 4\n[grid]\n\
                     \"controller.kind\" = [\"P\", \"R\"]\nrobots = [3]\n\
                     [[paper]]\ncell = { robots = 3 }\nsuccess = 1.0\n";

    #[test]
    fn every_differing_key_is_named_by_its_dotted_path_with_both_values() {
        let b = A
            .replace("runs = 2", "runs = 3")
            .replace("robots = 4", "robots = 5")
            .replace("[\"P\", \"R\"]", "[\"P\"]")
            .replace("success = 1.0", "success = 0.5")
            + "[labels]\nrobots = [\"three\"]\n";
        let found = differences(A, &b);
        let keys: Vec<&str> = found.iter().map(|d| d.key.as_str()).collect();
        assert_eq!(
            keys,
            [
                "base.robots",
                "grid.\"controller.kind\"",
                "labels",
                "paper[0].success",
                "runs"
            ]
        );
        assert_eq!(
            describe(&found[..2], "the folder", "t.toml"),
            "base.robots = 4 in the folder, 5 in t.toml; \
             grid.\"controller.kind\" = [\"P\", \"R\"] in the folder, [\"P\"] in t.toml"
        );
        assert_eq!((found[2].a.as_deref(), found[2].b.is_some()), (None, true));
        assert!(describe(&found[2..3], "x", "y").contains("= no value in x"));
        assert!(differences(A, A).is_empty());
    }

    #[test]
    fn a_text_that_is_not_toml_has_no_differences_to_name() {
        assert!(differences(A, "runs = [").is_empty());
    }
}
