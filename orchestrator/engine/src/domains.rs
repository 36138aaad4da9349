//! What dead runs leave behind, removed: the stale domains of any run
//! (nobody holds their lock), and everything of the domains tagged so (a
//! dead campaign's, found by its domain tag): their processes killed,
//! their shared-memory files and root folders removed.

use swarm_protocol::domain::{PREFIX_STEM, has_tag, roots_dir, shm_entries_with_prefix};

/// Removes every stale domain of this user: those whose lock nobody holds.
pub fn remove_stale() {
    swarm_protocol::domain::remove_stale(None);
}

/// Kills any process of the domains tagged `tag` and removes the domains'
/// files (the parent-death signal normally killed the processes already).
pub fn remove_tagged(tag: &str) {
    for p in crate::procs::in_domains(tag) {
        if let Some(pid) = rustix::process::Pid::from_raw(p.pid as i32) {
            let _ = rustix::process::kill_process(pid, rustix::process::Signal::KILL);
        }
    }
    for path in shm_entries_with_prefix(PREFIX_STEM) {
        if path
            .file_name()
            .is_some_and(|n| has_tag(&n.to_string_lossy(), tag))
        {
            let _ = std::fs::remove_file(path);
        }
    }
    if let Ok(entries) = std::fs::read_dir(roots_dir(None)) {
        for e in entries.filter_map(Result::ok) {
            if has_tag(&e.file_name().to_string_lossy(), tag) {
                let _ = std::fs::remove_dir_all(e.path());
            }
        }
    }
}
