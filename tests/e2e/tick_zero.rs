//! A run whose robots meet at tick 0 ends at once: every process leaves
//! by itself, none is waited for and killed.

use crate::harness::*;

#[test]
fn a_run_that_ends_at_tick_zero_stops_without_waiting_for_its_robots() {
    // One robot meets itself; a 1 km cube puts all ten within δ = 3 km.
    for set in ["robots=1", "workspace.size_km=1"] {
        for attempt in 0..5 {
            let out = run_swarm("tickzero", &["run", "--json", "--set", set]);
            let err = stderr(&out);
            assert_eq!(out.status.code(), Some(0), "{set}: {err}");
            assert_eq!(json_of(&out)["ticks"], 0, "{set}: the run ends at tick 0");
            assert!(
                !err.contains("did not leave in time"),
                "{set}, attempt {attempt}: a process had to be killed:\n{err}"
            );
        }
    }
}
