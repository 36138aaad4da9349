//! `[radio]`: the medium's keys as a scenario gives them (and as every
//! process gets them, as JSON in `SWARM_RADIO`), their bounds, and the
//! [`Medium`] they make for a run's tick length and radar noise.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::{
    Blackout, DEFAULT_MAX_BYTES, MAX_DELAY_TICKS, MAX_MAX_BYTES, Medium, PathLoss, RadioRange,
};
use crate::area::Sphere;
use crate::delay::{DelayKeys, DelaySpend};

/// The largest distance a radio key may hold (km), as the jams' bound.
const MAX_DISTANCE_KM: f64 = 1_000_000.0;

/// `[radio]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RadioKeys {
    /// `"radar"`: a sender reaches as far as its radar range (the default).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range: Option<String>,
    /// A fixed radio range for every robot (km), instead of the radar's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range_km: Option<f64>,
    pub max_bytes: usize,
    pub loss_probability: f64,
    pub delay_ticks: u64,
    /// `[radio.latency]`: a message's latency (ms), the keys of `[delay]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub latency: Option<DelayKeys>,
    /// Noise of the sender's position a receiver gets (km, per axis);
    /// unset: the radar's noise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position_noise_km: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path_loss: Option<PathLossKeys>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub blackout: Vec<BlackoutKeys>,
}

impl Default for RadioKeys {
    fn default() -> Self {
        Self {
            range: None,
            range_km: None,
            max_bytes: DEFAULT_MAX_BYTES,
            loss_probability: 0.0,
            delay_ticks: 0,
            latency: None,
            position_noise_km: None,
            path_loss: None,
            blackout: Vec::new(),
        }
    }
}

/// `[radio.path_loss]`: gz-sim's RF model's keys.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PathLossKeys {
    pub tx_power_dbm: f64,
    pub reference_loss_db: f64,
    pub exponent: f64,
    pub sigma_db: f64,
    pub sensitivity_dbm: f64,
}

impl Default for PathLossKeys {
    /// A 20 dBm radio with 60 dB lost at 1 km and free-space fading,
    /// heard down to −60 dBm: to 10 km exactly without shadowing.
    fn default() -> Self {
        Self {
            tx_power_dbm: 20.0,
            reference_loss_db: 60.0,
            exponent: 2.0,
            sigma_db: 0.0,
            sensitivity_dbm: -60.0,
        }
    }
}

/// `[[radio.blackout]]`: from `at_s` up to `until_s`, the radios of the
/// listed `robots` and of the robots inside the sphere (`center_km`,
/// `radius_km`) are off.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlackoutKeys {
    pub at_s: f64,
    pub until_s: f64,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub robots: Vec<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center_km: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_km: Option<f64>,
}

/// A `[radio]` key out of its bounds.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key} = {value}: {reason}")]
pub struct RadioError {
    pub key: String,
    pub value: String,
    pub reason: String,
}

fn ensure(ok: bool, key: &str, value: impl ToString, reason: &str) -> Result<(), RadioError> {
    match ok {
        true => Ok(()),
        false => Err(RadioError {
            key: format!("radio.{key}"),
            value: value.to_string(),
            reason: reason.to_string(),
        }),
    }
}

fn finite(key: &str, value: f64) -> Result<(), RadioError> {
    ensure(value.is_finite(), key, value, "must be a finite number")
}

/// What the keys are checked against.
#[derive(Debug, Clone, Copy)]
pub struct RadioBounds {
    pub robots: u32,
    pub max_time_s: f64,
    pub dt_s: f64,
}

impl RadioKeys {
    /// Every key within its bounds, or the first that is not, named.
    pub fn validate(&self, b: &RadioBounds) -> Result<(), RadioError> {
        match (&self.range, self.range_km) {
            (Some(_), Some(_)) => ensure(
                false,
                "range",
                format!("{:?}", self.range.as_deref().unwrap_or("")),
                "give either range = \"radar\" or range_km, not both",
            )?,
            (Some(range), None) => ensure(
                range == "radar",
                "range",
                format!("{range:?}"),
                "must be \"radar\" (the sender's radar range); a fixed range is range_km",
            )?,
            (None, Some(km)) => {
                finite("range_km", km)?;
                ensure(
                    km > 0.0 && km <= MAX_DISTANCE_KM,
                    "range_km",
                    km,
                    "must be a distance > 0 and at most 1000000 (km)",
                )?;
            }
            (None, None) => {}
        }
        ensure(
            (1..=MAX_MAX_BYTES).contains(&self.max_bytes),
            "max_bytes",
            self.max_bytes,
            "must be 1 to 1024 (bytes of one message)",
        )?;
        finite("loss_probability", self.loss_probability)?;
        ensure(
            (0.0..=1.0).contains(&self.loss_probability),
            "loss_probability",
            self.loss_probability,
            "must be a probability, 0 to 1",
        )?;
        ensure(
            self.delay_ticks <= MAX_DELAY_TICKS,
            "delay_ticks",
            self.delay_ticks,
            "must be 0 to 1000 (ticks a message spends in flight)",
        )?;
        if let Some(latency) = &self.latency {
            validate_latency(latency, b)?;
        }
        if let Some(noise) = self.position_noise_km {
            finite("position_noise_km", noise)?;
            ensure(
                (0.0..=MAX_DISTANCE_KM).contains(&noise),
                "position_noise_km",
                noise,
                "must be a distance, 0 to 1000000 (km)",
            )?;
        }
        if let Some(p) = &self.path_loss {
            for (key, value) in [
                ("path_loss.tx_power_dbm", p.tx_power_dbm),
                ("path_loss.reference_loss_db", p.reference_loss_db),
                ("path_loss.exponent", p.exponent),
                ("path_loss.sigma_db", p.sigma_db),
                ("path_loss.sensitivity_dbm", p.sensitivity_dbm),
            ] {
                finite(key, value)?;
            }
            ensure(
                p.exponent > 0.0 && p.exponent <= 10.0,
                "path_loss.exponent",
                p.exponent,
                "must be > 0 and at most 10 (2 in free space)",
            )?;
            ensure(
                p.sigma_db >= 0.0 && p.sigma_db <= 100.0,
                "path_loss.sigma_db",
                p.sigma_db,
                "must be 0 to 100 (dB)",
            )?;
        }
        for (i, blackout) in self.blackout.iter().enumerate() {
            validate_blackout(i, blackout, b)?;
        }
        Ok(())
    }

    /// The medium of a run with ticks of `dt_s` lasting `tick_ms` (dt_s /
    /// time_scale), a radar noise of `radar_noise_km` and, when `planar`,
    /// robots in their plane (the keys validated).
    pub fn medium(&self, dt_s: f64, tick_ms: f64, radar_noise_km: f64, planar: bool) -> Medium {
        let ticks = |t: f64| (t / dt_s).round() as u64;
        Medium {
            range: self.range_km.map_or(RadioRange::Radar, RadioRange::Fixed),
            max_bytes: self.max_bytes,
            loss_probability: self.loss_probability,
            path_loss: self.path_loss.map(|p| PathLoss {
                tx_power_dbm: p.tx_power_dbm,
                reference_loss_db: p.reference_loss_db,
                exponent: p.exponent,
                sigma_db: p.sigma_db,
                sensitivity_dbm: p.sensitivity_dbm,
            }),
            position_noise_km: self.position_noise_km.unwrap_or(radar_noise_km),
            delay_ticks: self.delay_ticks,
            latency: self.latency.as_ref().map(|l| l.delay(dt_s)),
            tick_ms,
            planar,
            blackouts: self
                .blackout
                .iter()
                .map(|b| Blackout {
                    from_tick: ticks(b.at_s),
                    until_tick: ticks(b.until_s),
                    robots: b.robots.clone(),
                    sphere: b.center_km.zip(b.radius_km).map(|(c, r)| Sphere {
                        center: DVec3::from_array(c),
                        radius_km: r,
                    }),
                })
                .collect(),
        }
    }
}

/// `[radio.latency]`: `[delay]`'s keys and bounds, but no `id` (it is
/// every message's) and no `how` (no process spends it).
fn validate_latency(latency: &DelayKeys, b: &RadioBounds) -> Result<(), RadioError> {
    ensure(
        latency.id.is_none(),
        "latency.id",
        latency.id.unwrap_or(0),
        "[radio.latency] is every message's: it has no id",
    )?;
    ensure(
        latency.how == DelaySpend::Sleep,
        "latency.how",
        "\"busy\"",
        "a message's latency is spent in the air, not by a process: no how",
    )?;
    latency.check(b.max_time_s).map_err(|e| RadioError {
        key: format!("radio.latency.{}", e.name),
        value: e.value,
        reason: e.reason,
    })
}

fn validate_blackout(i: usize, b: &BlackoutKeys, bounds: &RadioBounds) -> Result<(), RadioError> {
    let key = |field: &str| format!("blackout[{i}].{field}");
    finite(&key("at_s"), b.at_s)?;
    ensure(
        (0.0..=bounds.max_time_s).contains(&b.at_s),
        &key("at_s"),
        b.at_s,
        "must be a time within the run, 0 to max_time_s",
    )?;
    let ticks = |t: f64| (t / bounds.dt_s).round();
    ensure(
        b.until_s.is_finite() && b.until_s <= bounds.max_time_s && ticks(b.until_s) > ticks(b.at_s),
        &key("until_s"),
        b.until_s,
        "must be at least one step after at_s and at most max_time_s",
    )?;
    for &id in &b.robots {
        ensure(
            (1..=bounds.robots).contains(&id),
            &key("robots"),
            id,
            "robot ids are 1..=N",
        )?;
    }
    match (b.center_km, b.radius_km) {
        (None, None) => ensure(
            !b.robots.is_empty(),
            &key("robots"),
            "[]",
            "a blackout names its robots, or an area (center_km and radius_km), or both",
        ),
        (Some(c), Some(r)) => {
            ensure(
                c.iter()
                    .all(|x| x.is_finite() && x.abs() <= MAX_DISTANCE_KM),
                &key("center_km"),
                format!("{c:?}"),
                "must be three finite coordinates within 1000000 km",
            )?;
            ensure(
                r.is_finite() && r > 0.0 && r <= MAX_DISTANCE_KM,
                &key("radius_km"),
                r,
                "must be a distance > 0 and at most 1000000 (km)",
            )
        }
        (Some(_), None) => ensure(
            false,
            &key("radius_km"),
            "none",
            "an area needs its radius_km",
        ),
        (None, Some(_)) => ensure(
            false,
            &key("center_km"),
            "none",
            "an area needs its center_km",
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BOUNDS: RadioBounds = RadioBounds {
        robots: 10,
        max_time_s: 100.0,
        dt_s: 1.0,
    };

    fn keys(text: &str) -> RadioKeys {
        serde_json::from_str(text).expect("valid JSON keys")
    }

    #[test]
    fn defaults_follow_the_radar_with_128_bytes_and_no_loss() {
        let medium = RadioKeys::default().medium(1.0, 1000.0, 0.05, false);
        assert_eq!(medium.range, RadioRange::Radar);
        assert_eq!(medium.max_bytes, 128);
        assert_eq!(medium.position_noise_km, 0.05);
        assert_eq!(RadioKeys::default().validate(&BOUNDS), Ok(()));
    }

    #[test]
    fn each_bad_key_is_named() {
        let cases = [
            (r#"{"range":"sonar"}"#, "radio.range"),
            (r#"{"range":"radar","range_km":3.0}"#, "radio.range"),
            (r#"{"range_km":0.0}"#, "radio.range_km"),
            (r#"{"max_bytes":0}"#, "radio.max_bytes"),
            (r#"{"max_bytes":2000}"#, "radio.max_bytes"),
            (r#"{"loss_probability":1.5}"#, "radio.loss_probability"),
            (r#"{"delay_ticks":5000}"#, "radio.delay_ticks"),
            (r#"{"latency":{"fixed_ms":-1.0}}"#, "radio.latency.fixed_ms"),
            (
                r#"{"latency":{"spike_probability":2.0}}"#,
                "radio.latency.spike_probability",
            ),
            (r#"{"latency":{"how":"busy"}}"#, "radio.latency.how"),
            (r#"{"latency":{"id":3}}"#, "radio.latency.id"),
            (r#"{"latency":{"from_s":500.0}}"#, "radio.latency.from_s"),
            (r#"{"position_noise_km":-1.0}"#, "radio.position_noise_km"),
            (
                r#"{"path_loss":{"exponent":0.0}}"#,
                "radio.path_loss.exponent",
            ),
            (
                r#"{"blackout":[{"at_s":5.0,"until_s":5.0,"robots":[1]}]}"#,
                "radio.blackout[0].until_s",
            ),
            (
                r#"{"blackout":[{"at_s":5.0,"until_s":9.0,"robots":[11]}]}"#,
                "radio.blackout[0].robots",
            ),
            (
                r#"{"blackout":[{"at_s":5.0,"until_s":9.0}]}"#,
                "radio.blackout[0].robots",
            ),
            (
                r#"{"blackout":[{"at_s":5.0,"until_s":9.0,"center_km":[1,1,1]}]}"#,
                "radio.blackout[0].radius_km",
            ),
        ];
        for (text, key) in cases {
            let e = keys(text).validate(&BOUNDS).expect_err(text);
            assert_eq!(e.key, key, "{text}: {e}");
        }
        assert!(serde_json::from_str::<RadioKeys>(r#"{"max_byte":3}"#).is_err());
    }

    #[test]
    fn blackouts_become_ticks_and_spheres() {
        let medium = keys(
            r#"{"range_km":4.0,"blackout":[{"at_s":2.0,"until_s":6.0,"robots":[3],"center_km":[1,2,3],"radius_km":0.5}]}"#,
        )
        .medium(2.0, 2000.0, 0.0, false);
        assert_eq!(medium.range, RadioRange::Fixed(4.0));
        let b = &medium.blackouts[0];
        assert_eq!((b.from_tick, b.until_tick, &b.robots[..]), (1, 3, &[3][..]));
        assert_eq!(b.sphere.map(|s| s.radius_km), Some(0.5));
    }
}
