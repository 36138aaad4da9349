//! Robots on other hosts: `swarm host` daemons started on this machine,
//! each serving its runs in domains of its own, reached over 127.0.0.1
//! with a token, and a run's robots split between home and them.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::harness::{
    SWARM, TempDir, assert_clean, command, deterministic_part, fresh_tag, json_of, send, spawn,
    stderr, swarm, wait_for, wait_with_deadline,
};

/// A token for one test, long enough for `swarm host`.
fn token() -> String {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_nanos();
    format!("t{:x}{:x}", std::process::id(), nanos)
}

/// A `swarm host` of the test's, killed on drop.
struct Host {
    child: Option<Child>,
    address: String,
    /// Its runs' domains carry this tag.
    tag: String,
    log: Arc<Mutex<String>>,
}

impl Host {
    fn start(test: &str, token: &str, args: &[&str], dir: &Path) -> Self {
        Self::start_in(None, "127.0.0.1", test, token, args, dir)
    }

    /// Started inside network namespace `netns` (none: here), listening
    /// on `ip`.
    fn start_in(
        netns: Option<&str>,
        ip: &str,
        test: &str,
        token: &str,
        args: &[&str],
        dir: &Path,
    ) -> Self {
        // "hd...": told apart from the runs' own tags at a glance.
        let tag = fresh_tag(&format!("hd{test}"));
        let listen = format!("{ip}:0");
        let mut c = match netns {
            Some(ns) => {
                let mut c = command("ip");
                c.args(["netns", "exec", ns, SWARM]);
                c
            }
            None => command(SWARM),
        };
        c.args(["host", "--listen", &listen, "--domain-tag", &tag])
            .args(args)
            .env("SWARM_HOST_TOKEN", token)
            .current_dir(dir);
        let mut child = c.spawn().expect("swarm host starts");
        let err = child.stderr.take().expect("piped");
        let log = Arc::new(Mutex::new(String::new()));
        let (tx, rx) = std::sync::mpsc::channel();
        let kept = log.clone();
        std::thread::spawn(move || {
            for line in BufReader::new(err).lines().map_while(Result::ok) {
                if let Some(address) = line.strip_prefix("swarm host: listening on ") {
                    let _ = tx.send(address.to_string());
                }
                let mut log = kept.lock().unwrap();
                log.push_str(&line);
                log.push('\n');
            }
        });
        let address = rx
            .recv_timeout(Duration::from_secs(20))
            .unwrap_or_else(|_| panic!("swarm host did not listen: {}", log.lock().unwrap()));
        Self {
            child: Some(child),
            address,
            tag,
            log,
        }
    }

    fn pid(&self) -> u32 {
        self.child.as_ref().expect("running").id()
    }

    fn log(&self) -> String {
        self.log.lock().unwrap().clone()
    }

    /// Stops it as a user would (SIGTERM) and waits for it to end.
    fn stop(mut self) {
        if let Some(mut child) = self.child.take() {
            send("TERM", child.id());
            let _ = child.wait();
        }
    }
}

impl Drop for Host {
    /// SIGTERM first, so that the host removes its runs' files (a SIGKILL
    /// leaves them to the next swarm on the machine), SIGKILL after 5 s.
    fn drop(&mut self) {
        if let Some(mut child) = self.child.take() {
            send("TERM", child.id());
            let end = Instant::now() + Duration::from_secs(5);
            while child.try_wait().ok().flatten().is_none() && Instant::now() < end {
                std::thread::sleep(Duration::from_millis(10));
            }
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// Nothing of a host's runs is left: its processes end first and its
/// files go right after, so both are waited for.
fn assert_host_clean(tag: &str) {
    let left = wait_for(Duration::from_secs(5), || {
        let files = crate::harness::leftovers_of(tag);
        files.is_empty().then_some(()).ok_or(files.len())
    });
    assert!(left.is_ok(), "the host's runs left {left:?} files");
    assert_clean(tag);
}

/// A scenario file in `dir`: `body`, then `hosts` as `[[host]]` tables of
/// (name, address, robots).
fn scenario(dir: &Path, name: &str, body: &str, hosts: &[(&str, &str, &str)]) -> PathBuf {
    let mut text = body.to_string();
    for (host, address, robots) in hosts {
        text.push_str(&format!(
            "\n[[host]]\nname = \"{host}\"\naddress = \"{address}\"\nrobots = {robots}\n"
        ));
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `swarm run FILE --out OUT --json` with the token, to its end.
fn run_with_token(
    tag: &str,
    token: &str,
    file: &Path,
    out: &Path,
    extra: &[&str],
) -> std::process::Output {
    let mut args = vec![
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--json",
    ];
    args.extend(extra);
    let mut c = swarm(tag, &args);
    c.env("SWARM_HOST_TOKEN", token);
    wait_with_deadline(spawn(c), Duration::from_secs(120))
}

const TWENTY: &str = "robots = 20\nmax_time_s = 60\n";

/// The same run on this machine alone, as the reference.
fn one_host_run(dir: &Path, body: &str) -> PathBuf {
    let file = scenario(dir, "one.toml", body, &[]);
    let out = dir.join("one");
    let tag = fresh_tag("onehost");
    let o = swarm(
        &tag,
        &[
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    )
    .output()
    .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_clean(&tag);
    out
}

fn assert_same_run(a: &Path, b: &Path) {
    for file in ["trajectory.csv", "connectivity.csv"] {
        assert!(
            read(&a.join(file)) == read(&b.join(file)),
            "{file} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
    let summary = |d: &Path| {
        deterministic_part(&serde_json::from_str(&read(&d.join("summary.json"))).unwrap())
    };
    assert_eq!(summary(a), summary(b));
}

#[test]
fn robots_on_a_second_host_give_the_one_host_run_byte_for_byte() {
    let dir = TempDir::new("hosts2");
    let token = token();
    let host = Host::start("hostsb", &token, &[], dir.path());
    let reference = one_host_run(dir.path(), TWENTY);
    let file = scenario(
        dir.path(),
        "two.toml",
        TWENTY,
        &[("b", &host.address, "[\"11-20\"]")],
    );
    for attempt in 0..2 {
        let out = dir.path().join(format!("two{attempt}"));
        let tag = fresh_tag("hosts2");
        let o = run_with_token(&tag, &token, &file, &out, &[]);
        assert!(o.status.success(), "{}\nhost: {}", stderr(&o), host.log());
        assert_eq!(json_of(&o)["alive"], 20);
        assert_same_run(&reference, &out);
        assert_clean(&tag);
    }
    // The host served both runs and removed everything of them.
    wait_for(Duration::from_secs(5), || {
        let log = host.log();
        (log.matches(" ended").count() == 2)
            .then_some(())
            .ok_or(log)
    })
    .expect("the host ended both runs");
    assert_host_clean(&host.tag);
    host.stop();
}

#[test]
fn a_robot_on_another_host_sends_and_hears_as_at_home() {
    let dir = TempDir::new("hostsradio");
    let token = token();
    let host = Host::start("hostsr", &token, &[], dir.path());
    // Consensus over a lossy, delayed radio: every value depends on every
    // message, so one lost or late across the link would show.
    let body = "robots = 10\nmax_time_s = 30\n[task]\nkind = \"consensus\"\nrange_km = 12.0\n\
                [radio]\nloss_probability = 0.2\ndelay_ticks = 1\n";
    let reference = one_host_run(dir.path(), body);
    let file = scenario(
        dir.path(),
        "two.toml",
        body,
        &[("b", &host.address, "[\"6-10\"]")],
    );
    let out = dir.path().join("two");
    let tag = fresh_tag("hostsradio");
    let o = run_with_token(&tag, &token, &file, &out, &[]);
    assert!(o.status.success(), "{}\nhost: {}", stderr(&o), host.log());
    assert_same_run(&reference, &out);
    for file in ["radio.csv", "task.csv", "agent_values.csv"] {
        assert!(
            read(&reference.join(file)) == read(&out.join(file)),
            "{file} differs across hosts"
        );
    }
    // Robots of the host heard and were heard.
    let summary: serde_json::Value =
        serde_json::from_str(&read(&out.join("summary.json"))).unwrap();
    assert!(summary["radio"]["by_robot"]["8"]["heard"].as_u64().unwrap() > 0);
    assert_clean(&tag);
    host.stop();
}

#[test]
fn robots_spread_over_three_hosts_give_the_one_host_run() {
    let dir = TempDir::new("hosts3");
    let token = token();
    let b = Host::start("hostsb", &token, &[], dir.path());
    let c = Host::start("hostsc", &token, &[], dir.path());
    let reference = one_host_run(dir.path(), TWENTY);
    let file = scenario(
        dir.path(),
        "three.toml",
        TWENTY,
        &[
            ("b", &b.address, "[1, \"8-13\"]"),
            ("c", &c.address, "[\"14-20\"]"),
        ],
    );
    let out = dir.path().join("three");
    let tag = fresh_tag("hosts3");
    let o = run_with_token(&tag, &token, &file, &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same_run(&reference, &out);
    assert_clean(&tag);
    // Stopped as a user would: each host removes its runs before it ends.
    let (b_tag, c_tag) = (b.tag.clone(), c.tag.clone());
    b.stop();
    c.stop();
    assert_host_clean(&b_tag);
    assert_host_clean(&c_tag);
}

/// The test's Python environment on PATH (for a host's `python3`).
fn python_path() -> std::ffi::OsString {
    let python = crate::python::python();
    let bin = python.parent().unwrap().to_path_buf();
    let path = std::env::var_os("PATH").unwrap_or_default();
    let mut paths = vec![bin];
    paths.extend(std::env::split_paths(&path));
    std::env::join_paths(paths).unwrap()
}

#[test]
fn python_agents_on_a_remote_host_give_the_same_run() {
    let dir = TempDir::new("hostspy");
    // One [[agent]] for the host's robots, with params that change what
    // they do: the host must start each with them.
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/python");
    let token = token();
    // The host runs its own copy of the program, from its folder, found
    // through its own PATH: the run names the command, never a path.
    let tag = fresh_tag("hostspy");
    let mut c = command(SWARM);
    c.args([
        "host",
        "--listen",
        "127.0.0.1:0",
        "--domain-tag",
        &tag,
        "--allow",
        "python3 params.py",
    ])
    .env("SWARM_HOST_TOKEN", &token)
    .env("PATH", python_path())
    .current_dir(&examples);
    let mut child = c.spawn().unwrap();
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let address = loop {
        let line = lines
            .next()
            .expect("swarm host says where it listens")
            .unwrap();
        if let Some(a) = line.strip_prefix("swarm host: listening on ") {
            break a.to_string();
        }
    };
    std::thread::spawn(move || for _ in lines {});
    let host = Host {
        child: Some(child),
        address,
        tag,
        log: Arc::default(),
    };
    let agents = format!(
        "\n[[agent]]\nrobots = [\"11-20\"]\ncommand = [\"python3\", \"params.py\"]\nfolder = \"{}\"\nparams = {{ gain = 0.75 }}\n",
        examples.display()
    );
    let body = format!("{TWENTY}{agents}");
    let reference = {
        let file = scenario(dir.path(), "one.toml", &body, &[]);
        let out = dir.path().join("one");
        let tag = fresh_tag("hostspy");
        let o = swarm(
            &tag,
            &[
                "run",
                file.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
        )
        .env("PATH", python_path())
        .output()
        .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        assert_clean(&tag);
        out
    };
    let file = scenario(
        dir.path(),
        "two.toml",
        &body,
        &[("b", &host.address, "[\"11-20\"]")],
    );
    let out = dir.path().join("two");
    let tag = fresh_tag("hostspy");
    let o = run_with_token(&tag, &token, &file, &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same_run(&reference, &out);
    assert_clean(&tag);
    host.stop();
}

#[test]
fn a_campaign_with_a_host_gives_the_one_host_tables() {
    let dir = TempDir::new("hostscamp");
    let token = token();
    let host = Host::start("hostscamp", &token, &[], dir.path());
    let campaign = |name: &str, hosts: &str| {
        let path = dir.path().join(name);
        std::fs::write(
            &path,
            format!(
                "runs = 3\nseed = 5\n[base]\nrobots = 8\nmax_time_s = 40\n{hosts}\n[grid]\n\"controller.kind\" = [\"P\", \"R\"]\n"
            ),
        )
        .unwrap();
        path
    };
    let tables = |file: &Path, out: &str, with_token: bool| {
        let out = dir.path().join(out);
        let mut c = command(SWARM);
        c.args([
            "campaign",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--jobs",
            "1",
        ]);
        if with_token {
            c.env("SWARM_HOST_TOKEN", &token);
        }
        let o = wait_with_deadline(spawn(c), Duration::from_secs(300));
        assert!(o.status.success(), "{}", stderr(&o));
        assert_clean(&crate::campaigns::campaign_tag(&stderr(&o)));
        crate::campaigns::table_without_wall_time(&out)
    };
    let one = tables(&campaign("one.toml", ""), "one", false);
    let hosts = format!(
        "[[base.host]]\nname = \"b\"\naddress = \"{}\"\nrobots = [\"5-8\"]\n",
        host.address
    );
    let two = tables(&campaign("two.toml", &hosts), "two", true);
    assert_eq!(one, two);
    host.stop();
}

/// A run of 20 robots, 11-20 on `host`, long enough to be hit mid-run.
fn long_run_across(dir: &Path, host: &Host, max_time_s: u32, extra: &str) -> PathBuf {
    scenario(
        dir,
        "long.toml",
        &format!(
            "robots = 20\nmax_time_s = {max_time_s}\n[controller]\nkind = \"static\"\n{extra}"
        ),
        &[("b", &host.address, "[\"11-20\"]")],
    )
}

/// Waits until the run's stderr-free progress shows ticks: its robots on
/// the host are running (their processes exist on the host's side).
fn wait_for_remote_robots(host: &Host) {
    wait_for(Duration::from_secs(30), || {
        let n = crate::harness::processes_with(&host.tag).len();
        (n >= 10).then_some(()).ok_or(n)
    })
    .expect("the host's robots started");
}

fn host_lost_deaths(summary: &serde_json::Value) -> Vec<u64> {
    summary["deaths"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|d| d["cause"] == "host-lost")
        .map(|d| d["robot"].as_u64().unwrap())
        .collect()
}

#[test]
fn a_killed_host_loses_its_robots_and_the_run_goes_on() {
    let dir = TempDir::new("hostkill");
    let token = token();
    let host = Host::start("hostkill", &token, &[], dir.path());
    let file = long_run_across(
        dir.path(),
        &host,
        3000,
        "[clock]\nmode = \"realtime\"\ntime_scale = 300\n",
    );
    let out = dir.path().join("out");
    let tag = fresh_tag("hostkill");
    let mut c = swarm(
        &tag,
        &[
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--json",
        ],
    );
    c.env("SWARM_HOST_TOKEN", &token);
    let run = spawn(c);
    wait_for_remote_robots(&host);
    std::thread::sleep(Duration::from_millis(500));
    let killed = Instant::now();
    send("KILL", host.pid());
    let o = wait_with_deadline(run, Duration::from_secs(120));
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = json_of(&o);
    assert_eq!(
        host_lost_deaths(&summary),
        (11..=20).collect::<Vec<_>>(),
        "{summary}"
    );
    // Its robots died with it; what they left is removed by the next
    // swarm on that machine (here: the next host).
    let host_tag = host.tag.clone();
    drop(host);
    wait_for(Duration::from_secs(5), || {
        let p = crate::harness::processes_with(&host_tag);
        p.is_empty().then_some(()).ok_or(p)
    })
    .expect("the killed host's robots died with it");
    let next = Host::start("hostkill", &token, &[], dir.path());
    assert_host_clean(&host_tag);
    assert_clean(&tag);
    next.stop();
    let _ = killed;
}

#[test]
fn a_stopped_host_is_lost_within_the_lease_and_cleans_up_when_it_wakes() {
    let dir = TempDir::new("hoststop");
    let token = token();
    let host = Host::start("hoststop", &token, &[], dir.path());
    let file = long_run_across(
        dir.path(),
        &host,
        3000,
        "[clock]\nmode = \"realtime\"\ntime_scale = 300\n",
    );
    let out = dir.path().join("out");
    let tag = fresh_tag("hoststop");
    let mut c = swarm(
        &tag,
        &[
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--json",
        ],
    );
    c.env("SWARM_HOST_TOKEN", &token);
    let run = spawn(c);
    wait_for_remote_robots(&host);
    std::thread::sleep(Duration::from_millis(500));
    // A partition: the host says nothing more, its robots live on.
    send("STOP", host.pid());
    let o = wait_with_deadline(run, Duration::from_secs(120));
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = json_of(&o);
    assert_eq!(
        host_lost_deaths(&summary),
        (11..=20).collect::<Vec<_>>(),
        "{summary}"
    );
    assert_clean(&tag);
    // Woken, it finds home gone and removes the run; it is not reattached.
    send("CONT", host.pid());
    assert_host_clean(&host.tag);
    wait_for(Duration::from_secs(5), || {
        let log = host.log();
        log.contains(" ended").then_some(()).ok_or(log)
    })
    .expect("the host ended the run");
    host.stop();
}

#[test]
fn a_killed_orchestrator_is_left_by_its_host_within_the_lease() {
    let dir = TempDir::new("hostorch");
    let token = token();
    let host = Host::start("hostorch", &token, &[], dir.path());
    // Lockstep, 100,000 ticks: far longer than the test.
    let file = long_run_across(dir.path(), &host, 100_000, "");
    let tag = fresh_tag("hostorch");
    let mut c = swarm(&tag, &["run", file.to_str().unwrap()]);
    c.env("SWARM_HOST_TOKEN", &token);
    let run = spawn(c);
    wait_for_remote_robots(&host);
    // Ticking by then: the short lease holds (start-up has a longer one).
    std::thread::sleep(Duration::from_secs(1));
    let pid = run.id();
    send("KILL", pid);
    drop(run);
    // Within the lease (0.5 s) and its cleanup: nothing of the run left
    // on the host.
    assert_host_clean(&host.tag);
    // The host serves on; the next run at home removes what the killed
    // orchestrator left there.
    let again = scenario(
        dir.path(),
        "again.toml",
        TWENTY,
        &[("b", &host.address, "[\"11-20\"]")],
    );
    let out = dir.path().join("again");
    let next = fresh_tag("hostorch");
    let o = run_with_token(&next, &token, &again, &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_clean(&tag);
    assert_clean(&next);
    host.stop();
}

/// `swarm run` of `file` that must fail with `code`, its message naming
/// `words`, with nothing started anywhere.
fn refused(file: &Path, token: &str, extra: &[&str], code: i32, words: &[&str], hosts: &[&Host]) {
    let tag = fresh_tag("hostbad");
    let mut args = vec!["run", file.to_str().unwrap()];
    args.extend(extra);
    let mut c = swarm(&tag, &args);
    c.env("SWARM_HOST_TOKEN", token);
    let started = Instant::now();
    let o = wait_with_deadline(spawn(c), Duration::from_secs(60));
    let text = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "{text}");
    assert!(
        started.elapsed() < Duration::from_secs(30),
        "took {:?}",
        started.elapsed()
    );
    for w in words {
        assert!(text.contains(w), "{w:?} not in: {text}");
    }
    assert_clean(&tag);
    for h in hosts {
        assert_host_clean(&h.tag);
        assert!(!h.log().contains("accepted"), "{}", h.log());
    }
}

#[test]
fn bad_hosts_are_refused_naming_the_host_and_nothing_starts() {
    let dir = TempDir::new("hostbad");
    let token = token();
    let host = Host::start("hostbad", &token, &[], dir.path());
    let addr = host.address.clone();
    let two = scenario(
        dir.path(),
        "two.toml",
        TWENTY,
        &[("b", &addr, "[\"11-20\"]")],
    );
    // Scenario errors: exit 2.
    refused(
        &two,
        &token,
        &["--host", "z=127.0.0.1:1"],
        2,
        &["no host is named \"z\"", "b"],
        &[&host],
    );
    let both = scenario(
        dir.path(),
        "both.toml",
        TWENTY,
        &[("b", &addr, "[\"11-15\"]"), ("c", &addr, "[15]")],
    );
    refused(
        &both,
        &token,
        &[],
        2,
        &["robot 15 is on two hosts: \"b\" and \"c\""],
        &[&host],
    );
    let out_of_range = scenario(
        dir.path(),
        "range.toml",
        TWENTY,
        &[("b", &addr, "[\"15-25\"]")],
    );
    refused(
        &out_of_range,
        &token,
        &[],
        2,
        &["host \"b\": no such robot"],
        &[&host],
    );
    // Hosts that cannot serve: exit 3, within 30 s.
    let nobody = {
        let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        l.local_addr().unwrap().to_string()
    };
    refused(
        &two,
        &token,
        &["--host", &format!("b={nobody}")],
        3,
        &["host \"b\"", "cannot reach it"],
        &[&host],
    );
    refused(
        &two,
        "another-token-0123456789",
        &[],
        3,
        &["host \"b\"", "refused the connection"],
        &[&host],
    );
    let agent = format!("{TWENTY}\n[[agent]]\nid = 12\ncommand = [\"python3\", \"evil.py\"]\n");
    let with_agent = scenario(
        dir.path(),
        "agent.toml",
        &agent,
        &[("b", &addr, "[\"11-20\"]")],
    );
    refused(
        &with_agent,
        &token,
        &[],
        3,
        &[
            "host \"b\"",
            "robot 12's program `python3 evil.py` is not in this host's --allow list",
        ],
        &[&host],
    );
    host.stop();
}

#[test]
fn swarm_host_refuses_a_missing_or_public_token() {
    let dir = TempDir::new("hosttok");
    let o = command(SWARM)
        .args(["host", "--listen", "127.0.0.1:0"])
        .env_remove("SWARM_HOST_TOKEN")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("no token"), "{}", stderr(&o));
    // Set but unusable: named for what it is, not as no token.
    for (token, why) in [
        (
            "short",
            "SWARM_HOST_TOKEN: a token has at least 16 characters",
        ),
        (
            "0123456789:abcdef0123",
            "SWARM_HOST_TOKEN: a token has no spaces, colons or control characters",
        ),
    ] {
        let o = command(SWARM)
            .args(["host", "--listen", "127.0.0.1:0"])
            .env("SWARM_HOST_TOKEN", token)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains(why), "{token}: {}", stderr(&o));
        assert!(!stderr(&o).contains("no token"), "{}", stderr(&o));
    }
    let file = dir.path().join("token");
    std::fs::write(&file, "0123456789abcdef0123\n").unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&file, std::fs::Permissions::from_mode(0o644)).unwrap();
    let o = command(SWARM)
        .args([
            "host",
            "--listen",
            "127.0.0.1:0",
            "--token-file",
            file.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("others may read it"), "{}", stderr(&o));
    let _ = Command::new("true").status();
}

/// A realtime run of 20 static robots for 100 ticks, 11-20 on `host`
/// behind a link that delays each message 5 ms each way.
fn realtime_with_a_slow_link(dir: &Path, host: &Host, time_scale: u32) -> PathBuf {
    scenario(
        dir,
        &format!("rt{time_scale}.toml"),
        &format!(
            "robots = 20\nmax_time_s = 100\n[controller]\nkind = \"static\"\n\
             [clock]\nmode = \"realtime\"\ntime_scale = {time_scale}\n"
        ),
        &[],
    )
    .with_host(host, "network = { delay = { fixed_ms = 5 } }")
}

trait WithHost {
    fn with_host(self, host: &Host, extra: &str) -> PathBuf;
}

impl WithHost for PathBuf {
    /// Appends host `b` (robots 11-20) with `extra` keys to the file.
    fn with_host(self, host: &Host, extra: &str) -> PathBuf {
        let mut text = read(&self);
        text.push_str(&format!(
            "\n[[host]]\nname = \"b\"\naddress = \"{}\"\nrobots = [\"11-20\"]\n{extra}\n",
            host.address
        ));
        std::fs::write(&self, text).unwrap();
        self
    }
}

fn host_timing<'a>(summary: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    summary["timing"]["hosts"]
        .as_array()
        .unwrap_or_else(|| panic!("no timing by host: {summary}"))
        .iter()
        .find(|h| h["host"] == name)
        .unwrap_or_else(|| panic!("no timing of {name}: {summary}"))
}

#[test]
fn a_5_ms_link_is_in_time_at_50_ms_ticks_and_late_at_10_ms() {
    let _machine = crate::harness::machine_lock();
    let dir = TempDir::new("hostrt");
    let token = token();
    let host = Host::start("hostrt", &token, &[], dir.path());
    // 50 ms ticks: the 10 ms round trip fits. On a loaded machine a tick
    // may still come late to all of a host's robots at once (one late
    // wake-up): allow 5 a robot, as below for home, far from the fast
    // case's every tick.
    let file = realtime_with_a_slow_link(dir.path(), &host, 20);
    let tag = fresh_tag("hostrt");
    let o = run_with_token(&tag, &token, &file, &dir.path().join("slow"), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = json_of(&o);
    let (home, b) = (host_timing(&s, "home"), host_timing(&s, "b"));
    assert!(b["missed"].as_u64().unwrap() <= 10 * 5, "b missed: {s}");
    assert!(
        home["missed"].as_u64().unwrap() <= 10 * 5,
        "home missed: {s}"
    );
    // The link's 5 ms each way are in b's latencies, not in home's.
    assert!(b["latency_us"]["p50"].as_u64().unwrap() >= 10_000, "{b}");
    assert!(
        home["latency_us"]["p50"].as_u64().unwrap() < 10_000,
        "{home}"
    );
    assert_clean(&tag);
    // 10 ms ticks: a command cut off 9 ms after its detections cannot
    // make a 10 ms round trip: b's robots miss every tick, home's do not.
    let file = realtime_with_a_slow_link(dir.path(), &host, 100);
    let tag = fresh_tag("hostrt");
    let o = run_with_token(&tag, &token, &file, &dir.path().join("fast"), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = json_of(&o);
    let home = host_timing(&s, "home");
    // Ticks 1..=99 are on the clock (tick 0 is the warm-up, 100 the end).
    // A tick the emulator itself published late (a loaded machine) counts
    // its misses apart, as the emulator's.
    let b_missed: u64 = s["timing"]["robots"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["id"].as_u64().unwrap() > 10)
        .map(|r| r["missed"].as_u64().unwrap() + r["missed_during_stalls"].as_u64().unwrap())
        .sum();
    assert!(b_missed >= 10 * 95, "b missed {b_missed} of 990: {s}");
    assert!(
        home["missed"].as_u64().unwrap() <= 10 * 5,
        "home missed: {s}"
    );
    assert_clean(&tag);
    host.stop();
}

/// A network namespace of the test's own, joined to this one by a veth
/// pair on a /30 of its own; removed (and its link with it) on drop.
struct Netns {
    name: String,
    here: String,
    there: String,
}

impl Netns {
    /// Made with `ip`, or why it could not be (no privilege, no iproute2).
    fn make() -> Result<Self, String> {
        let id = std::process::id() % 100_000;
        let subnet = 10 + id % 240;
        let ns = Self {
            name: format!("swarmh{id}"),
            here: format!("10.213.{subnet}.1"),
            there: format!("10.213.{subnet}.2"),
        };
        let (outer, inner) = (format!("swh{id}o"), format!("swh{id}i"));
        let steps: Vec<Vec<String>> = [
            vec!["netns", "add", &ns.name],
            vec![
                "link", "add", &outer, "type", "veth", "peer", "name", &inner,
            ],
            vec!["link", "set", &inner, "netns", &ns.name],
            vec!["addr", "add", &format!("{}/30", ns.here), "dev", &outer],
            vec!["link", "set", &outer, "up"],
            vec![
                "netns",
                "exec",
                &ns.name,
                "ip",
                "addr",
                "add",
                &format!("{}/30", ns.there),
                "dev",
                &inner,
            ],
            vec!["netns", "exec", &ns.name, "ip", "link", "set", &inner, "up"],
            vec!["netns", "exec", &ns.name, "ip", "link", "set", "lo", "up"],
        ]
        .into_iter()
        .map(|step| step.into_iter().map(str::to_string).collect())
        .collect();
        for step in steps {
            let out = Command::new("ip")
                .args(&step)
                .output()
                .map_err(|e| format!("ip: {e}"))?;
            if !out.status.success() {
                return Err(format!(
                    "`ip {}`: {}",
                    step.join(" "),
                    String::from_utf8_lossy(&out.stderr).trim()
                ));
            }
        }
        Ok(ns)
    }
}

impl Drop for Netns {
    fn drop(&mut self) {
        // Deleting the namespace deletes its end of the pair, and so both.
        let _ = Command::new("ip")
            .args(["netns", "del", &self.name])
            .status();
    }
}

#[test]
fn a_host_in_another_network_namespace_gives_the_one_host_run() {
    let ns = match Netns::make() {
        Ok(ns) => ns,
        Err(why) => {
            eprintln!("skipped: cannot make a network namespace with a veth pair here: {why}");
            return;
        }
    };
    let dir = TempDir::new("hostns");
    let token = token();
    let host = Host::start_in(Some(&ns.name), &ns.there, "hostns", &token, &[], dir.path());
    assert!(host.address.starts_with(&ns.there), "{}", host.address);
    let reference = one_host_run(dir.path(), TWENTY);
    let file = scenario(
        dir.path(),
        "ns.toml",
        TWENTY,
        &[("b", &host.address, "[\"11-20\"]")],
    );
    let out = dir.path().join("ns");
    let tag = fresh_tag("hostns");
    let o = run_with_token(&tag, &token, &file, &out, &[]);
    assert!(o.status.success(), "{}\nhost: {}", stderr(&o), host.log());
    assert_same_run(&reference, &out);
    assert_clean(&tag);
    host.stop();
    drop(ns);
}

/// Values an agent logs on another host come home with its commands: the
/// run's agent_values.csv and its summary are the one-host run's.
#[test]
fn agent_values_of_robots_on_a_host_reach_home_as_on_one_machine() {
    let dir = TempDir::new("hostsval");
    let token = token();
    let fixture = PathBuf::from(SWARM)
        .parent()
        .unwrap()
        .join("examples/values-agent")
        .display()
        .to_string();
    let allow = format!("{fixture} --from-tick 2");
    let host = Host::start("hostsval", &token, &["--allow", &allow], dir.path());
    let agents: String = [5, 12, 17]
        .iter()
        .map(|id| {
            format!("\n[[agent]]\nid = {id}\ncommand = [{fixture:?}, \"--from-tick\", \"2\"]\n")
        })
        .collect();
    let body = format!("{TWENTY}{agents}");
    let reference = one_host_run(dir.path(), &body);
    // Robots 12 and 17 log on the host, robot 5 at home.
    let file = scenario(
        dir.path(),
        "two.toml",
        &body,
        &[("b", &host.address, "[\"11-20\"]")],
    );
    let out = dir.path().join("two");
    let tag = fresh_tag("hostsval");
    let o = run_with_token(&tag, &token, &file, &out, &[]);
    assert!(o.status.success(), "{}\nhost: {}", stderr(&o), host.log());
    assert_same_run(&reference, &out);
    let values = read(&out.join("agent_values.csv"));
    assert_eq!(values, read(&reference.join("agent_values.csv")));
    for robot in [5, 12, 17] {
        assert!(
            values.contains(&format!("\n2,{robot},tick,2")),
            "robot {robot}: {values}"
        );
    }
    assert_clean(&tag);
    host.stop();
}

#[test]
fn the_hosts_token_is_in_no_process_a_run_starts() {
    let _machine = crate::harness::machine_lock();
    let tag = fresh_tag("tokenenv");
    let token = "0123456789abcdef0123456789abcdef";
    // A run long enough to look at: paced at 20 ticks a second.
    let mut c = swarm(
        &tag,
        &[
            "run",
            "--set",
            "robots=3",
            "--set",
            "max_time_s=400",
            "--live",
            "0",
            "--live-rate",
            "20",
        ],
    );
    c.env("SWARM_HOST_TOKEN", token);
    let run = crate::harness::spawn(c);
    let children = crate::harness::wait_for(std::time::Duration::from_secs(30), || {
        let children = crate::harness::children_of(run.id());
        match children.len() >= 5 {
            true => Ok(children),
            false => Err(()),
        }
    })
    .expect("the world, the radar and three robots started");
    for (pid, cmdline) in &children {
        let environ = std::fs::read(format!("/proc/{pid}/environ")).unwrap_or_default();
        let text = String::from_utf8_lossy(&environ);
        assert!(
            !text.split('\0').any(|v| v.starts_with("SWARM_HOST_TOKEN=")),
            "{cmdline} (pid {pid}) has the token"
        );
    }
    let own = std::fs::read(format!("/proc/{}/environ", run.id())).unwrap();
    assert!(
        String::from_utf8_lossy(&own).contains("SWARM_HOST_TOKEN="),
        "the orchestrator itself keeps it (it speaks to the hosts)"
    );
    crate::harness::send("TERM", run.id());
    let out = crate::harness::wait_with_deadline(run, std::time::Duration::from_secs(60));
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    assert_clean(&tag);
}
