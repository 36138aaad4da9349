//! `swarm protocol`: the wire protocol as the binary itself describes it,
//! which agents in other languages check themselves against.

use crate::harness::{SWARM, command, json_of, stderr};

#[test]
fn protocol_json_describes_the_binary_for_the_n_given() {
    let out = command(SWARM)
        .args(["protocol", "--json", "--robots", "7"])
        .output()
        .expect("swarm starts");
    assert!(out.status.success(), "{}", stderr(&out));
    let d = json_of(&out);
    assert_eq!(d["protocol_version"], swarm_protocol::PROTOCOL_VERSION);
    assert_eq!(
        d["version_attribute"]["value"],
        swarm_protocol::PROTOCOL_VERSION.to_string()
    );
    assert_eq!(d["robots"], 7);
    let types = d["types"].as_array().unwrap();
    let command_type = types
        .iter()
        .find(|t| t["name"] == "swarm::Command")
        .expect("Command is described");
    assert_eq!(command_type["size"], 48);
    assert_eq!(command_type["align"], 8);
    let services = d["services"].as_array().unwrap();
    let ready = services
        .iter()
        .find(|s| s["name"] == "swarm/robot/{id}/detections-ready")
        .expect("a robot's wake-up service is described");
    assert_eq!(ready["pattern"], "event");
    assert_eq!(d["events"]["ready"]["radar"], 9);
    assert_eq!(d["events"]["ready"]["world"], 8);
    assert_eq!(d["endianness"], "little");

    // Without --json, a few lines for people.
    let text = command(SWARM).arg("protocol").output().unwrap();
    assert!(text.status.success());
    let text = String::from_utf8_lossy(&text.stdout);
    assert!(
        text.contains("swarm::Command") && text.contains("48"),
        "{text}"
    );
    assert!(text.contains("swarm/robot/{id}/command"), "{text}");
}

#[test]
fn protocol_refuses_a_robot_count_that_is_not_one_or_more() {
    for bad in ["0", "seven", "-1"] {
        let out = command(SWARM)
            .args(["protocol", "--json", "--robots", bad])
            .output()
            .expect("swarm starts");
        assert_eq!(out.status.code(), Some(2), "--robots {bad}");
        assert!(stderr(&out).contains("--robots"), "{}", stderr(&out));
        assert!(out.stdout.is_empty());
    }
}

/// PROTOCOL.md's generated tables (scripts/protocol_tables.py) say what
/// `swarm protocol --json` says, for several N: regenerate them when the
/// protocol changes.
#[test]
fn protocol_md_tables_are_the_binarys_description() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../PROTOCOL.md");
    let doc = std::fs::read_to_string(&path).expect("PROTOCOL.md is readable");
    for n in [1u32, 2, 7, 10, 1000] {
        let out = command(SWARM)
            .args(["protocol", "--json", "--robots", &n.to_string()])
            .output()
            .expect("swarm starts");
        assert!(out.status.success(), "{}", stderr(&out));
        let d = json_of(&out);
        check_types(block(&doc, "types"), &d);
        check_services(block(&doc, "services"), &d, n);
        check_codes(block(&doc, "codes"), &d);
    }
    assert!(
        doc.contains(&format!(
            "Protocol version **{}**",
            swarm_protocol::PROTOCOL_VERSION
        )),
        "PROTOCOL.md names another protocol version"
    );
    // Every version the document states is this one, the agent's
    // environment included.
    let version = swarm_protocol::PROTOCOL_VERSION.to_string();
    let mut mentions = 0;
    for pattern in [
        "`SWARM_PROTOCOL_VERSION` (",
        "| `SWARM_PROTOCOL_VERSION` | ",
    ] {
        for rest in doc.split(pattern).skip(1) {
            let number: String = rest.chars().take_while(char::is_ascii_digit).collect();
            assert_eq!(number, version, "PROTOCOL.md's SWARM_PROTOCOL_VERSION");
            mentions += 1;
        }
    }
    assert!(
        mentions > 0,
        "PROTOCOL.md never gives SWARM_PROTOCOL_VERSION"
    );
}

fn block<'a>(doc: &'a str, name: &str) -> &'a str {
    let begin = format!("<!-- BEGIN GENERATED: {name} -->");
    let end = format!("<!-- END GENERATED: {name} -->");
    let start = doc.find(&begin).unwrap_or_else(|| panic!("no {begin}")) + begin.len();
    let stop = doc[start..]
        .find(&end)
        .unwrap_or_else(|| panic!("no {end}"));
    &doc[start..start + stop]
}

/// The cells of a table row (`| a | b |`), trimmed, without backticks.
fn cells(line: &str) -> Vec<String> {
    let inner = line.trim().trim_start_matches('|').trim_end_matches('|');
    inner
        .split(" | ")
        .map(|c| c.trim().trim_matches('`').to_string())
        .collect()
}

/// Table rows of `text` (not the header, not the separator), each with
/// the header it is under.
fn rows(text: &str) -> Vec<(Vec<String>, Vec<String>)> {
    let mut found = Vec::new();
    let mut header: Option<Vec<String>> = None;
    for line in text.lines() {
        if !line.starts_with('|') {
            header = None;
            continue;
        }
        if line.starts_with("|---") {
            continue;
        }
        match &header {
            None => header = Some(cells(line)),
            Some(h) => found.push((h.clone(), cells(line))),
        }
    }
    found
}

fn number(text: &str) -> u64 {
    text.parse()
        .unwrap_or_else(|_| panic!("{text:?} is not a number"))
}

/// A table's size formula in N (`N + 2`, `N - 1 (1 at N = 1)`, `1024`) at `n`.
fn at(formula: &str, n: u64) -> u64 {
    let (formula, at_one) = match formula.split_once(" (") {
        Some((f, note)) => {
            let value = note.strip_suffix(" at N = 1)").expect("a note for N = 1");
            (f, Some(number(value)))
        }
        None => (formula, None),
    };
    if n == 1
        && let Some(v) = at_one
    {
        return v;
    }
    let parts: Vec<&str> = formula.split(' ').collect();
    let term = |t: &str| match t.strip_suffix("N") {
        Some("") => n,
        Some(coefficient) => number(coefficient.trim_end_matches('·')) * n,
        None => number(t),
    };
    match parts.as_slice() {
        [t] => term(t),
        [t, "+", k] => term(t) + number(k),
        [t, "-", k] => term(t) - number(k),
        _ => panic!("{formula:?} is not a formula in N"),
    }
}

fn check_types(text: &str, d: &serde_json::Value) {
    let types = d["types"].as_array().unwrap();
    let (summary, sections) = text.split_once("####").unwrap_or((text, ""));
    let listed: Vec<(String, u64, u64)> = rows(summary)
        .into_iter()
        .map(|(_, c)| (c[0].clone(), number(&c[1]), number(&c[2])))
        .collect();
    let described: Vec<(String, u64, u64)> = types
        .iter()
        .map(|t| {
            (
                t["name"].as_str().unwrap().to_string(),
                t["size"].as_u64().unwrap(),
                t["align"].as_u64().unwrap(),
            )
        })
        .collect();
    assert_eq!(listed, described, "PROTOCOL.md's type table");
    let mut with_fields = 0;
    for section in format!("####{sections}").split("####").skip(1) {
        let (heading, table) = section.split_once('\n').unwrap();
        let name = heading.trim().trim_matches('`');
        let t = types
            .iter()
            .find(|t| t["name"] == name)
            .unwrap_or_else(|| panic!("PROTOCOL.md describes {name}, which is no type"));
        let listed: Vec<(String, String, u64)> = rows(table)
            .into_iter()
            .map(|(_, c)| (c[0].clone(), c[1].clone(), number(&c[2])))
            .collect();
        let described: Vec<(String, String, u64)> = t["fields"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| {
                (
                    f["name"].as_str().unwrap().to_string(),
                    f["type"].as_str().unwrap().to_string(),
                    f["offset"].as_u64().unwrap(),
                )
            })
            .collect();
        assert_eq!(listed, described, "PROTOCOL.md's fields of {name}");
        with_fields += 1;
    }
    let expected = types
        .iter()
        .filter(|t| !t["fields"].as_array().unwrap().is_empty())
        .count();
    assert_eq!(with_fields, expected, "a type's fields are missing");
}

fn check_services(text: &str, d: &serde_json::Value, n: u32) {
    let n64 = u64::from(n);
    let services = d["services"].as_array().unwrap();
    let rows = rows(text);
    assert_eq!(rows.len(), services.len(), "PROTOCOL.md's services");
    for (header, row) in rows {
        let cell = |column: &str| {
            let i = header
                .iter()
                .position(|h| h == column)
                .unwrap_or_else(|| panic!("no column {column:?}"));
            row[i].as_str()
        };
        let name = cell("service");
        let s = services
            .iter()
            .find(|s| s["name"] == name)
            .unwrap_or_else(|| panic!("PROTOCOL.md lists {name}, which is no service"));
        let sized = |column: &str, key: &str| {
            assert_eq!(
                at(cell(column), n64),
                s[key].as_u64().unwrap(),
                "{name}: {column} at N = {n}"
            );
        };
        assert_eq!(cell("written by"), s["written_by"], "{name}");
        assert_eq!(cell("read by"), s["read_by"], "{name}");
        if s["pattern"] == "publish_subscribe" {
            let payload = cell("payload");
            let slice = payload.starts_with('[');
            assert_eq!(slice, s["slice"], "{name}");
            assert_eq!(payload.trim_matches(['[', ']']), s["payload"], "{name}");
            assert_eq!(cell("user header"), s["user_header"], "{name}");
            assert_eq!(cell("safe overflow") == "yes", s["safe_overflow"], "{name}");
            sized("max slice len", "max_slice_len");
            sized("publishers", "publishers");
            sized("subscribers", "subscribers");
            sized("nodes", "nodes");
            sized("subscriber buffer", "subscriber_buffer");
            sized("subscriber max buffer", "subscriber_max_buffer");
            sized("history", "history");
        } else {
            assert_eq!(s["pattern"], "event", "{name}");
            sized("notifiers", "notifiers");
            sized("listeners", "listeners");
            sized("nodes", "nodes");
            sized("event id max", "event_id_max");
            let ids: Vec<(String, String)> = cell("event ids")
                .split("; `")
                .map(|e| {
                    let (id, meaning) = e.trim_start_matches('`').split_once("`: ").unwrap();
                    let id = match id {
                        "any" => id.to_string(),
                        "1..=N" => format!("1..={n}"),
                        formula => at(formula, n64).to_string(),
                    };
                    (id, meaning.to_string())
                })
                .collect();
            let described: Vec<(String, String)> = s["event_ids"]
                .as_array()
                .unwrap()
                .iter()
                .map(|e| {
                    let id = match &e["id"] {
                        serde_json::Value::String(words) => words.clone(),
                        id => id.to_string(),
                    };
                    (id, e["meaning"].as_str().unwrap().to_string())
                })
                .collect();
            assert_eq!(ids, described, "{name}'s event ids at N = {n}");
        }
    }
}

fn check_codes(text: &str, d: &serde_json::Value) {
    let mut listed: Vec<(String, String, u64)> = rows(text)
        .into_iter()
        .map(|(_, c)| (c[0].clone(), c[2].clone(), number(&c[3])))
        .collect();
    let mut described = Vec::new();
    for set in [
        "sense_control",
        "command_status",
        "controller_codes",
        "clock_mode_codes",
        "late_policy_codes",
        "death_cause_codes",
    ] {
        for (name, code) in d[set].as_object().unwrap() {
            described.push((set.to_string(), name.clone(), code.as_u64().unwrap()));
        }
    }
    // (serde_json's objects here do not keep their order.)
    listed.sort();
    described.sort();
    assert_eq!(listed, described, "PROTOCOL.md's codes");
}
