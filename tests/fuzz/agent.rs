//! A robot writing arbitrary bits into every field of its commands
//! (tests/fixtures/agents/fuzz.rs), in real runs of both clock modes.
//! The run completes; whatever the robot sent is corrected or ignored and
//! charged to it alone; no position becomes non-finite; the robot dies
//! only of its own silence; nothing of the run is left behind.

use std::path::PathBuf;

use proptest::prelude::*;

use crate::budget::cases;
use crate::harness::{self, SWARM};
use crate::made::{LIMIT, run_bounded};

fn fuzz_agent() -> PathBuf {
    PathBuf::from(SWARM)
        .parent()
        .unwrap()
        .join("examples/fuzz-agent")
}

proptest! {
    #![proptest_config(cases(10))]

    #[test]
    fn a_robot_sending_arbitrary_commands_disturbs_nobody_else(
        seed in any::<u64>(),
        from_tick in 0u64..4,
        realtime in any::<bool>(),
    ) {
        let dir = tempfile::tempdir().unwrap();
        let scenario = dir.path().join("fuzz.toml");
        let clock = if realtime { "mode = \"realtime\"\ntime_scale = 50.0\n" } else { "" };
        std::fs::write(
            &scenario,
            format!(
                "robots = 6\nmax_time_s = 40.0\n[clock]\n{clock}robot_timeout_ms = 300\n[[agent]]\nid = 3\nprogram = {:?}\nargs = [\"--from-tick\", \"{from_tick}\", \"--seed\", \"{seed}\"]\n",
                fuzz_agent().display().to_string()
            ),
        )
        .unwrap();
        let out_dir = dir.path().join("out");
        let tag = harness::fresh_tag("fuzzagent");
        let mut c = harness::swarm(&tag, &["run", scenario.to_str().unwrap(), "--json"]);
        c.arg("--out").arg(&out_dir);
        let out = run_bounded(c, LIMIT);
        harness::assert_clean(&tag);
        let stderr = harness::stderr(&out);
        prop_assert!(out.status.success(), "{stderr}");
        prop_assert!(!stderr.contains("panicked"), "{stderr}");
        let s = harness::json_of(&out);
        // Only robot 3 may have anything corrected, and only it may die,
        // of its silence (a tick with no command for the right run and tick).
        let corrected = s["corrected_commands_by_robot"].as_object().unwrap();
        prop_assert!(corrected.keys().all(|id| id == "3"), "{s}");
        for death in s["deaths"].as_array().unwrap() {
            prop_assert_eq!(&death["robot"], 3, "{}", s);
            prop_assert_eq!(&death["cause"], "timeout", "{}", s);
        }
        let alive = s["alive"].as_u64().unwrap();
        prop_assert!(alive >= 5, "{s}");
        let csv = std::fs::read_to_string(out_dir.join("trajectory.csv")).unwrap();
        let lower = csv.to_lowercase();
        prop_assert!(!lower.contains("nan") && !lower.contains("inf"), "a non-finite position or range");
    }
}
