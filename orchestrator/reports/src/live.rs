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
//!
//! A run's server may also offer the service `/control` (JSON both ways),
//! which steers the run from the Foxglove app's Service Call panel: the
//! request is `{"command": "pause", "token": "…"}` with a command of the
//! steering grammar (`pause`, `resume`, `step [K]`, `stop`, `rate
//! TICKS_PER_S`, `kill …`, `jam …`, `unjam JAM`) and the token `swarm`
//! printed at start; the response is `{"ok": bool, "message": "…",
//! "tick": N}` (`tick` when it took effect). A request without the right
//! token, or that is not that JSON, is refused here, without reaching the
//! run; the rest goes to the caller's [`ControlHandler`] (this crate knows
//! nothing of the engine).

use std::collections::BTreeMap;
use std::net::{IpAddr, SocketAddr};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use foxglove::websocket::service::{Request, Service, ServiceSchema};
use foxglove::{Context, PartialMetadata, Schema, WebSocketServer, WebSocketServerHandle};
use serde_json::{Value, json};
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

/// Steers the run `/control` is for: given a command in words and who
/// asks (`live view client 3`), returns the JSON answer `{"ok": bool,
/// "message": "…", "tick": N?}`. Called on a blocking thread of its own
/// per request; it may wait (for the world) as long as it needs.
pub type ControlHandler = Arc<dyn Fn(&str, &str) -> Value + Send + Sync>;

/// The service that steers a run.
pub const CONTROL_SERVICE: &str = "/control";

/// The JSON schema of `/control`'s requests.
const CONTROL_REQUEST_SCHEMA: &str = r#"{"type":"object","properties":{"command":{"type":"string","description":"pause | resume | step [K] | stop | rate TICKS_PER_S | kill ID | kill cut-vertex | kill random [COUNT] | kill max-degree | kill area X,Y,Z R | kill area robot ID R | kill area random-robot R | jam X,Y,Z R | unjam JAM"},"token":{"type":"string","description":"the control token swarm printed at start"}},"required":["command","token"]}"#;

/// The JSON schema of `/control`'s responses.
const CONTROL_RESPONSE_SCHEMA: &str = r#"{"type":"object","properties":{"ok":{"type":"boolean"},"message":{"type":"string"},"tick":{"type":"integer","description":"the tick it took effect at"}},"required":["ok","message"]}"#;

fn refused(message: impl Into<String>) -> Value {
    json!({ "ok": false, "message": message.into() })
}

/// What `/control` answers `payload` (in `encoding`) from `by`: the
/// handler's answer, or a refusal naming what is wrong with the request.
fn control_answer(
    encoding: &str,
    payload: &[u8],
    by: &str,
    token: &str,
    handler: &ControlHandler,
) -> Value {
    const SHAPE: &str = r#"send {"command": "pause", "token": "TOKEN"}"#;
    if encoding != "json" {
        return refused(format!(
            "the request is encoded as {encoding:?}: /control takes json; {SHAPE}"
        ));
    }
    let request: Value = match serde_json::from_slice(payload) {
        Ok(v) => v,
        Err(e) => return refused(format!("the request is not JSON ({e}): {SHAPE}")),
    };
    if !request.is_object() {
        return refused(format!("the request is not a JSON object: {SHAPE}"));
    }
    match request.get("token") {
        None => {
            return refused(
                "the request has no token: add \"token\", the one swarm printed at start",
            );
        }
        Some(Value::String(t)) if t == token => {}
        Some(Value::String(_)) => {
            return refused("the token is wrong: use the one swarm printed at start");
        }
        Some(_) => {
            return refused(
                "the token is not a string: use the one swarm printed at start, in quotes",
            );
        }
    }
    match request.get("command") {
        Some(Value::String(command)) => handler(command, by),
        Some(_) => refused(format!("the command is not a string: {SHAPE}")),
        None => refused(format!("the request has no command: {SHAPE}")),
    }
}

/// The service `/control`: each request answered on a blocking thread.
fn control_service(handler: ControlHandler, token: String) -> Service {
    let schema = ServiceSchema::new("swarm.Control")
        .with_request(
            "json",
            Schema::new(
                "swarm.ControlRequest",
                "jsonschema",
                CONTROL_REQUEST_SCHEMA.as_bytes().to_vec(),
            ),
        )
        .with_response(
            "json",
            Schema::new(
                "swarm.ControlResponse",
                "jsonschema",
                CONTROL_RESPONSE_SCHEMA.as_bytes().to_vec(),
            ),
        );
    Service::builder(CONTROL_SERVICE, schema).blocking_handler_fn(
        move |request: Request| -> Result<Vec<u8>, std::convert::Infallible> {
            let by = format!("live view client {}", request.client_id());
            let answer =
                control_answer(request.encoding(), request.payload(), &by, &token, &handler);
            Ok(answer.to_string().into_bytes())
        },
    )
}

/// A running Foxglove WebSocket server with a context of its own.
pub struct LiveServer {
    context: Arc<Context>,
    server: Option<WebSocketServerHandle>,
    addr: SocketAddr,
}

impl LiveServer {
    /// Binds `addr` and starts serving (before anything of the run starts,
    /// so a port in use is refused first); with `control` (a handler and
    /// the token a request must carry), also the service `/control`.
    pub fn start(
        addr: SocketAddr,
        name: &str,
        control: Option<(ControlHandler, String)>,
    ) -> Result<Self, LiveError> {
        let context = Context::new();
        let mut server = WebSocketServer::new()
            .name(name)
            .context(&context)
            .bind(addr.ip().to_string(), addr.port());
        if let Some((handler, token)) = control {
            server = server
                .supported_encodings(["json"])
                .services([control_service(handler, token)]);
        }
        let server = server.start_blocking().map_err(|e| LiveError::Bind {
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
        self.channels
            .log_tick(tick)
            .map_err(|e| ResultsError::bad_file("the live view", e))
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

    fn echo() -> ControlHandler {
        Arc::new(
            |command: &str, by: &str| json!({ "ok": true, "message": format!("{by}: {command}"), "tick": 7 }),
        )
    }

    #[test]
    fn control_passes_on_a_request_with_the_token_and_refuses_the_rest_without_asking() {
        let handler = echo();
        let answer = |encoding: &str, payload: &str| {
            control_answer(
                encoding,
                payload.as_bytes(),
                "live view client 3",
                "abc",
                &handler,
            )
        };
        assert_eq!(
            answer("json", r#"{"command":"pause","token":"abc"}"#),
            json!({ "ok": true, "message": "live view client 3: pause", "tick": 7 })
        );
        for (encoding, payload, names) in [
            (
                "json",
                r#"{"command":"pause","token":"abd"}"#,
                "token is wrong",
            ),
            ("json", r#"{"command":"pause"}"#, "no token"),
            (
                "json",
                r#"{"command":"pause","token":1}"#,
                "token is not a string",
            ),
            ("json", r#"{"token":"abc"}"#, "no command"),
            (
                "json",
                r#"{"command":["pause"],"token":"abc"}"#,
                "command is not a string",
            ),
            ("json", "pause", "not JSON"),
            ("json", r#"["pause"]"#, "not a JSON object"),
            ("cbor", r#"{"command":"pause","token":"abc"}"#, "takes json"),
        ] {
            let a = answer(encoding, payload);
            assert_eq!(a["ok"], false, "{payload}: {a}");
            let message = a["message"].as_str().unwrap();
            assert!(message.contains(names), "{payload}: {message}");
            assert!(
                !message.contains("abc"),
                "the token is never said: {message}"
            );
        }
    }

    #[test]
    fn the_control_schemas_are_json() {
        for schema in [CONTROL_REQUEST_SCHEMA, CONTROL_RESPONSE_SCHEMA] {
            serde_json::from_str::<Value>(schema).unwrap();
        }
    }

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
