//! The Foxglove messages of a recording, as the SDK's typed schemas
//! (protobuf): the robots and their range shells, the detection links, the
//! radio links (a run with `[radio]`), the log entries. Built from the
//! results schema alone, so a recording and a live view show the same
//! scene.

use foxglove::messages::{
    Color, Duration, LinePrimitive, Log, Point3, Pose, Quaternion, SceneEntity, SceneUpdate,
    SpherePrimitive, Timestamp, Vector3, line_primitive, log,
};
use swarm_model::Body;
use swarm_model::area::Jam;

/// The scene's frame of reference; scene units are km.
pub const FRAME_ID: &str = "world";
/// Large enough to see from across the workspace, small beside δ.
const ROBOT_DIAMETER_KM: f64 = 0.6;
/// Most detection links `/links` draws in one tick. Beyond it each robot
/// draws only its links to the robots it sees nearest (`/state` keeps the
/// exact positions and ranges, from which the whole graph follows).
pub const LINK_BUDGET: usize = 4096;

/// A Foxglove timestamp from ns.
pub fn stamp(ns: u64) -> Timestamp {
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

fn point([x, y, z]: [f64; 3]) -> Point3 {
    Point3 { x, y, z }
}

fn pose([x, y, z]: [f64; 3]) -> Pose {
    Pose {
        position: Some(Vector3 { x, y, z }),
        orientation: Some(Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }),
    }
}

fn sphere(center: [f64; 3], diameter: f64, color: Color) -> SpherePrimitive {
    SpherePrimitive {
        pose: Some(pose(center)),
        size: Some(Vector3 {
            x: diameter,
            y: diameter,
            z: diameter,
        }),
        color: Some(color),
    }
}

/// A scene entity; a lifetime of zero keeps it until the next tick's entity
/// of the same id replaces it.
fn entity(id: &str, ns: u64) -> SceneEntity {
    SceneEntity {
        timestamp: Some(stamp(ns)),
        frame_id: FRAME_ID.into(),
        id: id.into(),
        lifetime: Some(Duration::new(0, 0)),
        ..Default::default()
    }
}

/// The live robots (the anchor in orange, a robot whose command missed
/// the last tick in red, a jammed one in grey), their range shells, and
/// the spheres of the jams active at `tick`.
pub fn robots_scene(
    bodies: &[Body],
    anchor: u32,
    missed: &[u32],
    jams: &[Jam],
    tick: u64,
    ns: u64,
) -> SceneUpdate {
    let live = || bodies.iter().enumerate().filter(|(_, b)| b.is_alive());
    let robots = live()
        .map(|(index, b)| {
            let id = index as u32 + 1;
            let c = if missed.contains(&id) {
                color(0.9, 0.1, 0.1, 1.0)
            } else if b.jammed {
                color(0.45, 0.45, 0.45, 1.0)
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
    let jammed = jams
        .iter()
        .filter(|jam| jam.is_active(tick))
        .map(|jam| {
            sphere(
                jam.sphere.center.to_array(),
                2.0 * jam.sphere.radius_km,
                color(0.5, 0.1, 0.6, 0.18),
            )
        })
        .collect();
    SceneUpdate {
        deletions: vec![],
        entities: vec![
            SceneEntity {
                spheres: robots,
                ..entity("robots", ns)
            },
            SceneEntity {
                spheres: shells,
                ..entity("ranges", ns)
            },
            SceneEntity {
                spheres: jammed,
                ..entity("jams", ns)
            },
        ],
    }
}

/// The links drawn for `adjacency`: every directed edge i→j while they fit
/// the [`LINK_BUDGET`]; beyond it, each robot's links to the
/// budget/N (at least 1) robots it sees nearest, ties by id.
pub fn drawn_links(bodies: &[Body], adjacency: &[Vec<usize>]) -> Vec<(usize, usize)> {
    let edges: usize = adjacency.iter().map(Vec::len).sum();
    if edges <= LINK_BUDGET {
        return adjacency
            .iter()
            .enumerate()
            .flat_map(|(i, seen)| seen.iter().map(move |&j| (i, j)))
            .collect();
    }
    let per_robot = (LINK_BUDGET / adjacency.len().max(1)).max(1);
    let mut drawn = Vec::with_capacity(per_robot * adjacency.len());
    let mut nearest: Vec<(f64, usize)> = Vec::new();
    for (i, seen) in adjacency.iter().enumerate() {
        nearest.clear();
        nearest.extend(
            seen.iter()
                .map(|&j| (bodies[i].position.distance_squared(bodies[j].position), j)),
        );
        let keep = per_robot.min(nearest.len());
        if keep < nearest.len() {
            nearest.select_nth_unstable_by(keep, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            nearest.truncate(keep);
        }
        nearest.sort_by_key(|&(_, j)| j);
        drawn.extend(nearest.iter().map(|&(_, j)| (i, j)));
    }
    drawn
}

/// One segment per drawn edge i→j of the true graph, bright at the
/// observer i and faint at the robot it sees, so direction shows.
pub fn links_scene(bodies: &[Body], adjacency: &[Vec<usize>], ns: u64) -> SceneUpdate {
    lines_scene(bodies, adjacency, ns, &SENSING_LINES)
}

/// One segment per drawn edge i→j of the radio graph (`[radio]` only), in
/// amber, wider and fainter than the sensing links so that a link of both
/// graphs shows as a green line in an amber band; bright at the sender i,
/// faint at the receiver j. Thinned past the same [`LINK_BUDGET`].
pub fn radio_links_scene(bodies: &[Body], radio: &[Vec<usize>], ns: u64) -> SceneUpdate {
    lines_scene(bodies, radio, ns, &RADIO_LINES)
}

/// How one graph's links are drawn.
struct LineLook {
    entity: &'static str,
    rgb: (f64, f64, f64),
    /// The alpha at the edge's source and at its target.
    alpha: (f64, f64),
    thickness: f64,
}

const SENSING_LINES: LineLook = LineLook {
    entity: "links",
    rgb: (0.3, 0.9, 0.4),
    alpha: (0.9, 0.15),
    thickness: 2.0,
};

/// The radio links' colour (amber), apart from the sensing links' green.
const RADIO_LINK_RGB: (f64, f64, f64) = (1.0, 0.7, 0.1);

const RADIO_LINES: LineLook = LineLook {
    entity: "radio-links",
    rgb: RADIO_LINK_RGB,
    alpha: (0.6, 0.12),
    thickness: 5.0,
};

fn lines_scene(bodies: &[Body], adjacency: &[Vec<usize>], ns: u64, look: &LineLook) -> SceneUpdate {
    let drawn = drawn_links(bodies, adjacency);
    let (r, g, b) = look.rgb;
    let mut points = Vec::with_capacity(2 * drawn.len());
    let mut colors = Vec::with_capacity(2 * drawn.len());
    for (i, j) in drawn {
        points.push(point(bodies[i].position.to_array()));
        points.push(point(bodies[j].position.to_array()));
        colors.push(color(r, g, b, look.alpha.0));
        colors.push(color(r, g, b, look.alpha.1));
    }
    let line = LinePrimitive {
        r#type: line_primitive::Type::LineList as i32,
        pose: Some(pose([0.0; 3])),
        thickness: look.thickness,
        scale_invariant: true,
        points,
        color: Some(color(r, g, b, look.alpha.0)),
        colors,
        indices: vec![],
    };
    SceneUpdate {
        deletions: vec![],
        entities: vec![SceneEntity {
            lines: vec![line],
            ..entity(look.entity, ns)
        }],
    }
}

/// A `foxglove.Log` entry.
pub fn log_entry(ns: u64, level: log::Level, message: &str) -> Log {
    Log {
        timestamp: Some(stamp(ns)),
        level: level as i32,
        message: message.into(),
        name: "swarm".into(),
        file: String::new(),
        line: 0,
    }
}
