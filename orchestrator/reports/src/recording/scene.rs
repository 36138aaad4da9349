//! The Foxglove messages of a recording, JSON-encoded: the robots and their
//! range shells, the detection links, the log entries.

use serde_json::{Value, json};
use swarm_model::Body;

/// The scene's frame of reference; scene units are km.
const FRAME_ID: &str = "world";
/// Large enough to see from across the workspace, small beside δ.
const ROBOT_DIAMETER_KM: f64 = 0.6;

/// A Foxglove `time` (or `duration`) from ns.
pub(super) fn time(ns: u64) -> Value {
    json!({ "sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000 })
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Value {
    json!({ "r": r, "g": g, "b": b, "a": a })
}

fn point([x, y, z]: [f64; 3]) -> Value {
    json!({ "x": x, "y": y, "z": z })
}

fn pose(position: [f64; 3]) -> Value {
    json!({ "position": point(position), "orientation": { "x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0 } })
}

fn sphere(center: [f64; 3], diameter: f64, color: Value) -> Value {
    json!({ "pose": pose(center), "size": point([diameter; 3]), "color": color })
}

/// A scene entity; a lifetime of zero keeps it until the next tick's entity
/// of the same id replaces it.
fn entity(id: &str, stamp: &Value, spheres: Vec<Value>, lines: Vec<Value>) -> Value {
    json!({
        "timestamp": stamp, "frame_id": FRAME_ID, "id": id,
        "lifetime": time(0), "frame_locked": false, "metadata": [],
        "arrows": [], "cubes": [], "spheres": spheres, "cylinders": [],
        "lines": lines, "triangles": [], "texts": [], "models": [],
    })
}

/// The live robots (the anchor in orange, a robot whose command missed
/// the last tick in red) and their range shells.
pub(super) fn robots_scene(bodies: &[Body], anchor: u32, missed: &[u32], stamp: &Value) -> Value {
    let live = || bodies.iter().enumerate().filter(|(_, b)| b.is_alive());
    let robots = live()
        .map(|(index, b)| {
            let id = index as u32 + 1;
            let c = if missed.contains(&id) {
                color(0.9, 0.1, 0.1, 1.0)
            } else if id == anchor {
                color(1.0, 0.55, 0.1, 1.0)
            } else {
                color(0.2, 0.6, 1.0, 1.0)
            };
            sphere(b.position.to_array(), ROBOT_DIAMETER_KM, c)
        })
        .collect();
    let shells = live()
        .map(|(_, b)| {
            sphere(
                b.position.to_array(),
                2.0 * b.range_km,
                color(0.2, 0.6, 1.0, 0.06),
            )
        })
        .collect();
    json!({
        "deletions": [],
        "entities": [entity("robots", stamp, robots, vec![]), entity("ranges", stamp, shells, vec![])],
    })
}

/// One segment per directed edge i→j of the true graph, bright at the
/// observer i and faint at the robot it sees, so direction shows.
pub(super) fn links_scene(bodies: &[Body], adjacency: &[Vec<usize>], stamp: &Value) -> Value {
    let (mut points, mut colors) = (Vec::new(), Vec::new());
    for (i, seen) in adjacency.iter().enumerate() {
        for &j in seen {
            points.push(point(bodies[i].position.to_array()));
            points.push(point(bodies[j].position.to_array()));
            colors.push(color(0.3, 0.9, 0.4, 0.9));
            colors.push(color(0.3, 0.9, 0.4, 0.15));
        }
    }
    let line = json!({
        "type": 2, "pose": pose([0.0; 3]), "thickness": 2.0, "scale_invariant": true,
        "points": points, "color": color(0.3, 0.9, 0.4, 0.9), "colors": colors, "indices": [],
    });
    json!({ "deletions": [], "entities": [entity("links", stamp, vec![], vec![line])] })
}

/// A `foxglove.Log` entry; level 2 INFO, 3 WARNING.
pub(super) fn log_entry(stamp: &Value, level: u32, message: &str) -> Value {
    json!({ "timestamp": stamp, "level": level, "message": message, "name": "swarm", "file": "", "line": 0 })
}
