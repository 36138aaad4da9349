//! The radio medium's own cost per tick, in the radar's process and no
//! IPC (BENCHMARKS.md "The radio"): N robots uniform in the default 20 km
//! cube, every radar at 10 km, every robot sending a message of 128
//! bytes each tick; one tick is every robot's message taken, then every
//! receiver's inbox computed and encoded, as the radar does. CPU time of
//! this thread, medians of the ticks.
//!
//!     cargo run --release -p radar-emulator --example medium_costs

use rand::{RngExt, SeedableRng};
use swarm_model::radio::RadioKeys;
use swarm_model::{Body, DVec3};
use swarm_protocol::RadioHeader;

use radar_emulator::medium::RadioMedium;

fn cpu_ns() -> u64 {
    let t = rustix::time::clock_gettime(rustix::time::ClockId::ThreadCPUTime);
    t.tv_sec as u64 * 1_000_000_000 + t.tv_nsec as u64
}

fn main() {
    println!("    N | take µs | inboxes µs | tick µs | heard a tick | bytes in inboxes");
    for n in [20usize, 100, 1000] {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
        let bodies: Vec<Body> = (0..n)
            .map(|_| {
                let p = DVec3::new(rng.random(), rng.random(), rng.random()) * 20.0;
                Body::new(p, 10.0)
            })
            .collect();
        let mut radio = RadioMedium::new(RadioKeys::default(), n);
        radio.start_run(1, 1, (1.0, 1000.0), 0.05, false);
        let payload = [0xA5u8; 128];
        let mut out = Vec::new();
        let ticks = if n <= 100 { 200 } else { 20 };
        let (mut takes, mut inboxes, mut heard, mut bytes) = (Vec::new(), Vec::new(), 0u64, 0u64);
        for tick in 0..ticks {
            let began = cpu_ns();
            radio.begin_tick(tick, &bodies);
            let mut h = 0;
            let mut b = 0;
            for receiver in 0..n {
                h += radio.inbox(tick, &bodies, receiver, &mut out);
                b += out.len();
            }
            let delivered = cpu_ns();
            for sender in 0..n {
                let header = RadioHeader { run: 1, tick };
                radio.take(sender, tick, [(header, &payload[..])]);
            }
            let taken = cpu_ns();
            if tick > 0 {
                inboxes.push(delivered - began);
                takes.push(taken - delivered);
                heard = u64::from(h);
                bytes = b as u64;
            }
        }
        let median = |v: &mut Vec<u64>| {
            v.sort_unstable();
            v[v.len() / 2] as f64 / 1e3
        };
        let (t, i) = (median(&mut takes), median(&mut inboxes));
        println!(
            "{n:>5} | {t:>7.1} | {i:>10.1} | {:>7.1} | {heard:>12} | {bytes:>16}",
            t + i
        );
    }
}
