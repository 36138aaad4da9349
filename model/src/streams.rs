//! Keyed random streams.
//!
//! Every random number of a run is drawn from a stream named by what it is
//! for: (seed, purpose, robot or robot pair, tick). No stream is shared, so the
//! numbers a robot gets never depend on the order in which processes were
//! scheduled or messages arrived, and a lockstep run is reproducible byte for
//! byte. The generator is PCG-64 (MCG variant), whose output is fixed by its
//! specification, seeded through SplitMix64 mixing of the key.

use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64Mcg;

/// What a stream is for. The discriminants are part of the reproducibility
/// contract: never renumber them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Purpose {
    /// Initial position of robot `a`.
    InitialPosition = 1,
    /// Process noise of robot `a` at tick `tick`.
    ProcessNoise = 2,
    /// Radar noise of observer `a` seeing robot `b` at tick `tick`.
    RadarNoise = 3,
    /// Order in which observer `a`'s detections are listed at tick `tick`.
    DetectionOrder = 4,
    /// Choice of the robots a failure destroys at tick `tick` (`a` tells
    /// the kinds of choice apart: 0 a cut-vertex tie, 1 random victims,
    /// 2 a max-degree tie, 3 the robot an area kill is centred on).
    Victim = 5,
    /// When scheduled failure `a` (its index) happens, when given a window.
    FailureTime = 6,
    /// Robot `a`'s injected controller delay at tick `tick`.
    ControllerDelay = 7,
    /// Host `a`'s injected network fault, direction `b`, at tick `tick`.
    NetworkFault = 8,
    /// Whether sender `a`'s message reaches receiver `b` at tick `tick`
    /// (the radio's loss and shadowing draws).
    RadioLoss = 9,
    /// The noise of sender `b`'s position as receiver `a` hears it at
    /// tick `tick`.
    RadioPosition = 10,
    /// The value a task gives robot `a` at the start of a run (consensus).
    TaskValue = 11,
    /// The latency of sender `a`'s message sent at tick `tick` (`[radio.latency]`).
    RadioLatency = 12,
}

/// SplitMix64's finaliser: a bijective 64-bit mix.
pub fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The generator for one key. `a` and `b` are robot ids (0 when unused).
pub fn stream(seed: u64, purpose: Purpose, a: u32, b: u32, tick: u64) -> Pcg64Mcg {
    let mut h = splitmix64(seed);
    h = splitmix64(h ^ purpose as u64);
    h = splitmix64(h ^ ((u64::from(a) << 32) | u64::from(b)));
    h = splitmix64(h ^ tick);
    let lo = splitmix64(h ^ 0x5EED);
    let hi = splitmix64(lo ^ h);
    Pcg64Mcg::from_seed(((u128::from(hi) << 64) | u128::from(lo)).to_le_bytes())
}

/// Three independent standard-normal draws scaled by `std` (per-axis noise).
pub fn gaussian3(rng: &mut Pcg64Mcg, std: f64) -> [f64; 3] {
    let mut draw = || -> f64 { StandardNormal.sample(rng) };
    [std * draw(), std * draw(), std * draw()]
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    #[test]
    fn same_key_same_numbers() {
        let a: u64 = stream(7, Purpose::ProcessNoise, 3, 0, 11).random();
        let b: u64 = stream(7, Purpose::ProcessNoise, 3, 0, 11).random();
        assert_eq!(a, b);
    }

    #[test]
    fn every_key_part_changes_the_stream() {
        let base: u64 = stream(7, Purpose::RadarNoise, 3, 4, 11).random();
        let variants = [
            stream(8, Purpose::RadarNoise, 3, 4, 11),
            stream(7, Purpose::ProcessNoise, 3, 4, 11),
            stream(7, Purpose::RadarNoise, 4, 3, 11),
            stream(7, Purpose::RadarNoise, 3, 5, 11),
            stream(7, Purpose::RadarNoise, 3, 4, 12),
        ];
        for mut rng in variants {
            let x: u64 = rng.random();
            assert_ne!(x, base);
        }
    }

    #[test]
    fn gaussian_has_the_requested_spread() {
        let mut rng = stream(1, Purpose::ProcessNoise, 1, 0, 0);
        let n = 20_000;
        let mut sum_sq = 0.0;
        for _ in 0..n {
            let v = gaussian3(&mut rng, 0.5);
            sum_sq += v.iter().map(|x| x * x).sum::<f64>();
        }
        let std = (sum_sq / (3 * n) as f64).sqrt();
        assert!((std - 0.5).abs() < 0.01, "std {std}");
    }
}

/// Pinned values of every keyed stream: a dependency update (rand,
/// rand_pcg, rand_distr) or an edit that changes one would change every
/// result in RESULTS.md, and must not pass unnoticed.
#[cfg(test)]
mod golden {
    use super::*;
    use rand::RngExt;

    #[test]
    fn every_purpose_gives_its_pinned_numbers() {
        let purposes = [
            (Purpose::InitialPosition, 3, 0, 0),
            (Purpose::ProcessNoise, 3, 0, 17),
            (Purpose::RadarNoise, 3, 4, 17),
            (Purpose::DetectionOrder, 3, 0, 17),
            (Purpose::Victim, 1, 0, 17),
            (Purpose::FailureTime, 2, 0, 0),
        ];
        let got: Vec<(u64, f64)> = purposes
            .iter()
            .map(|&(purpose, a, b, tick)| {
                let mut rng = stream(1, purpose, a, b, tick);
                (rng.random::<u64>(), rng.random::<f64>())
            })
            .collect();
        let pinned: [(u64, f64); 6] = PINNED;
        assert_eq!(got, pinned, "a keyed stream changed: {got:?}");
    }

    #[test]
    fn gaussian_draws_are_pinned() {
        let mut rng = stream(1, Purpose::ProcessNoise, 1, 0, 0);
        let draws = [gaussian3(&mut rng, 0.05), gaussian3(&mut rng, 1.0)];
        assert_eq!(draws, GAUSSIAN, "the normal draws changed: {draws:?}");
    }

    const PINNED: [(u64, f64); 6] = [
        (12158547709241633248, 0.2681079052370754),
        (17430329685109001542, 0.6971291547199568),
        (11409010582674734022, 0.8222389159146366),
        (2480380687653327545, 0.339318073189978),
        (16048551626708283546, 0.5635904046618376),
        (10718260202626686459, 0.5215597357229675),
    ];
    const GAUSSIAN: [[f64; 3]; 2] = [
        [
            -0.006103202164080397,
            0.03556135670930787,
            -0.01691367848651455,
        ],
        [-0.23857985887490052, -1.14392156768833, 1.0323750305287445],
    ];
}
