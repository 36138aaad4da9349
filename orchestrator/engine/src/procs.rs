//! The machine's processes, read from /proc: to find a run's children by
//! the domain on their command line (a resumed campaign, the benchmark's
//! memory probe, the end-to-end tests).

/// A live process and its command line (arguments joined by spaces).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Process {
    pub pid: u32,
    pub cmdline: String,
}

/// Every process with a command line (zombies have none).
pub fn processes() -> Vec<Process> {
    let Ok(dir) = std::fs::read_dir("/proc") else {
        return Vec::new();
    };
    dir.filter_map(Result::ok)
        .filter_map(|entry| {
            let pid = entry.file_name().to_str()?.parse().ok()?;
            let cmdline = std::fs::read(entry.path().join("cmdline")).ok()?;
            (!cmdline.is_empty()).then(|| Process {
                pid,
                cmdline: String::from_utf8_lossy(&cmdline).replace('\0', " "),
            })
        })
        .collect()
}

/// The processes whose command line names a domain tagged `tag`: the
/// children of the runs so tagged.
pub fn in_domains(tag: &str) -> Vec<Process> {
    processes()
        .into_iter()
        .filter(|p| {
            p.cmdline
                .split_once("--domain ")
                .and_then(|(_, rest)| rest.split_whitespace().next())
                .is_some_and(|prefix| swarm_protocol::domain::has_tag(prefix, tag))
        })
        .collect()
}

/// The parent of `pid`, if it is alive.
pub fn parent_of(pid: u32) -> Option<u32> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // After the parenthesised name: state, then the parent's pid.
    let (_, rest) = stat.rsplit_once(')')?;
    rest.split_whitespace().nth(1)?.parse().ok()
}

/// Whether `pid` is stopped (SIGSTOP, SIGTSTP, a debugger): its state in
/// /proc is `T` or `t`.
pub fn is_stopped(pid: u32) -> bool {
    let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else {
        return false;
    };
    stat.rsplit_once(')')
        .and_then(|(_, rest)| rest.split_whitespace().next())
        .is_some_and(|state| state == "T" || state == "t")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_itself_and_its_parent() {
        let me = std::process::id();
        assert!(processes().iter().any(|p| p.pid == me));
        assert_eq!(parent_of(me), Some(std::os::unix::process::parent_id()));
    }
}
