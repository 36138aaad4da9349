//! `[deployment]`: where the robots start (swarm_model::deployment builds
//! the positions). The default, `kind = "uniform"`, is the paper's cube and
//! is not written out, so a scenario without the table reads and writes as
//! before, byte for byte.

use serde::{Deserialize, Serialize};
use swarm_model::deployment::Deployment;

use super::ScenarioError;
use super::error::{ensure, invalid};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DeploymentConfig {
    /// "uniform", "clusters", "chain", "ring" or "grid".
    pub kind: String,
    /// clusters: how many.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clusters: Option<u32>,
    /// clusters: each cluster's radius (km).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cluster_radius_km: Option<f64>,
    /// clusters: the robots on the line between neighbouring clusters.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bridges: Option<u32>,
    /// chain, ring, grid: the distance between neighbours (km).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spacing_km: Option<f64>,
}

impl Default for DeploymentConfig {
    fn default() -> Self {
        Self {
            kind: "uniform".into(),
            clusters: None,
            cluster_radius_km: None,
            bridges: None,
            spacing_km: None,
        }
    }
}

/// The defaults of the keys a kind takes.
const CLUSTERS: u32 = 3;
const CLUSTER_RADIUS_KM: f64 = 1.5;
const BRIDGES: u32 = 1;
const SPACING_KM: f64 = 4.5;

impl DeploymentConfig {
    pub fn is_uniform(&self) -> bool {
        *self == Self::default()
    }

    /// The typed deployment; a key for another kind, an unknown kind or a
    /// value out of its domain is refused naming the key.
    pub fn deployment(&self) -> Result<Deployment, ScenarioError> {
        let kind = self.kind.as_str();
        let only = |key: &str, set: bool, kinds: &[&str]| {
            if set && !kinds.contains(&kind) {
                Err(invalid(
                    &format!("deployment.{key}"),
                    "set",
                    format!("only for kind = {}, not {kind:?}", kinds.join(" or ")),
                ))
            } else {
                Ok(())
            }
        };
        only("clusters", self.clusters.is_some(), &["clusters"])?;
        only(
            "cluster_radius_km",
            self.cluster_radius_km.is_some(),
            &["clusters"],
        )?;
        only("bridges", self.bridges.is_some(), &["clusters"])?;
        only(
            "spacing_km",
            self.spacing_km.is_some(),
            &["chain", "ring", "grid"],
        )?;
        let above_0 = |key: &str, v: f64| {
            ensure(v.is_finite() && v > 0.0, key, v, "must be above 0")?;
            super::validate::at_most(key, v, super::MAX_DISTANCE_KM, "km")
        };
        let spacing_km = self.spacing_km.unwrap_or(SPACING_KM);
        above_0("deployment.spacing_km", spacing_km)?;
        let radius_km = self.cluster_radius_km.unwrap_or(CLUSTER_RADIUS_KM);
        above_0("deployment.cluster_radius_km", radius_km)?;
        Ok(match kind {
            "uniform" => Deployment::Uniform,
            "clusters" => Deployment::Clusters {
                clusters: self.clusters.unwrap_or(CLUSTERS),
                radius_km,
                bridges: self.bridges.unwrap_or(BRIDGES),
            },
            "chain" => Deployment::Chain { spacing_km },
            "ring" => Deployment::Ring { spacing_km },
            "grid" => Deployment::Grid { spacing_km },
            other => {
                return Err(invalid(
                    "deployment.kind",
                    format!("{other:?}"),
                    "one of \"uniform\", \"clusters\", \"chain\", \"ring\", \"grid\"",
                ));
            }
        })
    }
}

/// Every robot's start as the scenario's deployment puts it (None for the
/// uniform cube); checked at validation, so it cannot fail later.
pub(super) fn positions(s: &super::Scenario) -> Result<Option<Vec<[f64; 3]>>, ScenarioError> {
    let deployment = s.deployment.deployment()?;
    deployment
        .positions(
            s.robots,
            s.seed,
            s.workspace.size_km,
            s.initial_range_km(),
            s.dynamics.planar,
        )
        .map_err(|e| invalid(e.key, e.value, e.reason))
}

#[cfg(test)]
mod tests {
    use crate::scenario::from_toml_str;

    #[test]
    fn bad_deployments_are_refused_naming_the_key() {
        let cases = [
            ("[deployment]\nkind = \"spiral\"\n", "deployment.kind"),
            (
                "[deployment]\nkind = \"chain\"\nclusters = 3\n",
                "deployment.clusters",
            ),
            (
                "[deployment]\nkind = \"clusters\"\nspacing_km = 4.0\n",
                "deployment.spacing_km",
            ),
            (
                "[deployment]\nkind = \"clusters\"\nclusters = 0\n",
                "deployment.clusters",
            ),
            (
                "[deployment]\nkind = \"clusters\"\ncluster_radius_km = -1.0\n",
                "deployment.cluster_radius_km",
            ),
            (
                "[deployment]\nkind = \"chain\"\nspacing_km = 0.0\n",
                "deployment.spacing_km",
            ),
            (
                "[deployment]\nkind = \"chain\"\nspacing_km = 1.0\n",
                "deployment.spacing_km",
            ),
            (
                "robots = 20\n[deployment]\nkind = \"chain\"\n",
                "workspace.size_km",
            ),
            ("[deployment]\nkind = \"ring\"\nshape = 1\n", "shape"),
        ];
        for (text, key) in cases {
            let e = from_toml_str(text).expect_err(text).to_string();
            assert!(e.contains(key), "{text:?}: {e}");
        }
    }

    #[test]
    fn a_deployment_places_every_robot_but_those_placed_by_hand() {
        let s = from_toml_str(
            "robots = 8\n[workspace]\nsize_km = 100.0\n[deployment]\nkind = \"ring\"\n\
             [[robot]]\nid = 3\nposition_km = [1.0, 2.0, 3.0]\n",
        )
        .unwrap();
        let setups = crate::wire::robot_setups(&s);
        assert!(setups.iter().all(|r| r.placed == 1));
        assert_eq!(setups[2].position_km, [1.0, 2.0, 3.0]);
        let uniform = from_toml_str("robots = 8\n").unwrap();
        assert!(
            crate::wire::robot_setups(&uniform)
                .iter()
                .all(|r| r.placed == 0)
        );
        // Not written out when uniform: scenarios serialise as before.
        let text = serde_json::to_string(&uniform).unwrap();
        assert!(!text.contains("deployment"), "{text}");
    }
}
