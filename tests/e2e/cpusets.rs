//! A `swarm` given only some of the machine's CPUs (a Slurm task's
//! affinity, a container's cpuset): it pins within them, by their numbers,
//! and refuses a CPU outside them naming the ones it has.

use std::os::unix::process::CommandExt;

use crate::harness::{assert_clean, fresh_tag, stderr, swarm};

/// The CPUs this test may use.
fn allowed() -> Vec<usize> {
    let set = rustix::thread::sched_getaffinity(None).expect("own affinity");
    (0..rustix::thread::CpuSet::MAX_CPU)
        .filter(|&c| set.is_set(c))
        .collect()
}

/// `swarm run --cpus CPU` started with only `given` for its affinity.
fn run_given(given: usize, cpu: usize) -> std::process::Output {
    let tag = fresh_tag("cpuset");
    let mut command = swarm(
        &tag,
        &[
            "run",
            "--set",
            "robots=3",
            "--set",
            "max_time_s=5",
            "--cpus",
            &cpu.to_string(),
            "--json",
        ],
    );
    // SAFETY: one system call between fork and exec, nothing allocated.
    unsafe {
        command.pre_exec(move || {
            let mut set = rustix::thread::CpuSet::new();
            set.set(given);
            rustix::thread::sched_setaffinity(None, &set)?;
            Ok(())
        });
    }
    let out = command.output().expect("swarm starts");
    assert_clean(&tag);
    out
}

#[test]
fn a_run_given_one_cpu_pins_to_it_by_its_number_and_refuses_another() {
    let cpus = allowed();
    let (Some(&first), Some(&last)) = (cpus.first(), cpus.last()) else {
        unreachable!("a process has a CPU");
    };
    if first == last {
        eprintln!("skipped: this test needs two CPUs to give swarm the second one only");
        return;
    }
    // Given only its last CPU, a run pinned there starts and completes:
    // once refused, its number being past the count of CPUs it had.
    let out = run_given(last, last);
    assert!(out.status.success(), "{}", stderr(&out));
    // Another CPU of the machine is not one it has.
    let out = run_given(last, first);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let text = stderr(&out);
    assert!(
        text.contains(&format!("CPU {first} is not one this process may use"))
            && text.contains(&format!("it may use CPUs {last}")),
        "{text}"
    );
}
