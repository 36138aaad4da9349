//! What `swarm run` prints for a person: its progress on a terminal (a
//! pseudo-terminal here, as stderr), nothing but the summary elsewhere, and
//! a text summary that gives a realtime run's timing and keeps large runs
//! short.

use std::io::Read;
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd};
use std::process::{Output, Stdio};
use std::time::Duration;

use crate::harness::*;

/// A pseudo-terminal: what `swarm` writes to its far end is read back
/// from the near one.
struct Pty {
    near: OwnedFd,
    far: OwnedFd,
}

fn open_pty() -> Pty {
    // Close-on-exec from the start: a child another test spawns meanwhile
    // must not hold the far end open (its end of file would never come).
    // SAFETY: plain calls on a descriptor this function owns, and a name
    // copied out of a buffer of the size given.
    unsafe {
        let near = libc::posix_openpt(libc::O_RDWR | libc::O_NOCTTY | libc::O_CLOEXEC);
        assert!(
            near >= 0,
            "posix_openpt: {}",
            std::io::Error::last_os_error()
        );
        let near = OwnedFd::from_raw_fd(near);
        assert_eq!(libc::grantpt(near.as_raw_fd()), 0, "grantpt");
        assert_eq!(libc::unlockpt(near.as_raw_fd()), 0, "unlockpt");
        let mut name: [libc::c_char; 128] = [0; 128];
        assert_eq!(
            libc::ptsname_r(near.as_raw_fd(), name.as_mut_ptr(), name.len()),
            0,
            "ptsname_r"
        );
        let far = libc::open(
            name.as_ptr(),
            libc::O_RDWR | libc::O_NOCTTY | libc::O_CLOEXEC,
        );
        assert!(
            far >= 0,
            "open the pty: {}",
            std::io::Error::last_os_error()
        );
        let far = OwnedFd::from_raw_fd(far);
        // A wide terminal, so that the bar's line is not cut.
        let size = libc::winsize {
            ws_row: 40,
            ws_col: 200,
            ws_xpixel: 0,
            ws_ypixel: 0,
        };
        assert_eq!(
            libc::ioctl(
                far.as_raw_fd(),
                libc::TIOCSWINSZ,
                &size as *const libc::winsize
            ),
            0
        );
        Pty { near, far }
    }
}

/// Runs `swarm run ARGS` with its stderr on a terminal (stdout piped);
/// returns its output, stderr being what the terminal showed.
fn run_on_terminal(test: &str, args: &[&str]) -> Output {
    let tag = fresh_tag(test);
    let pty = open_pty();
    let mut command = swarm(&tag, args);
    // A terminal that can draw (indicatif draws nothing for TERM=dumb).
    command
        .env("TERM", "xterm")
        .stderr(Stdio::from(pty.far.try_clone().unwrap()));
    let running = spawn(command);
    drop(pty.far);
    let reader = std::thread::spawn(move || {
        let mut shown = Vec::new();
        // The far end closed by every process reads as EIO: the end.
        let _ = std::fs::File::from(pty.near).read_to_end(&mut shown);
        shown
    });
    let mut out = wait_with_deadline(running, Duration::from_secs(60));
    out.stderr = reader.join().unwrap();
    assert_clean(&tag);
    out
}

/// A realtime run of about a second and a half: 30 ticks of 50 ms.
const REALTIME: [&str; 8] = [
    "--set",
    "clock.mode=realtime",
    "--set",
    "clock.time_scale=20",
    "--set",
    "max_time_s=30",
    "--set",
    "robots=5",
];

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn a_realtime_run_on_a_terminal_shows_its_progress_then_a_summary_with_its_timing() {
    let out = run_on_terminal("rtterm", &[&["run"][..], &REALTIME].concat());
    let shown = stderr(&out);
    assert!(out.status.success(), "{shown}");
    // The bar is redrawn at most 20 times a second: the start-up's first
    // step is drawn, not every one.
    for part in [
        "of 7 processes ready (",
        "of 30.0 s simulated",
        "s wall",
        "ticks/s",
        "(asked 20)",
    ] {
        assert!(
            shown.contains(part),
            "the terminal lacks {part:?}: {shown:?}"
        );
    }
    let text = stdout(&out);
    assert!(
        !text.contains('\x1b'),
        "the summary holds escape codes: {text:?}"
    );
    for part in [
        "ticking in realtime",
        "time scale     20 asked, ",
        " achieved, ",
        "commands       ",
        " late, ",
        " missed; latency p50 ",
        "jitter         ticks published late by p50 ",
    ] {
        assert!(text.contains(part), "the summary lacks {part:?}: {text}");
    }
    // --json's stdout stays one object with the bar on the terminal.
    let out = run_on_terminal("rtterm", &[&["run", "--json"][..], &REALTIME].concat());
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("ticks/s"), "{}", stderr(&out));
    assert_eq!(json_of(&out)["timing"]["mode"], "realtime");
}

#[test]
fn without_a_terminal_a_run_prints_its_summary_and_nothing_on_stderr() {
    let out = run_swarm("rtpipe", &[&["run"][..], &REALTIME].concat());
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(stderr(&out), "", "stderr is not a terminal");
    assert!(
        stdout(&out).contains("ticking in realtime"),
        "{}",
        stdout(&out)
    );
}

#[test]
fn a_lockstep_run_that_takes_seconds_shows_its_progress_on_a_terminal() {
    // Every robot takes 100 ms to decide: 20 ticks take two seconds.
    let args = [
        "run",
        "--set",
        "robots=3",
        "--set",
        "max_time_s=20",
        "--set",
        "delay.fixed_ms=100",
    ];
    let out = run_on_terminal("lsterm", &args);
    let shown = stderr(&out);
    assert!(out.status.success(), "{shown}");
    assert!(shown.contains("of 20.0 s simulated"), "{shown:?}");
    assert!(shown.contains("ticks/s"), "{shown:?}");
    assert!(!shown.contains("time scale"), "{shown:?}");
    let text = stdout(&out);
    assert!(text.contains("ticking in lockstep"), "{text}");
    assert!(!text.contains("time scale"), "{text}");
}

#[test]
fn a_run_of_more_than_24_robots_gives_min_median_and_max_of_their_ranges() {
    let out = run_swarm("manyrob", &["run", "--set", "robots=30"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    let ranges = text
        .lines()
        .find(|l| l.contains("final ranges"))
        .unwrap_or_else(|| panic!("no final ranges: {text}"));
    assert!(
        ranges.contains("km, 30 robots: min ")
            && ranges.contains(", median ")
            && ranges.contains(", max ")
            && ranges.contains("(every robot's in --json)"),
        "{ranges}"
    );
    assert!(!ranges.contains("30:"), "robot by robot: {ranges}");
    let out = run_swarm("manyrob", &["run", "--set", "robots=30", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let json = json_of(&out);
    assert_eq!(json["final_ranges_km"].as_object().unwrap().len(), 30);
}
