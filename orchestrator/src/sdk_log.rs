//! The Foxglove SDK's own warnings on `swarm`'s stderr. The SDK offers no
//! hook for a refused viewer: its server logs one (through `tracing`, which
//! falls back to the `log` crate when no subscriber is set) and drops the
//! connection. This logger prints the SDK's warnings and errors as
//! `swarm: live view: ...` lines, with what a refused handshake means.

/// Where the SDK's messages come from (`log` targets are module paths).
const SDK_TARGET: &str = "foxglove";

/// What the SDK says when a client's WebSocket handshake failed.
const HANDSHAKE_FAILED: &str = "handshake failed";

struct SdkLogger;

impl log::Log for SdkLogger {
    fn enabled(&self, metadata: &log::Metadata<'_>) -> bool {
        metadata.level() <= log::Level::Warn && metadata.target().starts_with(SDK_TARGET)
    }

    fn log(&self, record: &log::Record<'_>) {
        if self.enabled(record.metadata()) {
            let line = line(&record.args().to_string());
            crate::progress::above_the_bar(|| eprintln!("{line}"));
        }
    }

    fn flush(&self) {}
}

/// The line `swarm` prints for an SDK message.
fn line(message: &str) -> String {
    let mut line = format!("swarm: live view: {message}");
    if message.contains(HANDSHAKE_FAILED) {
        line += " (this server speaks the WebSocket subprotocol foxglove.sdk.v1 or \
                 foxglove.sdk.v1.1; a viewer that offers only the older foxglove.websocket.v1 \
                 is refused with HTTP 400: see README, \"Watching\")";
    }
    line
}

/// Routes the SDK's warnings to stderr; once per process (a second call
/// changes nothing).
pub fn install() {
    static LOGGER: SdkLogger = SdkLogger;
    if log::set_logger(&LOGGER).is_ok() {
        log::set_max_level(log::LevelFilter::Warn);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_refused_handshake_says_which_subprotocol_the_server_speaks() {
        let refused = line("Dropping client 127.0.0.1:5000: handshake failed");
        assert!(
            refused.starts_with("swarm: live view: Dropping client 127.0.0.1:5000")
                && refused.contains("foxglove.sdk.v1")
                && refused.contains("foxglove.websocket.v1"),
            "{refused}"
        );
        let other = line("Failed to send required server info");
        assert_eq!(
            other,
            "swarm: live view: Failed to send required server info"
        );
    }

    #[test]
    fn only_the_sdks_warnings_are_printed() {
        use log::Log as _;
        let at = |level: log::Level, target: &str| {
            SdkLogger.enabled(&log::Metadata::builder().level(level).target(target).build())
        };
        assert!(at(log::Level::Error, "foxglove::websocket::server"));
        assert!(at(log::Level::Warn, "foxglove::websocket::server"));
        assert!(!at(log::Level::Info, "foxglove::websocket::server"));
        assert!(!at(log::Level::Error, "mcap::read"));
    }
}
