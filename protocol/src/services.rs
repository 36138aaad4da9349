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
    BodyState, Command, Detection, DetectionHeader, ForwardedCommand, FrameHeader,
    PROTOCOL_VERSION, Placement, RobotId, RunConfig, TickHeader,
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
    /// answered.
    pub fn command_ready_notifier(&self) -> Result<Notifier<Ipc>, ServiceError> {
        self.notifier(command_ready_service(), self.n(), 1, self.n())
    }

    pub fn command_ready_listener(&self) -> Result<Listener<Ipc>, ServiceError> {
        self.listener(command_ready_service(), self.n(), 1, self.n())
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
            .max_nodes(2)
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
        assert_eq!((size_of::<RunConfig>(), align_of::<RunConfig>()), (120, 8));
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
            (40, 8)
        );
        assert_eq!(
            (size_of::<FrameHeader>(), align_of::<FrameHeader>()),
            (32, 8)
        );
        assert_eq!((size_of::<BodyState>(), align_of::<BodyState>()), (48, 8));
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
