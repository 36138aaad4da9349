//! `swarm bench --live-view`: what streaming a run live costs. Each N is
//! run twice, one right after the other: without a viewer, and with the
//! live view and one viewer (a WebSocket client in a thread of this
//! process, subscribed to every topic, reading as fast as it can), both
//! unpaced (`--live-rate 0`). Printed: the median tick of each, the live
//! sink's own time per tick, and how many of the `/robots` messages the
//! viewer received (the server drops what a viewer does not keep up with).

use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::sync::atomic::AtomicBool;
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use swarm_engine::{RunOptions, run};
use swarm_reports::live::LiveServer;
use swarm_reports::recording::RunInfo;
use swarm_results::TickSink;
use tungstenite::Message;
use tungstenite::client::IntoClientRequest;

use super::stats::median;
use super::{BenchArgs, TickTimes, Timed, bench_scenario};
use crate::error::CliError;

/// What the viewer got: messages and bytes per topic.
type Received = BTreeMap<String, (u64, u64)>;

/// Connects to `addr`, subscribes to every channel advertised (says so on
/// `subscribed` once it has `topics` of them), then counts what comes
/// until the server closes.
fn viewer(addr: SocketAddr, topics: usize, subscribed: mpsc::Sender<()>) -> Received {
    let mut request = format!("ws://{addr}").into_client_request().expect("a URL");
    request.headers_mut().insert(
        "Sec-WebSocket-Protocol",
        "foxglove.sdk.v1".parse().expect("a header"),
    );
    let mut received = Received::new();
    let Ok((mut socket, _)) = tungstenite::connect(request) else {
        return received;
    };
    let mut topic_of = BTreeMap::new();
    let mut told = false;
    while let Ok(message) = socket.read() {
        match message {
            Message::Text(text) => {
                let m: serde_json::Value = serde_json::from_str(&text).unwrap_or_default();
                if m["op"] != "advertise" {
                    continue;
                }
                for c in m["channels"].as_array().into_iter().flatten() {
                    let id = c["id"].as_u64().unwrap_or(0);
                    topic_of.insert(id as u32, c["topic"].as_str().unwrap_or("").to_string());
                    let subscribe = serde_json::json!({
                        "op": "subscribe", "subscriptions": [{ "id": id, "channelId": id }],
                    });
                    let _ = socket.send(Message::text(subscribe.to_string()));
                }
                if !told && topic_of.len() >= topics {
                    told = true;
                    let _ = subscribed.send(());
                }
            }
            Message::Binary(b) if b.len() > 13 && b[0] == 1 => {
                let sub = u32::from_le_bytes(b[1..5].try_into().expect("4 bytes"));
                let topic = topic_of.get(&sub).cloned().unwrap_or_default();
                let entry = received.entry(topic).or_default();
                entry.0 += 1;
                entry.1 += b.len() as u64;
            }
            Message::Close(_) => break,
            _ => {}
        }
    }
    received
}

/// One run of `robots`; with a live view and a viewer when `live`.
/// Returns (median tick µs, live sink µs per tick, ticks, what the viewer got).
fn one_run(
    robots: u32,
    ticks: u32,
    live: bool,
    executable: &std::path::Path,
    interrupted: &AtomicBool,
) -> Result<(f64, f64, u64, Received), CliError> {
    let scenario = bench_scenario(robots, ticks, 1);
    let mut options = RunOptions::new(executable.to_path_buf());
    options.domain_tag = Some(format!("b{robots}live"));
    let intervals = Arc::new(Mutex::new(Vec::new()));
    let spent = Arc::new(Mutex::new((Duration::ZERO, 0)));
    let mut sinks: Vec<Box<dyn TickSink>> = vec![Box::new(TickTimes {
        last_ns: None,
        intervals_us: Arc::clone(&intervals),
    })];
    let mut viewer_thread = None;
    if live {
        let server = LiveServer::start(
            "127.0.0.1:0".parse().expect("an address"),
            "swarm bench",
            None,
        )?;
        let info = RunInfo {
            scenario_json: String::new(),
            dt_s: scenario.dt_s,
            anchor: scenario.dynamics.anchor,
            jams: Vec::new(),
            task_metrics: &[],
        };
        let view = server.view(&info, None).map_err(CliError::Live)?;
        let addr = view.addr();
        let (tx, rx) = mpsc::channel();
        viewer_thread = Some(std::thread::spawn(move || viewer(addr, 6, tx)));
        // The run starts once the viewer listens to every topic.
        let _ = rx.recv_timeout(Duration::from_secs(10));
        sinks.push(Box::new(Timed {
            inner: Box::new(view),
            spent: Arc::clone(&spent),
        }));
    }
    let outcome = run(&scenario, &options, interrupted, &mut sinks)?;
    for sink in sinks {
        sink.finish(&outcome.summary).map_err(CliError::Output)?;
    }
    let received = viewer_thread
        .map(|t| t.join().unwrap_or_default())
        .unwrap_or_default();
    let tick = median(&mut intervals.lock().unwrap());
    let (time, n) = *spent.lock().unwrap();
    let live_us = time.as_secs_f64() * 1e6 / n.max(1) as f64;
    Ok((tick, live_us, outcome.summary.ticks + 1, received))
}

pub fn live_view(
    args: &BenchArgs,
    executable: &std::path::Path,
    interrupted: &AtomicBool,
) -> Result<(), CliError> {
    println!(
        "swarm bench --live-view: lockstep [P], {} ticks, unpaced, one viewer subscribed to every topic",
        args.ticks
    );
    println!(
        "| N | tick µs, no viewer | tick µs, live view + viewer | live sink µs/tick | /robots received of sent | viewer MB/s |"
    );
    println!("|---:|---:|---:|---:|---:|---:|");
    for &robots in &args.robots {
        let (plain, _, _, _) = one_run(robots, args.ticks, false, executable, interrupted)?;
        let (tick, live_us, ticks, received) =
            one_run(robots, args.ticks, true, executable, interrupted)?;
        let got = received.get("/robots").map_or(0, |r| r.0);
        let bytes: u64 = received.values().map(|r| r.1).sum();
        let seconds = tick * ticks as f64 / 1e6;
        println!(
            "| {robots} | {plain:.0} | {tick:.0} | {live_us:.0} | {got} of {ticks} | {:.1} |",
            bytes as f64 / 1e6 / seconds.max(1e-9)
        );
    }
    Ok(())
}
