//! What a hostile or unlucky user's input gets: outputs that are not
//! regular files, a small or full file system, another local user, stray
//! signals, huge values. Cases that need root, a device file or a private
//! /dev/shm run inside `unshare -m` over a private tmpfs, never against
//! this machine's own /dev or /dev/shm.

use std::os::unix::fs::FileTypeExt;
use std::path::Path;
use std::process::Output;

use crate::harness::*;

/// Runs `script` with `sh -c` in a private mount namespace (as root), or
/// says why it cannot.
fn in_private_mounts(script: &str) -> Option<Output> {
    let probe = std::process::Command::new("unshare")
        .args(["-m", "true"])
        .output();
    match probe {
        Ok(o) if o.status.success() => {}
        other => {
            eprintln!("skipped: this kernel refuses `unshare -m` ({other:?})");
            return None;
        }
    }
    Some(
        command("unshare")
            .args(["-m", "sh", "-c", script])
            .env("SWARM", SWARM)
            .output()
            .unwrap(),
    )
}

#[test]
fn outputs_over_fifos_folders_and_dangling_symlinks_are_refused_before_anything_starts() {
    let scratch = TempDir::new("outputs");
    let dir = scratch.path();
    let fifo = dir.join("rec.mcap");
    assert!(
        std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let out = dir.join("out");
    std::fs::create_dir_all(out.join("summary.json")).unwrap();
    let dangling = dir.join("gone");
    std::os::unix::fs::symlink(dir.join("nowhere"), &dangling).unwrap();
    let cases: [(&[&str], &str); 3] = [
        (&["run", "--record", fifo.to_str().unwrap()], "a fifo"),
        (&["run", "--out", out.to_str().unwrap()], "a folder"),
        (
            &["run", "--out", dangling.to_str().unwrap()],
            "does not exist",
        ),
    ];
    for (args, what) in cases {
        let o = run_swarm("outputs", args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(what), "{args:?}: {}", stderr(&o));
        // Refused before anything started: no progress, no processes.
        assert!(!stderr(&o).contains("robot-agent"), "{}", stderr(&o));
    }
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 1);
}

#[test]
fn a_device_node_given_as_an_output_is_refused_and_kept() {
    // A private tmpfs holds the device node: never the machine's /dev.
    let script = r#"
        d=$(mktemp -d) && mount -t tmpfs tmpfs "$d" && mknod -m 666 "$d/null" c 1 3 || exit 99
        "$SWARM" run --record "$d/null"; echo "record=$?"
        "$SWARM" run --out "$d" --set robots=2 >/dev/null; ls -l "$d" | grep -c '^-' | sed 's/^/regular=/'
        mkdir "$d/o" && mknod "$d/o/trajectory.csv" c 1 3 && "$SWARM" run --out "$d/o"; echo "out=$?"
        test -c "$d/null" && test -c "$d/o/trajectory.csv" && echo "devices kept"
    "#;
    let Some(o) = in_private_mounts(script) else {
        return;
    };
    let text = String::from_utf8_lossy(&o.stdout);
    if text.is_empty() && o.status.code() == Some(99) {
        eprintln!(
            "skipped: cannot mount a tmpfs or make a device node here: {}",
            stderr(&o)
        );
        return;
    }
    assert!(text.contains("record=2"), "{text}\n{}", stderr(&o));
    assert!(text.contains("out=2"), "{text}\n{}", stderr(&o));
    assert!(text.contains("devices kept"), "{text}\n{}", stderr(&o));
    assert!(stderr(&o).contains("a character device"), "{}", stderr(&o));
}

#[test]
fn a_small_dev_shm_is_refused_before_the_run_and_a_full_one_named_after() {
    let script = r#"
        mount -t tmpfs -o size=600k tmpfs /dev/shm || exit 99
        "$SWARM" run --set robots=20; echo "checked=$?"
        ls -A /dev/shm | wc -l | sed 's/^ *//; s/^/left=/'
        mount -o remount,size=1m /dev/shm
        SWARM_SHM_CHECK=0 "$SWARM" run --set robots=20; echo "unchecked=$?"
        ls -A /dev/shm | wc -l | sed 's/^ *//; s/^/left=/'
    "#;
    let Some(o) = in_private_mounts(script) else {
        return;
    };
    let text = String::from_utf8_lossy(&o.stdout);
    let err = stderr(&o);
    assert!(text.contains("checked=3"), "{text}\n{err}");
    assert!(
        err.contains("need about") && err.contains("/dev/shm (a file system of 0.6 MiB)"),
        "{err}"
    );
    assert!(
        err.contains("--shm-size") && err.contains("remount,size="),
        "{err}"
    );
    // With the check off, the run fails on the full file system, says so,
    // and leaves nothing.
    assert!(text.contains("unchecked=3"), "{text}\n{err}");
    assert!(err.contains("/dev/shm is full"), "{err}");
    assert_eq!(text.matches("left=0").count(), 2, "{text}");
}

#[test]
fn the_shared_memory_estimate_covers_a_real_runs_files() {
    // The need checked before a run is the sizes of its files: measure
    // them on a live run (the test fails if the protocol grows past it).
    for robots in [4u32, 40] {
        let tag = fresh_tag("shmsize");
        let long = fixture_path("long.toml");
        let n = robots.to_string();
        let child = spawn(swarm(
            &tag,
            &[
                "run",
                long.to_str().unwrap(),
                "--set",
                &format!("robots={n}"),
            ],
        ));
        robot_pid(&tag, robots);
        // Robots start before the services exist: let the run tick first.
        std::thread::sleep(std::time::Duration::from_secs(2));
        let mut bytes = 0;
        for path in leftovers_of(&tag) {
            bytes += size_of_tree(&path);
        }
        drop(child);
        let need = swarm_engine::limits::shared_memory_bytes(robots);
        assert!(
            bytes > 0 && bytes <= need,
            "N = {robots}: {bytes} bytes against {need}"
        );
        assert!(
            need < bytes * 2,
            "N = {robots}: {need} is far above {bytes}"
        );
        let _ = wait_for(std::time::Duration::from_secs(10), || {
            processes_with(&tag).is_empty().then_some(()).ok_or(())
        });
        let next = run_swarm("shmsizenext", &["run", "--set", "robots=2"]);
        assert_eq!(next.status.code(), Some(0));
    }
}

fn size_of_tree(path: &Path) -> u64 {
    let Ok(meta) = std::fs::symlink_metadata(path) else {
        return 0;
    };
    if !meta.is_dir() {
        return meta.len();
    }
    std::fs::read_dir(path)
        .map(|d| {
            d.filter_map(Result::ok)
                .map(|e| size_of_tree(&e.path()))
                .sum()
        })
        .unwrap_or(0)
}

#[test]
fn a_full_disk_leaves_no_file_of_the_run_and_says_so() {
    let script = r#"
        d=$(mktemp -d) && mount -t tmpfs -o size=40k tmpfs "$d" || exit 99
        "$SWARM" run --out "$d/out" --record "$d/r.mcap"; echo "exit=$?"
        ls -A "$d/out" | wc -l | sed 's/^ *//; s/^/files=/'
        ls -A "$d" | sed 's/^/entry=/'
    "#;
    let Some(o) = in_private_mounts(script) else {
        return;
    };
    let text = String::from_utf8_lossy(&o.stdout);
    let err = stderr(&o);
    assert!(text.contains("exit=3"), "{text}\n{err}");
    assert!(text.contains("files=0"), "{text}\n{err}");
    assert!(!text.contains(".tmp"), "{text}");
    assert!(err.contains("No space left on device"), "{err}");
}

#[test]
fn a_stdout_that_cannot_be_written_is_exit_3_with_one_line() {
    let tag = fresh_tag("stdout");
    let full = std::fs::File::options().write(true).open("/dev/full");
    let Ok(full) = full else {
        eprintln!("skipped: this machine has no /dev/full");
        return;
    };
    let o = swarm(&tag, &["run", "--json", "--set", "robots=2"])
        .stdout(full)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("cannot write to stdout") && !err.contains("panicked"),
        "{err}"
    );
    assert_clean(&tag);
}

#[test]
fn a_json_run_that_fails_still_answers_on_stdout() {
    let o = run_swarm("jsonerr", &["run", "--json", "--set", "robots=0"]);
    assert_eq!(o.status.code(), Some(2));
    let answer = json_of(&o);
    assert_eq!(answer["exit_code"], 2);
    assert!(
        answer["error"].as_str().unwrap().contains("robots"),
        "{answer}"
    );
}

#[test]
fn a_huge_bad_value_is_named_not_echoed() {
    let scratch = TempDir::new("huge");
    let file = scratch.path().join("huge.toml");
    std::fs::write(&file, format!("robots = \"{}\"\n", "x".repeat(5_000_000))).unwrap();
    let o = run_swarm("huge", &["run", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.len() < 4_000, "{} bytes of stderr", err.len());
    assert!(
        err.contains("robots") && err.contains("bytes in all"),
        "{err}"
    );
}

#[test]
fn a_stall_names_the_process_that_does_not_answer() {
    let tag = fresh_tag("stall");
    let long = fixture_path("long.toml");
    let child = spawn(swarm(&tag, &["run", long.to_str().unwrap()]));
    robot_pid(&tag, 4);
    // Past start-up (a world stopped before it is ready is a start failure).
    std::thread::sleep(std::time::Duration::from_secs(2));
    let world = processes_with(&tag)
        .into_iter()
        .find(|(_, c)| c.starts_with("world-server"))
        .expect("the world runs")
        .0;
    send("STOP", world);
    let out = wait_with_deadline(child, std::time::Duration::from_secs(60));
    // Killed with the run by now; nothing to wake if so.
    let _ = std::process::Command::new("kill")
        .args(["-CONT", &world.to_string()])
        .status();
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("no progress")
            && err.contains(&format!("world-server (pid {world}) is stopped")),
        "{err}"
    );
    assert_clean(&tag);
}

#[test]
fn another_local_user_can_neither_squat_nor_break_a_users_runs() {
    let medium = fixture_path("medium.toml");
    // A private /dev/shm open to all users, as the machine's is, and a copy
    // of the binary the second user (nobody) can run.
    let script = format!(
        r#"
        cd / && mount -t tmpfs -o mode=1777 tmpfs /dev/shm || exit 99
        b=$(mktemp -d) && mount -t tmpfs -o mode=755 tmpfs "$b" && cp "$SWARM" "$b/swarm" || exit 99
        other="setpriv --reuid=65534 --regid=65534 --clear-groups"
        $other true || exit 99
        me=$(id -u)
        $other mkdir /dev/shm/swarm-$me && "$b/swarm" run --set robots=2; echo "squatted=$?"
        rmdir /dev/shm/swarm-$me
        "$b/swarm" run {medium} --domain-tag hmedium --json > "$b/out.json" & run=$!
        while ! ls /dev/shm | grep -q global_mgmt; do sleep 0.05; done
        sleep 0.5
        for f in /dev/shm/*global_mgmt; do
            $other sh -c "printf '\377\377\377\377\377\377\377\377\377\377\377\377\377\377\377\377' > $f" 2>/dev/null
            echo "tamper=$?"
        done
        $other ls /dev/shm/swarm-$me >/dev/null 2>&1; echo "listed=$?"
        $other "$b/swarm" run --set robots=2 >/dev/null; echo "other=$?"
        "$b/swarm" control hmedium stop >/dev/null 2>&1; echo "stopped=$?"
        wait $run; echo "run=$?"
        ls -A /dev/shm | wc -l | sed 's/^ *//; s/^/left=/'
    "#,
        medium = medium.display()
    );
    let Some(o) = in_private_mounts(&script) else {
        return;
    };
    let text = String::from_utf8_lossy(&o.stdout);
    let err = stderr(&o);
    if o.status.code() == Some(99) {
        eprintln!("skipped: no tmpfs, or no second user (setpriv to uid 65534) here: {err}");
        return;
    }
    assert!(text.contains("squatted=3"), "{text}\n{err}");
    assert!(
        err.contains("is not this user's own private folder"),
        "{err}"
    );
    assert!(
        text.contains("tamper=") && !text.contains("tamper=0"),
        "{text}\n{err}"
    );
    assert!(
        text.contains("listed=2") || text.contains("listed=1"),
        "{text}"
    );
    assert!(text.contains("other=0"), "{text}\n{err}");
    // Stopped by its user (0), or already at its horizon (3): either way
    // it was never broken by the other user.
    assert!(
        text.contains("stopped=0") || text.contains("stopped=3"),
        "{text}\n{err}"
    );
    assert!(text.contains("run=0"), "{text}\n{err}");
    assert!(text.contains("left=0"), "{text}\n{err}");
}
