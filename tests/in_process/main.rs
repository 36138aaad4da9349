//! The world, the radar and every robot driven through their `run()`
//! functions in threads of this one process, over real iceoryx2 services
//! in a domain of their own: the test shows that the process shells add
//! nothing to the model. Their frames must equal, bit for bit, those of
//! the same run computed with no IPC at all (`orchestrator::in_process`).

use std::collections::BTreeSet;
use std::time::{Duration, Instant};

use iceoryx2::prelude::EventId;
use orchestrator::in_process::{SimulatedFrame, simulate};
use swarm_engine::scenario::{self, Scenario};
use swarm_engine::wire;
use swarm_protocol::services::{FRAME_BUFFER, control};
use swarm_protocol::{Domain, RunStatus, RunTag, Services};

fn scenario() -> Scenario {
    // Noise on, a random kill and a cut-vertex kill, [P].
    scenario::from_toml_str(
        "robots = 7\nseed = 3\nmax_time_s = 120.0\n\
         [[failure]]\nat_s = 6.0\nkill = \"random\"\n\
         [[failure]]\nat_s = 12.0\nkill = \"cut-vertex\"\nfallback = \"random\"\n",
    )
    .expect("a valid scenario")
}

#[test]
fn threads_over_shared_memory_give_the_frames_of_the_pure_model() {
    let s = scenario();
    let n = s.robots;
    let config = wire::run_config(&s, 1);
    let placements = wire::robot_setups(&s);
    let failures = wire::failure_specs(&s);
    let expected = simulate(&config, &placements, &failures);
    assert!(expected.len() > 20, "the run lasts a while");
    assert!(
        expected
            .last()
            .unwrap()
            .states
            .iter()
            .any(|b| !b.is_alive()),
        "the kills happened"
    );

    let tag = format!("inp{:x}", std::process::id());
    let domain = Domain::unique(None, Some(&tag)).unwrap();
    let _lock = domain.create_root().unwrap();
    let frames = {
        let services = Services::new("test", &domain.iceoryx_config(), n).unwrap();
        let _all = services.create_all().unwrap();
        let frames_in = services.frame_subscriber(FRAME_BUFFER).unwrap();
        let ready = services.ready_listener().unwrap();
        let start = services.control_notifier().unwrap();
        let configs = services.config_publisher().unwrap();
        let failures_out = services.failures_publisher().unwrap();

        let mut threads = Vec::new();
        {
            let d = domain.clone();
            threads.push(std::thread::spawn(move || {
                world_server::server::run(&d, n, &Default::default())
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            }));
            let d = domain.clone();
            threads.push(std::thread::spawn(move || {
                radar_emulator::server::run(&d, n, 2)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            }));
            for id in 1..=n {
                let d = domain.clone();
                threads.push(std::thread::spawn(move || {
                    let config = robot_agent::agent::AgentConfig::new(id, n);
                    robot_agent::agent::run(&d, &config, Default::default())
                        .map(|_| ())
                        .map_err(|e| e.to_string())
                }));
            }
        }

        // Everyone ready (robots 1..=N, then the world and the radar).
        let mut seen = BTreeSet::new();
        let deadline = Instant::now() + Duration::from_secs(60);
        while seen.len() < n as usize + 2 {
            assert!(Instant::now() < deadline, "ready: only {seen:?}");
            let _ = ready.timed_wait(
                |a| {
                    seen.insert(a.id.as_value());
                },
                Duration::from_millis(10),
            );
        }

        let sample = failures_out.loan_slice_uninit(failures.len()).unwrap();
        let mut sample = sample.write_from_slice(&failures);
        *sample.user_header_mut() = RunTag { run: 1 };
        sample.send().unwrap();
        let sample = configs.loan_slice_uninit(placements.len()).unwrap();
        let mut sample = sample.write_from_slice(&placements);
        *sample.user_header_mut() = config;
        sample.send().unwrap();
        start
            .notify_with_custom_event_id(EventId::new(control::START))
            .unwrap();

        let mut frames: Vec<SimulatedFrame> = Vec::new();
        let deadline = Instant::now() + Duration::from_secs(120);
        while frames.last().is_none_or(|f| !f.status.is_final()) {
            assert!(
                Instant::now() < deadline,
                "stuck after {} frames",
                frames.len()
            );
            match frames_in.receive().unwrap() {
                Some(sample) => frames.push(SimulatedFrame {
                    tick: sample.user_header().tick,
                    status: sample.user_header().status().unwrap_or(RunStatus::Running),
                    states: sample.payload().to_vec(),
                }),
                None => std::thread::sleep(Duration::from_millis(1)),
            }
        }
        start
            .notify_with_custom_event_id(EventId::new(control::SHUTDOWN))
            .unwrap();
        for thread in threads {
            assert_eq!(thread.join().expect("no thread panicked"), Ok(()));
        }
        frames
    };
    domain.remove().unwrap();
    assert!(domain.shm_entries().is_empty());
    assert_eq!(frames.len(), expected.len(), "same number of ticks");
    // Everything but the latencies, which measure the machine.
    let model = |f: &SimulatedFrame| {
        let states: Vec<_> = f
            .states
            .iter()
            .map(|b| (b.body(), b.corrections(), b.lateness()))
            .collect();
        (f.tick, f.status, states)
    };
    for (got, want) in frames.iter().zip(&expected) {
        assert_eq!(model(got), model(want), "tick {}", want.tick);
    }
}
