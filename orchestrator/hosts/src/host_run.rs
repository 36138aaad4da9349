//! One run on a host: its own domain (the same per-user root, permissions
//! and lock as a local run's), its robots supervised as the local
//! supervisor does, and the bridge's host side — one thread publishes what
//! home sends (settings, detections) and carries out kills, the other
//! gathers the robots' commands into one message per tick, says who is
//! ready and reports what ended. Everything is removed when the run ends,
//! when home goes silent for the lease, or when the daemon stops.

use std::collections::BTreeSet;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crossbeam::channel::{Receiver, Sender};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use swarm_engine::RunOptions;
use swarm_engine::scenario::{Agent, agent_of};
use swarm_engine::supervisor::{Role, Supervisor, describe};
use swarm_protocol::services::{
    AgentValuesSubscriber, CommandSubscriber, ConfigPublisher, DetectionPublisher, InboxPublisher,
    Ipc, RadioSubscriber,
};
use swarm_protocol::wait::wait_any;
use swarm_protocol::{
    Detection, DetectionHeader, Domain, InboxHeader, RobotSetup, RunConfig, SenseControl,
    ServiceError, Services,
};
use zenoh::Wait;

use crate::session::{self, HEARTBEAT, LEASE, RunKeys, STARTUP_LEASE};
use crate::wire::{self, CommandBatch, Down, Open, RobotInbox, RobotMessage, RobotValues, Up};

/// How long an accepted run waits for home to start it.
const START_WAIT: Duration = Duration::from_secs(30);
/// Commands still missing after this quiet time go in a message of their own.
const BATCH_GAP: Duration = Duration::from_micros(300);
/// How long a robot that just ended may take to deliver its last output.
const OUTPUT_GRACE: Duration = Duration::from_millis(200);

type DownSubscriber =
    zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>;

/// An accepted run, as the daemon hands it over.
pub struct Accepted {
    pub open: Open,
    /// The host's own `[[agent]]`s for the run's agent robots (its
    /// `--allow` entries, in its own folder).
    pub agents: Vec<Agent>,
    /// Put into the name of the run's domain here.
    pub domain_tag: String,
    /// Pin the run's robots to the core this thread runs on.
    pub pin: bool,
}

/// A run's tick traffic on this host's link: messages and their bytes
/// (encoded, before Zenoh's framing), each way.
#[derive(Default)]
struct Traffic {
    detections: AtomicU64,
    detection_bytes: AtomicU64,
    commands: AtomicU64,
    command_bytes: AtomicU64,
}

impl Traffic {
    fn count(counter: &AtomicU64, bytes: &AtomicU64, len: usize) {
        counter.fetch_add(1, Ordering::Relaxed);
        bytes.fetch_add(len as u64, Ordering::Relaxed);
    }

    /// In words, per tick message.
    fn said(&self) -> String {
        let per = |n: &AtomicU64, b: &AtomicU64| {
            let (n, b) = (n.load(Ordering::Relaxed), b.load(Ordering::Relaxed));
            format!(
                "{n} messages, {} B each on average",
                b.checked_div(n).unwrap_or(0)
            )
        };
        format!(
            "detections in: {}; commands out: {}",
            per(&self.detections, &self.detection_bytes),
            per(&self.commands, &self.command_bytes)
        )
    }
}

/// What the two threads of a run share.
struct Shared {
    /// Robots sent detections and not answered yet.
    owed: Mutex<BTreeSet<u32>>,
    /// When home last spoke.
    last_heard: Mutex<Instant>,
    /// Home has sent a tick's detections: the short lease holds.
    ticking: AtomicBool,
    /// The run is over: home said so, went silent, or the daemon stops.
    ended: AtomicBool,
}

/// Serves one accepted run to its end. `stop` is the daemon's.
pub fn serve(session: zenoh::Session, run: Accepted, stop: Arc<AtomicBool>) -> String {
    let keys = RunKeys::new(&run.open.run_key, &run.open.host);
    let (subscriber, up) = match (
        session.declare_subscriber(keys.down.clone()).wait(),
        session::publisher(&session, &keys.up),
    ) {
        (Ok(s), Ok(p)) => (s, p),
        (Err(e), _) | (_, Err(e)) => return format!("could not listen for it: {e}"),
    };
    let up = Arc::new(up);
    let traffic = Arc::new(Traffic::default());
    let send = |message: &Up| {
        let bytes = wire::encode(message);
        if matches!(message, Up::Commands(_)) {
            Traffic::count(&traffic.commands, &traffic.command_bytes, bytes.len());
        }
        let _ = up.put(bytes).wait();
    };
    // The host says it is there every HEARTBEAT for as long as it serves
    // the run, whatever else it is doing (home loses a host it has not
    // heard for LEASE).
    let serving = Arc::new(AtomicBool::new(true));
    let beat = {
        let (up, serving) = (up.clone(), serving.clone());
        std::thread::spawn(move || {
            while serving.load(Ordering::Relaxed) {
                let _ = up.put(wire::encode(&Up::Heartbeat)).wait();
                std::thread::sleep(HEARTBEAT);
            }
        })
    };
    let why = match await_start(&subscriber, &stop) {
        Err(why) => why,
        Ok(()) => match Robots::start(&run) {
            Ok(robots) => robots.serve(&run, subscriber, &send, &stop, &traffic),
            Err(why) => {
                send(&Up::Fault(why.clone()));
                why
            }
        },
    };
    serving.store(false, Ordering::Relaxed);
    let _ = beat.join();
    format!("{why} ({})", traffic.said())
}

/// Waits for home's `Start`; why not, if it never comes.
fn await_start(subscriber: &DownSubscriber, stop: &AtomicBool) -> Result<(), String> {
    let deadline = Instant::now() + START_WAIT;
    while Instant::now() < deadline && !stop.load(Ordering::Relaxed) {
        if let Ok(Some(sample)) = subscriber.recv_timeout(Duration::from_millis(100)) {
            match wire::decode::<Down>(&sample.payload().to_bytes()) {
                Ok(Down::Start) => return Ok(()),
                Ok(Down::End) => return Err("home ended it before it started".into()),
                _ => {}
            }
        }
    }
    Err(format!("not started within {} s", START_WAIT.as_secs()))
}

/// The run's processes and the ports the gathering thread owns.
struct Robots {
    // Ports drop before the node, the node before the domain's files.
    ready: Listener<Ipc>,
    command_ready: Listener<Ipc>,
    commands: Vec<CommandSubscriber>,
    /// The robots' radio messages (a run with a radio), forwarded before
    /// their commands.
    radios: Vec<RadioSubscriber>,
    /// The robots' own values, forwarded with their commands.
    values: AgentValuesSubscriber,
    _all: swarm_protocol::services::AllServices,
    _radio: Option<swarm_protocol::services::AllServices>,
    _services: Services,
    supervisor: Supervisor,
    domain: Domain,
    _lock: swarm_protocol::domain::DomainLock,
}

impl Robots {
    fn start(run: &Accepted) -> Result<Self, String> {
        let open = &run.open;
        let fail = |e: &dyn std::fmt::Display| format!("could not set up its domain: {e}");
        // What N needs of this machine (descriptors above all: the bridge
        // holds ports for every robot of the host), raised or refused.
        swarm_engine::limits::prepare(open.n, open.radio.is_some())
            .map_err(|e| format!("this machine's limits: {e}"))?;
        let domain = Domain::unique(None, Some(&run.domain_tag)).map_err(|e| fail(&e))?;
        let lock = domain.create_root().map_err(|e| fail(&e))?;
        let mut supervisor = Supervisor::new().map_err(|e| fail(&e))?;
        // The task as home gives it: its robots parse it, and refuse a
        // wrong one naming it.
        supervisor.set_env(swarm_protocol::TASK_VARIABLE, open.task.clone());
        if let Some(radio) = &open.radio {
            supervisor.set_env(swarm_protocol::RADIO_VARIABLE, radio.clone());
        }
        if run.pin {
            // SAFETY: a plain query of the calling thread's CPU.
            let cpu = unsafe { libc::sched_getcpu() };
            supervisor.pin_to(&usize::try_from(cpu).map(|c| vec![c]).unwrap_or_default());
        }
        // Robot-agent robots start first, behind the gate, as at home: a
        // fork of a process that holds the run's services costs every
        // child a copy of its maps, and start-up grows with N².
        let exe = std::env::current_exe().map_err(|e| format!("cannot find swarm itself: {e}"))?;
        for id in open
            .robots
            .iter()
            .filter(|id| agent_of(&run.agents, **id).is_none())
        {
            let args: Vec<String> = [
                "--domain",
                domain.prefix(),
                "--root",
                &domain.root().display().to_string(),
                "--robots",
                &open.n.to_string(),
                "--gated",
                "--id",
                &id.to_string(),
            ]
            .map(str::to_string)
            .into();
            supervisor
                .spawn_gated(Role::Robot(*id), &exe, &args)
                .map_err(|e| format!("cannot start robot {id}: {e}"))?;
        }
        let services =
            Services::new("host", &domain.iceoryx_config(), open.n).map_err(|e| fail(&e))?;
        domain.restrict_shm().map_err(|e| fail(&e))?;
        let all = services.create_all().map_err(|e| fail(&e))?;
        let radio = match open.radio {
            Some(_) => Some(services.create_radio().map_err(|e| fail(&e))?),
            None => None,
        };
        let ports = (|| -> Result<_, ServiceError> {
            let commands = open
                .robots
                .iter()
                .map(|&id| services.command_subscriber(id))
                .collect::<Result<Vec<_>, _>>()?;
            let radios = match open.radio {
                Some(_) => open
                    .robots
                    .iter()
                    .map(|&id| services.radio_subscriber(id))
                    .collect::<Result<Vec<_>, _>>()?,
                None => Vec::new(),
            };
            Ok((
                services.ready_listener()?,
                services.command_ready_listener()?,
                commands,
                services.agent_values_subscriber()?,
                radios,
            ))
        })()
        .map_err(|e| fail(&e))?;
        Ok(Self {
            ready: ports.0,
            command_ready: ports.1,
            commands: ports.2,
            values: ports.3,
            radios: ports.4,
            _all: all,
            _radio: radio,
            _services: services,
            supervisor,
            domain,
            _lock: lock,
        })
    }

    /// Lets the robot-agent robots go (the ports they talk to exist), and
    /// starts the `[[agent]]` programs.
    fn spawn_all(&mut self, run: &Accepted) -> Result<(), String> {
        self.supervisor.open_gate();
        let exe = std::env::current_exe().map_err(|e| format!("cannot find swarm itself: {e}"))?;
        let options = RunOptions::new(exe);
        for id in run.agents.iter().flat_map(Agent::robot_ids) {
            swarm_engine::pool::spawn_robot(
                &mut self.supervisor,
                id,
                run.open.n,
                &run.agents,
                &options,
                &self.domain,
                None,
            )
            .map_err(|e| e.to_string())?;
        }
        Ok(())
    }

    fn serve(
        mut self,
        run: &Accepted,
        subscriber: DownSubscriber,
        send: &dyn Fn(&Up),
        stop: &AtomicBool,
        traffic: &Arc<Traffic>,
    ) -> String {
        let shared = Arc::new(Shared {
            owed: Mutex::default(),
            last_heard: Mutex::new(Instant::now()),
            ticking: AtomicBool::new(false),
            ended: AtomicBool::new(false),
        });
        let (kills_tx, kills_rx) = crossbeam::channel::unbounded();
        let (ready_tx, ready_rx) = crossbeam::channel::bounded(1);
        let publisher = Publisher {
            domain: self.domain.clone(),
            open: run.open.clone(),
            shared: shared.clone(),
            kills: kills_tx,
            traffic: traffic.clone(),
        };
        let thread = std::thread::spawn(move || publisher.run(subscriber, ready_tx));
        let opened = ready_rx
            .recv()
            .unwrap_or_else(|_| Err("its thread ended".into()));
        let why = match opened.and_then(|()| self.spawn_all(run)) {
            Ok(()) => self.gather(run, &shared, &kills_rx, send, stop),
            Err(why) => {
                let why = format!("could not start its robots: {why}");
                send(&Up::Fault(why.clone()));
                why
            }
        };
        shared.ended.store(true, Ordering::Relaxed);
        let _ = thread.join();
        self.supervisor.terminate_all(Duration::from_millis(500));
        let domain = self.domain.clone();
        drop(self);
        if let Err(e) = domain.remove() {
            return format!("{why}; removing its domain: {e}");
        }
        why
    }

    /// Gathers the robots' commands into one message per tick, forwards
    /// readiness and deaths, until the run ends.
    fn gather(
        &mut self,
        run: &Accepted,
        shared: &Shared,
        kills: &Receiver<u32>,
        send: &dyn Fn(&Up),
        stop: &AtomicBool,
    ) -> String {
        let ids = &run.open.robots;
        let mut batch = CommandBatch::default();
        loop {
            if stop.load(Ordering::Relaxed) {
                return "the host is stopping".into();
            }
            if shared.ended.load(Ordering::Relaxed) {
                return "home ended it".into();
            }
            let silent = shared.last_heard.lock().expect("not poisoned").elapsed();
            let lease = match shared.ticking.load(Ordering::Relaxed) {
                true => LEASE,
                false => STARTUP_LEASE,
            };
            if silent > lease {
                return format!("nothing heard from home for {:.1} s", silent.as_secs_f64());
            }
            let timeout = if batch.commands.is_empty() {
                HEARTBEAT / 2
            } else {
                BATCH_GAP
            };
            let mut ready = Vec::new();
            let mut answered = BTreeSet::new();
            let waited = wait_any(&[&self.ready, &self.command_ready], timeout, |l, a| {
                let id = a.id.as_value() as u32;
                match l {
                    0 => ready.push(id),
                    _ => {
                        answered.insert(id);
                    }
                }
            });
            let quiet = waited.map_or(true, |w| w.notifications == 0);
            if !ready.is_empty() {
                send(&Up::Ready(ready));
            }
            for (index, subscriber) in self.commands.iter().enumerate() {
                if !(answered.contains(&ids[index]) || quiet) {
                    continue;
                }
                // A robot's message came before its command.
                if let Some(radio) = self.radios.get(index) {
                    while let Ok(Some(sample)) = radio.receive() {
                        batch.messages.push(RobotMessage {
                            id: ids[index],
                            header: wire::bytes_of(sample.user_header()),
                            payload: sample.payload().to_vec(),
                        });
                    }
                }
                while let Ok(Some(sample)) = subscriber.receive() {
                    batch
                        .commands
                        .push((ids[index], wire::bytes_of(sample.payload())));
                    shared
                        .owed
                        .lock()
                        .expect("not poisoned")
                        .remove(&ids[index]);
                }
            }
            // After the commands: a robot's values came before its command,
            // so every command taken has its values in by now.
            while let Ok(Some(sample)) = self.values.receive() {
                batch.values.push(RobotValues {
                    header: wire::bytes_of(sample.user_header()),
                    values: wire::bytes_of_slice(sample.payload()),
                });
            }
            let all_in = shared.owed.lock().expect("not poisoned").is_empty();
            if !batch.commands.is_empty() && (all_in || quiet) {
                send(&Up::Commands(std::mem::take(&mut batch)));
            }
            for id in kills.try_iter() {
                self.supervisor.kill(Role::Robot(id));
            }
            for death in self.supervisor.poll() {
                let Role::Robot(id) = death.role else {
                    continue;
                };
                shared.owed.lock().expect("not poisoned").remove(&id);
                send(&Up::Ended {
                    id,
                    status: describe(death.status),
                    killed: death.was_killed(),
                    output: self.supervisor.output_tail(death.role, OUTPUT_GRACE),
                });
            }
        }
    }
}

/// The thread that publishes what home sends into the host's domain.
struct Publisher {
    domain: Domain,
    open: Open,
    shared: Arc<Shared>,
    kills: Sender<u32>,
    traffic: Arc<Traffic>,
}

struct PublisherPorts {
    configs: ConfigPublisher,
    detections: Vec<DetectionPublisher>,
    /// Per robot, its inbox (a run with a radio).
    inboxes: Vec<InboxPublisher>,
    wakes: Vec<Notifier<Ipc>>,
    _services: Services,
}

impl Publisher {
    fn run(self, subscriber: DownSubscriber, ready: Sender<Result<(), String>>) {
        let ports = match self.open_ports() {
            Ok(ports) => ports,
            Err(e) => {
                let _ = ready.send(Err(e.to_string()));
                return;
            }
        };
        let _ = ready.send(Ok(()));
        while !self.shared.ended.load(Ordering::Relaxed) {
            let Ok(Some(sample)) = subscriber.recv_timeout(HEARTBEAT / 2) else {
                continue;
            };
            *self.shared.last_heard.lock().expect("not poisoned") = Instant::now();
            let bytes = sample.payload().to_bytes();
            let message = wire::decode::<Down>(&bytes);
            if let Ok(Down::Detections(_)) = &message {
                self.shared.ticking.store(true, Ordering::Relaxed);
                let t = &self.traffic;
                Traffic::count(&t.detections, &t.detection_bytes, bytes.len());
            }
            match message {
                Ok(Down::Config { header, setups }) => {
                    self.publish_config(&ports, &header, &setups)
                }
                Ok(Down::Detections(batch)) => {
                    for d in batch {
                        if let Some(inbox) = &d.inbox {
                            self.publish_inbox(&ports, d.id, inbox);
                        }
                        self.publish_detections(&ports, d.id, &d.header, &d.detections);
                    }
                }
                Ok(Down::Kill(id)) => {
                    let _ = self.kills.send(id);
                }
                Ok(Down::End) | Err(_) => {
                    self.shared.ended.store(true, Ordering::Relaxed);
                }
                Ok(Down::Start | Down::Heartbeat) => {}
            }
        }
    }

    fn open_ports(&self) -> Result<PublisherPorts, ServiceError> {
        let services = Services::new("host-in", &self.domain.iceoryx_config(), self.open.n)?;
        let mut detections = Vec::new();
        let mut wakes = Vec::new();
        for &id in &self.open.robots {
            detections.push(services.detections_publisher(id)?);
            wakes.push(services.detections_ready_notifier(id)?);
        }
        // The host checked the radio's JSON when it took the request.
        let max_bytes = self
            .open
            .radio
            .as_deref()
            .and_then(|text| swarm_protocol::radio_env::parse_radio(text).ok())
            .map(|keys| keys.max_bytes);
        let inboxes = match max_bytes {
            Some(max_bytes) => self
                .open
                .robots
                .iter()
                .map(|&id| services.inbox_publisher(id, max_bytes))
                .collect::<Result<_, _>>()?,
            None => Vec::new(),
        };
        Ok(PublisherPorts {
            configs: services.config_publisher()?,
            detections,
            inboxes,
            wakes,
            _services: services,
        })
    }

    fn publish_config(&self, ports: &PublisherPorts, header: &[u8], setups: &[u8]) {
        let (Some(header), Some(setups)) = (
            wire::value_of::<RunConfig>(header),
            wire::slice_of::<RobotSetup>(setups),
        ) else {
            return;
        };
        if let Ok(sample) = ports.configs.loan_slice_uninit(setups.len()) {
            let mut sample = sample.write_from_slice(&setups);
            *sample.user_header_mut() = header;
            let _ = sample.send();
        }
    }

    /// A robot's inbox, as the radar published it at home.
    fn publish_inbox(&self, ports: &PublisherPorts, id: u32, inbox: &RobotInbox) {
        let (Some(index), Some(header)) = (
            self.open.robots.iter().position(|&r| r == id),
            wire::value_of::<InboxHeader>(&inbox.header),
        ) else {
            return;
        };
        if let Some(publisher) = ports.inboxes.get(index) {
            let _ = swarm_protocol::services::send_bytes(publisher, header, &inbox.records);
        }
    }

    fn publish_detections(&self, ports: &PublisherPorts, id: u32, header: &[u8], list: &[u8]) {
        let (Some(index), Some(header), Some(list)) = (
            self.open.robots.iter().position(|&r| r == id),
            wire::value_of::<DetectionHeader>(header),
            wire::slice_of::<Detection>(list),
        ) else {
            return;
        };
        if header.control == SenseControl::Sense as u32 {
            self.shared.owed.lock().expect("not poisoned").insert(id);
        }
        if let Ok(sample) = ports.detections[index].loan_slice_uninit(list.len()) {
            let mut sample = sample.write_from_slice(&list);
            *sample.user_header_mut() = header;
            let _ = sample.send();
            let _ = ports.wakes[index].notify();
        }
    }
}
