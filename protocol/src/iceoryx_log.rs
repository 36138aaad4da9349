//! iceoryx2's own log, which every process of a run sets first thing.
//!
//! iceoryx2 logs to stderr from Info up by default, and a process that
//! loses its domain (a run stopped at start) dumps whole port structures at
//! Warn: thousands of characters before the one line that says what went
//! wrong. So every process of a run logs only Fatal (what iceoryx2 says
//! just before it panics) unless `IOX2_LOG_LEVEL`, iceoryx2's own knob,
//! says otherwise; the orchestrator gives every child the level it runs at
//! (`swarm run --verbose`: Debug).

use std::sync::atomic::{AtomicU8, Ordering};

pub use iceoryx2::prelude::LogLevel;

/// The environment variable iceoryx2 (and its Python bindings) read.
pub const ENV: &str = "IOX2_LOG_LEVEL";
/// A run's level without `--verbose`: nothing but a fatal error.
pub const QUIET: LogLevel = LogLevel::Fatal;
/// `--verbose`'s level.
pub const VERBOSE: LogLevel = LogLevel::Debug;

/// The level last set here (iceoryx2 keeps its own but does not say it
/// as a [`LogLevel`]).
static LEVEL: AtomicU8 = AtomicU8::new(QUIET as u8);

/// Sets this process's level from [`ENV`], or [`QUIET`] without it.
/// Returns the value of [`ENV`] if it names no level (then [`QUIET`]).
pub fn init() -> Option<String> {
    let text = std::env::var(ENV).ok();
    let level = text.as_deref().map_or(Some(QUIET), parse);
    set(level.unwrap_or(QUIET));
    match level {
        Some(_) => None,
        None => text,
    }
}

/// Sets this process's level.
pub fn set(level: LogLevel) {
    LEVEL.store(level as u8, Ordering::Relaxed);
    iceoryx2::prelude::set_log_level(level);
}

/// The level this process logs at, as [`ENV`] spells it: what its children
/// are given.
pub fn current_name() -> &'static str {
    let level = LEVEL.load(Ordering::Relaxed);
    LEVELS
        .iter()
        .find(|(_, l)| *l as u8 == level)
        .map_or("fatal", |(name, _)| name)
}

const LEVELS: [(&str, LogLevel); 6] = [
    ("trace", LogLevel::Trace),
    ("debug", LogLevel::Debug),
    ("info", LogLevel::Info),
    ("warn", LogLevel::Warn),
    ("error", LogLevel::Error),
    ("fatal", LogLevel::Fatal),
];

/// A level as iceoryx2 reads it from [`ENV`] (any case).
pub fn parse(text: &str) -> Option<LogLevel> {
    LEVELS
        .iter()
        .find(|(name, _)| name.eq_ignore_ascii_case(text.trim()))
        .map(|(_, level)| *level)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_level_reads_back_under_its_name() {
        for (name, level) in LEVELS {
            assert_eq!(parse(name), Some(level));
            assert_eq!(parse(&name.to_uppercase()), Some(level));
        }
        assert_eq!(parse("loud"), None);
    }

    #[test]
    fn the_level_set_is_the_one_named_for_children() {
        set(LogLevel::Warn);
        assert_eq!(current_name(), "warn");
        set(QUIET);
        assert_eq!(current_name(), "fatal");
    }
}
