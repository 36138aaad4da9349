//! End-to-end tests of `swarm`: real processes, real shared memory, real
//! signals. Each run has its own iceoryx2 domain, and every test checks
//! that nothing of its runs survives them.

mod agent_values;
mod agents;
mod bench;
mod bounds;
mod campaigns;
mod cpusets;
mod deployments;
mod failures;
mod golden;
mod hardening;
mod harness;
mod hosts;
mod interrupts;
mod lifecycle;
mod live;
mod messages;
mod own_agents;
mod planar;
mod plots;
mod protocol;
mod python;
mod radio;
mod realtime;
mod recordings;
mod reruns;
mod results;
mod runs;
mod scale;
mod scenarios;
mod scores;
mod splits;
mod steering;
mod tasks;
mod terminal;
mod tick_zero;
mod velocities;
