//! A steering request in words, as `swarm control` and the live view's
//! `/control` take it, and as a summary records it: parsed, checked and
//! written back in one grammar.

use std::fmt;

/// What a caller asks of a running run.
#[derive(Debug, Clone, PartialEq)]
pub enum Request {
    Pause,
    Resume,
    /// While paused (lockstep): run this many ticks and hold again.
    Step(u32),
    /// End the run here, keeping its outputs.
    Stop,
    /// Lockstep: at most this many ticks a second (0: unpaced).
    Rate(f64),
    KillRobot(u32),
    KillCutVertex,
    KillRandom(u32),
    KillMaxDegree,
    /// Every live robot within `radius_km` of a point or a robot.
    KillArea {
        at: AreaAt,
        radius_km: f64,
    },
    Jam {
        center_km: [f64; 3],
        radius_km: f64,
    },
    /// End the jam steering started as this one (1, 2, … in order).
    Unjam(u32),
}

/// Where an area kill is centred.
#[derive(Debug, Clone, PartialEq)]
pub enum AreaAt {
    Point([f64; 3]),
    /// Where this robot is at the tick the kill takes effect.
    Robot(u32),
    RandomRobot,
}

/// The grammar, for messages and `swarm control --help`.
pub const GRAMMAR: &str = "pause | resume | step [K] | stop | rate TICKS_PER_S | kill ID | \
    kill cut-vertex | kill random [COUNT] | kill max-degree | kill area X,Y,Z RADIUS_KM | \
    kill area robot ID RADIUS_KM | kill area random-robot RADIUS_KM | jam X,Y,Z RADIUS_KM | \
    unjam JAM";

impl Request {
    /// Parses one request; the error names what is wrong.
    pub fn parse(text: &str) -> Result<Self, String> {
        let words: Vec<&str> = text.split_whitespace().collect();
        let bad = |why: String| Err(format!("{why} (expected: {GRAMMAR})"));
        let request = match words.as_slice() {
            ["pause"] => Self::Pause,
            ["resume"] => Self::Resume,
            ["stop"] => Self::Stop,
            ["step"] => Self::Step(1),
            ["step", k] => Self::Step(count("step", k)?),
            ["rate", r] => Self::Rate(rate(r)?),
            ["kill", "cut-vertex"] => Self::KillCutVertex,
            ["kill", "max-degree"] => Self::KillMaxDegree,
            ["kill", "random"] => Self::KillRandom(1),
            ["kill", "random", n] => Self::KillRandom(count("kill random", n)?),
            ["kill", "area", "robot", id, r] => Self::KillArea {
                at: AreaAt::Robot(robot(id)?),
                radius_km: radius(r)?,
            },
            ["kill", "area", "random-robot", r] => Self::KillArea {
                at: AreaAt::RandomRobot,
                radius_km: radius(r)?,
            },
            ["kill", "area", c, r] => Self::KillArea {
                at: AreaAt::Point(point(c)?),
                radius_km: radius(r)?,
            },
            ["kill", id] => Self::KillRobot(robot(id)?),
            ["jam", c, r] => Self::Jam {
                center_km: point(c)?,
                radius_km: radius(r)?,
            },
            ["unjam", j] => Self::Unjam(count("unjam", j)?),
            [] => return bad("an empty request".into()),
            _ => return bad(format!("{:?} is not a request", text.trim())),
        };
        Ok(request)
    }

    /// Whether it destroys robots.
    pub fn is_kill(&self) -> bool {
        matches!(
            self,
            Self::KillRobot(_)
                | Self::KillCutVertex
                | Self::KillRandom(_)
                | Self::KillMaxDegree
                | Self::KillArea { .. }
        )
    }
}

fn count(what: &str, text: &str) -> Result<u32, String> {
    match text.parse::<u32>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(format!("{what} {text:?}: give a whole number of 1 or more")),
    }
}

fn robot(text: &str) -> Result<u32, String> {
    text.parse::<u32>()
        .map_err(|_| format!("{text:?} is not a robot id (a whole number) nor a kill kind"))
}

fn rate(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(r) if r.is_finite() && r >= 0.0 => Ok(r),
        _ => Err(format!(
            "rate {text:?}: give ticks per second, 0 or more (0: unpaced)"
        )),
    }
}

fn radius(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(r) if r.is_finite() && r > 0.0 => Ok(r),
        _ => Err(format!("radius {text:?}: give a distance > 0 in km")),
    }
}

fn point(text: &str) -> Result<[f64; 3], String> {
    let parts: Vec<Option<f64>> = text
        .split(',')
        .map(|p| p.parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect();
    match parts.as_slice() {
        [Some(x), Some(y), Some(z)] => Ok([*x, *y, *z]),
        _ => Err(format!("{text:?} is not a point: give X,Y,Z in km")),
    }
}

impl fmt::Display for Request {
    /// The words [`Request::parse`] reads back to the same request.
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        let p = |c: &[f64; 3]| format!("{},{},{}", c[0], c[1], c[2]);
        match self {
            Self::Pause => write!(f, "pause"),
            Self::Resume => write!(f, "resume"),
            Self::Stop => write!(f, "stop"),
            Self::Step(k) => write!(f, "step {k}"),
            Self::Rate(r) => write!(f, "rate {r}"),
            Self::KillRobot(id) => write!(f, "kill {id}"),
            Self::KillCutVertex => write!(f, "kill cut-vertex"),
            Self::KillRandom(n) => write!(f, "kill random {n}"),
            Self::KillMaxDegree => write!(f, "kill max-degree"),
            Self::KillArea { at, radius_km } => match at {
                AreaAt::Point(c) => write!(f, "kill area {} {radius_km}", p(c)),
                AreaAt::Robot(id) => write!(f, "kill area robot {id} {radius_km}"),
                AreaAt::RandomRobot => write!(f, "kill area random-robot {radius_km}"),
            },
            Self::Jam {
                center_km,
                radius_km,
            } => write!(f, "jam {} {radius_km}", p(center_km)),
            Self::Unjam(j) => write!(f, "unjam {j}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_request_reads_back_from_its_words() {
        for text in [
            "pause",
            "resume",
            "stop",
            "step 3",
            "rate 20",
            "rate 0.5",
            "kill 7",
            "kill cut-vertex",
            "kill random 2",
            "kill max-degree",
            "kill area 1,2.5,3 4",
            "kill area robot 5 2.5",
            "kill area random-robot 3",
            "jam 10,10,10 5",
            "unjam 1",
        ] {
            let request = Request::parse(text).unwrap();
            assert_eq!(request.to_string(), text);
            assert_eq!(Request::parse(&request.to_string()).unwrap(), request);
        }
        assert_eq!(Request::parse("  step ").unwrap(), Request::Step(1));
    }

    #[test]
    fn bad_requests_are_named() {
        for (text, named) in [
            ("", "empty"),
            ("fly", "\"fly\" is not a request"),
            ("kill seven", "\"seven\" is not a robot id"),
            ("step 0", "step \"0\""),
            ("rate -1", "rate \"-1\""),
            ("jam 1,2 3", "\"1,2\" is not a point"),
            ("jam 1,2,3 0", "radius \"0\""),
            ("kill area 1,2,3 nan", "radius \"nan\""),
        ] {
            let err = Request::parse(text).unwrap_err();
            assert!(err.contains(named), "{text}: {err}");
        }
    }
}
