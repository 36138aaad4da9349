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
