//! Robots lent by other machines (`[[host]]`): a host's name, the address
//! of its `swarm host`, the robots it runs, and their validation.

use serde::{Deserialize, Serialize};
use swarm_model::network::NetworkFault;

use super::error::{ensure, invalid};
use super::robot_ids::{self, Claims, RobotIds};
use super::{DelayConfig, ScenarioError};

/// Most hosts a run may use.
pub const MAX_HOSTS: usize = 64;

/// A machine that runs some of the robots (`[[host]]`): `name` (how every
/// message names it), `address` (`HOST:PORT` of its `swarm host`) and
/// `robots`, ids or ranges (`[1, 2, "11-20"]`). Robots no host names run on
/// this machine.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Host {
    pub name: String,
    pub address: String,
    pub robots: Vec<RobotIds>,
    /// Faults injected on its link (`network = { delay = { fixed_ms = 5 },
    /// loss_probability = 0.01 }`): none by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub network: Option<NetworkConfig>,
}

/// Faults injected on a host's link, each way: every message (a tick's
/// detections down, its commands up) is delayed by a draw of `delay` (the
/// keys of `[delay]`; its `how` is not used) or lost with
/// `loss_probability`, from `from_s` until `until_s`, drawn from the run's
/// seed like controller delays. A message delayed does not overtake the
/// one before it (TCP does not reorder).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NetworkConfig {
    pub delay: DelayConfig,
    pub loss_probability: f64,
    pub from_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub until_s: Option<f64>,
}

impl NetworkConfig {
    /// The model's faults, their times in ticks of `dt_s`.
    pub fn fault(&self, dt_s: f64) -> NetworkFault {
        let ticks = |s: f64| (s / dt_s).round() as u64;
        NetworkFault {
            delay: self.delay.delay(dt_s),
            loss_probability: self.loss_probability,
            from_tick: ticks(self.from_s),
            until_tick: self.until_s.map(ticks),
        }
    }

    fn validate(&self, key: &str, max_time_s: f64) -> Result<(), ScenarioError> {
        ensure(
            self.delay.id.is_none() && self.delay.from_s == 0.0,
            &format!("{key}.delay"),
            "id or from_s",
            "a link's delay has no id, and its start is the link's from_s",
        )?;
        super::validate::validate_delay(&format!("{key}.delay"), &self.delay, max_time_s)?;
        let p = self.loss_probability;
        ensure(
            (0.0..=1.0).contains(&p),
            &format!("{key}.loss_probability"),
            p,
            "must be within [0, 1]",
        )?;
        ensure(
            self.from_s.is_finite() && (0.0..=max_time_s).contains(&self.from_s),
            &format!("{key}.from_s"),
            self.from_s,
            format!("must be within [0, max_time_s = {max_time_s}]"),
        )?;
        if let Some(until) = self.until_s {
            ensure(
                until.is_finite() && until > self.from_s,
                &format!("{key}.until_s"),
                until,
                format!("must be after from_s = {}", self.from_s),
            )?;
        }
        Ok(())
    }
}

impl Host {
    /// The robots this host runs, in id order (valid once validated).
    pub fn robot_ids(&self) -> Vec<u32> {
        robot_ids::ids_of(&self.robots)
    }

    /// Whether this host runs robot `id`.
    pub fn runs(&self, id: u32) -> bool {
        robot_ids::names(&self.robots, id)
    }
}

/// Whether `name` may name a host: it goes into Zenoh keys and messages.
fn is_host_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 64
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

/// Refuses an address that is not `HOST:PORT` with a port of 1 to 65535.
pub fn check_address(address: &str) -> Result<(), String> {
    let (host, port) = address
        .rsplit_once(':')
        .ok_or("an address is HOST:PORT, such as 192.168.1.20:7447")?;
    let host = host.trim_start_matches('[').trim_end_matches(']');
    if host.is_empty() || host.chars().any(|c| c.is_whitespace() || c == '/') {
        return Err("an address is HOST:PORT, such as 192.168.1.20:7447".into());
    }
    match port.parse::<u16>() {
        Ok(p) if p > 0 => Ok(()),
        _ => Err(format!("{port:?} is not a port (1 to 65535)")),
    }
}

pub(super) fn validate_hosts(hosts: &[Host], n: u32, max_time_s: f64) -> Result<(), ScenarioError> {
    if hosts.len() > MAX_HOSTS {
        return Err(invalid(
            "host",
            hosts.len(),
            format!("at most {MAX_HOSTS} hosts"),
        ));
    }
    let mut claims = Claims::new(n);
    for (i, host) in hosts.iter().enumerate() {
        let key = |field: &str| format!("host[{i}].{field}");
        if !is_host_name(&host.name) {
            return Err(invalid(
                &key("name"),
                format!("{:?}", host.name),
                "a host's name is 1 to 64 letters, digits, '-' or '_'",
            ));
        }
        if let Some(j) = hosts[..i].iter().position(|h| h.name == host.name) {
            return Err(invalid(
                &key("name"),
                format!("{:?}", host.name),
                format!("host[{j}] has this name already"),
            ));
        }
        check_address(&host.address).map_err(|reason| {
            invalid(
                &key("address"),
                format!("{:?}", host.address),
                format!("host {:?}: {reason}", host.name),
            )
        })?;
        if let Some(network) = &host.network {
            network.validate(&key("network"), max_time_s)?;
        }
        if host.robots.is_empty() {
            return Err(invalid(
                &key("robots"),
                "[]",
                format!(
                    "host {:?} runs no robot: name its robots or leave it out",
                    host.name
                ),
            ));
        }
        let who = format!("host {:?}", host.name);
        for (r, entry) in host.robots.iter().enumerate() {
            let key = format!("host[{i}].robots[{r}]");
            claims.claim(&key, entry, i, &who, |id, j| {
                format!(
                    "robot {id} is on two hosts: {:?} and {:?}",
                    hosts[j].name, host.name
                )
            })?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn host(name: &str, robots: Vec<RobotIds>) -> Host {
        Host {
            name: name.into(),
            address: "127.0.0.1:7447".into(),
            robots,
            network: None,
        }
    }

    #[test]
    fn a_links_faults_are_checked_and_turned_into_ticks() {
        let mut h = host("b", vec![RobotIds::One(1)]);
        let mut network = NetworkConfig {
            loss_probability: 0.5,
            from_s: 10.0,
            until_s: Some(20.0),
            ..NetworkConfig::default()
        };
        network.delay.fixed_ms = 5.0;
        h.network = Some(network.clone());
        validate_hosts(std::slice::from_ref(&h), 2, 300.0).unwrap();
        let fault = network.fault(0.5);
        assert_eq!((fault.from_tick, fault.until_tick), (20, Some(40)));
        assert_eq!(fault.delay.fixed_ms, 5.0);
        for (bad, word) in [
            (
                NetworkConfig {
                    loss_probability: 1.5,
                    ..network.clone()
                },
                "loss_probability",
            ),
            (
                NetworkConfig {
                    until_s: Some(5.0),
                    ..network.clone()
                },
                "until_s",
            ),
            (
                NetworkConfig {
                    from_s: -1.0,
                    ..network.clone()
                },
                "from_s",
            ),
        ] {
            h.network = Some(bad);
            let e = validate_hosts(std::slice::from_ref(&h), 2, 300.0)
                .unwrap_err()
                .to_string();
            assert!(e.contains(&format!("host[0].network.{word}")), "{e}");
        }
    }

    #[test]
    fn ranges_and_ids_name_the_robots_in_order() {
        let h = host("b", vec![RobotIds::Range("11-13".into()), RobotIds::One(2)]);
        validate_hosts(std::slice::from_ref(&h), 20, 300.0).unwrap();
        assert_eq!(h.robot_ids(), vec![2, 11, 12, 13]);
    }

    #[test]
    fn bad_hosts_are_refused_naming_the_host() {
        let err = |hosts: &[Host]| validate_hosts(hosts, 20, 300.0).unwrap_err().to_string();
        let two = [
            host("a", vec![RobotIds::Range("1-5".into())]),
            host("b", vec![RobotIds::One(5)]),
        ];
        assert!(
            err(&two).contains("robot 5 is on two hosts: \"a\" and \"b\""),
            "{}",
            err(&two)
        );
        let out = [host("a", vec![RobotIds::Range("15-21".into())])];
        assert!(err(&out).contains("host \"a\": no such robot: ids are 1..=20"));
        let backwards = [host("a", vec![RobotIds::Range("9-3".into())])];
        assert!(err(&backwards).contains("backwards"));
        let zero = [host("a", vec![RobotIds::One(0)])];
        assert!(err(&zero).contains("no such robot"));
        let mut bad = host("a", vec![RobotIds::One(1)]);
        bad.address = "nowhere".into();
        assert!(err(&[bad]).contains("host[0].address"));
        let unnamed = [host("a b", vec![RobotIds::One(1)])];
        assert!(err(&unnamed).contains("host[0].name"));
        let same = [
            host("a", vec![RobotIds::One(1)]),
            host("a", vec![RobotIds::One(2)]),
        ];
        assert!(err(&same).contains("host[0] has this name already"));
        assert!(err(&[host("a", vec![])]).contains("runs no robot"));
    }

    #[test]
    fn addresses_need_a_host_and_a_port() {
        assert!(check_address("127.0.0.1:7447").is_ok());
        assert!(check_address("lab-pc.local:1").is_ok());
        assert!(check_address("[::1]:7447").is_ok());
        for bad in ["7447", ":7447", "a:0", "a:70000", "a:x", "a b:1"] {
            assert!(check_address(bad).is_err(), "{bad}");
        }
    }
}
