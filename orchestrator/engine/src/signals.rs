//! Ctrl-C and SIGTERM: they set a flag that every wait of a run polls, so
//! a run stops in order and cleans up instead of dying mid-way.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// A flag set by SIGINT and SIGTERM from now on.
pub fn interrupt_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        let _ = signal_hook::flag::register(signal, Arc::clone(&flag));
    }
    flag
}
