//! The run's home side: [`ZenohTransport`] reaches every host of a run and
//! has it check that it can serve; then, per host, a bridge of two threads
//! stands in for that host's robots in the run's domain. One takes their
//! detections from the radar and sends each tick's as one message; the
//! other publishes the commands that come back, says who is ready, and
//! reports robots that ended and a host that went silent.

use std::collections::BTreeSet;
use std::net::{TcpStream, ToSocketAddrs};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam::channel::{Receiver, Sender};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::EventId;
use swarm_engine::remote::{HostError, HostEvent, RemoteHosts, RemotePlan, Transport};
use swarm_engine::scenario::{Host, agent_of};
use swarm_protocol::services::{
    AgentValuesPublisher, CommandPublisher, ConfigSubscriber, DetectionSubscriber, InboxSubscriber,
    Ipc, RadioPublisher,
};
use swarm_protocol::wait::wait_any;
use swarm_protocol::{
    AgentValue, AgentValuesHeader, Command, DetectionHeader, Domain, RadioHeader, SenseControl,
    ServiceError, Services,
};
use zenoh::Wait;

use crate::faults::{DelayLine, LinkFaults};
use crate::session::{self, HEARTBEAT, LEASE, RunKeys, STARTUP_LEASE};
use crate::token;
use crate::wire::{self, AgentCommand, CommandBatch, Down, Open, OpenReply, RobotDetections, Up};
use swarm_model::network::{Direction, Fate};

/// How long a host may take to answer an open request.
const OPEN_TIMEOUT: Duration = Duration::from_secs(10);
/// How long a TCP connection to a host may take before it is unreachable.
const REACH_TIMEOUT: Duration = Duration::from_secs(3);
/// Detections of a tick still missing after this quiet time are sent in a
/// message of their own: the batch goes without them.
const BATCH_GAP: Duration = Duration::from_micros(300);

/// Reaches hosts over Zenoh (TCP), with the token in `SWARM_HOST_TOKEN`.
#[derive(Debug, Default)]
pub struct ZenohTransport;

impl Transport for ZenohTransport {
    fn connect(&self, plan: &RemotePlan) -> Result<Box<dyn RemoteHosts>, HostError> {
        let run_key = format!("{:016x}", rand::random::<u64>());
        let mut links = Vec::new();
        for host in &plan.hosts {
            links.push(HostLink::open(host, plan, &run_key)?);
        }
        Ok(Box::new(ZenohHosts {
            n: plan.robots,
            radio: plan.radio.is_some(),
            links,
            events: crossbeam::channel::unbounded(),
        }))
    }
}

fn host_error(host: &Host, reason: impl Into<String>) -> HostError {
    HostError {
        host: host.name.clone(),
        address: host.address.clone(),
        reason: reason.into(),
    }
}

/// Whether a TCP connection to `address` opens, or why not.
fn reach(address: &str) -> Result<(), String> {
    let addresses: Vec<_> = address
        .to_socket_addrs()
        .map_err(|e| format!("cannot resolve {address}: {e}"))?
        .collect();
    let mut last = String::from("it resolves to no address");
    for a in addresses {
        match TcpStream::connect_timeout(&a, REACH_TIMEOUT) {
            Ok(_) => return Ok(()),
            Err(e) => last = e.to_string(),
        }
    }
    Err(last)
}

/// One host of the run: its session, and its bridge once started.
struct HostLink {
    host: Host,
    robots: Vec<u32>,
    session: zenoh::Session,
    keys: RunKeys,
    down: Arc<zenoh::pubsub::Publisher<'static>>,
    /// Robots the bridge no longer waits for (dead, killed, or stopped).
    gone: Arc<Mutex<BTreeSet<u32>>>,
    closing: Arc<AtomicBool>,
    threads: Vec<JoinHandle<()>>,
    /// Declared lost: nothing more is said to it or heard from it.
    lost: Arc<AtomicBool>,
}

impl HostLink {
    fn open(host: &Host, plan: &RemotePlan, run_key: &str) -> Result<Self, HostError> {
        let token = token::from_env().map_err(|reason| host_error(host, reason))?;
        reach(&host.address).map_err(|e| {
            host_error(
                host,
                format!(
                    "cannot reach it: {e} (is `swarm host --listen {}` running there, and its port open?)",
                    host.address
                ),
            )
        })?;
        let config = session::home_config(&host.address, &token)
            .map_err(|e| host_error(host, format!("cannot configure Zenoh: {e}")))?;
        let session = session::open(config).map_err(|_| {
            host_error(
                host,
                "it refused the connection: its token is not this one (SWARM_HOST_TOKEN), \
                 or it is not a `swarm host`",
            )
        })?;
        let robots = host.robot_ids();
        let agents = robots
            .iter()
            .filter_map(|&id| agent_of(&plan.agents, id).map(|a| (id, a)))
            .map(|(id, a)| AgentCommand {
                id,
                command: std::iter::once(a.program_name().display().to_string())
                    .chain(a.own_args().iter().cloned())
                    .collect(),
                params: a.params_json(),
            })
            .collect();
        let open = Open {
            protocol_version: swarm_protocol::PROTOCOL_VERSION,
            types: wire::type_details(),
            run_key: run_key.to_string(),
            host: host.name.clone(),
            n: plan.robots,
            robots: robots.clone(),
            agents,
            iceoryx_log: plan.iceoryx_log.clone(),
            lockstep: plan.lockstep,
            task: plan.task.clone(),
            radio: plan.radio.clone(),
        };
        let keys = RunKeys::new(run_key, &host.name);
        let down = session::publisher(&session, &keys.down)
            .map_err(|e| host_error(host, format!("cannot publish to it: {e}")))?;
        let reply = ask(&session, &open).map_err(|reason| host_error(host, reason))?;
        if let OpenReply::Refused(reason) = reply {
            return Err(host_error(
                host,
                format!("it cannot serve the run: {reason}"),
            ));
        }
        let mut link = Self {
            host: host.clone(),
            robots,
            session,
            keys,
            down: Arc::new(down),
            gone: Arc::default(),
            closing: Arc::default(),
            threads: Vec::new(),
            lost: Arc::default(),
        };
        link.threads.push(link.heartbeat());
        Ok(link)
    }

    /// Says home is there every [`HEARTBEAT`] until the run ends, whatever
    /// else is sent (a host loses a home it has not heard for [`LEASE`]).
    fn heartbeat(&self) -> JoinHandle<()> {
        let (down, closing, lost) = (self.down.clone(), self.closing.clone(), self.lost.clone());
        std::thread::Builder::new()
            .name(format!("bridge-{}-beat", self.host.name))
            .spawn(move || {
                while !closing.load(Ordering::Relaxed) && !lost.load(Ordering::Relaxed) {
                    let _ = down.put(wire::encode(&Down::Heartbeat)).wait();
                    std::thread::sleep(HEARTBEAT);
                }
            })
            .expect("a thread starts")
    }

    fn send(&self, message: &Down) {
        if !self.lost.load(Ordering::Relaxed) {
            let _ = self.down.put(wire::encode(message)).wait();
        }
    }
}

/// Sends the open request and waits for the host's answer.
fn ask(session: &zenoh::Session, open: &Open) -> Result<OpenReply, String> {
    let replies = session
        .get(session::OPEN_KEY)
        .payload(wire::encode(open))
        .timeout(OPEN_TIMEOUT)
        .wait()
        .map_err(|e| format!("cannot ask it: {e}"))?;
    match replies.recv() {
        Ok(reply) => match reply.result() {
            Ok(sample) => wire::decode::<OpenReply>(&sample.payload().to_bytes())
                .map_err(|e| format!("it answered in a form this build does not read: {e}")),
            Err(e) => Err(format!("it failed to answer: {:?}", e.payload().to_bytes())),
        },
        Err(_) => Err(format!(
            "it did not answer within {} s",
            OPEN_TIMEOUT.as_secs()
        )),
    }
}

/// A run's hosts, connected.
struct ZenohHosts {
    n: u32,
    /// The run has a radio: its messages and inboxes cross too.
    radio: bool,
    links: Vec<HostLink>,
    events: (Sender<HostEvent>, Receiver<HostEvent>),
}

impl RemoteHosts for ZenohHosts {
    fn start(&mut self, domain: &Domain) -> Result<(), HostError> {
        for (number, link) in (1..).zip(&mut self.links) {
            let faults = LinkFaults::new(number, link.host.network.clone());
            let (ready_tx, ready_rx) = crossbeam::channel::bounded(2);
            let out = Outbound {
                host: link.host.clone(),
                robots: link.robots.clone(),
                domain: domain.clone(),
                n: self.n,
                radio: self.radio,
                down: link.down.clone(),
                gone: link.gone.clone(),
                closing: link.closing.clone(),
                lost: link.lost.clone(),
                faults: faults.clone(),
            };
            link.threads.push(
                std::thread::Builder::new()
                    .name(format!("bridge-{}-out", link.host.name))
                    .spawn(move || out.run(ready_tx))
                    .expect("a thread starts"),
            );
            let subscriber = link
                .session
                .declare_subscriber(link.keys.up.clone())
                .wait()
                .map_err(|e| host_error(&link.host, format!("cannot listen to it: {e}")))?;
            let inbound = Inbound {
                host: link.host.clone(),
                robots: link.robots.clone(),
                domain: domain.clone(),
                n: self.n,
                radio: self.radio,
                events: self.events.0.clone(),
                gone: link.gone.clone(),
                closing: link.closing.clone(),
                lost: link.lost.clone(),
                faults,
            };
            let (in_ready_tx, in_ready_rx) = crossbeam::channel::bounded(2);
            link.threads.push(
                std::thread::Builder::new()
                    .name(format!("bridge-{}-in", link.host.name))
                    .spawn(move || inbound.run(subscriber, in_ready_tx))
                    .expect("a thread starts"),
            );
            for ready in [ready_rx, in_ready_rx] {
                ready
                    .recv()
                    .unwrap_or_else(|_| Err("the bridge thread ended".into()))
                    .map_err(|e| host_error(&link.host, format!("cannot bridge it: {e}")))?;
            }
            link.send(&Down::Start);
        }
        Ok(())
    }

    fn poll(&mut self) -> Vec<HostEvent> {
        self.events.1.try_iter().collect()
    }

    fn kill(&mut self, id: u32) {
        if let Some(link) = self.links.iter().find(|l| l.robots.contains(&id)) {
            link.gone.lock().expect("not poisoned").insert(id);
            link.send(&Down::Kill(id));
        }
    }

    fn close(&mut self) {
        for link in &mut self.links {
            link.closing.store(true, Ordering::Relaxed);
            for thread in link.threads.drain(..) {
                let _ = thread.join();
            }
            link.send(&Down::End);
        }
    }
}

impl Drop for ZenohHosts {
    fn drop(&mut self) {
        self.close();
    }
}

/// Home → host: the radar's detections for the host's robots, a tick's
/// in one message, and the run's settings.
struct Outbound {
    host: Host,
    robots: Vec<u32>,
    domain: Domain,
    n: u32,
    radio: bool,
    down: Arc<zenoh::pubsub::Publisher<'static>>,
    gone: Arc<Mutex<BTreeSet<u32>>>,
    closing: Arc<AtomicBool>,
    lost: Arc<AtomicBool>,
    faults: LinkFaults,
}

/// The outbound thread's ports: it reads what the radar sends the host's
/// robots, as they would.
struct OutPorts {
    configs: ConfigSubscriber,
    /// Per robot of the host (in `robots`' order); dropped once its stop
    /// went, so the radar sees it leave.
    detections: Vec<Option<DetectionSubscriber>>,
    wakes: Vec<Listener<Ipc>>,
    /// Per robot, its inbox, in a run with a radio.
    inboxes: Vec<InboxSubscriber>,
    /// Owns the node: dropped last.
    _services: Services,
}

impl Outbound {
    fn run(self, ready: Sender<Result<(), String>>) {
        let ports = match self.open_ports() {
            Ok(ports) => ports,
            Err(e) => {
                let _ = ready.send(Err(e.to_string()));
                return;
            }
        };
        let _ = ready.send(Ok(()));
        self.forward(ports);
    }

    fn open_ports(&self) -> Result<OutPorts, ServiceError> {
        let name = format!("bridge-{}-out", self.host.name);
        let services = Services::new(&name, &self.domain.iceoryx_config(), self.n)?;
        let mut detections = Vec::new();
        let mut wakes = Vec::new();
        for &id in &self.robots {
            detections.push(Some(services.detections_subscriber(id)?));
            wakes.push(services.detections_ready_listener(id)?);
        }
        let inboxes = match self.radio {
            true => self
                .robots
                .iter()
                .map(|&id| services.inbox_subscriber(id))
                .collect::<Result<_, _>>()?,
            false => Vec::new(),
        };
        Ok(OutPorts {
            configs: services.config_subscriber()?,
            detections,
            wakes,
            inboxes,
            _services: services,
        })
    }

    fn send(&self, message: &Down) {
        if !self.lost.load(Ordering::Relaxed) {
            let _ = self.down.put(wire::encode(message)).wait();
        }
    }

    fn forward(&self, mut ports: OutPorts) {
        let mut batch: Vec<RobotDetections> = Vec::new();
        let mut delayed: DelayLine<Vec<RobotDetections>> = DelayLine::default();
        while !self.closing.load(Ordering::Relaxed) {
            for due in delayed.due() {
                self.send(&Down::Detections(due));
            }
            let timeout = if batch.is_empty() {
                HEARTBEAT
            } else {
                BATCH_GAP
            };
            let timeout = delayed.wait().map_or(timeout, |w| w.min(timeout));
            let wakes: Vec<&Listener<Ipc>> = ports.wakes.iter().collect();
            let mut woken = vec![false; wakes.len()];
            let waited = wait_any(&wakes, timeout, |index, _| woken[index] = true);
            let quiet = waited.map_or(true, |w| w.notifications == 0);
            for (index, subscriber) in ports.detections.iter().enumerate() {
                // A quiet wait looks at all: a wake-up can be lost.
                if !(woken[index] || quiet) {
                    continue;
                }
                let Some(subscriber) = subscriber else {
                    continue;
                };
                while let Ok(Some(sample)) = subscriber.receive() {
                    // The inbox came before its detections.
                    let inbox = ports.inboxes.get(index).and_then(|inbox| {
                        inbox_of(inbox, sample.user_header().run, sample.user_header().tick)
                    });
                    batch.push(RobotDetections {
                        id: self.robots[index],
                        header: wire::bytes_of(sample.user_header()),
                        detections: wire::bytes_of_slice(sample.payload()),
                        inbox,
                    });
                }
            }
            // The run's settings go before its first detections: published
            // before the run started, they are in by the time any detection
            // is (nothing wakes this thread for them).
            while let Ok(Some(sample)) = ports.configs.receive() {
                self.faults.start_run(sample.user_header());
                self.send(&Down::Config {
                    header: wire::bytes_of(sample.user_header()),
                    setups: wire::bytes_of_slice(sample.payload()),
                });
            }
            if !batch.is_empty() && (quiet || self.complete(&batch)) {
                let stopped: Vec<u32> = batch
                    .iter()
                    .filter(|d| is_stop(&d.header))
                    .map(|d| d.id)
                    .collect();
                self.dispatch(
                    std::mem::take(&mut batch),
                    !stopped.is_empty(),
                    &mut delayed,
                );
                for id in stopped {
                    self.gone.lock().expect("not poisoned").insert(id);
                    if let Some(index) = self.robots.iter().position(|&r| r == id) {
                        ports.detections[index] = None;
                    }
                }
            }
        }
    }

    /// Sends a tick's detections, or holds or drops them as the link's
    /// faults have it. A stop goes at once, after whatever is held.
    fn dispatch(
        &self,
        batch: Vec<RobotDetections>,
        stop: bool,
        delayed: &mut DelayLine<Vec<RobotDetections>>,
    ) {
        if stop {
            for held in delayed.drain() {
                self.send(&Down::Detections(held));
            }
            self.send(&Down::Detections(batch));
            return;
        }
        let tick = batch
            .first()
            .and_then(|d| wire::value_of::<DetectionHeader>(&d.header))
            .map_or(0, |h| h.tick);
        match self.faults.fate(Direction::Down, tick) {
            Fate::Lost => {}
            Fate::Delivered { delay_ms } if delay_ms > 0.0 || !delayed.is_empty() => {
                delayed.push(delay_ms, batch);
            }
            Fate::Delivered { .. } => self.send(&Down::Detections(batch)),
        }
    }

    /// Whether `batch` has a tick's detections for every robot of the host
    /// still owed them.
    fn complete(&self, batch: &[RobotDetections]) -> bool {
        let gone = self.gone.lock().expect("not poisoned");
        self.robots
            .iter()
            .filter(|id| !gone.contains(id))
            .all(|id| batch.iter().any(|d| d.id == *id))
    }
}

fn is_stop(header: &[u8]) -> bool {
    wire::value_of::<DetectionHeader>(header)
        .is_some_and(|h| h.control == SenseControl::Stop as u32)
}

/// Host → home: commands published as the host's robots' own, readiness,
/// and what ended.
struct Inbound {
    host: Host,
    robots: Vec<u32>,
    domain: Domain,
    n: u32,
    radio: bool,
    events: Sender<HostEvent>,
    gone: Arc<Mutex<BTreeSet<u32>>>,
    closing: Arc<AtomicBool>,
    lost: Arc<AtomicBool>,
    faults: LinkFaults,
}

type UpSubscriber =
    zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>;

/// The inbound thread's ports: it writes what the host's robots would.
struct InPorts {
    commands: Vec<CommandPublisher>,
    /// Per robot, its radio messages' publisher (a run with a radio).
    radios: Vec<RadioPublisher>,
    /// Each robot's values publisher, opened at its first values (as the
    /// robot itself would): index as `robots`.
    values: Vec<std::cell::OnceCell<AgentValuesPublisher>>,
    command_ready: Notifier<Ipc>,
    ready: Notifier<Ipc>,
    services: Services,
}

impl Inbound {
    fn run(self, subscriber: UpSubscriber, ready: Sender<Result<(), String>>) {
        let ports = match self.open_ports() {
            Ok(ports) => ports,
            Err(e) => {
                let _ = ready.send(Err(e.to_string()));
                return;
            }
        };
        let _ = ready.send(Ok(()));
        self.receive(&subscriber, &ports);
    }

    fn open_ports(&self) -> Result<InPorts, ServiceError> {
        let name = format!("bridge-{}-in", self.host.name);
        let services = Services::new(&name, &self.domain.iceoryx_config(), self.n)?;
        let commands = self
            .robots
            .iter()
            .map(|&id| services.command_publisher(id))
            .collect::<Result<_, _>>()?;
        let radios = match self.radio {
            true => self
                .robots
                .iter()
                .map(|&id| services.radio_publisher(id))
                .collect::<Result<_, _>>()?,
            false => Vec::new(),
        };
        Ok(InPorts {
            commands,
            radios,
            values: self.robots.iter().map(|_| Default::default()).collect(),
            command_ready: services.command_ready_notifier()?,
            ready: services.ready_notifier()?,
            services,
        })
    }

    fn receive(&self, subscriber: &UpSubscriber, ports: &InPorts) {
        let mut last_heard = Instant::now();
        // The short lease once the run ticks (its first commands came).
        let mut lease = STARTUP_LEASE;
        let mut delayed: DelayLine<CommandBatch> = DelayLine::default();
        while !self.closing.load(Ordering::Relaxed) {
            for due in delayed.due() {
                self.publish_commands(ports, due);
            }
            let timeout = delayed
                .wait()
                .map_or(HEARTBEAT / 2, |w| w.min(HEARTBEAT / 2));
            let sample = match subscriber.recv_timeout(timeout) {
                Ok(Some(sample)) => sample,
                Ok(None) => {
                    if last_heard.elapsed() > lease {
                        self.lose(format!(
                            "nothing heard from it for {:.1} s",
                            last_heard.elapsed().as_secs_f64()
                        ));
                        return;
                    }
                    continue;
                }
                Err(_) => {
                    self.lose("its connection closed".into());
                    return;
                }
            };
            last_heard = Instant::now();
            match wire::decode::<Up>(&sample.payload().to_bytes()) {
                Ok(Up::Commands(commands)) => {
                    lease = LEASE;
                    let tick = commands
                        .commands
                        .first()
                        .and_then(|(_, bytes)| wire::value_of::<Command>(bytes))
                        .map_or(0, |c| c.tick);
                    match self.faults.fate(Direction::Up, tick) {
                        Fate::Lost => {}
                        Fate::Delivered { delay_ms } if delay_ms > 0.0 || !delayed.is_empty() => {
                            delayed.push(delay_ms, commands);
                        }
                        Fate::Delivered { .. } => self.publish_commands(ports, commands),
                    }
                }
                Ok(Up::Ready(ids)) => {
                    for id in ids.into_iter().filter(|id| self.robots.contains(id)) {
                        let _ = ports
                            .ready
                            .notify_with_custom_event_id(EventId::new(id as usize));
                    }
                }
                Ok(Up::Ended {
                    id,
                    status,
                    killed,
                    output,
                }) if self.robots.contains(&id) => {
                    self.gone.lock().expect("not poisoned").insert(id);
                    let _ = self.events.send(HostEvent::RobotEnded {
                        id,
                        host: self.host.name.clone(),
                        status,
                        killed,
                        output,
                    });
                }
                Ok(Up::Fault(why)) => {
                    self.lose(why);
                    return;
                }
                Ok(_) => {}
                Err(e) => {
                    self.lose(format!("it sent a message this build does not read: {e}"));
                    return;
                }
            }
        }
    }

    /// Publishes the robots' values, then their commands, as the robots'
    /// own, and wakes the radar.
    fn publish_commands(&self, ports: &InPorts, batch: CommandBatch) {
        for sample in batch.values {
            self.publish_values(ports, &sample.header, &sample.values);
        }
        // A robot's message goes before its command: the radar takes it
        // with the command.
        for message in batch.messages {
            let (Some(index), Some(header)) = (
                self.robots.iter().position(|&r| r == message.id),
                wire::value_of::<RadioHeader>(&message.header),
            ) else {
                continue;
            };
            if let Some(publisher) = ports.radios.get(index) {
                let _ = swarm_protocol::services::send_bytes(publisher, header, &message.payload);
            }
        }
        for (id, bytes) in batch.commands {
            let (Some(index), Some(command)) = (
                self.robots.iter().position(|&r| r == id),
                wire::value_of::<Command>(&bytes),
            ) else {
                continue;
            };
            let _ = ports.commands[index].send_copy(command);
            let _ = ports
                .command_ready
                .notify_with_custom_event_id(EventId::new(id as usize));
        }
    }

    /// Publishes one sample of a robot's values as that robot's own (the
    /// orchestrator judges what it holds, as it would the robot's).
    fn publish_values(&self, ports: &InPorts, header: &[u8], values: &[u8]) {
        let (Some(header), Some(values)) = (
            wire::value_of::<AgentValuesHeader>(header),
            wire::slice_of::<AgentValue>(values),
        ) else {
            return;
        };
        let Some(index) = self.robots.iter().position(|&r| r == header.robot) else {
            return;
        };
        let publisher = match ports.values[index].get() {
            Some(p) => p,
            None => match ports.services.agent_values_publisher() {
                Ok(p) => ports.values[index].get_or_init(|| p),
                Err(_) => return,
            },
        };
        // Only a sample longer than a robot may send fails: nothing to keep.
        let _ = swarm_protocol::services::send_agent_values(publisher, header, &values);
    }

    /// Declares the host lost: its robots are reported, and nothing more is
    /// said to it or heard from it (a host that comes back is not
    /// reattached).
    fn lose(&self, why: String) {
        if self.lost.swap(true, Ordering::Relaxed) {
            return;
        }
        let gone = self.gone.lock().expect("not poisoned");
        let robots = self
            .robots
            .iter()
            .copied()
            .filter(|id| !gone.contains(id))
            .collect();
        let _ = self.events.send(HostEvent::HostLost {
            host: self.host.name.clone(),
            robots,
            why,
        });
    }
}

/// A host robot's inbox of `run`'s `tick` as bytes, if the radar published
/// one (the newest of that tick; others are dropped: they missed it).
fn inbox_of(inbox: &InboxSubscriber, run: u64, tick: u64) -> Option<wire::RobotInbox> {
    let mut found = None;
    while let Ok(Some(sample)) = inbox.receive() {
        let header = sample.user_header();
        if header.run == run && header.tick == tick {
            found = Some(wire::RobotInbox {
                header: wire::bytes_of(header),
                records: sample.payload().to_vec(),
            });
        }
    }
    found
}
