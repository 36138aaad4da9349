//! The services of a run: one spec per service (name, kind, sizes), and the
//! ports every process opens from those specs.
//!
//! iceoryx2 fixes a service's limits when it is created, and its defaults
//! (20 nodes, 8 subscribers, 2 publishers, 16 notifiers per service) are far
//! below a swarm's. [`Service::spec`] sizes each service for the run's N in
//! one place; the orchestrator creates them all from those specs
//! ([`Services::create_all`]) and every process opens them through the same
//! specs, so whoever opens a service asks for exactly what it was created
//! with. Every service carries the protocol version as an attribute that
//! every opener requires.
//!
//! Per robot, the command and detection services have exactly one publisher:
//! a robot can write only its own command and read only its own detections,
//! and no robot process opens the world's frame service.

use std::error::Error;

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::service::Service as ServiceType;
use iceoryx2::service::attribute::{AttributeKey, AttributeValue};
use iceoryx2::service::builder::publish_subscribe as publish_subscribe_builder;
use iceoryx2::service::port_factory::{event, publish_subscribe};

use crate::agent_to_orchestrator::MAX_VALUES_PER_TICK;
use crate::{
    AgentValue, AgentValuesHeader, BodyState, Command, DeathNotice, Detection, DetectionHeader,
    FailureSpec, ForwardedCommand, FrameHeader, InboxHeader, PROTOCOL_VERSION, RadioHeader,
    RadioTally, RadioTallyHeader, RobotId, RobotSetup, RunConfig, RunTag, Steer, Steered,
    TickHeader,
};

/// The service type of every port: inter-process, shared memory.
pub type Ipc = ipc::Service;

pub type FramePublisher<S = Ipc> = Publisher<S, [BodyState], FrameHeader>;
pub type FrameSubscriber<S = Ipc> = Subscriber<S, [BodyState], FrameHeader>;
pub type CommandsPublisher<S = Ipc> = Publisher<S, [ForwardedCommand], TickHeader>;
pub type CommandsSubscriber<S = Ipc> = Subscriber<S, [ForwardedCommand], TickHeader>;
pub type DetectionPublisher<S = Ipc> = Publisher<S, [Detection], DetectionHeader>;
pub type DetectionSubscriber<S = Ipc> = Subscriber<S, [Detection], DetectionHeader>;
/// A robot's detections service itself: who is still subscribed to it.
pub type DetectionService<S = Ipc> =
    publish_subscribe::PortFactory<S, [Detection], DetectionHeader>;
pub type CommandPublisher<S = Ipc> = Publisher<S, Command, ()>;
pub type CommandSubscriber<S = Ipc> = Subscriber<S, Command, ()>;
pub type ConfigPublisher<S = Ipc> = Publisher<S, [RobotSetup], RunConfig>;
pub type ConfigSubscriber<S = Ipc> = Subscriber<S, [RobotSetup], RunConfig>;
pub type FailuresPublisher<S = Ipc> = Publisher<S, [FailureSpec], RunTag>;
pub type FailuresSubscriber<S = Ipc> = Subscriber<S, [FailureSpec], RunTag>;
pub type DeathsPublisher<S = Ipc> = Publisher<S, DeathNotice, ()>;
pub type DeathsSubscriber<S = Ipc> = Subscriber<S, DeathNotice, ()>;
pub type SteerPublisher<S = Ipc> = Publisher<S, Steer, ()>;
pub type SteerSubscriber<S = Ipc> = Subscriber<S, Steer, ()>;
pub type SteeredPublisher<S = Ipc> = Publisher<S, Steered, ()>;
pub type SteeredSubscriber<S = Ipc> = Subscriber<S, Steered, ()>;
pub type AgentValuesPublisher<S = Ipc> = Publisher<S, [AgentValue], AgentValuesHeader>;
pub type AgentValuesSubscriber<S = Ipc> = Subscriber<S, [AgentValue], AgentValuesHeader>;
pub type RadioPublisher<S = Ipc> = Publisher<S, [u8], RadioHeader>;
pub type RadioSubscriber<S = Ipc> = Subscriber<S, [u8], RadioHeader>;
pub type InboxPublisher<S = Ipc> = Publisher<S, [u8], InboxHeader>;
pub type InboxSubscriber<S = Ipc> = Subscriber<S, [u8], InboxHeader>;
pub type TalliesPublisher<S = Ipc> = Publisher<S, [RadioTally], RadioTallyHeader>;
pub type TalliesSubscriber<S = Ipc> = Subscriber<S, [RadioTally], RadioTallyHeader>;

/// Steering requests (and answers) that may wait unread: far more than a
/// person or a script sends between two ticks.
pub const STEER_BUFFER: usize = 256;

/// Most scheduled failures a run may have.
pub const MAX_FAILURES: usize = 1024;

/// Event ids on the `run/control` service (orchestrator → world).
pub mod control {
    pub const START: usize = 1;
    pub const SHUTDOWN: usize = 2;
    /// A steering request waits on `run/steer`.
    pub const STEER: usize = 3;
}

/// Frames the orchestrator may lag behind the world before the world waits
/// for it (it drains them every few milliseconds).
pub const FRAME_BUFFER: usize = 512;

/// Agent-values samples of one robot that may wait for the orchestrator.
/// A robot's values of tick k come before its command of tick k, hence
/// before frame k + 1, and the world cannot run more than
/// [`FRAME_BUFFER`] frames ahead of the orchestrator, which drains the
/// values with every frame: a robot that sends one sample a tick never
/// finds the buffer full. One that sends more waits (the publisher's
/// backpressure), and loses nothing.
pub const AGENT_VALUES_BUFFER: usize = FRAME_BUFFER + 2;

/// Radio tallies that may wait for the orchestrator: the radar publishes a
/// tick's before the world steps, and the world cannot run more than
/// [`FRAME_BUFFER`] frames ahead of the orchestrator, which drains them
/// with every frame; never overflowing, so no tally is lost.
pub const TALLIES_BUFFER: usize = FRAME_BUFFER + 2;

/// The bytes an inbox sample of a run of `robots` robots whose messages
/// hold at most `max_bytes` may need: a message from each of the N − 1
/// others, the most a tick can bring (one message a robot goes in flight
/// a tick).
pub fn inbox_bytes(robots: u32, max_bytes: usize) -> usize {
    (robots.saturating_sub(1).max(1) as usize) * crate::inbox::record_bytes(max_bytes)
}

/// The largest inbox sample given its full size from the start. A fixed
/// size keeps the radar's publisher off iceoryx2's resizable segments,
/// which cost every sample (an N = 100 tick 2.5 times the radio-less one
/// with them, 1.7 without: BENCHMARKS.md "The radio"); beyond it the
/// segments are made as the traffic needs (doubling from this size), since
/// N samples of N − 1 messages each (170 MB at N = 1,000) would be mapped
/// and touched whether heard or not.
pub const INBOX_FIXED_BYTES: usize = 64 * 1024;

/// The name of the attribute that carries [`PROTOCOL_VERSION`].
pub const VERSION_ATTRIBUTE: &str = "swarm-protocol";

type Source = Box<dyn Error + Send + Sync>;

#[derive(Debug, thiserror::Error)]
pub enum ServiceError {
    #[error("cannot create the iceoryx2 node {name:?}: {source}")]
    Node {
        name: String,
        #[source]
        source: Source,
    },
    #[error("cannot open service {service:?}: {source}")]
    Open {
        service: String,
        #[source]
        source: Source,
    },
    #[error("cannot create a port on service {service:?}: {source}")]
    Port {
        service: String,
        #[source]
        source: Source,
    },
}

/// Every service of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Service {
    /// world → radar, orchestrator: the true state of every robot.
    Frame,
    /// world → radar: a frame is out.
    FrameReady,
    /// radar → world: the tick's commands, gathered.
    Commands,
    /// radar → world: the gathered commands are out.
    CommandsReady,
    /// every robot → radar: my command is in (event id = robot id); the
    /// orchestrator → radar: look at `run/deaths` ([`deaths_event_id`]).
    CommandReady,
    /// every child → orchestrator: I am ready (robot id, or
    /// [`world_ready_id`], [`radar_ready_id`]).
    Ready,
    /// orchestrator → world: start a run, or shut down ([`control`]).
    Control,
    /// orchestrator → everyone: the next run's settings.
    Config,
    /// orchestrator → world: the run's kill schedule.
    Failures,
    /// orchestrator → radar: a robot's process died.
    Deaths,
    /// orchestrator → world: steer the running run.
    Steer,
    /// world → orchestrator: what became of a steering request.
    Steered,
    /// every robot that logs → orchestrator: its own values of a tick.
    AgentValues,
    /// robot i → radar: its command.
    Command(RobotId),
    /// radar → robot i: its detections (also its tick signal).
    Detections(RobotId),
    /// radar → robot i: detections are out.
    DetectionsReady(RobotId),
    /// radar → orchestrator: what the radio did at a tick (`[radio]` only).
    RadioTallies,
    /// robot i → radar: its radio message of a tick (`[radio]` only).
    Radio(RobotId),
    /// radar → robot i: the messages it heard (`[radio]` only).
    Inbox(RobotId),
}

/// How one service is sized.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spec {
    PubSub(PubSubSpec),
    Event(EventSpec),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PubSubSpec {
    pub publishers: usize,
    pub subscribers: usize,
    pub nodes: usize,
    /// The largest buffer a subscriber may ask for (samples).
    pub max_buffer: usize,
    /// The buffer a subscriber gets unless it asks for another.
    pub buffer: usize,
    /// Elements of a slice payload a publisher can loan at most (1 for a
    /// single payload).
    pub max_slice_len: usize,
    /// A full subscriber buffer overwrites its oldest sample (else the
    /// publisher waits for the subscriber).
    pub safe_overflow: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EventSpec {
    pub notifiers: usize,
    pub listeners: usize,
    pub nodes: usize,
    pub max_event_id: usize,
}

/// What a publish-subscribe service carries: iceoryx2's type names of its
/// payload (of one element, for a slice) and of its user header.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Carries {
    pub payload: &'static str,
    /// The payload is a slice of `payload`.
    pub slice: bool,
    pub user_header: &'static str,
}

impl Carries {
    fn slice<T: ZeroCopySend, H: ZeroCopySend>() -> Self {
        Self {
            slice: true,
            ..Self::single::<T, H>()
        }
    }

    fn single<T: ZeroCopySend, H: ZeroCopySend>() -> Self {
        // SAFETY: type_name only returns a static string.
        unsafe {
            Self {
                payload: <T as ZeroCopySend>::type_name(),
                slice: false,
                user_header: <H as ZeroCopySend>::type_name(),
            }
        }
    }
}

/// Samples a new subscriber is given from before it connected: none (a
/// process that needs a sample opens its subscriber before it says it is
/// ready).
pub const HISTORY: usize = 0;

/// iceoryx2's signal handling on every node of a run: off (see
/// [`Services::new`]).
pub const SIGNAL_HANDLING: SignalHandlingMode = SignalHandlingMode::Disabled;

/// Event id on `robots/command-ready` with which the orchestrator tells the
/// radar to look at `run/deaths`.
pub fn deaths_event_id(robots: u32) -> usize {
    robots as usize + 1
}

/// Event ids on the `run/ready` service: robot ids are 1..=N, then these.
pub fn world_ready_id(robots: u32) -> usize {
    robots as usize + 1
}
pub fn radar_ready_id(robots: u32) -> usize {
    robots as usize + 2
}

const fn event(notifiers: usize, listeners: usize, max_event_id: usize) -> Spec {
    Spec::Event(EventSpec {
        notifiers,
        listeners,
        nodes: notifiers + listeners + 1,
        max_event_id,
    })
}

impl Service {
    /// Every service of a run of `robots` robots.
    pub fn all(robots: u32) -> impl Iterator<Item = Service> {
        [
            Self::Frame,
            Self::FrameReady,
            Self::Commands,
            Self::CommandsReady,
            Self::CommandReady,
            Self::Ready,
            Self::Control,
            Self::Config,
            Self::Failures,
            Self::Deaths,
            Self::Steer,
            Self::Steered,
            Self::AgentValues,
        ]
        .into_iter()
        .chain((1..=robots).flat_map(|id| {
            [
                Self::Command(id),
                Self::Detections(id),
                Self::DetectionsReady(id),
            ]
        }))
    }

    /// The services a run with `[radio]` has besides [`Service::all`]'s.
    pub fn radio(robots: u32) -> impl Iterator<Item = Service> {
        std::iter::once(Self::RadioTallies)
            .chain((1..=robots).flat_map(|id| [Self::Radio(id), Self::Inbox(id)]))
    }

    /// The service's name; a per-robot service's has `{id}` where the
    /// robot's id goes.
    pub fn name_template(self) -> &'static str {
        match self {
            Self::Frame => "swarm/world/frame",
            Self::FrameReady => "swarm/world/frame-ready",
            Self::Commands => "swarm/radar/commands",
            Self::CommandsReady => "swarm/radar/commands-ready",
            Self::CommandReady => "swarm/robots/command-ready",
            Self::Ready => "swarm/run/ready",
            Self::Control => "swarm/run/control",
            Self::Config => "swarm/run/config",
            Self::Failures => "swarm/run/failures",
            Self::Deaths => "swarm/run/deaths",
            Self::Steer => "swarm/run/steer",
            Self::Steered => "swarm/run/steered",
            Self::AgentValues => "swarm/agents/values",
            Self::Command(_) => "swarm/robot/{id}/command",
            Self::Detections(_) => "swarm/robot/{id}/detections",
            Self::DetectionsReady(_) => "swarm/robot/{id}/detections-ready",
            Self::RadioTallies => "swarm/radar/radio",
            Self::Radio(_) => "swarm/robot/{id}/radio",
            Self::Inbox(_) => "swarm/robot/{id}/inbox",
        }
    }

    /// The robot a per-robot service is for.
    pub fn robot(self) -> Option<RobotId> {
        match self {
            Self::Command(id)
            | Self::Detections(id)
            | Self::DetectionsReady(id)
            | Self::Radio(id)
            | Self::Inbox(id) => Some(id),
            _ => None,
        }
    }

    pub fn name(self) -> String {
        let template = self.name_template();
        match self.robot() {
            Some(id) => template.replace("{id}", &id.to_string()),
            None => template.to_string(),
        }
    }

    /// The payload and user header a publish-subscribe service carries, as
    /// iceoryx2 names them (`None` for an event service).
    pub fn carries(self) -> Option<Carries> {
        match self {
            Self::Frame => Some(Carries::slice::<BodyState, FrameHeader>()),
            Self::Commands => Some(Carries::slice::<ForwardedCommand, TickHeader>()),
            Self::Config => Some(Carries::slice::<RobotSetup, RunConfig>()),
            Self::Failures => Some(Carries::slice::<FailureSpec, RunTag>()),
            Self::Deaths => Some(Carries::single::<DeathNotice, ()>()),
            Self::Steer => Some(Carries::single::<Steer, ()>()),
            Self::Steered => Some(Carries::single::<Steered, ()>()),
            Self::AgentValues => Some(Carries::slice::<AgentValue, AgentValuesHeader>()),
            Self::Command(_) => Some(Carries::single::<Command, ()>()),
            Self::Detections(_) => Some(Carries::slice::<Detection, DetectionHeader>()),
            Self::RadioTallies => Some(Carries::slice::<RadioTally, RadioTallyHeader>()),
            Self::Radio(_) => Some(Carries::slice::<u8, RadioHeader>()),
            Self::Inbox(_) => Some(Carries::slice::<u8, InboxHeader>()),
            Self::FrameReady
            | Self::CommandsReady
            | Self::CommandReady
            | Self::Ready
            | Self::Control
            | Self::DetectionsReady(_) => None,
        }
    }

    /// The service's limits in a run of `robots` robots.
    pub fn spec(self, robots: u32) -> Spec {
        let n = robots as usize;
        let pubsub = |subscribers: usize, max_buffer, buffer, max_slice_len, safe_overflow| {
            Spec::PubSub(PubSubSpec {
                publishers: 1,
                subscribers,
                nodes: subscribers + 2,
                max_buffer,
                buffer,
                max_slice_len,
                safe_overflow,
            })
        };
        match self {
            // The world waits for a slow subscriber instead of dropping
            // frames: the orchestrator records every tick.
            Self::Frame => pubsub(4, FRAME_BUFFER, 2, n, false),
            Self::Commands => pubsub(2, 2, 2, n, true),
            // One setup per robot.
            Self::Config => pubsub(n + 2, 2, 2, n.max(1), true),
            Self::Failures => pubsub(2, 2, 2, MAX_FAILURES, true),
            Self::Deaths => pubsub(2, n.max(1), n.max(1), 1, true),
            Self::Steer | Self::Steered => pubsub(1, STEER_BUFFER, STEER_BUFFER, 1, true),
            // Every robot may publish (each opens its publisher at its first
            // value; a robot on another host through its bridge, which
            // takes the place of that robot's own), the orchestrator reads.
            // Never overflowing: a value is never lost.
            Self::AgentValues => Spec::PubSub(PubSubSpec {
                publishers: n.max(1),
                subscribers: 1,
                nodes: n + 2,
                max_buffer: AGENT_VALUES_BUFFER,
                buffer: AGENT_VALUES_BUFFER,
                max_slice_len: MAX_VALUES_PER_TICK,
                safe_overflow: false,
            }),
            // A robot that floods overwrites its own older commands and
            // nobody else's: the newest few are kept, never blocking it.
            Self::Command(_) => pubsub(2, 4, 4, 1, true),
            // Sized for the worst case of N − 1 detections; a slice, so a
            // sample carries only the detections there are.
            Self::Detections(_) => pubsub(1, 2, 2, n.saturating_sub(1).max(1), true),
            Self::RadioTallies => Spec::PubSub(PubSubSpec {
                publishers: 1,
                subscribers: 1,
                nodes: 3,
                max_buffer: TALLIES_BUFFER,
                buffer: TALLIES_BUFFER,
                max_slice_len: n.max(1),
                safe_overflow: false,
            }),
            // Like a command: a robot that floods overwrites its own older
            // messages and nobody else's. Sized for the largest limit a
            // scenario may set; the medium refuses what is over the run's.
            Self::Radio(_) => pubsub(2, 4, 4, swarm_model::radio::MAX_MAX_BYTES, true),
            // A robot that never reads its inbox keeps the newest two:
            // bounded, and the radar never waits for it.
            Self::Inbox(_) => pubsub(
                1,
                2,
                2,
                inbox_bytes(robots, swarm_model::radio::DEFAULT_MAX_BYTES),
                true,
            ),
            Self::FrameReady | Self::CommandsReady | Self::DetectionsReady(_) => event(1, 1, 1),
            Self::CommandReady => event(n + 1, 1, deaths_event_id(robots)),
            Self::Ready => event(n + 2, 1, radar_ready_id(robots)),
            Self::Control => event(1, 1, control::STEER),
        }
    }

    fn pubsub_spec(self, robots: u32) -> PubSubSpec {
        match self.spec(robots) {
            Spec::PubSub(spec) => spec,
            Spec::Event(_) => unreachable!("{} is an event service", self.name()),
        }
    }

    fn event_spec(self, robots: u32) -> EventSpec {
        match self.spec(robots) {
            Spec::Event(spec) => spec,
            Spec::PubSub(_) => unreachable!("{} is a publish-subscribe service", self.name()),
        }
    }
}

fn version_attribute() -> AttributeVerifier {
    let key = AttributeKey::new(VERSION_ATTRIBUTE.as_bytes()).expect("valid key");
    let value = AttributeValue::new(PROTOCOL_VERSION.to_string().as_bytes()).expect("valid value");
    AttributeVerifier::new()
        .require(&key, &value)
        .expect("one attribute fits")
}

type PubSub<S, P, H> = publish_subscribe::PortFactory<S, P, H>;

/// Every service of a run, held open (see [`Services::create_all`]).
pub struct AllServices<S: ServiceType = Ipc> {
    _pubsub: Vec<Box<dyn std::any::Any>>,
    _events: Vec<event::PortFactory<S>>,
}

/// Opens a run's services for one process. Every process constructs it
/// with the same robot count, so every service is sized identically
/// whoever creates it.
pub struct Services<S: ServiceType = Ipc> {
    node: Node<S>,
    robots: u32,
}

impl Services<Ipc> {
    /// Creates this process's node in `config`'s domain, over shared
    /// memory (every process of a run talks to its own machine's domain;
    /// another host is reached through a bridge, not another service type).
    pub fn new(node_name: &str, config: &Config, robots: u32) -> Result<Self, ServiceError> {
        Self::with_service_type(node_name, config, robots)
    }
}

/// Written once for every iceoryx2 service type, as iceoryx2's own ports
/// are: `Services::<local::Service>` opens the same run in one process.
impl<S: ServiceType + 'static> Services<S> {
    /// Creates this process's node in `config`'s domain. iceoryx2's own
    /// signal handling is off: a SIGTERM from the orchestrator ends the
    /// process at once, and the orchestrator removes the whole domain.
    pub fn with_service_type(
        node_name: &str,
        config: &Config,
        robots: u32,
    ) -> Result<Self, ServiceError> {
        let node_err = |source: Source| ServiceError::Node {
            name: node_name.to_string(),
            source,
        };
        let name = NodeName::new(node_name).map_err(|e| node_err(Box::new(e)))?;
        let node = NodeBuilder::new()
            .name(&name)
            .config(config)
            .signal_handling_mode(SIGNAL_HANDLING)
            .create::<S>()
            .map_err(|e| node_err(Box::new(e)))?;
        Ok(Self { node, robots })
    }

    pub fn node(&self) -> &Node<S> {
        &self.node
    }

    pub fn robots(&self) -> u32 {
        self.robots
    }

    fn service_name(service: Service) -> Result<ServiceName, ServiceError> {
        ServiceName::new(&service.name()).map_err(|e| open_err(service, e))
    }

    fn event(&self, service: Service) -> Result<event::PortFactory<S>, ServiceError> {
        let spec = service.event_spec(self.robots);
        self.node
            .service_builder(&Self::service_name(service)?)
            .event()
            .max_notifiers(spec.notifiers)
            .max_listeners(spec.listeners)
            .max_nodes(spec.nodes)
            .event_id_max_value(spec.max_event_id)
            .disable_notifier_created_event()
            .disable_notifier_dropped_event()
            .disable_notifier_dead_event()
            .open_or_create_with_attributes(&version_attribute())
            .map_err(|e| open_err(service, e))
    }

    fn notifier(&self, service: Service) -> Result<Notifier<S>, ServiceError> {
        self.event(service)?
            .notifier_builder()
            .create()
            .map_err(|e| port_err(service, e))
    }

    fn listener(&self, service: Service) -> Result<Listener<S>, ServiceError> {
        self.event(service)?
            .listener_builder()
            .create()
            .map_err(|e| port_err(service, e))
    }

    /// A builder with the service's limits from its spec.
    fn sized<P, H>(
        &self,
        service: Service,
    ) -> Result<publish_subscribe_builder::Builder<P, H, S>, ServiceError>
    where
        P: std::fmt::Debug + IceoryxSend + ?Sized,
        H: std::fmt::Debug + ZeroCopySend,
    {
        let spec = service.pubsub_spec(self.robots);
        Ok(self
            .node
            .service_builder(&Self::service_name(service)?)
            .publish_subscribe::<P>()
            .user_header::<H>()
            .max_publishers(spec.publishers)
            .max_subscribers(spec.subscribers)
            .max_nodes(spec.nodes)
            .subscriber_max_buffer_size(spec.max_buffer)
            .history_size(HISTORY)
            .enable_safe_overflow(spec.safe_overflow))
    }

    fn pubsub<P, H>(&self, service: Service) -> Result<PubSub<S, P, H>, ServiceError>
    where
        P: std::fmt::Debug + ZeroCopySend,
        H: std::fmt::Debug + ZeroCopySend,
    {
        self.sized::<P, H>(service)?
            .open_or_create_with_attributes(&version_attribute())
            .map_err(|e| open_err(service, e))
    }

    fn pubsub_slice<T, H>(&self, service: Service) -> Result<PubSub<S, [T], H>, ServiceError>
    where
        T: std::fmt::Debug + ZeroCopySend,
        H: std::fmt::Debug + ZeroCopySend,
    {
        self.sized::<[T], H>(service)?
            .open_or_create_with_attributes(&version_attribute())
            .map_err(|e| open_err(service, e))
    }

    /// A subscriber with the spec's buffer, or `buffer` when given.
    fn subscriber<P, H>(
        &self,
        service: Service,
        buffer: Option<usize>,
    ) -> Result<Subscriber<S, P, H>, ServiceError>
    where
        P: std::fmt::Debug + ZeroCopySend,
        H: std::fmt::Debug + ZeroCopySend,
    {
        let spec = service.pubsub_spec(self.robots);
        self.pubsub::<P, H>(service)?
            .subscriber_builder()
            .buffer_size(buffer.unwrap_or(spec.buffer))
            .create()
            .map_err(|e| port_err(service, e))
    }

    fn slice_subscriber<T, H>(
        &self,
        service: Service,
        buffer: Option<usize>,
    ) -> Result<Subscriber<S, [T], H>, ServiceError>
    where
        T: std::fmt::Debug + ZeroCopySend,
        H: std::fmt::Debug + ZeroCopySend,
    {
        let spec = service.pubsub_spec(self.robots);
        self.pubsub_slice::<T, H>(service)?
            .subscriber_builder()
            .buffer_size(buffer.unwrap_or(spec.buffer))
            .create()
            .map_err(|e| port_err(service, e))
    }

    /// A publisher of slices as long as the spec allows. `backpressure`
    /// matters only where the spec has no safe overflow.
    fn slice_publisher<T, H>(
        &self,
        service: Service,
        backpressure: Option<BackpressureStrategy>,
        max_loaned: Option<usize>,
    ) -> Result<Publisher<S, [T], H>, ServiceError>
    where
        T: std::fmt::Debug + ZeroCopySend,
        H: std::fmt::Debug + ZeroCopySend,
    {
        let spec = service.pubsub_spec(self.robots);
        let factory = self.pubsub_slice::<T, H>(service)?;
        let mut builder = factory
            .publisher_builder()
            .initial_max_slice_len(spec.max_slice_len)
            .allocation_strategy(AllocationStrategy::Static);
        if let Some(strategy) = backpressure {
            builder = builder.backpressure_strategy(strategy);
        }
        if let Some(max) = max_loaned {
            builder = builder.max_loaned_samples(max);
        }
        builder.create().map_err(|e| port_err(service, e))
    }

    /// Creates every service of the run, sized for it, and keeps them open
    /// for as long as the returned value lives. The orchestrator does this
    /// before starting any process, so no service is ever half-created by
    /// a process that gets killed while creating it (others would then
    /// find it "hanging in creation").
    pub fn create_all(&self) -> Result<AllServices<S>, ServiceError> {
        let mut pubsub: Vec<Box<dyn std::any::Any>> = Vec::new();
        let mut events = Vec::new();
        for service in Service::all(self.robots) {
            match service {
                Service::Frame => pubsub.push(Box::new(
                    self.pubsub_slice::<BodyState, FrameHeader>(service)?,
                )),
                Service::Commands => pubsub.push(Box::new(
                    self.pubsub_slice::<ForwardedCommand, TickHeader>(service)?,
                )),
                Service::Config => pubsub.push(Box::new(
                    self.pubsub_slice::<RobotSetup, RunConfig>(service)?,
                )),
                Service::Failures => {
                    pubsub.push(Box::new(self.pubsub_slice::<FailureSpec, RunTag>(service)?))
                }
                Service::Deaths => pubsub.push(Box::new(self.pubsub::<DeathNotice, ()>(service)?)),
                Service::Steer => pubsub.push(Box::new(self.pubsub::<Steer, ()>(service)?)),
                Service::Steered => pubsub.push(Box::new(self.pubsub::<Steered, ()>(service)?)),
                Service::AgentValues => pubsub.push(Box::new(
                    self.pubsub_slice::<AgentValue, AgentValuesHeader>(service)?,
                )),
                Service::Command(_) => pubsub.push(Box::new(self.pubsub::<Command, ()>(service)?)),
                Service::Detections(_) => pubsub.push(Box::new(
                    self.pubsub_slice::<Detection, DetectionHeader>(service)?,
                )),
                Service::RadioTallies | Service::Radio(_) | Service::Inbox(_) => {
                    pubsub.push(self.radio_service(service)?)
                }
                Service::FrameReady
                | Service::CommandsReady
                | Service::CommandReady
                | Service::Ready
                | Service::Control
                | Service::DetectionsReady(_) => events.push(self.event(service)?),
            }
        }
        Ok(AllServices {
            _pubsub: pubsub,
            _events: events,
        })
    }

    /// Creates the radio's services ([`Service::radio`]) and keeps them
    /// open as [`Services::create_all`] does, for a run with `[radio]`.
    pub fn create_radio(&self) -> Result<AllServices<S>, ServiceError> {
        let pubsub = Service::radio(self.robots)
            .map(|service| self.radio_service(service))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(AllServices {
            _pubsub: pubsub,
            _events: Vec::new(),
        })
    }

    fn radio_service(&self, service: Service) -> Result<Box<dyn std::any::Any>, ServiceError> {
        Ok(match service {
            Service::RadioTallies => {
                Box::new(self.pubsub_slice::<RadioTally, RadioTallyHeader>(service)?)
            }
            Service::Radio(_) => Box::new(self.pubsub_slice::<u8, RadioHeader>(service)?),
            Service::Inbox(_) => Box::new(self.pubsub_slice::<u8, InboxHeader>(service)?),
            _ => unreachable!("{} is not a radio service", service.name()),
        })
    }

    // --- radio (`[radio]` only): robot → radar → robot, radar → orchestrator

    pub fn radio_publisher(&self, id: RobotId) -> Result<RadioPublisher<S>, ServiceError> {
        self.slice_publisher(Service::Radio(id), None, Some(1))
    }

    pub fn radio_subscriber(&self, id: RobotId) -> Result<RadioSubscriber<S>, ServiceError> {
        self.slice_subscriber(Service::Radio(id), None)
    }

    /// Robot `id`'s inbox publisher, its samples of [`inbox_bytes`] for
    /// the run's `max_bytes` up to [`INBOX_FIXED_BYTES`], growing beyond.
    pub fn inbox_publisher(
        &self,
        id: RobotId,
        max_bytes: usize,
    ) -> Result<InboxPublisher<S>, ServiceError> {
        let service = Service::Inbox(id);
        let (bytes, strategy) = match inbox_bytes(self.robots, max_bytes) {
            fits if fits <= INBOX_FIXED_BYTES => (fits, AllocationStrategy::Static),
            _ => (INBOX_FIXED_BYTES, AllocationStrategy::PowerOfTwo),
        };
        self.pubsub_slice::<u8, InboxHeader>(service)?
            .publisher_builder()
            .initial_max_slice_len(bytes)
            .allocation_strategy(strategy)
            .max_loaned_samples(1)
            .create()
            .map_err(|e| port_err(service, e))
    }

    pub fn inbox_subscriber(&self, id: RobotId) -> Result<InboxSubscriber<S>, ServiceError> {
        self.slice_subscriber(Service::Inbox(id), None)
    }

    /// The radar's tally publisher: it waits for a slow orchestrator
    /// rather than lose a tally (the world waits for it as long).
    pub fn tallies_publisher(&self) -> Result<TalliesPublisher<S>, ServiceError> {
        self.slice_publisher(
            Service::RadioTallies,
            Some(BackpressureStrategy::RetryUntilDelivered),
            None,
        )
    }

    pub fn tallies_subscriber(&self) -> Result<TalliesSubscriber<S>, ServiceError> {
        self.slice_subscriber(Service::RadioTallies, None)
    }

    // --- world frame: world → radar, orchestrator -------------------------

    /// The world's frame publisher. It waits for a slow subscriber instead
    /// of dropping frames: the orchestrator records every tick.
    pub fn frame_publisher(&self) -> Result<FramePublisher<S>, ServiceError> {
        self.slice_publisher(
            Service::Frame,
            Some(BackpressureStrategy::RetryUntilDelivered),
            None,
        )
    }

    pub fn frame_subscriber(&self, buffer: usize) -> Result<FrameSubscriber<S>, ServiceError> {
        self.slice_subscriber(Service::Frame, Some(buffer))
    }

    pub fn frame_ready_notifier(&self) -> Result<Notifier<S>, ServiceError> {
        self.notifier(Service::FrameReady)
    }

    pub fn frame_ready_listener(&self) -> Result<Listener<S>, ServiceError> {
        self.listener(Service::FrameReady)
    }

    // --- gathered commands: radar → world ---------------------------------

    pub fn commands_publisher(&self) -> Result<CommandsPublisher<S>, ServiceError> {
        self.slice_publisher(Service::Commands, None, None)
    }

    pub fn commands_subscriber(&self) -> Result<CommandsSubscriber<S>, ServiceError> {
        self.slice_subscriber(Service::Commands, None)
    }

    pub fn commands_ready_notifier(&self) -> Result<Notifier<S>, ServiceError> {
        self.notifier(Service::CommandsReady)
    }

    pub fn commands_ready_listener(&self) -> Result<Listener<S>, ServiceError> {
        self.listener(Service::CommandsReady)
    }

    // --- per robot: command (robot → radar) -------------------------------

    pub fn command_publisher(&self, id: RobotId) -> Result<CommandPublisher<S>, ServiceError> {
        let service = Service::Command(id);
        self.pubsub::<Command, ()>(service)?
            .publisher_builder()
            .max_loaned_samples(1)
            .create()
            .map_err(|e| port_err(service, e))
    }

    pub fn command_subscriber(&self, id: RobotId) -> Result<CommandSubscriber<S>, ServiceError> {
        self.subscriber(Service::Command(id), None)
    }

    /// Robots → radar: "my command is in", event id = robot id. One listener
    /// for all robots, so the radar never scans N subscribers to find who
    /// answered. The orchestrator notifies it too, with
    /// [`deaths_event_id`], when a robot's process died.
    pub fn command_ready_notifier(&self) -> Result<Notifier<S>, ServiceError> {
        self.notifier(Service::CommandReady)
    }

    pub fn command_ready_listener(&self) -> Result<Listener<S>, ServiceError> {
        self.listener(Service::CommandReady)
    }

    // --- per robot: detections (radar → robot) ----------------------------

    pub fn detections_publisher(&self, id: RobotId) -> Result<DetectionPublisher<S>, ServiceError> {
        self.slice_publisher(Service::Detections(id), None, Some(1))
    }

    pub fn detections_subscriber(
        &self,
        id: RobotId,
    ) -> Result<DetectionSubscriber<S>, ServiceError> {
        self.slice_subscriber(Service::Detections(id), None)
    }

    /// Robot `id`'s detections service, to count its subscribers: the
    /// radar waits at shutdown until its robots have left.
    pub fn detections_service(&self, id: RobotId) -> Result<DetectionService<S>, ServiceError> {
        self.pubsub_slice(Service::Detections(id))
    }

    pub fn detections_ready_notifier(&self, id: RobotId) -> Result<Notifier<S>, ServiceError> {
        self.notifier(Service::DetectionsReady(id))
    }

    pub fn detections_ready_listener(&self, id: RobotId) -> Result<Listener<S>, ServiceError> {
        self.listener(Service::DetectionsReady(id))
    }

    // --- run config: orchestrator → everyone -----------------------------

    pub fn config_publisher(&self) -> Result<ConfigPublisher<S>, ServiceError> {
        self.slice_publisher(Service::Config, None, None)
    }

    pub fn config_subscriber(&self) -> Result<ConfigSubscriber<S>, ServiceError> {
        self.slice_subscriber(Service::Config, None)
    }

    // --- failures: orchestrator → world; deaths: orchestrator → radar ------

    pub fn failures_publisher(&self) -> Result<FailuresPublisher<S>, ServiceError> {
        self.slice_publisher(Service::Failures, None, None)
    }

    pub fn failures_subscriber(&self) -> Result<FailuresSubscriber<S>, ServiceError> {
        self.slice_subscriber(Service::Failures, None)
    }

    pub fn deaths_publisher(&self) -> Result<DeathsPublisher<S>, ServiceError> {
        self.single_publisher::<DeathNotice>(Service::Deaths)
    }

    /// The publisher of a service that carries one `T` with no header.
    fn single_publisher<T: std::fmt::Debug + ZeroCopySend + 'static>(
        &self,
        service: Service,
    ) -> Result<Publisher<S, T, ()>, ServiceError> {
        self.pubsub::<T, ()>(service)?
            .publisher_builder()
            .create()
            .map_err(|e| port_err(service, e))
    }

    pub fn deaths_subscriber(&self) -> Result<DeathsSubscriber<S>, ServiceError> {
        self.subscriber(Service::Deaths, None)
    }

    // --- steering: orchestrator → world → orchestrator --------------------

    pub fn steer_publisher(&self) -> Result<SteerPublisher<S>, ServiceError> {
        self.single_publisher::<Steer>(Service::Steer)
    }

    pub fn steer_subscriber(&self) -> Result<SteerSubscriber<S>, ServiceError> {
        self.subscriber(Service::Steer, None)
    }

    pub fn steered_publisher(&self) -> Result<SteeredPublisher<S>, ServiceError> {
        self.single_publisher::<Steered>(Service::Steered)
    }

    pub fn steered_subscriber(&self) -> Result<SteeredSubscriber<S>, ServiceError> {
        self.subscriber(Service::Steered, None)
    }

    // --- agent values: robots → orchestrator ------------------------------

    /// A robot's publisher of its own values: it waits while the
    /// orchestrator's buffer for it is full, rather than lose a value.
    pub fn agent_values_publisher(&self) -> Result<AgentValuesPublisher<S>, ServiceError> {
        self.slice_publisher(
            Service::AgentValues,
            Some(BackpressureStrategy::RetryUntilDelivered),
            Some(1),
        )
    }

    pub fn agent_values_subscriber(&self) -> Result<AgentValuesSubscriber<S>, ServiceError> {
        self.slice_subscriber(Service::AgentValues, None)
    }

    // --- run lifecycle: children → orchestrator, orchestrator → world -----

    pub fn ready_notifier(&self) -> Result<Notifier<S>, ServiceError> {
        self.notifier(Service::Ready)
    }

    pub fn ready_listener(&self) -> Result<Listener<S>, ServiceError> {
        self.listener(Service::Ready)
    }

    pub fn control_notifier(&self) -> Result<Notifier<S>, ServiceError> {
        self.notifier(Service::Control)
    }

    pub fn control_listener(&self) -> Result<Listener<S>, ServiceError> {
        self.listener(Service::Control)
    }
}

/// Sends one tick's values of a robot as one sample (at most
/// [`MAX_VALUES_PER_TICK`]).
pub fn send_agent_values<S: ServiceType>(
    publisher: &AgentValuesPublisher<S>,
    header: AgentValuesHeader,
    values: &[AgentValue],
) -> Result<(), ServiceError> {
    let service = Service::AgentValues;
    let sample = publisher
        .loan_slice_uninit(values.len())
        .map_err(|e| port_err(service, e))?;
    let mut sample = sample.write_from_slice(values);
    *sample.user_header_mut() = header;
    sample.send().map_err(|e| port_err(service, e))?;
    Ok(())
}

/// Publishes `bytes` with `header` on a service of bytes (a radio message,
/// an inbox): a loan of their length, filled, sent.
pub fn send_bytes<S: ServiceType, H>(
    publisher: &Publisher<S, [u8], H>,
    header: H,
    bytes: &[u8],
) -> Result<(), Box<dyn Error + Send + Sync>>
where
    H: std::fmt::Debug + Default + ZeroCopySend,
{
    let sample = publisher.loan_slice_uninit(bytes.len())?;
    let mut sample = sample.write_from_slice(bytes);
    *sample.user_header_mut() = header;
    sample.send()?;
    Ok(())
}

fn open_err(service: Service, e: impl Error + Send + Sync + 'static) -> ServiceError {
    ServiceError::Open {
        service: service.name(),
        source: Box::new(e),
    }
}

fn port_err(service: Service, e: impl Error + Send + Sync + 'static) -> ServiceError {
    ServiceError::Port {
        service: service.name(),
        source: Box::new(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::mem::{align_of, size_of};

    use crate::DelaySpec;

    // The layouts are part of the protocol: a change here must bump
    // PROTOCOL_VERSION.
    #[test]
    fn payload_layouts_are_fixed() {
        assert_eq!((size_of::<Command>(), align_of::<Command>()), (48, 8));
        assert_eq!((size_of::<RunConfig>(), align_of::<RunConfig>()), (144, 8));
        assert_eq!(
            (size_of::<FailureSpec>(), align_of::<FailureSpec>()),
            (72, 8)
        );
        assert_eq!(
            (size_of::<DeathNotice>(), align_of::<DeathNotice>()),
            (16, 8)
        );
        assert_eq!(
            (size_of::<RobotSetup>(), align_of::<RobotSetup>()),
            (112, 8)
        );
        assert_eq!(
            (size_of::<RadioHeader>(), align_of::<RadioHeader>()),
            (16, 8)
        );
        assert_eq!(
            (size_of::<InboxHeader>(), align_of::<InboxHeader>()),
            (24, 8)
        );
        assert_eq!(
            (
                size_of::<crate::MessageHeader>(),
                align_of::<crate::MessageHeader>()
            ),
            (40, 8)
        );
        assert_eq!((size_of::<RadioTally>(), align_of::<RadioTally>()), (24, 4));
        assert_eq!((size_of::<DelaySpec>(), align_of::<DelaySpec>()), (72, 8));
        assert_eq!((size_of::<Detection>(), align_of::<Detection>()), (24, 8));
        assert_eq!(
            (size_of::<DetectionHeader>(), align_of::<DetectionHeader>()),
            (32, 8)
        );
        assert_eq!((size_of::<TickHeader>(), align_of::<TickHeader>()), (24, 8));
        assert_eq!(
            (
                size_of::<ForwardedCommand>(),
                align_of::<ForwardedCommand>()
            ),
            (56, 8)
        );
        assert_eq!(
            (size_of::<FrameHeader>(), align_of::<FrameHeader>()),
            (64, 8)
        );
        assert_eq!((size_of::<BodyState>(), align_of::<BodyState>()), (104, 8));
        assert_eq!(
            (
                size_of::<AgentValuesHeader>(),
                align_of::<AgentValuesHeader>()
            ),
            (24, 8)
        );
        assert_eq!((size_of::<AgentValue>(), align_of::<AgentValue>()), (48, 8));
    }

    #[test]
    fn type_names_are_explicit() {
        // SAFETY: type_name only returns a static string.
        unsafe {
            assert_eq!(<Command as ZeroCopySend>::type_name(), "swarm::Command");
            assert_eq!(<BodyState as ZeroCopySend>::type_name(), "swarm::BodyState");
            assert_eq!(<Detection as ZeroCopySend>::type_name(), "swarm::Detection");
        }
    }

    #[test]
    fn a_different_protocol_version_is_refused_at_connect() {
        let domain = crate::Domain::unique(None, Some("ptest")).unwrap();
        let _lock = domain.create_root().unwrap();
        {
            let services = Services::new("versions", &domain.iceoryx_config(), 3).unwrap();
            let _publisher = services.command_publisher(1).unwrap();
            let key = AttributeKey::new(VERSION_ATTRIBUTE.as_bytes()).unwrap();
            let future = AttributeValue::new(b"999").unwrap();
            let opened = services
                .node()
                .service_builder(&Services::<Ipc>::service_name(Service::Command(1)).unwrap())
                .publish_subscribe::<Command>()
                .open_with_attributes(&AttributeVerifier::new().require(&key, &future).unwrap());
            assert!(opened.is_err(), "a version-999 opener was let in");
            // The same version connects.
            assert!(services.command_subscriber(1).is_ok());
            assert!(!domain.shm_entries().is_empty());
        }
        domain.remove().unwrap();
        assert!(domain.shm_entries().is_empty());
        assert!(!domain.root().exists());
    }

    #[test]
    fn every_service_has_its_own_name_and_a_spec() {
        let services: Vec<Service> = Service::all(12).collect();
        assert_eq!(services.len(), 13 + 3 * 12);
        let mut names: Vec<String> = services.iter().map(|s| s.name()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), services.len(), "names collide");
        assert_ne!(Service::Command(1).name(), Service::Command(11).name());
        // Every event id the protocol uses fits its service.
        let max_id = |s: Service| match s.spec(12) {
            Spec::Event(e) => e.max_event_id,
            Spec::PubSub(_) => panic!("{} is not an event", s.name()),
        };
        assert!(max_id(Service::Ready) >= radar_ready_id(12));
        assert!(max_id(Service::CommandReady) >= deaths_event_id(12));
        assert!(max_id(Service::Control) >= control::SHUTDOWN.max(control::START));
    }

    #[test]
    fn every_service_is_created_and_opened_from_its_spec() {
        let domain = crate::Domain::unique(None, Some("pspec")).unwrap();
        let _lock = domain.create_root().unwrap();
        {
            let creator = Services::new("creator", &domain.iceoryx_config(), 3).unwrap();
            let _all = creator.create_all().unwrap();
            let opener = Services::new("opener", &domain.iceoryx_config(), 3).unwrap();
            // One port of each kind, opened by a second node.
            let _frames = opener.frame_publisher().unwrap();
            let _frames_in = opener.frame_subscriber(FRAME_BUFFER).unwrap();
            let _commands = opener.commands_publisher().unwrap();
            let _config = opener.config_subscriber().unwrap();
            let _failures = opener.failures_publisher().unwrap();
            let _deaths = opener.deaths_subscriber().unwrap();
            let _command = opener.command_publisher(3).unwrap();
            let _detections = opener.detections_subscriber(3).unwrap();
            let _ready = opener.ready_notifier().unwrap();
            let _control = opener.control_listener().unwrap();
            // A node sized for a larger N asks for more readers of the
            // config than the service was created for: refused.
            let other = Services::new("other", &domain.iceoryx_config(), 4).unwrap();
            assert!(other.config_subscriber().is_err());
        }
        domain.remove().unwrap();
    }

    #[test]
    fn the_same_services_open_over_another_service_type() {
        use iceoryx2::prelude::EventId;
        use iceoryx2::service::local;
        // In-process services of one run: the same specs, the same ports.
        let domain = crate::Domain::unique(None, Some("plocal")).unwrap();
        let _lock = domain.create_root().unwrap();
        {
            let config = domain.iceoryx_config();
            let run = Services::<local::Service>::with_service_type("a", &config, 2).unwrap();
            let _all = run.create_all().unwrap();
            let robot = Services::<local::Service>::with_service_type("b", &config, 2).unwrap();
            let command = robot.command_publisher(2).unwrap();
            let wake = robot.command_ready_notifier().unwrap();
            let commands = run.command_subscriber(2).unwrap();
            let listener = run.command_ready_listener().unwrap();
            let sent = Command {
                run: 1,
                tick: 4,
                velocity_km_s: [0.5, 0.0, -0.5],
                next_range_km: 3.0,
            };
            command.send_copy(sent).unwrap();
            wake.notify_with_custom_event_id(EventId::new(2)).unwrap();
            let mut ids = Vec::new();
            listener.try_wait(|a| ids.push(a.id.as_value())).unwrap();
            assert_eq!(ids, vec![2]);
            assert_eq!(*commands.receive().unwrap().unwrap().payload(), sent);
        }
        let _ = domain.remove();
    }
}
