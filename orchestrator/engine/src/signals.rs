//! Ctrl-C, SIGTERM, SIGHUP (a closed terminal) and SIGQUIT: they set a
//! flag that every wait of a run polls, so a run stops in order and cleans
//! up instead of dying mid-way.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// The signals that stop a run in order.
pub const STOPPING: [i32; 4] = [
    signal_hook::consts::SIGINT,
    signal_hook::consts::SIGTERM,
    signal_hook::consts::SIGHUP,
    signal_hook::consts::SIGQUIT,
];

/// A flag set by any of [`STOPPING`] from now on.
pub fn interrupt_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    for signal in STOPPING {
        let _ = signal_hook::flag::register(signal, Arc::clone(&flag));
    }
    flag
}
