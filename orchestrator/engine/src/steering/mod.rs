//! Steering a running run: requests come in words from whoever the caller
//! lets ask (`swarm control`'s socket, the live view's `/control`), are
//! checked against what the orchestrator knows, go to the world, which
//! applies each at its next tick boundary and says which tick that was,
//! and come back as an answer to the asker and an intervention in the
//! run's record. [`replay`] turns a run's interventions into the scenario
//! that gives the same run.

mod replay;
mod request;
mod socket;

use std::collections::BTreeMap;

use crossbeam::channel::{Receiver, Sender};
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::EventId;
use swarm_protocol::services::{Ipc, SteerPublisher, SteeredSubscriber, control};
use swarm_protocol::{
    AreaCenter, CENTER_ON_TARGET, FailureKind, Steer, SteerAction, SteerOutcome, Steered,
};
use swarm_results::Intervention;

pub use replay::replay;
pub use request::{AreaAt, GRAMMAR, Request};
pub use socket::{CONTROL_SOCKET, ControlSocket, ask_run};

/// One request and where its answer goes.
pub struct Ask {
    /// The request in words ([`GRAMMAR`]).
    pub command: String,
    /// Who asks, as the record names them.
    pub by: String,
    pub answer: Sender<Answer>,
}

/// What became of a request.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Answer {
    pub ok: bool,
    /// A sentence: what was done and at which tick, or why not.
    pub message: String,
    /// The tick it took effect at.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tick: Option<u64>,
}

impl Answer {
    pub fn refused(message: impl Into<String>) -> Self {
        Self {
            ok: false,
            message: message.into(),
            tick: None,
        }
    }
}

/// Where asks come from: the run's end of the channel its servers send on.
pub type Asks = Receiver<Ask>;

/// A steered run's channel: its servers (the control socket, the live
/// view) ask on `ask`; the run answers what comes in on `asks`.
#[derive(Debug, Clone)]
pub struct Control {
    pub ask: Sender<Ask>,
    pub asks: Asks,
    /// Lockstep: ticks a second from the start (0: unpaced); `rate`
    /// changes it.
    pub pace_hz: f64,
}

impl Control {
    pub fn new(pace_hz: f64) -> Self {
        let (ask, asks) = crossbeam::channel::unbounded();
        Self { ask, asks, pace_hz }
    }
}

/// What the orchestrator knows of the run when it checks a request.
pub struct RunView<'a> {
    pub robots: u32,
    pub workspace_km: f64,
    pub lockstep: bool,
    /// Index = id − 1: destroyed as far as the frames drained so far say.
    pub destroyed: &'a [bool],
    /// The run's scenario: a request is sent only if the scenario that
    /// replays it ([`replay`]) passes its validation.
    pub scenario: &'a crate::scenario::Scenario,
    /// The newest tick of the frames drained so far.
    pub tick: u64,
}

struct Pending {
    request: Request,
    by: String,
    answer: Sender<Answer>,
}

/// The orchestrator's ends of `run/steer` and `run/steered`.
pub struct SteerPorts {
    pub out: SteerPublisher,
    pub answers: SteeredSubscriber,
}

/// The orchestrator's side of steering one run.
pub struct Steerer {
    asks: Asks,
    ports: SteerPorts,
    run: u64,
    seq: u64,
    pending: BTreeMap<u64, Pending>,
    /// Jams steering started, by their number (1, 2, …): the request's seq.
    jams: Vec<u64>,
    paused: bool,
    paused_since_ns: Option<u64>,
    /// Each pause's start and end (CLOCK_MONOTONIC ns, the world's).
    pauses: Vec<(u64, u64)>,
    /// Applied, in the order the world applied them.
    interventions: Vec<Intervention>,
    /// The first intervention not yet handed to the sinks.
    handed: usize,
    /// An ask that woke [`Steerer::wait`], taken at the next poll.
    woke: Option<Ask>,
}

impl Steerer {
    /// Steers run `run`, paced from its start at `pace_hz` (a request of
    /// its own, seq 0: not an intervention).
    pub fn new(
        asks: Asks,
        ports: SteerPorts,
        run: u64,
        pace_hz: f64,
        wake: &Notifier<Ipc>,
    ) -> Self {
        if pace_hz > 0.0 {
            let pace = Steer {
                run,
                seq: 0,
                action: SteerAction::Pace as u32,
                rate_hz: pace_hz,
                ..Steer::default()
            };
            let _ = ports.out.send_copy(pace);
            let _ = wake.notify_with_custom_event_id(EventId::new(control::STEER));
        }
        Self {
            asks,
            ports,
            run,
            seq: 0,
            pending: BTreeMap::new(),
            jams: Vec::new(),
            paused: false,
            paused_since_ns: None,
            pauses: Vec::new(),
            interventions: Vec::new(),
            handed: 0,
            woke: None,
        }
    }

    /// Whether the world holds the run (a stall is then no stall).
    pub fn paused(&self) -> bool {
        self.paused
    }

    /// Takes the world's answers, then the new asks (checked, then sent).
    pub fn poll(&mut self, view: &RunView, wake: &Notifier<Ipc>) {
        // Answers first: a frame drained after them cannot be of a tick
        // whose intervention is still unheard.
        self.take_answers();
        while let Some(ask) = self.woke.take().or_else(|| self.asks.try_recv().ok()) {
            match Request::parse(&ask.command).and_then(|r| self.check(r, view)) {
                Ok(request) => self.send(request, ask, wake),
                Err(why) => {
                    let _ = ask.answer.send(Answer::refused(why));
                }
            }
        }
    }

    /// Sleeps up to `timeout`, or until an ask comes (then at once).
    pub fn wait(&mut self, timeout: std::time::Duration) {
        if self.woke.is_none() {
            self.woke = self.asks.recv_timeout(timeout).ok();
        }
    }

    fn take_answers(&mut self) {
        while let Ok(Some(sample)) = self.ports.answers.receive() {
            let answer = *sample.payload();
            if answer.run == self.run {
                self.answered(answer);
            }
        }
    }

    /// The interventions of ticks up to `tick` not handed out yet.
    pub fn take_until(&mut self, tick: u64) -> &[Intervention] {
        let start = self.handed;
        while self
            .interventions
            .get(self.handed)
            .is_some_and(|i| i.tick <= tick)
        {
            self.handed += 1;
        }
        &self.interventions[start..self.handed]
    }

    /// The run ended at `tick`: whoever still waits is told, and the
    /// record and the ports are given back.
    pub fn finish(mut self, tick: u64, end_ns: u64) -> (Steering, SteerPorts) {
        // The world answers before it publishes the frame a request ends
        // the run at (a stop): that answer is in by now.
        self.take_answers();
        while let Some(ask) = self.woke.take().or_else(|| self.asks.try_recv().ok()) {
            let _ = ask
                .answer
                .send(Answer::refused(format!("the run ended at tick {tick}")));
        }
        for (_, p) in std::mem::take(&mut self.pending) {
            let _ = p.answer.send(Answer::refused(format!(
                "the run ended at tick {tick} before {:?} took effect",
                p.request.to_string()
            )));
        }
        if let Some(since) = self.paused_since_ns.take() {
            self.pauses.push((since, end_ns.max(since)));
        }
        let steering = Steering {
            interventions: self.interventions,
            pauses: self.pauses,
        };
        (steering, self.ports)
    }

    /// Refuses what the orchestrator already knows cannot be done.
    fn check(&self, request: Request, view: &RunView) -> Result<Request, String> {
        let robot = |id: u32| -> Result<(), String> {
            if id == 0 || id > view.robots {
                return Err(format!(
                    "no robot {id}: this run's robots are 1 to {}",
                    view.robots
                ));
            }
            if view.destroyed[id as usize - 1] {
                return Err(format!("robot {id} is already destroyed"));
            }
            Ok(())
        };
        let inside = |c: &[f64; 3], what: &str| -> Result<(), String> {
            match c.iter().all(|x| (0.0..=view.workspace_km).contains(x)) {
                true => Ok(()),
                false => Err(format!(
                    "the {what}'s centre {c:?} is outside the workspace, [0, {0}] km on each axis",
                    view.workspace_km
                )),
            }
        };
        match &request {
            Request::Step(_) | Request::Rate(_) if !view.lockstep => {
                return Err(format!(
                    "{request} is for lockstep runs: a realtime run goes by its clock"
                ));
            }
            Request::Step(_) if !self.paused => {
                return Err("step is for a paused run: pause it first".into());
            }
            Request::KillRobot(id)
            | Request::KillArea {
                at: AreaAt::Robot(id),
                ..
            } => robot(*id)?,
            Request::KillArea {
                at: AreaAt::Point(c),
                ..
            } => inside(c, "area")?,
            Request::Jam { center_km, .. } => inside(center_km, "jam")?,
            Request::Unjam(j) if *j as usize > self.jams.len() => {
                return Err(match self.jams.len() {
                    0 => format!("no jam {j}: steering has started no jam"),
                    n => format!("no jam {j}: the jams steering started are 1 to {n}"),
                });
            }
            _ => {}
        }
        self.replays(&request, view)?;
        Ok(request)
    }

    /// Whether the record `request` would leave replays: the scenario of
    /// the interventions so far and this one, at the tick it would take,
    /// passes
    /// the scenario's own validation. So a request is refused exactly when
    /// its replay would be (a count beyond N, a radius beyond the bound, a
    /// jam ended at the tick it started).
    fn replays(&self, request: &Request, view: &RunView) -> Result<(), String> {
        let leaves_a_record =
            request.is_kill() || matches!(request, Request::Jam { .. } | Request::Unjam(_));
        if !leaves_a_record {
            return Ok(());
        }
        // The world applies a request at its next tick: held before tick
        // N (frames up to N − 1 out), at N, where the pause was recorded.
        let last = self.interventions.last().map_or(0, |i| i.tick);
        let tick = last.max(view.tick + 1);
        let mut interventions = self.interventions.clone();
        interventions.push(Intervention {
            tick,
            what: request.to_string(),
            by: String::new(),
            destroyed: None,
            // A robot's place, known once the world answers: the centre
            // of the workspace stands for it here.
            center_km: Some([view.workspace_km / 2.0; 3]),
        });
        replay(view.scenario, &interventions)
            .validate()
            .map_err(|e| format!("{request}: its record would not replay: {e}"))
    }

    fn send(&mut self, request: Request, ask: Ask, wake: &Notifier<Ipc>) {
        self.seq += 1;
        let steer = self.steer_of(&request);
        let sent = self.ports.out.send_copy(steer).is_ok()
            && wake
                .notify_with_custom_event_id(EventId::new(control::STEER))
                .is_ok();
        if !sent {
            let _ = ask
                .answer
                .send(Answer::refused("the world could not be reached"));
            return;
        }
        if matches!(request, Request::Jam { .. }) {
            self.jams.push(self.seq);
        }
        self.pending.insert(
            self.seq,
            Pending {
                request,
                by: ask.by,
                answer: ask.answer,
            },
        );
    }

    fn steer_of(&self, request: &Request) -> Steer {
        let mut steer = Steer {
            run: self.run,
            seq: self.seq,
            ..Steer::default()
        };
        let mut fail = |kind: FailureKind| {
            steer.action = SteerAction::Fail as u32;
            steer.kind = kind as u32;
        };
        match *request {
            Request::KillRobot(id) => {
                fail(FailureKind::Robot);
                steer.target = id;
            }
            Request::KillCutVertex => fail(FailureKind::CutVertex),
            Request::KillRandom(n) => {
                fail(FailureKind::Random);
                steer.count = n;
            }
            Request::KillMaxDegree => fail(FailureKind::MaxDegree),
            Request::KillArea { ref at, radius_km } => {
                fail(FailureKind::Area);
                steer.radius_km = radius_km;
                match *at {
                    AreaAt::Point(c) => steer.center_km = c,
                    AreaAt::Robot(id) => {
                        steer.center = CENTER_ON_TARGET;
                        steer.target = id;
                    }
                    AreaAt::RandomRobot => steer.center = AreaCenter::RandomRobot as u32,
                }
            }
            Request::Jam {
                center_km,
                radius_km,
            } => {
                fail(FailureKind::Jam);
                steer.center_km = center_km;
                steer.radius_km = radius_km;
            }
            Request::Unjam(j) => {
                steer.action = SteerAction::EndJam as u32;
                steer.jam_seq = self.jams[j as usize - 1];
            }
            Request::Pause => steer.action = SteerAction::Pause as u32,
            Request::Resume => steer.action = SteerAction::Resume as u32,
            Request::Stop => steer.action = SteerAction::Stop as u32,
            Request::Step(k) => {
                steer.action = SteerAction::Step as u32;
                steer.count = k;
            }
            Request::Rate(r) => {
                steer.action = SteerAction::Pace as u32;
                steer.rate_hz = r;
            }
        }
        steer
    }

    fn answered(&mut self, answer: Steered) {
        let Some(p) = self.pending.remove(&answer.seq) else {
            return;
        };
        let tick = answer.tick;
        let refused = |why: &str| Answer::refused(format!("{}: {why}", p.request));
        let reply = match answer.outcome() {
            Some(SteerOutcome::Applied) => {
                self.applied(&p.request, &answer);
                let what = match &p.request {
                    Request::Pause => format!("paused before tick {tick}"),
                    Request::Resume => format!("resumed at tick {tick}"),
                    Request::Step(k) => {
                        format!(
                            "stepping {k} ticks from tick {tick} (holds at tick {})",
                            tick + u64::from(*k)
                        )
                    }
                    Request::Stop => format!("stopped: tick {tick} is the run's last"),
                    Request::Jam { .. } => {
                        format!("jam {} started at tick {tick}", self.jams.len())
                    }
                    r if r.is_kill() => match answer.destroyed {
                        Steered::NOT_YET => format!(
                            "{r} takes effect at tick {tick}, when the run goes on (it is paused)"
                        ),
                        0 => format!("{r} at tick {tick}: nobody was destroyed"),
                        1 => format!(
                            "{r} at tick {tick}: robot {} destroyed",
                            answer.first_destroyed
                        ),
                        n => format!("{r} at tick {tick}: {n} robots destroyed"),
                    },
                    r => format!("{r} at tick {tick}"),
                };
                let mut record = Intervention {
                    tick,
                    what: p.request.to_string(),
                    by: p.by,
                    destroyed: (p.request.is_kill() && answer.destroyed != Steered::NOT_YET)
                        .then_some(answer.destroyed),
                    center_km: None,
                };
                if let Request::KillArea {
                    at: AreaAt::Robot(_),
                    ..
                } = p.request
                {
                    record.center_km = Some(answer.center_km);
                }
                self.interventions.push(record);
                Answer {
                    ok: true,
                    message: what,
                    tick: Some(tick),
                }
            }
            Some(SteerOutcome::RobotDead) => refused("that robot is already destroyed"),
            Some(SteerOutcome::NotPaused) => refused("the run is not paused (pause it first)"),
            Some(SteerOutcome::TooManyFailures) => {
                refused("the run has as many failures as it may have")
            }
            Some(SteerOutcome::NoSuchJam) => refused("that jam has already ended"),
            Some(SteerOutcome::NotLockstep) => refused("only a lockstep run does that"),
            Some(SteerOutcome::Malformed) | None => refused("the world did not understand it"),
        };
        let _ = p.answer.send(reply);
    }

    /// Keeps the pause state and its time.
    fn applied(&mut self, request: &Request, answer: &Steered) {
        match request {
            Request::Pause if !self.paused => {
                self.paused = true;
                self.paused_since_ns = Some(answer.at_ns);
            }
            Request::Resume | Request::Stop => {
                self.paused = false;
                if let Some(since) = self.paused_since_ns.take() {
                    self.pauses.push((since, answer.at_ns.max(since)));
                }
            }
            _ => {}
        }
    }
}

/// What steering did to a run, for its summary.
#[derive(Debug, Clone, Default)]
pub struct Steering {
    pub interventions: Vec<Intervention>,
    /// Each pause's start and end (CLOCK_MONOTONIC ns, the world's).
    pub pauses: Vec<(u64, u64)>,
}

impl Steering {
    pub fn paused_s(&self) -> f64 {
        self.pauses.iter().map(|(a, b)| b - a).sum::<u64>() as f64 / 1e9
    }
}
