//! `swarm run --live` and `swarm replay --live`: a real Foxglove WebSocket
//! client (tungstenite, subprotocol foxglove.sdk.v1, the SDK 0.30 name of
//! foxglove.websocket.v1: the same messages, inline schemas; a client that
//! offers only the old name is refused) against the real server, and the
//! runs it watches unchanged.

use std::io::{BufRead, BufReader};
use std::net::TcpStream;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

use foxglove::messages::SceneUpdate;
use prost::Message as _;
use serde_json::Value;
use tungstenite::client::IntoClientRequest;
use tungstenite::stream::MaybeTlsStream;
use tungstenite::{Message, WebSocket};

use crate::harness::{
    TempDir, assert_clean, deterministic_part, fresh_tag, json_of, machine_lock, run_swarm, send,
    stderr, swarm,
};
use crate::steering::{assert_replays, whats};

type Socket = WebSocket<MaybeTlsStream<TcpStream>>;

/// Reads `child`'s stderr until the line naming its live address; the
/// rest of its stderr is kept by a thread and returned at the end.
fn live_addr(child: &mut Child) -> (String, std::thread::JoinHandle<String>) {
    let (line, rest) = live_line(child);
    (word_after(&line, "ws://"), rest)
}

/// The line of `child`'s stderr naming its live address, and the rest
/// of its stderr (kept by a thread, returned at the end).
fn live_line(child: &mut Child) -> (String, std::thread::JoinHandle<String>) {
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let mut seen = String::new();
    for line in lines.by_ref() {
        let line = line.unwrap();
        seen += &line;
        seen.push('\n');
        if line.contains("ws://") {
            let rest =
                std::thread::spawn(move || lines.map(|l| l.unwrap() + "\n").collect::<String>());
            return (line, rest);
        }
    }
    panic!("swarm never said where it serves:\n{seen}");
}

/// The word right after `marker` in `line`.
fn word_after(line: &str, marker: &str) -> String {
    let at = line
        .find(marker)
        .unwrap_or_else(|| panic!("no {marker:?} in {line:?}"));
    line[at + marker.len()..]
        .split_whitespace()
        .next()
        .unwrap_or_else(|| panic!("nothing after {marker:?} in {line:?}"))
        .to_string()
}

fn connect(addr: &str) -> Socket {
    let mut request = format!("ws://{addr}").into_client_request().unwrap();
    request
        .headers_mut()
        .insert("Sec-WebSocket-Protocol", "foxglove.sdk.v1".parse().unwrap());
    let (mut socket, response) = tungstenite::connect(request).expect("the live server accepts");
    assert_eq!(
        response.headers()["sec-websocket-protocol"],
        "foxglove.sdk.v1"
    );
    if let MaybeTlsStream::Plain(s) = socket.get_mut() {
        s.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    }
    socket
}

fn next_text(socket: &mut Socket) -> Value {
    loop {
        match socket.read().expect("the server sends") {
            Message::Text(t) => return serde_json::from_str(&t).unwrap(),
            Message::Ping(_) | Message::Pong(_) => {}
            other => panic!("expected a JSON message, got {other:?}"),
        }
    }
}

/// The topics of a run without a radio or task of its own.
const EVERY_TOPIC: [&str; 7] = [
    "/robots",
    "/state",
    "/links",
    "/events",
    "/connectivity",
    "/timing",
    "/velocity",
];

/// The server's info and the channels advertised until every topic in
/// `needed` is among them (the server sends them in the order it likes,
/// and a run may have more topics than a test needs).
fn handshake(socket: &mut Socket, needed: &[&str]) -> (Value, Vec<Value>) {
    let mut info = None;
    let mut channels: Vec<Value> = Vec::new();
    let missing = |channels: &[Value]| {
        needed
            .iter()
            .any(|topic| !channels.iter().any(|c| c["topic"] == *topic))
    };
    while info.is_none() || missing(&channels) {
        let m = next_text(socket);
        match m["op"].as_str() {
            Some("serverInfo") => info = Some(m),
            Some("advertise") => channels.extend(m["channels"].as_array().unwrap().iter().cloned()),
            _ => {}
        }
    }
    (info.unwrap(), channels)
}

fn channel<'a>(channels: &'a [Value], topic: &str) -> &'a Value {
    channels
        .iter()
        .find(|c| c["topic"] == topic)
        .unwrap_or_else(|| {
            let topics: Vec<&Value> = channels.iter().map(|c| &c["topic"]).collect();
            panic!("{topic} not advertised, only {topics:?}")
        })
}

fn subscribe(socket: &mut Socket, subscription: u32, channel_id: &Value) {
    let request = serde_json::json!({
        "op": "subscribe",
        "subscriptions": [{ "id": subscription, "channelId": channel_id }],
    });
    socket.send(Message::text(request.to_string())).unwrap();
}

/// The next message data of `subscription`: (log time ns, payload).
fn next_data(socket: &mut Socket, subscription: u32) -> (u64, Vec<u8>) {
    loop {
        if let Message::Binary(b) = socket.read().expect("the server sends") {
            // opcode 1: message data; subscription id, timestamp, payload.
            if b[0] == 1 && u32::from_le_bytes(b[1..5].try_into().unwrap()) == subscription {
                let time = u64::from_le_bytes(b[5..13].try_into().unwrap());
                return (time, b[13..].to_vec());
            }
        }
    }
}

#[test]
fn a_viewer_sees_the_run_live_and_changes_nothing_whether_connected_stalled_or_gone() {
    let tag = fresh_tag("live");
    let args = [
        "run",
        "--set",
        "robots=5",
        "--seed",
        "4",
        "--json",
        "--live",
        "127.0.0.1:0",
        "--live-wait",
        "--live-rate",
        "40",
    ];
    let mut command = swarm(&tag, &args);
    command.stderr(Stdio::piped());
    let mut child = command.spawn().unwrap();
    let (addr, rest) = live_addr(&mut child);

    // A viewer that subscribes to everything and then never reads: stalled.
    let mut stalled = connect(&addr);
    let (_, all) = handshake(&mut stalled, &EVERY_TOPIC);
    for (i, c) in all.iter().enumerate() {
        subscribe(&mut stalled, 100 + i as u32, &c["id"]);
    }

    let mut viewer = connect(&addr);
    let (info, channels) = handshake(&mut viewer, &EVERY_TOPIC);
    assert_eq!(info["name"], "swarm run");
    let robots = channel(&channels, "/robots");
    assert_eq!(robots["schemaName"], "foxglove.SceneUpdate");
    assert_eq!(robots["encoding"], "protobuf");
    assert_eq!(robots["schemaEncoding"], "protobuf");
    let state = channel(&channels, "/state");
    assert_eq!(
        (&state["encoding"], &state["schemaEncoding"]),
        (&"cdr".into(), &"omgidl".into())
    );
    assert!(
        state["schema"]
            .as_str()
            .unwrap()
            .contains("struct RobotStates")
    );
    channel(&channels, "/links");
    channel(&channels, "/events");
    subscribe(&mut viewer, 1, &robots["id"]);
    let mut times = Vec::new();
    for _ in 0..4 {
        let (time, payload) = next_data(&mut viewer, 1);
        let scene = SceneUpdate::decode(&payload[..]).expect("a SceneUpdate");
        assert_eq!(scene.entities[0].id, "robots");
        assert_eq!(scene.entities[0].spheres.len(), 5, "every robot alive");
        times.push(time);
    }
    // The ticks advance (dt = 1 s of simulated time per message).
    assert!(times.windows(2).all(|w| w[1] > w[0]), "{times:?}");
    // Gone mid-run.
    drop(viewer);

    let deadline = Instant::now() + Duration::from_secs(60);
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        assert!(Instant::now() < deadline, "the live run did not end");
        std::thread::sleep(Duration::from_millis(50));
    };
    let mut stdout = String::new();
    std::io::Read::read_to_string(child.stdout.as_mut().unwrap(), &mut stdout).unwrap();
    let err = rest.join().unwrap();
    assert!(status.success(), "{err}");
    assert_clean(&tag);
    drop(stalled);

    let live: Value = serde_json::from_str(stdout.trim()).unwrap();
    let plain = json_of(&run_swarm(
        "liveref",
        &["run", "--set", "robots=5", "--seed", "4", "--json"],
    ));
    assert_eq!(deterministic_part(&live), deterministic_part(&plain));
}

#[test]
fn ctrl_c_while_waiting_for_a_viewer_ends_cleanly_with_130() {
    let tag = fresh_tag("livewait");
    let mut command = swarm(&tag, &["run", "--live", "127.0.0.1:0", "--live-wait"]);
    command.stderr(Stdio::piped());
    let mut child = command.spawn().unwrap();
    let (_addr, rest) = live_addr(&mut child);
    send("INT", child.id());
    let status = child.wait().unwrap();
    let _ = rest.join();
    assert_eq!(status.code(), Some(130));
    assert_clean(&tag);
}

#[test]
fn a_viewer_offering_only_foxglove_websocket_v1_is_refused_and_swarm_says_so() {
    let tag = fresh_tag("livev1");
    // A bare port 0: any free port on 127.0.0.1.
    let mut command = swarm(&tag, &["run", "--live", "0", "--live-wait"]);
    command.stderr(Stdio::piped());
    let mut child = command.spawn().unwrap();
    // stderr's lines as they come; a wait for one is bounded, so that a
    // swarm that never says it fails the test instead of hanging it.
    let (tx, rx) = std::sync::mpsc::channel();
    let stderr_lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let reader = std::thread::spawn(move || {
        for line in stderr_lines {
            let _ = tx.send(line.unwrap());
        }
    });
    let mut seen = String::new();
    let mut next_line_with = |needle: &str| loop {
        match rx.recv_timeout(Duration::from_secs(60)) {
            Ok(line) if line.contains(needle) => return line,
            Ok(line) => seen += &(line + "\n"),
            Err(_) => {
                let _ = child.kill();
                panic!("swarm never printed {needle:?}; it printed:\n{seen}");
            }
        }
    };
    let live = next_line_with("ws://");
    let addr = live.split_once("ws://").unwrap().1;
    let addr = addr.split_whitespace().next().unwrap().to_owned();
    assert!(
        addr.starts_with("127.0.0.1:") && !addr.ends_with(":0"),
        "{addr}"
    );
    let mut request = format!("ws://{addr}").into_client_request().unwrap();
    request.headers_mut().insert(
        "Sec-WebSocket-Protocol",
        "foxglove.websocket.v1".parse().unwrap(),
    );
    match tungstenite::connect(request) {
        Err(tungstenite::Error::Http(response)) => assert_eq!(response.status(), 400),
        Err(other) => panic!("refused otherwise: {other}"),
        Ok(_) => panic!("a foxglove.websocket.v1-only client was accepted"),
    }
    // swarm says why on stderr (and keeps waiting for a viewer it can serve).
    let said = next_line_with("handshake failed");
    assert!(
        said.starts_with("swarm: live view: ")
            && said.contains("foxglove.sdk.v1")
            && said.contains("foxglove.websocket.v1"),
        "{said}"
    );
    send("INT", child.id());
    let status = child.wait().unwrap();
    reader.join().unwrap();
    assert_eq!(status.code(), Some(130));
    assert_clean(&tag);
}

#[test]
fn a_bad_address_or_a_port_in_use_is_refused_before_anything_starts() {
    for bad in ["nonsense", "127.0.0.1:99999", "localhost", "65536", ":x"] {
        let tag = fresh_tag("livebad");
        let out = swarm(&tag, &["run", "--live", bad]).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{bad}: {}", stderr(&out));
        assert!(
            stderr(&out).contains(&format!("{bad:?}")),
            "{}",
            stderr(&out)
        );
        assert_clean(&tag);
    }
    for (args, named) in [
        (
            &["run", "--live", "127.0.0.1:0", "--live-rate", "-1"][..],
            "--live-rate -1",
        ),
        (
            &["run", "--live", "127.0.0.1:0", "--live-rate", "NaN"][..],
            "--live-rate NaN",
        ),
    ] {
        let tag = fresh_tag("liverate");
        let out = swarm(&tag, args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
        assert!(stderr(&out).contains(named), "{}", stderr(&out));
        assert_clean(&tag);
    }
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = taken.local_addr().unwrap().to_string();
    let tag = fresh_tag("livebusy");
    let out = swarm(&tag, &["run", "--live", &addr]).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains(&addr), "{}", stderr(&out));
    assert!(
        !stderr(&out).contains("swarm run: "),
        "a run started: {}",
        stderr(&out)
    );
    assert_clean(&tag);
    // Every interface: said before binding (here on a port in use on
    // 127.0.0.1, so that nothing is ever bound beyond loopback).
    let port = taken.local_addr().unwrap().port();
    let every = format!("0.0.0.0:{port}");
    let tag = fresh_tag("liveevery");
    let out = swarm(&tag, &["run", "--live", &every]).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains(&format!(
            "swarm run: warning: --live {every} accepts connections on every network interface"
        )),
        "{}",
        stderr(&out)
    );
    assert_clean(&tag);
}

#[test]
fn a_recording_is_served_live_at_simulated_speed() {
    let dir = TempDir::new("replaylive");
    let file = dir.path().join("run.mcap");
    let out = run_swarm(
        "replaylive",
        &[
            "run",
            "--set",
            "robots=4",
            "--set",
            "max_time_s=20",
            "--record",
            file.to_str().unwrap(),
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let mut command = crate::harness::command(crate::harness::SWARM);
    command
        .args([
            "replay",
            file.to_str().unwrap(),
            "--live",
            "127.0.0.1:0",
            "--live-wait",
            "--speed",
            "20",
        ])
        .stderr(Stdio::piped());
    let mut child = command.spawn().unwrap();
    let (addr, rest) = live_addr(&mut child);
    let mut viewer = connect(&addr);
    let (_, channels) = handshake(&mut viewer, &["/state"]);
    let state = channel(&channels, "/state");
    subscribe(&mut viewer, 7, &state["id"]);
    let (first, _) = next_data(&mut viewer, 7);
    let (second, _) = next_data(&mut viewer, 7);
    assert_eq!(second - first, 1_000_000_000, "one tick of dt = 1 s apart");
    let status = child.wait().unwrap();
    let _ = rest.join();
    assert!(status.success());
}

/// The server's services, from its `advertiseServices` (after its info
/// and channels, in the order it likes).
fn advertised_services(socket: &mut Socket) -> Vec<Value> {
    loop {
        let m = next_text(socket);
        if m["op"] == "advertiseServices" {
            return m["services"].as_array().unwrap().clone();
        }
    }
}

/// Calls service `service` (Foxglove WebSocket v1: a client binary
/// message, opcode 2) with `request` in JSON; its JSON response (server
/// binary message, opcode 3).
fn call(socket: &mut Socket, service: u32, call_id: u32, request: &Value) -> Value {
    let payload = request.to_string();
    let mut message = vec![2u8];
    message.extend(service.to_le_bytes());
    message.extend(call_id.to_le_bytes());
    message.extend(4u32.to_le_bytes());
    message.extend(b"json");
    message.extend(payload.as_bytes());
    socket.send(Message::binary(message)).unwrap();
    loop {
        match socket.read().expect("the server answers") {
            Message::Binary(b) if b[0] == 3 => {
                let u32_at = |at: usize| u32::from_le_bytes(b[at..at + 4].try_into().unwrap());
                assert_eq!(u32_at(1), service);
                if u32_at(5) != call_id {
                    continue;
                }
                let encoding_len = u32_at(9) as usize;
                assert_eq!(&b[13..13 + encoding_len], b"json");
                return serde_json::from_slice(&b[13 + encoding_len..]).unwrap();
            }
            Message::Text(t) => {
                let m: Value = serde_json::from_str(&t).unwrap();
                assert_ne!(m["op"], "serviceCallFailure", "{m}");
            }
            _ => {}
        }
    }
}

/// Kills the child if the test ends before it did (its children die with it).
struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
fn the_live_view_steers_the_run_through_control_with_the_token_swarm_printed() {
    let tag = fresh_tag("livectl");
    let args = [
        "run",
        "--set",
        "robots=6",
        "--set",
        "max_time_s=400",
        "--json",
        "--live",
        "0",
        "--live-rate",
        "50",
    ];
    let mut command = swarm(&tag, &args);
    command.stderr(Stdio::piped());
    let mut child = Killed(command.spawn().unwrap());
    let (line, rest) = live_line(&mut child.0);
    let addr = word_after(&line, "ws://");
    let token = word_after(&line, "control token ");
    assert!(
        token.len() == 16
            && token
                .bytes()
                .all(|b| b.is_ascii_hexdigit() && !b.is_ascii_uppercase()),
        "{line}"
    );
    assert!(line.contains("for /control"), "{line}");

    let mut viewer = connect(&addr);
    let services = advertised_services(&mut viewer);
    let control = services
        .iter()
        .find(|s| s["name"] == "/control")
        .unwrap_or_else(|| panic!("/control not advertised, only {services:?}"));
    assert_eq!(control["request"]["encoding"], "json");
    assert_eq!(control["request"]["schemaEncoding"], "jsonschema");
    let schema: Value =
        serde_json::from_str(control["request"]["schema"].as_str().unwrap()).unwrap();
    assert_eq!(schema["required"], serde_json::json!(["command", "token"]));
    let id = u32::try_from(control["id"].as_u64().unwrap()).unwrap();

    let paused = call(
        &mut viewer,
        id,
        1,
        &serde_json::json!({ "command": "pause", "token": token }),
    );
    assert_eq!(paused["ok"], true, "{paused}");
    assert!(paused["tick"].is_u64(), "{paused}");

    for (n, wrong) in [
        serde_json::json!({ "command": "stop", "token": "0123456789abcdef" }),
        serde_json::json!({ "command": "stop" }),
    ]
    .iter()
    .enumerate()
    {
        let refused = call(&mut viewer, id, 2 + n as u32, wrong);
        assert_eq!(refused["ok"], false, "{refused}");
        let message = refused["message"].as_str().unwrap();
        assert!(message.contains("token"), "{message}");
        assert!(
            !message.contains(&token),
            "the token is never said: {message}"
        );
    }

    let stopped = call(
        &mut viewer,
        id,
        9,
        &serde_json::json!({ "command": "stop", "token": token }),
    );
    assert_eq!(stopped["ok"], true, "{stopped}");

    let deadline = Instant::now() + Duration::from_secs(60);
    let status = loop {
        if let Some(status) = child.0.try_wait().unwrap() {
            break status;
        }
        assert!(Instant::now() < deadline, "the stopped run did not end");
        std::thread::sleep(Duration::from_millis(50));
    };
    let mut stdout = String::new();
    std::io::Read::read_to_string(child.0.stdout.as_mut().unwrap(), &mut stdout).unwrap();
    let err = rest.join().unwrap();
    assert!(status.success(), "{status}: {err}");
    assert!(!err.contains(&token), "the token is said once only: {err}");
    let summary: Value =
        serde_json::from_str(stdout.trim()).unwrap_or_else(|e| panic!("{e}: {stdout:?}\n{err}"));
    let interventions = summary["interventions"].as_array().unwrap_or_else(|| {
        panic!("no interventions: {summary}");
    });
    let whats: Vec<&str> = interventions
        .iter()
        .map(|i| i["what"].as_str().unwrap())
        .collect();
    assert_eq!(whats, ["pause", "stop"], "{summary}");
    for i in interventions {
        assert!(i["by"].as_str().unwrap().contains("live view"), "{i}");
    }
    assert_clean(&tag);
}

#[test]
fn a_lockstep_run_steered_from_the_live_view_is_recorded_and_replayed() {
    // Timed like the steering tests (three ticks at 20 a second must be
    // done within a sleep), so not beside a machine-loading test.
    let _machine = machine_lock();
    let dir = TempDir::new("livesteer");
    let tag = fresh_tag("livesteer");
    let args = [
        "run",
        "--json",
        "--live",
        "0",
        "--live-rate",
        "20",
        "--out",
        dir.path().to_str().unwrap(),
        "--set",
        "robots=10",
        "--set",
        "max_time_s=400",
    ];
    let mut command = swarm(&tag, &args);
    command.stderr(Stdio::piped());
    let mut child = Killed(command.spawn().unwrap());
    let (line, rest) = live_line(&mut child.0);
    let addr = word_after(&line, "ws://");
    let token = word_after(&line, "control token ");

    let mut viewer = connect(&addr);
    let services = advertised_services(&mut viewer);
    let control = services
        .iter()
        .find(|s| s["name"] == "/control")
        .unwrap_or_else(|| panic!("/control not advertised, only {services:?}"));
    let id = u32::try_from(control["id"].as_u64().unwrap()).unwrap();
    let mut call_id = 0;
    let mut ask = |command: &str| -> (String, u64) {
        call_id += 1;
        let answer = call(
            &mut viewer,
            id,
            call_id,
            &serde_json::json!({ "command": command, "token": token }),
        );
        assert_eq!(answer["ok"], true, "{command}: {answer}");
        let message = answer["message"].as_str().unwrap().to_string();
        let tick = answer["tick"]
            .as_u64()
            .unwrap_or_else(|| panic!("{command}: no tick in {answer}"));
        (message, tick)
    };

    let (paused, held) = ask("pause");
    assert_eq!(paused, format!("paused before tick {held}"));
    // Held: nothing moves while paused.
    std::thread::sleep(Duration::from_millis(300));
    let (stepped, at) = ask("step 3");
    assert!(stepped.contains("stepping 3 ticks"), "{stepped}");
    assert_eq!(at, held, "{stepped}");
    // Three ticks at 20 a second, then held again.
    std::thread::sleep(Duration::from_millis(800));
    let (killed, at) = ask("kill cut-vertex");
    assert!(
        killed.contains(&format!("takes effect at tick {}", held + 3)),
        "{killed}"
    );
    assert_eq!(at, held + 3, "{killed}");
    let (jammed, at) = ask("jam 10,10,10 5");
    assert_eq!(jammed, format!("jam 1 started at tick {}", held + 3));
    assert_eq!(at, held + 3, "{jammed}");
    let (_, at) = ask("resume");
    assert_eq!(at, held + 3);
    ask("rate 0");

    let deadline = Instant::now() + Duration::from_secs(60);
    let status = loop {
        if let Some(status) = child.0.try_wait().unwrap() {
            break status;
        }
        assert!(Instant::now() < deadline, "the steered run did not end");
        std::thread::sleep(Duration::from_millis(50));
    };
    let mut stdout = String::new();
    std::io::Read::read_to_string(child.0.stdout.as_mut().unwrap(), &mut stdout).unwrap();
    let err = rest.join().unwrap();
    assert_eq!(status.code(), Some(0), "{status}: {err}");
    let summary: Value =
        serde_json::from_str(stdout.trim()).unwrap_or_else(|e| panic!("{e}: {stdout:?}\n{err}"));
    let steps = whats(&summary);
    let names: Vec<&str> = steps.iter().map(|(_, w)| w.as_str()).collect();
    assert_eq!(
        names,
        [
            "pause",
            "step 3",
            "kill cut-vertex",
            "jam 10,10,10 5",
            "resume",
            "rate 0"
        ],
        "{summary}"
    );
    // The world decided the ticks: the step from where it held, the rest
    // where the step left it.
    assert_eq!(steps[0].0, held);
    assert_eq!(steps[1].0, held);
    for (tick, what) in &steps[2..5] {
        assert_eq!(*tick, held + 3, "{what}");
    }
    for i in summary["interventions"].as_array().unwrap() {
        assert!(i["by"].as_str().unwrap().contains("live view"), "{i}");
    }
    assert_eq!(summary["jams"][0]["tick"], held + 3, "{summary}");
    assert_replays(&dir, &summary);
    assert_clean(&tag);
}
