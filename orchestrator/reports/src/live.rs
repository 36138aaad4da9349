//! Watching a run live in Foxglove: the Foxglove SDK's WebSocket server
//! (subprotocol `foxglove.sdk.v1` or `foxglove.sdk.v1.1`, as foxglove_bridge
//! 3.x; a client offering only the older `foxglove.websocket.v1` is
//! refused with HTTP 400), fed from the orchestrator's frames
//! with the same channels as a recording. Nothing here is on a robot's or
//! the world's path: the SDK queues each viewer's messages apart and drops
//! them for a viewer that does not keep up, so a slow, stalled or absent
//! viewer changes nothing of a run. In lockstep the stream may be paced
//! (the run then waits for it, which changes no result); in realtime it
//! goes as the run goes.

use std::collections::BTreeMap;
use std::net::{IpAddr, SocketAddr};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use foxglove::{Context, PartialMetadata, Schema, WebSocketServer, WebSocketServerHandle};
use swarm_results::{ResultsError, Summary, Tick, TickSink};

use crate::recording::{RecordingError, RunInfo, SceneChannels};

/// Where `--live` serves when no address is given.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8765";

#[derive(Debug, thiserror::Error)]
pub enum LiveError {
    #[error(
        "bad --live address {0:?}: give PORT, :PORT or HOST:PORT with HOST an IP address or localhost, e.g. 8765 or 127.0.0.1:8765 (port 0: any free one)"
    )]
    Address(String),
    #[error("cannot serve --live on {addr}: {detail}")]
    Bind { addr: String, detail: String },
    #[error("the live view's channels: {0}")]
    Channels(String),
}

/// `PORT`, `:PORT` or `HOST:PORT`, HOST an IP address or `localhost`, and
/// PORT 0 for any free one. Without a host the view stays on this machine
/// (127.0.0.1).
pub fn parse_addr(text: &str) -> Result<SocketAddr, LiveError> {
    let bad = || LiveError::Address(text.to_string());
    if let Ok(addr) = text.parse::<SocketAddr>() {
        return Ok(addr);
    }
    let (host, port) = text.rsplit_once(':').unwrap_or(("", text));
    let ip: IpAddr = match host {
        "" | "localhost" => IpAddr::from([127, 0, 0, 1]),
        other => other.parse().map_err(|_| bad())?,
    };
    // Digits only: u16's parser would also take "+8765".
    if port.is_empty() || !port.bytes().all(|b| b.is_ascii_digit()) {
        return Err(bad());
    }
    Ok(SocketAddr::new(ip, port.parse().map_err(|_| bad())?))
}

/// A running Foxglove WebSocket server with a context of its own.
pub struct LiveServer {
    context: Arc<Context>,
    server: Option<WebSocketServerHandle>,
    addr: SocketAddr,
}

impl LiveServer {
    /// Binds `addr` and starts serving (before anything of the run starts,
    /// so a port in use is refused first).
    pub fn start(addr: SocketAddr, name: &str) -> Result<Self, LiveError> {
        let context = Context::new();
        let server = WebSocketServer::new()
            .name(name)
            .context(&context)
            .bind(addr.ip().to_string(), addr.port())
            .start_blocking()
            .map_err(|e| LiveError::Bind {
                addr: addr.to_string(),
                detail: e.to_string(),
            })?;
        let addr = SocketAddr::new(addr.ip(), server.port());
        Ok(Self {
            context,
            server: Some(server),
            addr,
        })
    }

    /// The address served (its port chosen by the system if 0 was asked).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    pub fn viewers(&self) -> usize {
        self.server
            .as_ref()
            .map_or(0, WebSocketServerHandle::client_count)
    }

    /// Waits until a viewer connects, or `interrupted`; true if one did.
    pub fn wait_for_viewer(&self, interrupted: &AtomicBool) -> bool {
        while self.viewers() == 0 {
            if interrupted.load(Ordering::Relaxed) {
                return false;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        true
    }

    /// A run's sink streaming its ticks, at most `rate` ticks per second
    /// when given (lockstep), else as they come.
    pub fn view(self, info: &RunInfo, rate: Option<f64>) -> Result<LiveView, LiveError> {
        let channels = SceneChannels::new(&self.context, info).map_err(LiveError::Channels)?;
        Ok(LiveView {
            pace: rate
                .filter(|r| *r > 0.0)
                .map(|r| Duration::from_secs_f64(1.0 / r)),
            next: None,
            channels,
            server: self,
        })
    }

    fn stop(&mut self) {
        if let Some(server) = self.server.take() {
            if server.client_count() > 0 {
                // Let the last messages leave first.
                std::thread::sleep(Duration::from_millis(100));
            }
            server.stop().wait_blocking();
        }
    }
}

impl Drop for LiveServer {
    fn drop(&mut self) {
        self.stop();
    }
}

/// A run's live stream, as one of its sinks.
pub struct LiveView {
    channels: SceneChannels,
    pace: Option<Duration>,
    next: Option<Instant>,
    server: LiveServer,
}

impl LiveView {
    pub fn addr(&self) -> SocketAddr {
        self.server.addr()
    }
}

impl TickSink for LiveView {
    fn tick(&mut self, tick: &Tick) -> Result<(), ResultsError> {
        if let Some(pace) = self.pace {
            let now = Instant::now();
            let due = *self.next.get_or_insert(now);
            if due > now {
                std::thread::sleep(due - now);
            }
            // Paced from the schedule, not from the last send: no drift.
            self.next = Some(due.max(now - pace) + pace);
        }
        self.channels.log_tick(tick);
        Ok(())
    }

    fn finish(mut self: Box<Self>, summary: &Summary) -> Result<(), ResultsError> {
        self.channels.log_end(summary);
        self.server.stop();
        Ok(())
    }
}

/// Serves a recording's messages (any swarm recording: its channels as
/// the file has them) at `speed` × simulated time, until its end or
/// `interrupted`. Returns the messages sent.
pub fn serve_recording(
    path: &Path,
    server: &LiveServer,
    speed: f64,
    interrupted: &AtomicBool,
) -> Result<u64, RecordingError> {
    let bytes = std::fs::read(path).map_err(|source| RecordingError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let not_mcap = |source| RecordingError::NotMcap {
        path: path.to_path_buf(),
        source,
    };
    // Refuses a truncated file before anything is served.
    let index = mcap::Summary::read(&bytes)
        .map_err(not_mcap)?
        .ok_or_else(|| RecordingError::NoSummary {
            path: path.to_path_buf(),
        })?;
    // Every channel advertised at once, as the file has them.
    let mut channels = BTreeMap::new();
    for (id, c) in &index.channels {
        let mut builder = server
            .context
            .channel_builder(c.topic.as_str())
            .message_encoding(c.message_encoding.as_str());
        if let Some(s) = &c.schema {
            builder = builder.schema(Schema::new(
                s.name.as_str(),
                s.encoding.as_str(),
                s.data.to_vec(),
            ));
        }
        let raw = builder.build_raw().map_err(|e| RecordingError::Invalid {
            path: path.to_path_buf(),
            what: format!("channel {}", c.topic),
            detail: e.to_string(),
        })?;
        channels.insert(*id, raw);
    }
    let start = Instant::now();
    let mut sent = 0;
    for message in mcap::MessageStream::new(&bytes).map_err(not_mcap)? {
        if interrupted.load(Ordering::Relaxed) {
            break;
        }
        let message = message.map_err(not_mcap)?;
        let Some(channel) = channels.get(&message.channel.id) else {
            continue;
        };
        let due = start + Duration::from_secs_f64(message.log_time as f64 / 1e9 / speed);
        let now = Instant::now();
        if due > now {
            std::thread::sleep(due - now);
        }
        channel.log_with_meta(
            &message.data,
            PartialMetadata::with_log_time(message.log_time),
        );
        sent += 1;
    }
    Ok(sent)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bare_port_serves_on_this_machine_and_port_0_is_any_free_one() {
        let local = |port| SocketAddr::new(IpAddr::from([127, 0, 0, 1]), port);
        for (text, addr) in [
            ("0", local(0)),
            (":0", local(0)),
            ("8765", local(8765)),
            (":8765", local(8765)),
            ("localhost:0", local(0)),
            ("127.0.0.1:0", local(0)),
            ("0.0.0.0:8765", "0.0.0.0:8765".parse().unwrap()),
            ("[::1]:0", "[::1]:0".parse().unwrap()),
        ] {
            assert_eq!(parse_addr(text).unwrap(), addr, "{text}");
        }
    }

    #[test]
    fn an_address_that_does_not_parse_is_named() {
        for text in [
            "",
            ":",
            "localhost",
            "nonsense",
            "65536",
            "+8765",
            "host:80",
            "127.0.0.1:",
            "1.2.3:80",
        ] {
            let err = parse_addr(text).unwrap_err().to_string();
            assert!(err.contains(&format!("{text:?}")), "{text}: {err}");
        }
    }
}
