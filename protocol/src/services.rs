//! The services of a run: their names, payload types and sizes.
//!
//! iceoryx2 fixes a service's limits when it is created, and its defaults
//! (20 nodes, 8 subscribers, 2 publishers, 16 notifiers per service) are far
//! below a swarm's. Every process opens every service through these helpers
//! with `open_or_create`, so whichever process comes first creates it sized
//! for the run, and every service carries the protocol version as an
//! attribute that every opener requires.
//!
//! Per robot, the command and detection services have exactly one publisher:
//! a robot can write only its own command and read only its own detections,
//! and no robot process opens the world's frame service.

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::service::attribute::{AttributeKey, AttributeValue};

use crate::{
    BodyState, Command, DeathNotice, Detection, DetectionHeader, FailureSpec, ForwardedCommand,
    FrameHeader, PROTOCOL_VERSION, Placement, RobotId, RunConfig, RunTag, TickHeader,
};

/// The service type of every port: inter-process, shared memory.
pub type Ipc = ipc::Service;

pub type FramePublisher = Publisher<Ipc, [BodyState], FrameHeader>;
pub type FrameSubscriber = Subscriber<Ipc, [BodyState], FrameHeader>;
pub type CommandsPublisher = Publisher<Ipc, [ForwardedCommand], TickHeader>;
pub type CommandsSubscriber = Subscriber<Ipc, [ForwardedCommand], TickHeader>;
pub type DetectionPublisher = Publisher<Ipc, [Detection], DetectionHeader>;
pub type DetectionSubscriber = Subscriber<Ipc, [Detection], DetectionHeader>;
pub type CommandPublisher = Publisher<Ipc, Command, ()>;
pub type CommandSubscriber = Subscriber<Ipc, Command, ()>;
pub type ConfigPublisher = Publisher<Ipc, [Placement], RunConfig>;
pub type ConfigSubscriber = Subscriber<Ipc, [Placement], RunConfig>;
pub type FailuresPublisher = Publisher<Ipc, [FailureSpec], RunTag>;
pub type FailuresSubscriber = Subscriber<Ipc, [FailureSpec], RunTag>;
pub type DeathsPublisher = Publisher<Ipc, DeathNotice, ()>;
pub type DeathsSubscriber = Subscriber<Ipc, DeathNotice, ()>;

/// Most scheduled failures a run may have.
pub const MAX_FAILURES: usize = 1024;

/// Event ids on the `run/control` service (orchestrator → world).
pub mod control {
    pub const START: usize = 1;
    pub const SHUTDOWN: usize = 2;
}

/// Frames the orchestrator may lag behind the world before the world waits
/// for it (it drains them every millisecond or so).
pub const FRAME_BUFFER: usize = 512;

#[derive(Debug, thiserror::Error)]
pub enum ServiceError {
    #[error("cannot create the iceoryx2 node {name:?}: {detail}")]
    Node { name: String, detail: String },
    #[error("cannot open service {service:?}: {detail}")]
    Open { service: String, detail: String },
    #[error("cannot create a port on service {service:?}: {detail}")]
    Port { service: String, detail: String },
}

type PubSub<P, H> = iceoryx2::service::port_factory::publish_subscribe::PortFactory<Ipc, P, H>;

/// Every service of a run, held open (see [`Services::create_all`]).
pub struct AllServices {
    _frame: PubSub<[BodyState], FrameHeader>,
    _commands: PubSub<[ForwardedCommand], TickHeader>,
    _config: PubSub<[Placement], RunConfig>,
    _failures: PubSub<[FailureSpec], RunTag>,
    _deaths: PubSub<DeathNotice, ()>,
    _events: Vec<iceoryx2::service::port_factory::event::PortFactory<Ipc>>,
    _robots: Vec<RobotServices>,
}

/// One robot's command and detection services.
type RobotServices = (PubSub<Command, ()>, PubSub<[Detection], DetectionHeader>);

/// Opens a run's services for one process. Every process constructs it
/// with the same robot count, so every service is sized identically
/// whoever creates it.
pub struct Services {
    node: Node<Ipc>,
    robots: u32,
}

fn open_err(service: &str, e: impl std::fmt::Debug) -> ServiceError {
    ServiceError::Open {
        service: service.to_string(),
        detail: format!("{e:?}"),
    }
}

fn port_err(service: &str, e: impl std::fmt::Debug) -> ServiceError {
    ServiceError::Port {
        service: service.to_string(),
        detail: format!("{e:?}"),
    }
}

fn name(service: &str) -> Result<ServiceName, ServiceError> {
    ServiceName::new(service).map_err(|e| open_err(service, e))
}

fn version_attribute() -> AttributeVerifier {
    let key = AttributeKey::new(b"swarm-protocol").expect("valid key");
    let value = AttributeValue::new(PROTOCOL_VERSION.to_string().as_bytes()).expect("valid value");
    AttributeVerifier::new()
        .require(&key, &value)
        .expect("one attribute fits")
}

pub fn frame_service() -> &'static str {
    "swarm/world/frame"
}
pub fn frame_ready_service() -> &'static str {
    "swarm/world/frame-ready"
}
pub fn commands_service() -> &'static str {
    "swarm/radar/commands"
}
pub fn commands_ready_service() -> &'static str {
    "swarm/radar/commands-ready"
}
pub fn command_ready_service() -> &'static str {
    "swarm/robots/command-ready"
}
pub fn ready_service() -> &'static str {
    "swarm/run/ready"
}
pub fn control_service() -> &'static str {
    "swarm/run/control"
}
pub fn config_service() -> &'static str {
    "swarm/run/config"
}
pub fn failures_service() -> &'static str {
    "swarm/run/failures"
}
pub fn deaths_service() -> &'static str {
    "swarm/run/deaths"
}

/// Event id on `robots/command-ready` with which the orchestrator tells the
/// radar to look at `run/deaths`.
pub fn deaths_event_id(robots: u32) -> usize {
    robots as usize + 1
}
pub fn command_service(id: RobotId) -> String {
    format!("swarm/robot/{id}/command")
}
pub fn detections_service(id: RobotId) -> String {
    format!("swarm/robot/{id}/detections")
}
pub fn detections_ready_service(id: RobotId) -> String {
    format!("swarm/robot/{id}/detections-ready")
}

/// Event ids on the `run/ready` service: robot ids are 1..=N, then these.
pub fn world_ready_id(robots: u32) -> usize {
    robots as usize + 1
}
pub fn radar_ready_id(robots: u32) -> usize {
    robots as usize + 2
}

impl Services {
    /// Creates this process's node in `config`'s domain. iceoryx2's own
    /// signal handling is off: a SIGTERM from the orchestrator ends the
    /// process at once, and the orchestrator removes the whole domain.
    pub fn new(node_name: &str, config: &Config, robots: u32) -> Result<Self, ServiceError> {
        let node_err = |detail: String| ServiceError::Node {
            name: node_name.to_string(),
            detail,
        };
        let name = NodeName::new(node_name).map_err(|e| node_err(format!("{e:?}")))?;
        let node = NodeBuilder::new()
            .name(&name)
            .config(config)
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<Ipc>()
            .map_err(|e| node_err(format!("{e:?}")))?;
        Ok(Self { node, robots })
    }

    pub fn node(&self) -> &Node<Ipc> {
        &self.node
    }

    pub fn robots(&self) -> u32 {
        self.robots
    }

    fn n(&self) -> usize {
        self.robots as usize
    }

    fn event(
        &self,
        service: &str,
        notifiers: usize,
        listeners: usize,
        max_event_id: usize,
    ) -> Result<iceoryx2::service::port_factory::event::PortFactory<Ipc>, ServiceError> {
        self.node
            .service_builder(&name(service)?)
            .event()
            .max_notifiers(notifiers)
            .max_listeners(listeners)
            .max_nodes(notifiers + listeners + 1)
            .event_id_max_value(max_event_id)
            .disable_notifier_created_event()
            .disable_notifier_dropped_event()
            .disable_notifier_dead_event()
            .open_or_create_with_attributes(&version_attribute())
            .map_err(|e| open_err(service, e))
    }

    fn notifier(
        &self,
        service: &str,
        notifiers: usize,
        listeners: usize,
        max_event_id: usize,
    ) -> Result<Notifier<Ipc>, ServiceError> {
        self.event(service, notifiers, listeners, max_event_id)?
            .notifier_builder()
            .create()
            .map_err(|e| port_err(service, e))
    }

    fn listener(
        &self,
        service: &str,
        notifiers: usize,
        listeners: usize,
        max_event_id: usize,
    ) -> Result<Listener<Ipc>, ServiceError> {
        self.event(service, notifiers, listeners, max_event_id)?
            .listener_builder()
            .create()
            .map_err(|e| port_err(service, e))
    }

    /// Creates every service of the run, sized for it, and keeps them open
    /// for as long as the returned value lives. The orchestrator does this
    /// before starting any process, so no service is ever half-created by
    /// a process that gets killed while creating it (others would then
    /// find it "hanging in creation").
    pub fn create_all(&self) -> Result<AllServices, ServiceError> {
        let n = self.n();
        let mut events = vec![
            self.event(frame_ready_service(), 1, 1, 1)?,
            self.event(commands_ready_service(), 1, 1, 1)?,
            self.event(command_ready_service(), n + 1, 1, n + 1)?,
            self.event(ready_service(), n + 2, 1, radar_ready_id(self.robots))?,
            self.event(control_service(), 1, 1, control::SHUTDOWN)?,
        ];
        let mut robots = Vec::with_capacity(n);
        for id in 1..=self.robots {
            events.push(self.event(&detections_ready_service(id), 1, 1, 1)?);
            robots.push((self.command_factory(id)?, self.detections_factory(id)?));
        }
        Ok(AllServices {
            _frame: self.frame_factory()?,
            _commands: self.commands_factory()?,
            _config: self.config_factory()?,
            _failures: self.failures_factory()?,
            _deaths: self.deaths_factory()?,
            _events: events,
            _robots: robots,
        })
    }

    // --- world frame: world → radar, orchestrator -------------------------

    fn frame_factory(
        &self,
    ) -> Result<
        iceoryx2::service::port_factory::publish_subscribe::PortFactory<
            Ipc,
            [BodyState],
            FrameHeader,
        >,
        ServiceError,
    > {
        let service = frame_service();
        self.node
            .service_builder(&name(service)?)
            .publish_subscribe::<[BodyState]>()
            .user_header::<FrameHeader>()
            .max_publishers(1)
            .max_subscribers(4)
            .max_nodes(6)
            .subscriber_max_buffer_size(FRAME_BUFFER)
            .history_size(0)
            .enable_safe_overflow(false)
            .open_or_create_with_attributes(&version_attribute())
            .map_err(|e| open_err(service, e))
    }

    /// The world's frame publisher. It waits for a slow subscriber instead
    /// of dropping frames: the orchestrator records every tick.
    pub fn frame_publisher(&self) -> Result<FramePublisher, ServiceError> {
        self.frame_factory()?
            .publisher_builder()
            .initial_max_slice_len(self.n())
            .allocation_strategy(AllocationStrategy::Static)
            .backpressure_strategy(BackpressureStrategy::RetryUntilDelivered)
            .create()
            .map_err(|e| port_err(frame_service(), e))
    }

    pub fn frame_subscriber(&self, buffer: usize) -> Result<FrameSubscriber, ServiceError> {
        self.frame_factory()?
            .subscriber_builder()
            .buffer_size(buffer)
            .create()
            .map_err(|e| port_err(frame_service(), e))
    }

    pub fn frame_ready_notifier(&self) -> Result<Notifier<Ipc>, ServiceError> {
        self.notifier(frame_ready_service(), 1, 1, 1)
    }

    pub fn frame_ready_listener(&self) -> Result<Listener<Ipc>, ServiceError> {
        self.listener(frame_ready_service(), 1, 1, 1)
    }

    // --- gathered commands: radar → world ---------------------------------

    fn commands_factory(
        &self,
    ) -> Result<
        iceoryx2::service::port_factory::publish_subscribe::PortFactory<
            Ipc,
            [ForwardedCommand],
            TickHeader,
        >,
        ServiceError,
    > {
        let service = commands_service();
        self.node
            .service_builder(&name(service)?)
            .publish_subscribe::<[ForwardedCommand]>()
            .user_header::<TickHeader>()
            .max_publishers(1)
            .max_subscribers(2)
            .max_nodes(4)
            .subscriber_max_buffer_size(2)
            .history_size(0)
            .enable_safe_overflow(true)
            .open_or_create_with_attributes(&version_attribute())
            .map_err(|e| open_err(service, e))
    }

    pub fn commands_publisher(&self) -> Result<CommandsPublisher, ServiceError> {
        self.commands_factory()?
            .publisher_builder()
            .initial_max_slice_len(self.n())
            .allocation_strategy(AllocationStrategy::Static)
            .create()
            .map_err(|e| port_err(commands_service(), e))
    }

    pub fn commands_subscriber(&self) -> Result<CommandsSubscriber, ServiceError> {
        self.commands_factory()?
            .subscriber_builder()
            .create()
            .map_err(|e| port_err(commands_service(), e))
    }

    pub fn commands_ready_notifier(&self) -> Result<Notifier<Ipc>, ServiceError> {
        self.notifier(commands_ready_service(), 1, 1, 1)
    }

    pub fn commands_ready_listener(&self) -> Result<Listener<Ipc>, ServiceError> {
        self.listener(commands_ready_service(), 1, 1, 1)
    }

    // --- per robot: command (robot → radar) -------------------------------

    fn command_factory(
        &self,
        id: RobotId,
    ) -> Result<
        iceoryx2::service::port_factory::publish_subscribe::PortFactory<Ipc, Command, ()>,
        ServiceError,
    > {
        let service = command_service(id);
        self.node
            .service_builder(&name(&service)?)
            .publish_subscribe::<Command>()
            .max_publishers(1)
            .max_subscribers(2)
            .max_nodes(3)
            // A robot that floods overwrites its own older commands and
            // nobody else's: the newest few are kept, never blocking it.
            .subscriber_max_buffer_size(4)
            .history_size(0)
            .enable_safe_overflow(true)
            .open_or_create_with_attributes(&version_attribute())
            .map_err(|e| open_err(&service, e))
    }

    pub fn command_publisher(&self, id: RobotId) -> Result<CommandPublisher, ServiceError> {
        self.command_factory(id)?
            .publisher_builder()
            .max_loaned_samples(1)
            .create()
            .map_err(|e| port_err(&command_service(id), e))
    }

    pub fn command_subscriber(&self, id: RobotId) -> Result<CommandSubscriber, ServiceError> {
        self.command_factory(id)?
            .subscriber_builder()
            .buffer_size(4)
            .create()
            .map_err(|e| port_err(&command_service(id), e))
    }

    /// Robots → radar: "my command is in", event id = robot id. One listener
    /// for all robots, so the radar never scans N subscribers to find who
    /// answered. The orchestrator notifies it too, with
    /// [`deaths_event_id`], when a robot's process died.
    pub fn command_ready_notifier(&self) -> Result<Notifier<Ipc>, ServiceError> {
        self.notifier(command_ready_service(), self.n() + 1, 1, self.n() + 1)
    }

    pub fn command_ready_listener(&self) -> Result<Listener<Ipc>, ServiceError> {
        self.listener(command_ready_service(), self.n() + 1, 1, self.n() + 1)
    }

    // --- per robot: detections (radar → robot) ----------------------------

    fn detections_factory(
        &self,
        id: RobotId,
    ) -> Result<
        iceoryx2::service::port_factory::publish_subscribe::PortFactory<
            Ipc,
            [Detection],
            DetectionHeader,
        >,
        ServiceError,
    > {
        let service = detections_service(id);
        self.node
            .service_builder(&name(&service)?)
            .publish_subscribe::<[Detection]>()
            .user_header::<DetectionHeader>()
            .max_publishers(1)
            .max_subscribers(1)
            .max_nodes(3)
            .subscriber_max_buffer_size(2)
            .history_size(0)
            .enable_safe_overflow(true)
            .open_or_create_with_attributes(&version_attribute())
            .map_err(|e| open_err(&service, e))
    }

    /// Sized for the worst case of N − 1 detections; a slice, so a sample
    /// carries only the detections there are.
    pub fn detections_publisher(&self, id: RobotId) -> Result<DetectionPublisher, ServiceError> {
        self.detections_factory(id)?
            .publisher_builder()
            .initial_max_slice_len(self.n().saturating_sub(1).max(1))
            .allocation_strategy(AllocationStrategy::Static)
            .max_loaned_samples(1)
            .create()
            .map_err(|e| port_err(&detections_service(id), e))
    }

    pub fn detections_subscriber(&self, id: RobotId) -> Result<DetectionSubscriber, ServiceError> {
        self.detections_factory(id)?
            .subscriber_builder()
            .buffer_size(2)
            .create()
            .map_err(|e| port_err(&detections_service(id), e))
    }

    pub fn detections_ready_notifier(&self, id: RobotId) -> Result<Notifier<Ipc>, ServiceError> {
        self.notifier(&detections_ready_service(id), 1, 1, 1)
    }

    pub fn detections_ready_listener(&self, id: RobotId) -> Result<Listener<Ipc>, ServiceError> {
        self.listener(&detections_ready_service(id), 1, 1, 1)
    }

    // --- run config: orchestrator → everyone -----------------------------

    fn config_factory(
        &self,
    ) -> Result<
        iceoryx2::service::port_factory::publish_subscribe::PortFactory<
            Ipc,
            [Placement],
            RunConfig,
        >,
        ServiceError,
    > {
        let service = config_service();
        let readers = self.n() + 2;
        self.node
            .service_builder(&name(service)?)
            .publish_subscribe::<[Placement]>()
            .user_header::<RunConfig>()
            .max_publishers(1)
            .max_subscribers(readers)
            .max_nodes(readers + 1)
            .subscriber_max_buffer_size(2)
            .history_size(0)
            .enable_safe_overflow(true)
            .open_or_create_with_attributes(&version_attribute())
            .map_err(|e| open_err(service, e))
    }

    /// Sized for a placement of every robot.
    pub fn config_publisher(&self) -> Result<ConfigPublisher, ServiceError> {
        self.config_factory()?
            .publisher_builder()
            .initial_max_slice_len(self.n().max(1))
            .allocation_strategy(AllocationStrategy::Static)
            .create()
            .map_err(|e| port_err(config_service(), e))
    }

    pub fn config_subscriber(&self) -> Result<ConfigSubscriber, ServiceError> {
        self.config_factory()?
            .subscriber_builder()
            .buffer_size(2)
            .create()
            .map_err(|e| port_err(config_service(), e))
    }

    // --- failures: orchestrator → world; deaths: orchestrator → radar ------

    fn failures_factory(
        &self,
    ) -> Result<
        iceoryx2::service::port_factory::publish_subscribe::PortFactory<Ipc, [FailureSpec], RunTag>,
        ServiceError,
    > {
        let service = failures_service();
        self.node
            .service_builder(&name(service)?)
            .publish_subscribe::<[FailureSpec]>()
            .user_header::<RunTag>()
            .max_publishers(1)
            .max_subscribers(2)
            .max_nodes(3)
            .subscriber_max_buffer_size(2)
            .history_size(0)
            .enable_safe_overflow(true)
            .open_or_create_with_attributes(&version_attribute())
            .map_err(|e| open_err(service, e))
    }

    pub fn failures_publisher(&self) -> Result<FailuresPublisher, ServiceError> {
        self.failures_factory()?
            .publisher_builder()
            .initial_max_slice_len(MAX_FAILURES)
            .allocation_strategy(AllocationStrategy::Static)
            .create()
            .map_err(|e| port_err(failures_service(), e))
    }

    pub fn failures_subscriber(&self) -> Result<FailuresSubscriber, ServiceError> {
        self.failures_factory()?
            .subscriber_builder()
            .buffer_size(2)
            .create()
            .map_err(|e| port_err(failures_service(), e))
    }

    fn deaths_factory(
        &self,
    ) -> Result<
        iceoryx2::service::port_factory::publish_subscribe::PortFactory<Ipc, DeathNotice, ()>,
        ServiceError,
    > {
        let service = deaths_service();
        let buffer = self.n().max(1);
        self.node
            .service_builder(&name(service)?)
            .publish_subscribe::<DeathNotice>()
            .max_publishers(1)
            .max_subscribers(2)
            .max_nodes(3)
            .subscriber_max_buffer_size(buffer)
            .history_size(0)
            .enable_safe_overflow(true)
            .open_or_create_with_attributes(&version_attribute())
            .map_err(|e| open_err(service, e))
    }

    pub fn deaths_publisher(&self) -> Result<DeathsPublisher, ServiceError> {
        self.deaths_factory()?
            .publisher_builder()
            .create()
            .map_err(|e| port_err(deaths_service(), e))
    }

    pub fn deaths_subscriber(&self) -> Result<DeathsSubscriber, ServiceError> {
        self.deaths_factory()?
            .subscriber_builder()
            .buffer_size(self.n().max(1))
            .create()
            .map_err(|e| port_err(deaths_service(), e))
    }

    // --- run lifecycle: children → orchestrator, orchestrator → world -----

    pub fn ready_notifier(&self) -> Result<Notifier<Ipc>, ServiceError> {
        self.notifier(
            ready_service(),
            self.n() + 2,
            1,
            radar_ready_id(self.robots),
        )
    }

    pub fn ready_listener(&self) -> Result<Listener<Ipc>, ServiceError> {
        self.listener(
            ready_service(),
            self.n() + 2,
            1,
            radar_ready_id(self.robots),
        )
    }

    pub fn control_notifier(&self) -> Result<Notifier<Ipc>, ServiceError> {
        self.notifier(control_service(), 1, 1, control::SHUTDOWN)
    }

    pub fn control_listener(&self) -> Result<Listener<Ipc>, ServiceError> {
        self.listener(control_service(), 1, 1, control::SHUTDOWN)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::mem::{align_of, size_of};

    // The layouts are part of the protocol: a change here must bump
    // PROTOCOL_VERSION.
    #[test]
    fn payload_layouts_are_fixed() {
        assert_eq!((size_of::<Command>(), align_of::<Command>()), (48, 8));
        assert_eq!((size_of::<RunConfig>(), align_of::<RunConfig>()), (128, 8));
        assert_eq!(
            (size_of::<FailureSpec>(), align_of::<FailureSpec>()),
            (24, 8)
        );
        assert_eq!(
            (size_of::<DeathNotice>(), align_of::<DeathNotice>()),
            (16, 8)
        );
        assert_eq!((size_of::<Placement>(), align_of::<Placement>()), (32, 8));
        assert_eq!((size_of::<Detection>(), align_of::<Detection>()), (24, 8));
        assert_eq!(
            (size_of::<DetectionHeader>(), align_of::<DetectionHeader>()),
            (32, 8)
        );
        assert_eq!((size_of::<TickHeader>(), align_of::<TickHeader>()), (16, 8));
        assert_eq!(
            (
                size_of::<ForwardedCommand>(),
                align_of::<ForwardedCommand>()
            ),
            (48, 8)
        );
        assert_eq!(
            (size_of::<FrameHeader>(), align_of::<FrameHeader>()),
            (40, 8)
        );
        assert_eq!((size_of::<BodyState>(), align_of::<BodyState>()), (64, 8));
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
        domain.create_root().unwrap();
        {
            let services = Services::new("versions", &domain.iceoryx_config(), 3).unwrap();
            let _publisher = services.command_publisher(1).unwrap();
            let key = AttributeKey::new(b"swarm-protocol").unwrap();
            let future = AttributeValue::new(b"999").unwrap();
            let opened = services
                .node()
                .service_builder(&name(&command_service(1)).unwrap())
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
    fn per_robot_names_are_distinct() {
        assert_ne!(command_service(1), command_service(11));
        assert_ne!(detections_service(2), detections_ready_service(2));
    }
}
