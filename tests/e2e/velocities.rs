//! `velocity.csv` and the recording's `/velocity`: the velocity the world
//! applied to each robot over each step, after its corrections.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::harness::*;

/// `velocity.csv` as (tick, robot) → (vx, vy, vz), in file order.
fn velocity_rows(dir: &Path) -> Vec<((u64, u32), [f64; 3])> {
    std::fs::read_to_string(dir.join("velocity.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            let v = |i: usize| c[i].parse::<f64>().unwrap();
            (
                (c[0].parse().unwrap(), c[1].parse().unwrap()),
                [v(2), v(3), v(4)],
            )
        })
        .collect()
}

/// Every robot's exact position by tick, from the recording's `/state`
/// (CDR, as its IDL says: tick, then per robot 4 doubles, an id, a
/// boolean), read with the mcap crate alone.
fn exact_positions(file: &Path) -> BTreeMap<(u64, u32), ([f64; 3], bool)> {
    let bytes = std::fs::read(file).unwrap();
    let mut positions = BTreeMap::new();
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        if message.channel.topic != "/state" {
            continue;
        }
        let data = &message.data[4..];
        let mut at = 0usize;
        let mut take = |align: usize, n: usize| {
            at = at.next_multiple_of(align);
            let s = &data[at..at + n];
            at += n;
            s
        };
        let tick = u64::from_le_bytes(take(8, 8).try_into().unwrap());
        let n = u32::from_le_bytes(take(4, 4).try_into().unwrap());
        for _ in 0..n {
            let mut p = [0.0; 3];
            for x in &mut p {
                *x = f64::from_le_bytes(take(8, 8).try_into().unwrap());
            }
            let _range = take(8, 8);
            let id = u32::from_le_bytes(take(4, 4).try_into().unwrap());
            let alive = take(1, 1)[0] == 1;
            positions.insert((tick, id), (p, alive));
        }
    }
    positions
}

fn nan_agent() -> PathBuf {
    PathBuf::from(SWARM)
        .parent()
        .unwrap()
        .join("examples/nan-agent")
}

/// 6 robots without process noise at dt = 0.5 s; robot 3 sends NaN
/// velocities from tick 4, robot 5 is killed at t = 3 s.
fn noiseless(dir: &TempDir) -> PathBuf {
    let path = dir.path().join("noiseless.toml");
    let text = format!(
        "robots = 6\ndt_s = 0.5\n[dynamics]\nnoise_km = 0.0\n\
         [[failure]]\nat_s = 3.0\nkill = 5\n\
         [[agent]]\nid = 3\nprogram = {:?}\nargs = [\"--from-tick\", \"4\"]\n",
        nan_agent().display().to_string()
    );
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn without_noise_each_velocity_is_its_step_over_dt_after_the_worlds_corrections() {
    let dir = TempDir::new("vel");
    let scenario = noiseless(&dir);
    let (out, file) = (dir.path().join("out"), dir.path().join("run.mcap"));
    let r = run_swarm(
        "vel",
        &[
            "run",
            scenario.to_str().unwrap(),
            "--json",
            "--out",
            out.to_str().unwrap(),
            "--record",
            file.to_str().unwrap(),
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let summary = json_of(&r);
    let ticks = summary["ticks"].as_u64().unwrap();
    assert!(ticks > 10, "{summary}");
    let rows = velocity_rows(&out);
    let exact = exact_positions(&file);
    let dt = 0.5;
    // A row for every robot alive at each tick but the final one, in order.
    let expected: Vec<(u64, u32)> = (0..ticks)
        .flat_map(|k| (1..=6).map(move |i| (k, i)))
        .filter(|key| exact[key].1)
        .collect();
    let keys: Vec<(u64, u32)> = rows.iter().map(|(k, _)| *k).collect();
    assert_eq!(keys, expected);
    assert!(
        keys.contains(&(5, 5)) && !keys.contains(&(6, 5)),
        "killed at tick 6"
    );
    for &((k, i), v) in &rows {
        let (from, _) = exact[&(k, i)];
        let (to, _) = exact[&(k + 1, i)];
        for a in 0..3 {
            // The world's own arithmetic, u(k+1) = u(k) + v·dt + 0: the
            // recorded positions and the file's velocities are exact, so
            // this holds to the bit.
            assert_eq!(
                (from[a] + v[a] * dt).to_bits(),
                to[a].to_bits(),
                "tick {k}, robot {i}, axis {a}: {from:?} + {v:?}·dt != {to:?}"
            );
            // And as a difference quotient: the subtraction of two
            // positions this close is exact (Sterbenz), so it differs from
            // v·dt only by the rounding of the world's addition, at most
            // half an ulp of the position: |Δx/dt − v| ≤ ε·|x|/(2·dt).
            let slack = f64::EPSILON * to[a].abs().max(from[a].abs()) / (2.0 * dt);
            assert!(
                ((to[a] - from[a]) / dt - v[a]).abs() <= slack,
                "tick {k}, robot {i}"
            );
        }
        // The anchor never moves; the NaN robot is moved with zero.
        if i == 1 || (i == 3 && k >= 4) {
            assert_eq!(v, [0.0; 3], "tick {k}, robot {i}");
        }
    }
    // The robots moved (the test is not about robots standing still).
    assert!(rows.iter().any(|(_, v)| v[0] != 0.0));
    // Beside trajectory.csv, rounded to 1e-9 km: within that rounding.
    let trajectory: BTreeMap<(u64, u32), [f64; 3]> =
        std::fs::read_to_string(out.join("trajectory.csv"))
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| {
                let c: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
                ((c[0] as u64, c[1] as u32), [c[2], c[3], c[4]])
            })
            .collect();
    for &((k, i), v) in &rows {
        let (a, b) = (trajectory[&(k, i)], trajectory[&(k + 1, i)]);
        for axis in 0..3 {
            // Each position is within 0.5e-9 km of the truth.
            assert!(((b[axis] - a[axis]) / dt - v[axis]).abs() <= 1.0001e-9 / dt);
        }
    }
}

#[test]
fn velocity_csv_is_the_same_bytes_run_after_run_and_replays_from_the_recording() {
    let dir = TempDir::new("velsame");
    let scenario = noiseless(&dir);
    let mut files = Vec::new();
    for n in 0..2 {
        let out = dir.path().join(format!("out{n}"));
        let file = dir.path().join(format!("run{n}.mcap"));
        let r = run_swarm(
            "velsame",
            &[
                "run",
                scenario.to_str().unwrap(),
                "--set",
                "dynamics.noise_km=0.05",
                "--out",
                out.to_str().unwrap(),
                "--record",
                file.to_str().unwrap(),
            ],
        );
        assert!(r.status.success(), "{}", stderr(&r));
        files.push((out, file));
    }
    let velocity = |out: &Path| std::fs::read(out.join("velocity.csv")).unwrap();
    assert_eq!(velocity(&files[0].0), velocity(&files[1].0));
    let replayed = dir.path().join("replayed.csv");
    let replay = command(SWARM)
        .args(["replay", files[0].1.to_str().unwrap(), "--velocity"])
        .arg(&replayed)
        .output()
        .unwrap();
    assert!(replay.status.success(), "{}", stderr(&replay));
    assert_eq!(std::fs::read(&replayed).unwrap(), velocity(&files[0].0));
}
