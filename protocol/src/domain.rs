//! One iceoryx2 domain per run: its own file prefix (shared memory in
//! /dev/shm) and its own root path (service and node files), so that runs on
//! one machine never see each other, and removing a run's resources is
//! removing exactly the files of its domain, whatever state its processes
//! died in.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

use iceoryx2::config::Config;
use iceoryx2::prelude::{FileName, SemanticString};

/// Where POSIX shared memory lives on Linux.
pub const SHM_DIR: &str = "/dev/shm";

/// The folder that holds the domains' root folders, under `base` when
/// given. By default it is on /dev/shm, a memory file system: a run of N
/// robots creates and removes thousands of files there, which on a disk
/// file system (ext4) tripled the start-up of N = 300.
pub fn roots_dir(base: Option<&Path>) -> PathBuf {
    match base {
        Some(base) => base.join("swarm"),
        None if Path::new(SHM_DIR).is_dir() => Path::new(SHM_DIR).join("swarm"),
        None => std::env::temp_dir().join("swarm"),
    }
}

/// Every run's prefix starts with this, so leftovers are easy to recognise.
pub const PREFIX_STEM: &str = "iox2_sw_";

/// iceoryx2 names a listener's Unix socket root + prefix + a 39-digit id +
/// ".event", and a socket path has at most 107 bytes: root and prefix
/// together must stay within this.
const MAX_ROOT_AND_PREFIX: usize = 62;

/// A domain tag: 1 to 10 lowercase letters or digits (no '_': it separates
/// the parts of a domain's names).
pub fn valid_tag(tag: &str) -> bool {
    (1..=10).contains(&tag.len())
        && tag
            .bytes()
            .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit())
}

#[derive(Debug, thiserror::Error)]
pub enum DomainError {
    #[error("invalid domain tag {0:?}: use 1 to 10 lowercase letters or digits")]
    InvalidTag(String),
    #[error(
        "domain root {root:?} and prefix {prefix:?} are {len} bytes together, more than the {MAX_ROOT_AND_PREFIX} \
         iceoryx2's socket paths allow: use a shorter TMPDIR"
    )]
    TooLong {
        root: PathBuf,
        prefix: String,
        len: usize,
    },
    #[error("invalid domain prefix {0:?}: use letters, digits and '_' only, at most 64 characters")]
    InvalidPrefix(String),
    #[error("invalid domain root {0:?}: it must be an absolute path of at most 200 bytes")]
    InvalidRoot(PathBuf),
    #[error("cannot create the domain root {path}: {source}")]
    CreateRoot {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot remove {path}: {source}")]
    Remove {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// A run's domain, as passed to every process of the run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Domain {
    prefix: String,
    root: PathBuf,
}

impl Domain {
    /// A domain from its parts, as given on a process's command line.
    pub fn new(prefix: impl Into<String>, root: impl Into<PathBuf>) -> Result<Self, DomainError> {
        let prefix = prefix.into();
        let root = root.into();
        let prefix_ok = !prefix.is_empty()
            && prefix.len() <= 64
            && prefix
                .bytes()
                .all(|b| b.is_ascii_alphanumeric() || b == b'_');
        if !prefix_ok {
            return Err(DomainError::InvalidPrefix(prefix));
        }
        let root_ok = root.is_absolute()
            && root.as_os_str().len() <= 200
            && root
                .to_str()
                .is_some_and(|s| !s.contains(char::is_whitespace));
        if !root_ok {
            return Err(DomainError::InvalidRoot(root));
        }
        let len = root.as_os_str().len() + 1 + prefix.len();
        if len > MAX_ROOT_AND_PREFIX {
            return Err(DomainError::TooLong { root, prefix, len });
        }
        Ok(Self { prefix, root })
    }

    /// A fresh domain, unique on this machine. Its id is this process's pid
    /// and a counter, skipping any id whose files still exist (a dead run of
    /// a recycled pid). `tag`, when given, goes into both names so that a
    /// test or a user can find the run's resources. The root lives under
    /// `base` (the system temp dir when `None`). Nothing is created yet.
    pub fn unique(base: Option<&Path>, tag: Option<&str>) -> Result<Self, DomainError> {
        static COUNTER: AtomicU32 = AtomicU32::new(0);
        let tag = match tag {
            Some(t) if !valid_tag(t) => return Err(DomainError::InvalidTag(t.to_string())),
            Some(t) => format!("_{t}"),
            None => String::new(),
        };
        let base = roots_dir(base);
        loop {
            let n = COUNTER.fetch_add(1, Ordering::Relaxed);
            // The id comes first and names the orchestrator's pid, so a
            // later run can tell whether its owner is still alive.
            let id = format!("{:x}p{n:x}", std::process::id());
            let domain = Self::new(
                format!("{PREFIX_STEM}{id}{tag}_"),
                base.join(format!("{id}{tag}")),
            )?;
            if domain.shm_entries().is_empty() && !domain.root.exists() {
                return Ok(domain);
            }
        }
    }

    pub fn prefix(&self) -> &str {
        &self.prefix
    }

    pub fn root(&self) -> &Path {
        &self.root
    }

    /// Creates the root folder (iceoryx2 would create it too, but an error
    /// here is clearer than one from deep inside a node).
    pub fn create_root(&self) -> Result<(), DomainError> {
        // Another run may remove the shared parent, empty, between our
        // creating it and our folder in it: try again.
        let mut tries = 0;
        loop {
            match std::fs::create_dir_all(&self.root) {
                Err(e) if e.kind() == std::io::ErrorKind::NotFound && tries < 3 => tries += 1,
                result => {
                    return result.map_err(|source| DomainError::CreateRoot {
                        path: self.root.clone(),
                        source,
                    });
                }
            }
        }
    }

    /// The iceoryx2 configuration of this domain. Dead-node scans on node
    /// creation, destruction and service open are off: each is a scan over
    /// every node of the run (quadratic start-up at large N), and the
    /// orchestrator removes the whole domain at the end instead.
    pub fn iceoryx_config(&self) -> Config {
        let mut config = Config::default();
        config.global.prefix = FileName::new(self.prefix.as_bytes()).expect("prefix was validated");
        let mut root = self.root.to_string_lossy().into_owned();
        if !root.ends_with('/') {
            root.push('/');
        }
        config.global.set_root_path(
            &iceoryx2::prelude::Path::new(root.as_bytes()).expect("root was validated"),
        );
        config.global.node.cleanup_dead_nodes_on_creation = false;
        config.global.node.cleanup_dead_nodes_on_destruction = false;
        config.global.service.cleanup_dead_nodes_on_open = false;
        config
    }

    /// Files this domain has in /dev/shm.
    pub fn shm_entries(&self) -> Vec<PathBuf> {
        shm_entries_with_prefix(&self.prefix)
    }

    /// Removes every resource of the domain: its shared memory (including the
    /// management file iceoryx2 leaves per prefix on purpose) and its root
    /// folder. Call it only once no process of the run is left.
    pub fn remove(&self) -> Result<(), DomainError> {
        let mut first_error = None;
        for path in self.shm_entries() {
            if let Err(source) = std::fs::remove_file(&path)
                && source.kind() != std::io::ErrorKind::NotFound
            {
                first_error.get_or_insert(DomainError::Remove { path, source });
            }
        }
        if let Err(source) = std::fs::remove_dir_all(&self.root)
            && source.kind() != std::io::ErrorKind::NotFound
        {
            first_error.get_or_insert(DomainError::Remove {
                path: self.root.clone(),
                source,
            });
        }
        // The folder of roots goes with the last domain in it (this fails,
        // harmlessly, while another run's root is there).
        if let Some(parent) = self.root.parent() {
            let _ = std::fs::remove_dir(parent);
        }
        match first_error {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// Removes the domains that orchestrators which no longer exist left
/// behind (one SIGKILLed leaves its domain's files: its children die with
/// it, but nobody removes them). A domain is stale when the pid in its name
/// is not a live process. Returns the prefixes removed.
pub fn remove_stale(base: Option<&Path>) -> Vec<String> {
    let Ok(dir) = std::fs::read_dir(SHM_DIR) else {
        return Vec::new();
    };
    let mut stale = std::collections::BTreeSet::new();
    for entry in dir.filter_map(Result::ok) {
        let name = entry.file_name().to_string_lossy().into_owned();
        if let Some((id, owner)) = domain_id(&name)
            && owner != std::process::id()
            && !Path::new(&format!("/proc/{owner}")).exists()
        {
            stale.insert(id.to_string());
        }
    }
    let roots: Vec<PathBuf> = std::fs::read_dir(roots_dir(base))
        .map(|d| d.filter_map(Result::ok).map(|e| e.path()).collect())
        .unwrap_or_default();
    // A root whose shared memory is gone (removed, or never made) is stale
    // by the same test.
    for root in &roots {
        let name = root
            .file_name()
            .map(|n| format!("{PREFIX_STEM}{}", n.to_string_lossy()));
        if let Some((id, owner)) = name.as_deref().and_then(domain_id)
            && owner != std::process::id()
            && !Path::new(&format!("/proc/{owner}")).exists()
        {
            stale.insert(id.to_string());
        }
    }
    for id in &stale {
        // The id is unique to one domain: every file and folder named by it
        // is that domain's, whatever its tag.
        for path in shm_entries_with_prefix(&format!("{PREFIX_STEM}{id}_")) {
            let _ = std::fs::remove_file(path);
        }
        for root in &roots {
            let name = root.file_name().map(|n| n.to_string_lossy().into_owned());
            if name.is_some_and(|n| n == *id || n.starts_with(&format!("{id}_"))) {
                let _ = std::fs::remove_dir_all(root);
            }
        }
    }
    stale.into_iter().collect()
}

/// The id of a domain file's name (`iox2_sw_<pid>p<n>_...`) and the pid in it.
fn domain_id(name: &str) -> Option<(&str, u32)> {
    let id = name.strip_prefix(PREFIX_STEM)?.split('_').next()?;
    let (pid, n) = id.split_once('p')?;
    let hex = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_hexdigit());
    if !hex(pid) || !hex(n) {
        return None;
    }
    Some((id, u32::from_str_radix(pid, 16).ok()?))
}

/// Whether a domain prefix, a /dev/shm name or a root folder's name
/// belongs to a domain tagged `tag`.
pub fn has_tag(name: &str, tag: &str) -> bool {
    let name = name.strip_prefix(PREFIX_STEM).unwrap_or(name);
    let mut parts = name.split('_');
    parts.next();
    parts.next() == Some(tag)
}

/// Entries of /dev/shm whose name starts with `prefix`.
pub fn shm_entries_with_prefix(prefix: &str) -> Vec<PathBuf> {
    let Ok(dir) = std::fs::read_dir(SHM_DIR) else {
        return Vec::new();
    };
    let mut found: Vec<PathBuf> = dir
        .filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy().starts_with(prefix))
        .map(|e| e.path())
        .collect();
    found.sort();
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unique_domains_differ() {
        let a = Domain::unique(None, None).unwrap();
        let b = Domain::unique(None, Some("t1")).unwrap();
        assert!(b.prefix().starts_with(PREFIX_STEM) && b.prefix().ends_with("_t1_"));
        assert!(has_tag(b.prefix(), "t1") && !has_tag(a.prefix(), "t1"));
        assert!(
            b.root().ends_with(
                b.prefix()
                    .trim_start_matches(PREFIX_STEM)
                    .trim_end_matches('_')
            )
        );
        assert!(Domain::unique(None, Some("Bad Tag")).is_err());
        assert_ne!(a.prefix(), b.prefix());
        assert_ne!(a.root(), b.root());
        assert!(a.prefix().starts_with(PREFIX_STEM));
    }

    #[test]
    fn stale_domains_of_dead_orchestrators_are_removed_and_live_ones_kept() {
        // A pid that cannot be alive (above the kernel's maximum).
        let dead = format!("{PREFIX_STEM}7ffffffep1_stale_");
        let live = format!("{PREFIX_STEM}{:x}p1_stale_", std::process::id());
        for prefix in [&dead, &live] {
            std::fs::write(format!("{SHM_DIR}/{prefix}x.data"), b"").unwrap();
        }
        let removed = remove_stale(None);
        assert!(removed.contains(&"7ffffffep1".to_string()), "{removed:?}");
        assert_eq!(
            removed.iter().filter(|id| id.ends_with("p1")).count(),
            1,
            "{removed:?}"
        );
        assert!(shm_entries_with_prefix(&dead).is_empty());
        assert_eq!(shm_entries_with_prefix(&live).len(), 1);
        std::fs::remove_file(format!("{SHM_DIR}/{live}x.data")).unwrap();
    }

    #[test]
    fn bad_parts_are_refused() {
        assert!(matches!(
            Domain::new("has space", "/tmp/x"),
            Err(DomainError::InvalidPrefix(_))
        ));
        assert!(matches!(
            Domain::new("", "/tmp/x"),
            Err(DomainError::InvalidPrefix(_))
        ));
        assert!(matches!(
            Domain::new("ok_", "relative/path"),
            Err(DomainError::InvalidRoot(_))
        ));
        assert!(matches!(
            Domain::new(
                "iox2_sw_a_long_prefix_",
                "/a/rather/long/temporary/folder/for/swarm/x"
            ),
            Err(DomainError::TooLong { .. })
        ));
    }

    #[test]
    fn config_carries_prefix_and_root() {
        let d = Domain::new("iox2_sw_test_", "/tmp/swarm/test").unwrap();
        let c = d.iceoryx_config();
        assert_eq!(c.global.prefix.as_string().to_string(), "iox2_sw_test_");
        assert_eq!(
            c.global.root_path().as_string().to_string(),
            "/tmp/swarm/test/"
        );
        assert!(!c.global.node.cleanup_dead_nodes_on_creation);
    }
}
