//! Zenoh, configured explicitly on both sides: peer mode, no scouting, TCP
//! only, the listen or connect endpoint given, a short lease, and the
//! run's token as the user/password authentication every connection must
//! pass; and the key expressions a run uses, all under its own namespace.

use std::path::Path;
use std::time::Duration;

use zenoh::Wait;

/// The Zenoh user name the token goes with.
const USER: &str = "swarm";

/// How long a side may hear nothing from the other before it is lost:
/// each side sends a heartbeat at least every [`HEARTBEAT`], so a host
/// whose `swarm host` ended, whose machine went or whose network was cut
/// is lost this long after it last spoke. Below the default
/// `robot_timeout_ms` (1 s), so its robots read `host-lost`, not
/// `timeout`.
pub const LEASE: Duration = Duration::from_millis(500);
/// The lease until a run's first tick has crossed the link: starting
/// hundreds of processes on a loaded machine can starve a heartbeat for
/// longer than [`LEASE`], and a host lost then fails the whole run.
pub const STARTUP_LEASE: Duration = Duration::from_secs(10);
/// How often a side that has nothing else to send says it is there.
pub const HEARTBEAT: Duration = Duration::from_millis(100);
/// Zenoh's own link lease (ms): closes a dead transport soon after [`LEASE`].
const LINK_LEASE_MS: u64 = 1_000;
/// How long a connection may take to open, TCP and authentication.
pub const CONNECT_TIMEOUT: Duration = Duration::from_secs(5);

/// The key a host's daemon answers open requests on.
pub const OPEN_KEY: &str = "swarm/host/open";

/// The keys of run `run_key` on host `host`.
pub struct RunKeys {
    /// home → host.
    pub down: String,
    /// host → home.
    pub up: String,
}

impl RunKeys {
    pub fn new(run_key: &str, host: &str) -> Self {
        let base = format!("swarm/run/{run_key}/{host}");
        Self {
            down: format!("{base}/down"),
            up: format!("{base}/up"),
        }
    }
}

fn json(value: &str) -> String {
    serde_json::to_string(value).expect("a string always encodes")
}

fn base_config(endpoint_key: &str, endpoint: &str) -> zenoh::Result<zenoh::Config> {
    let mut config = zenoh::Config::default();
    config.insert_json5("mode", &json("peer"))?;
    config.insert_json5("scouting/multicast/enabled", "false")?;
    config.insert_json5("scouting/gossip/enabled", "false")?;
    config.insert_json5("adminspace/enabled", "false")?;
    config.insert_json5("timestamping/enabled", "false")?;
    config.insert_json5(endpoint_key, &format!("[{}]", json(endpoint)))?;
    config.insert_json5("transport/link/tx/lease", &LINK_LEASE_MS.to_string())?;
    config.insert_json5("transport/link/tx/keep_alive", "4")?;
    Ok(config)
}

/// A `swarm host`'s session: listening on `address`, admitting only
/// connections whose password is the token (`dictionary` holds it).
pub fn host_config(address: &str, dictionary: &Path) -> zenoh::Result<zenoh::Config> {
    let mut config = base_config("listen/endpoints", &format!("tcp/{address}"))?;
    config.insert_json5("connect/endpoints", "[]")?;
    config.insert_json5(
        "transport/auth/usrpwd/dictionary_file",
        &json(&dictionary.display().to_string()),
    )?;
    Ok(config)
}

/// The dictionary file's one line: the user and the token.
pub fn dictionary_line(token: &str) -> String {
    format!("{USER}:{token}\n")
}

/// The orchestrator's session to one host: connecting to `address` with
/// the token, listening nowhere.
pub fn home_config(address: &str, token: &str) -> zenoh::Result<zenoh::Config> {
    let mut config = base_config("connect/endpoints", &format!("tcp/{address}"))?;
    config.insert_json5("listen/endpoints", "[]")?;
    config.insert_json5(
        "connect/timeout_ms",
        &CONNECT_TIMEOUT.as_millis().to_string(),
    )?;
    config.insert_json5("connect/exit_on_failure", "true")?;
    config.insert_json5("transport/auth/usrpwd/user", &json(USER))?;
    config.insert_json5("transport/auth/usrpwd/password", &json(token))?;
    Ok(config)
}

/// Opens a session with `config`.
pub fn open(config: zenoh::Config) -> zenoh::Result<zenoh::Session> {
    zenoh::open(config).wait()
}

/// A publisher that never drops and never batches what it sends: a tick
/// waits for it.
pub fn publisher(
    session: &zenoh::Session,
    key: &str,
) -> zenoh::Result<zenoh::pubsub::Publisher<'static>> {
    session
        .declare_publisher(key.to_string())
        .congestion_control(zenoh::qos::CongestionControl::Block)
        .express(true)
        .wait()
}
