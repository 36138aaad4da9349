//! Where the engine's text goes. The engine prints nothing itself: the
//! lines a run's processes print and the engine's own warnings go to the
//! one sink the binary installs (`swarm` writes both to its stderr); before
//! one is installed they are dropped.

use std::sync::OnceLock;

/// A piece of text for the user.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Text<'a> {
    /// A line a run's process printed (without its newline), and the
    /// label of the process (`robot-agent 3`, `python3 agent.py 2`).
    Output { from: &'a str, line: &'a str },
    /// Something went wrong that does not fail the run.
    Warning(&'a str),
}

type Sink = Box<dyn Fn(Text<'_>) + Send + Sync>;

static SINK: OnceLock<Sink> = OnceLock::new();

/// Sends all the engine's text to `sink` from now on. Only the first call
/// installs one; returns whether this one did.
pub fn install(sink: impl Fn(Text<'_>) + Send + Sync + 'static) -> bool {
    SINK.set(Box::new(sink)).is_ok()
}

/// Hands `text` to the installed sink, if any.
pub(crate) fn emit(text: Text<'_>) {
    if let Some(sink) = SINK.get() {
        sink(text);
    }
}

/// A warning, to the installed sink.
pub(crate) fn warn(text: &str) {
    emit(Text::Warning(text));
}
