//! `/agents/ID/values`: what robot ID logged of its own at a tick
//! (`context.log`), one JSON object a tick, `{"estimate": 0.8, "mode": 2}`
//! in the order logged, at time tick·dt; a robot's topic appears with its
//! first value. Foxglove plots it as `/agents/3/values.estimate`. Nothing
//! else is in the object, so that any name an agent gives is a field of
//! its own; the tick is the message's time.

use serde::de::{Deserialize, Deserializer, MapAccess, Visitor};
use serde::ser::{Serialize, SerializeMap, Serializer};
use serde_json::{Value, json};
use swarm_results::AgentValueRow;

pub const SCHEMA_NAME: &str = "swarm.AgentValues";

/// The topic of robot `id`'s values.
pub fn topic(id: u32) -> String {
    format!("/agents/{id}/values")
}

/// The robot whose values `topic` carries, if it is such a topic.
pub fn robot_of(topic: &str) -> Option<u32> {
    let id = topic.strip_prefix("/agents/")?.strip_suffix("/values")?;
    id.parse().ok().filter(|&id| id > 0)
}

/// Any names, every value a number.
pub fn schema() -> Value {
    json!({
        "title": SCHEMA_NAME,
        "type": "object",
        "additionalProperties": { "type": "number" },
    })
}

/// One robot's values of one tick, in the order logged.
#[derive(Debug, Clone, PartialEq)]
pub struct Values(pub Vec<(String, f64)>);

impl Serialize for Values {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (name, value) in &self.0 {
            map.serialize_entry(name, value)?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for Values {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct InOrder;
        impl<'de> Visitor<'de> for InOrder {
            type Value = Values;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("an object of numbers")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Values, A::Error> {
                let mut values = Vec::new();
                while let Some(entry) = map.next_entry::<String, f64>()? {
                    values.push(entry);
                }
                Ok(Values(values))
            }
        }
        d.deserialize_map(InOrder)
    }
}

/// The messages of `rows` (in the file's order): (tick, robot, JSON
/// bytes), one per robot and tick.
pub fn messages(rows: &[AgentValueRow]) -> Vec<(u64, u32, Vec<u8>)> {
    let mut out: Vec<(u64, u32, Values)> = Vec::new();
    for row in rows {
        match out.last_mut() {
            Some((tick, robot, values)) if (*tick, *robot) == (row.tick, row.robot) => {
                values.0.push((row.name.clone(), row.value));
            }
            _ => out.push((
                row.tick,
                row.robot,
                Values(vec![(row.name.clone(), row.value)]),
            )),
        }
    }
    out.into_iter()
        .map(|(tick, robot, values)| {
            let json = serde_json::to_vec(&values).expect("JSON serialises");
            (tick, robot, json)
        })
        .collect()
}

/// A message's rows back, for robot `robot` at `tick`.
pub fn rows(robot: u32, tick: u64, json: &[u8]) -> Result<Vec<AgentValueRow>, String> {
    let Values(values) = serde_json::from_slice(json).map_err(|e| e.to_string())?;
    Ok(values
        .into_iter()
        .map(|(name, value)| AgentValueRow {
            tick,
            robot,
            name,
            value,
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(robot: u32, name: &str, value: f64) -> AgentValueRow {
        AgentValueRow {
            tick: 3,
            robot,
            name: name.into(),
            value,
        }
    }

    #[test]
    fn each_robot_gets_one_object_in_the_order_logged_and_it_reads_back() {
        let tick = [
            row(2, "z", 0.1 + 0.2),
            row(2, "a \"q\"", -1.0),
            row(5, "z", 1e-300),
        ];
        let messages = messages(&tick);
        assert_eq!(messages.len(), 2);
        assert_eq!(
            String::from_utf8(messages[0].2.clone()).unwrap(),
            r#"{"z":0.30000000000000004,"a \"q\"":-1.0}"#
        );
        let back: Vec<AgentValueRow> = messages
            .iter()
            .flat_map(|(tick, robot, json)| rows(*robot, *tick, json).unwrap())
            .collect();
        assert_eq!(back, tick);
        assert!(rows(2, 3, b"{\"a\": \"text\"}").is_err());
    }

    #[test]
    fn a_topic_names_its_robot() {
        assert_eq!(topic(7), "/agents/7/values");
        assert_eq!(robot_of("/agents/7/values"), Some(7));
        for other in [
            "/agents/0/values",
            "/agents/x/values",
            "/state",
            "/agents/7",
        ] {
            assert_eq!(robot_of(other), None, "{other}");
        }
    }
}
