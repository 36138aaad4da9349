//! The protocol's arguments of an agent's program: `--domain D --root R
//! --robots N --id I`, which the orchestrator appends after the program's
//! own, or the `SWARM_*` variables that say the same (PROTOCOL.md "Being a
//! robot").

use swarm_protocol::{Domain, DomainError, RobotId};

/// Where the run lives and which robot this is.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentArgs {
    /// The run's iceoryx2 prefix.
    pub domain: String,
    /// The run's iceoryx2 root path.
    pub root: String,
    /// N.
    pub robots: u32,
    pub id: RobotId,
    /// The program's own arguments, the protocol's taken out.
    pub rest: Vec<String>,
}

/// Why the protocol's arguments are missing or wrong.
#[derive(Debug, thiserror::Error)]
pub enum ArgsError {
    #[error(
        "no --{flag} argument nor {variable} variable: an agent is started by `swarm run` \
         ([[agent]] in a scenario), which passes both"
    )]
    Missing {
        flag: &'static str,
        variable: &'static str,
    },
    #[error("--{flag} {text:?} is not a whole number of at least 1")]
    NotACount { flag: &'static str, text: String },
    #[error("--id {id} is outside 1..={robots}")]
    OutOfRange { id: u32, robots: u32 },
    #[error(transparent)]
    Domain(#[from] DomainError),
}

/// The four flags, with the variable that stands for each.
const FLAGS: [(&str, &str); 4] = [
    ("domain", "SWARM_DOMAIN"),
    ("root", "SWARM_ROOT"),
    ("robots", "SWARM_ROBOTS"),
    ("id", "SWARM_ID"),
];

impl AgentArgs {
    /// This process's: its arguments, then its environment for any flag
    /// they lack.
    pub fn from_env() -> Result<Self, ArgsError> {
        let argv = std::env::args_os()
            .skip(1)
            .map(|a| a.to_string_lossy().into_owned());
        Self::parse(argv, |name| std::env::var(name).ok())
    }

    /// From `argv` (without the program's name: `--flag value` or
    /// `--flag=value`, anywhere) and, for a flag it lacks, `variable(name)`.
    pub fn parse(
        argv: impl IntoIterator<Item = String>,
        variable: impl Fn(&str) -> Option<String>,
    ) -> Result<Self, ArgsError> {
        let mut given: [Option<String>; 4] = Default::default();
        let mut rest = Vec::new();
        let mut argv = argv.into_iter();
        while let Some(arg) = argv.next() {
            let (name, inline) = match arg.strip_prefix("--") {
                Some(body) => match body.split_once('=') {
                    Some((name, value)) => (name.to_string(), Some(value.to_string())),
                    None => (body.to_string(), None),
                },
                None => (String::new(), None),
            };
            match FLAGS.iter().position(|(flag, _)| *flag == name) {
                Some(at) => given[at] = inline.or_else(|| argv.next()),
                None => rest.push(arg),
            }
        }
        let mut value = |at: usize| {
            let (flag, variable_name) = FLAGS[at];
            given[at]
                .take()
                .or_else(|| variable(variable_name))
                .filter(|v| !v.is_empty())
                .ok_or(ArgsError::Missing {
                    flag,
                    variable: variable_name,
                })
        };
        let count = |at: usize, text: String| match text.parse::<u32>() {
            Ok(n) if n >= 1 => Ok(n),
            _ => Err(ArgsError::NotACount {
                flag: FLAGS[at].0,
                text,
            }),
        };
        let args = Self {
            domain: value(0)?,
            root: value(1)?,
            robots: count(2, value(2)?)?,
            id: count(3, value(3)?)?,
            rest,
        };
        if args.id > args.robots {
            return Err(ArgsError::OutOfRange {
                id: args.id,
                robots: args.robots,
            });
        }
        Ok(args)
    }

    /// The run's domain, checked.
    pub fn domain(&self) -> Result<Domain, DomainError> {
        Domain::new(self.domain.clone(), self.root.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(text: &str) -> Vec<String> {
        text.split_whitespace().map(str::to_owned).collect()
    }

    #[test]
    fn the_protocols_arguments_come_after_the_programs_own() {
        let args = AgentArgs::parse(
            words("--gain 2 --domain iox2_sw_x_ --root=/tmp/r --robots 7 --id 3 -v"),
            |_| None,
        )
        .unwrap();
        assert_eq!(
            (
                args.domain.as_str(),
                args.root.as_str(),
                args.robots,
                args.id
            ),
            ("iox2_sw_x_", "/tmp/r", 7, 3)
        );
        assert_eq!(args.rest, words("--gain 2 -v"));
    }

    #[test]
    fn the_environment_stands_in_for_a_missing_flag() {
        let env = |name: &str| match name {
            "SWARM_DOMAIN" => Some("iox2_sw_y_".to_string()),
            "SWARM_ROOT" => Some("/r".to_string()),
            "SWARM_ROBOTS" => Some("4".to_string()),
            "SWARM_ID" => Some("2".to_string()),
            _ => None,
        };
        let args = AgentArgs::parse(words("--id 4"), env).unwrap();
        assert_eq!((args.robots, args.id), (4, 4));
        assert_eq!(args.domain, "iox2_sw_y_");
    }

    #[test]
    fn missing_or_wrong_arguments_are_named() {
        for (argv, needle) in [
            (
                "--root r --robots 2 --id 1",
                "no --domain argument nor SWARM_DOMAIN",
            ),
            (
                "--domain d --root r --robots two --id 1",
                "--robots \"two\"",
            ),
            ("--domain d --root r --robots 2 --id 0", "--id \"0\""),
            (
                "--domain d --root r --robots 2 --id 3",
                "--id 3 is outside 1..=2",
            ),
            ("--domain d --root r --robots 2 --id", "no --id argument"),
        ] {
            let e = AgentArgs::parse(words(argv), |_| None)
                .unwrap_err()
                .to_string();
            assert!(e.contains(needle), "{argv}: {e}");
        }
    }
}
