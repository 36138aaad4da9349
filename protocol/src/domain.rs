//! One iceoryx2 domain per run: its own file prefix (shared memory in
//! /dev/shm) and its own root path (service and node files), so that runs on
//! one machine never see each other, and removing a run's resources is
//! removing exactly the files of its domain, whatever state its processes
//! died in.
//!
//! Every root lives in a folder of its user's own (`swarm-UID`, mode 0700,
//! owner checked), so no other local user can see, rename or replace a
//! run's files; a root holds a lock its orchestrator keeps for the run's
//! life, and a domain is stale exactly when nobody holds that lock (the
//! kernel drops it with its holder, in any PID namespace).

use std::fs::File;
use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

use iceoryx2::config::Config;
use iceoryx2::prelude::{FileName, SemanticString};

/// Where POSIX shared memory lives on Linux.
pub const SHM_DIR: &str = "/dev/shm";

/// The folder of this user's domains' root folders (`swarm-UID`), under
/// `base` when given. By default it is on /dev/shm, a memory file system: a
/// run of N robots creates and removes thousands of files there, which on a
/// disk file system (ext4) tripled the start-up of N = 300.
pub fn roots_dir(base: Option<&Path>) -> PathBuf {
    let name = format!("swarm-{}", rustix::process::geteuid().as_raw());
    match base {
        Some(base) => base.join(name),
        None if Path::new(SHM_DIR).is_dir() => Path::new(SHM_DIR).join(name),
        None => std::env::temp_dir().join(name),
    }
}

/// The file in a domain's root that its orchestrator holds locked.
pub const LOCK_FILE: &str = ".owner.lock";

/// A domain's lock, held for as long as this value lives: while it is
/// held, no other `swarm` removes the domain as stale.
#[derive(Debug)]
#[must_use = "the domain is stale as soon as its lock is dropped"]
pub struct DomainLock {
    _file: File,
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
    #[error(
        "{} is not this user's own private folder: {why}; swarm keeps every run's files there, so \
         it refuses to use it (remove it, or ask whoever made it to)",
        path.display()
    )]
    NotPrivate { path: PathBuf, why: String },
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

    /// A fresh domain, unique on this machine. Its id is random (pids
    /// repeat across PID namespaces that share /dev/shm), skipping any id
    /// whose files exist; [`create_root`](Self::create_root) claims it.
    /// `tag`, when given, goes into both names so that a test or a user can
    /// find the run's resources. The root lives under `base` (/dev/shm when
    /// `None`). Nothing is created yet.
    pub fn unique(base: Option<&Path>, tag: Option<&str>) -> Result<Self, DomainError> {
        let tag = match tag {
            Some(t) if !valid_tag(t) => return Err(DomainError::InvalidTag(t.to_string())),
            Some(t) => format!("_{t}"),
            None => String::new(),
        };
        let base = roots_dir(base);
        loop {
            let id = random_id();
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

    /// Claims the domain: creates its root folder (which must not exist)
    /// inside this user's private folder, and locks it for as long as the
    /// returned lock lives.
    pub fn create_root(&self) -> Result<DomainLock, DomainError> {
        let err = |source| DomainError::CreateRoot {
            path: self.root.clone(),
            source,
        };
        let parent = self
            .root
            .parent()
            .ok_or_else(|| err(std::io::ErrorKind::InvalidInput.into()))?;
        // Another run may remove the user's folder, empty, between our
        // making sure of it and our folder in it: try again.
        let mut tries = 0;
        loop {
            ensure_private_dir(parent)?;
            match std::fs::DirBuilder::new().mode(0o700).create(&self.root) {
                Err(e) if e.kind() == std::io::ErrorKind::NotFound && tries < 3 => tries += 1,
                Err(e) => return Err(err(e)),
                Ok(()) => break,
            }
        }
        let file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(self.root.join(LOCK_FILE))
            .map_err(err)?;
        rustix::fs::flock(&file, rustix::fs::FlockOperation::NonBlockingLockExclusive)
            .map_err(|e| err(e.into()))?;
        Ok(DomainLock { _file: file })
    }

    /// Makes every shared-memory file of the domain its user's alone
    /// (iceoryx2 leaves its management segment open to all, 0666): call it
    /// once the first node exists, before any other process of the run can
    /// open the domain.
    pub fn restrict_shm(&self) -> Result<(), DomainError> {
        for path in self.shm_entries() {
            let private = std::fs::Permissions::from_mode(0o600);
            match std::fs::symlink_metadata(&path) {
                Ok(meta) if meta.mode() & 0o077 == 0 => {}
                Ok(_) => std::fs::set_permissions(&path, private)
                    .map_err(|source| DomainError::CreateRoot { path, source })?,
                Err(_) => {}
            }
        }
        Ok(())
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
        // The user's folder of roots goes with the last domain in it (this
        // fails, harmlessly, while another run's root is there); never a
        // folder that is not the user's own, which a refused run found.
        if let Some(parent) = self.root.parent()
            && check_private_dir(parent).is_ok()
        {
            let _ = std::fs::remove_dir(parent);
        }
        match first_error {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// Removes the domains of this user that orchestrators which no longer
/// exist left behind (one SIGKILLed leaves its domain's files: its
/// children die with it, but nobody removes them). A domain is stale when
/// nobody holds its root's lock: never decided by a pid, which means
/// nothing across PID namespaces. Returns the names of the roots removed.
pub fn remove_stale(base: Option<&Path>) -> Vec<String> {
    let dir = roots_dir(base);
    // Only a folder of our own is ours to clean.
    if check_private_dir(&dir).is_err() {
        return Vec::new();
    }
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return Vec::new();
    };
    let mut removed = Vec::new();
    for entry in entries.filter_map(Result::ok) {
        let root = entry.path();
        let Some(name) = entry.file_name().to_str().map(str::to_owned) else {
            continue;
        };
        let Some(_lock) = lock_if_stale(&root) else {
            continue;
        };
        for path in shm_entries_with_prefix(&format!("{PREFIX_STEM}{name}_")) {
            let _ = std::fs::remove_file(path);
        }
        let _ = std::fs::remove_dir_all(&root);
        removed.push(name);
    }
    removed
}

/// How long a root may be without its lock file before it is taken for
/// the leftover of an orchestrator that died between creating the two.
const UNLOCKED_ROOT_GRACE: std::time::Duration = std::time::Duration::from_secs(60);

/// The lock of a root nobody holds (taken, so that no other sweeper
/// removes it at the same time), or `None` while its owner lives.
fn lock_if_stale(root: &Path) -> Option<Option<File>> {
    use std::os::unix::fs::OpenOptionsExt;
    let meta = std::fs::symlink_metadata(root).ok()?;
    if !meta.is_dir() {
        return None;
    }
    match std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(rustix::fs::OFlags::NOFOLLOW.bits() as i32)
        .open(root.join(LOCK_FILE))
    {
        Ok(file) => rustix::fs::flock(&file, rustix::fs::FlockOperation::NonBlockingLockExclusive)
            .ok()
            .map(|()| Some(file)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            let age = meta.modified().ok()?.elapsed().ok()?;
            (age > UNLOCKED_ROOT_GRACE).then_some(None)
        }
        Err(_) => None,
    }
}

/// Makes sure `dir` is a private folder of this user's: creates it (0700)
/// if it does not exist; an existing one must be a real folder (not a
/// symlink) owned by this user, and is made 0700 if it was not.
pub fn ensure_private_dir(dir: &Path) -> Result<(), DomainError> {
    match std::fs::DirBuilder::new().mode(0o700).create(dir) {
        Ok(()) => return check_private_dir(dir).map(drop),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
        Err(source) => {
            return Err(DomainError::CreateRoot {
                path: dir.to_path_buf(),
                source,
            });
        }
    }
    let meta = check_private_dir(dir)?;
    if meta.mode() & 0o077 != 0 {
        std::fs::set_permissions(dir, std::fs::Permissions::from_mode(0o700)).map_err(
            |source| DomainError::CreateRoot {
                path: dir.to_path_buf(),
                source,
            },
        )?;
    }
    Ok(())
}

/// Refuses `dir` unless it is a real folder owned by this user; gives its
/// metadata.
fn check_private_dir(dir: &Path) -> Result<std::fs::Metadata, DomainError> {
    let not_private = |why: String| DomainError::NotPrivate {
        path: dir.to_path_buf(),
        why,
    };
    let meta = std::fs::symlink_metadata(dir).map_err(|source| DomainError::CreateRoot {
        path: dir.to_path_buf(),
        source,
    })?;
    let uid = rustix::process::geteuid().as_raw();
    if meta.file_type().is_symlink() {
        let target = std::fs::read_link(dir).unwrap_or_default();
        return Err(not_private(format!(
            "it is a symlink (to {})",
            target.display()
        )));
    }
    if !meta.is_dir() {
        return Err(not_private("it is not a folder".into()));
    }
    if meta.uid() != uid {
        return Err(not_private(format!(
            "it belongs to uid {}, and this is uid {uid}",
            meta.uid()
        )));
    }
    Ok(meta)
}

/// A short random id: 5 base-36 digits (60 million), drawn from the
/// process's randomly keyed hasher, a clock and a counter.
fn random_id() -> String {
    use std::hash::{BuildHasher, Hasher};
    static COUNTER: AtomicU32 = AtomicU32::new(0);
    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
    h.write_u32(std::process::id());
    h.write_u32(COUNTER.fetch_add(1, Ordering::Relaxed));
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    h.write_u128(nanos);
    let mut n = h.finish() % 36u64.pow(5);
    let digits = b"0123456789abcdefghijklmnopqrstuvwxyz";
    let mut id = [b'0'; 5];
    for d in id.iter_mut().rev() {
        *d = digits[(n % 36) as usize];
        n /= 36;
    }
    String::from_utf8(id.to_vec()).expect("ASCII digits")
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
    fn a_domain_is_stale_exactly_when_nobody_holds_its_lock() {
        let base = tempfile::tempdir().unwrap();
        let live = Domain::unique(Some(base.path()), Some("live")).unwrap();
        let dead = Domain::unique(Some(base.path()), Some("dead")).unwrap();
        let _held = live.create_root().unwrap();
        drop(dead.create_root().unwrap());
        for domain in [&live, &dead] {
            std::fs::write(format!("{SHM_DIR}/{}x.data", domain.prefix()), b"").unwrap();
        }
        let removed = remove_stale(Some(base.path()));
        let name = |d: &Domain| d.root().file_name().unwrap().to_string_lossy().into_owned();
        assert_eq!(removed, [name(&dead)]);
        assert!(dead.shm_entries().is_empty() && !dead.root().exists());
        assert_eq!(live.shm_entries().len(), 1);
        assert!(live.root().join(LOCK_FILE).exists());
        live.remove().unwrap();
    }

    #[test]
    fn a_users_folder_of_roots_is_private_and_refused_when_it_is_not_its_own() {
        use std::os::unix::fs::{MetadataExt, PermissionsExt};
        let base = tempfile::tempdir().unwrap();
        let domain = Domain::unique(Some(base.path()), None).unwrap();
        let _lock = domain.create_root().unwrap();
        let users = domain.root().parent().unwrap();
        assert_eq!(std::fs::metadata(users).unwrap().mode() & 0o777, 0o700);
        // A folder of ours left open to others is closed again.
        std::fs::set_permissions(users, std::fs::Permissions::from_mode(0o777)).unwrap();
        let second = Domain::unique(Some(base.path()), None).unwrap();
        let _second = second.create_root().unwrap();
        assert_eq!(std::fs::metadata(users).unwrap().mode() & 0o777, 0o700);
        domain.remove().unwrap();
        second.remove().unwrap();
        // A symlink where the folder should be is refused, naming it.
        let elsewhere = tempfile::tempdir().unwrap();
        std::fs::remove_dir_all(users).ok();
        std::os::unix::fs::symlink(elsewhere.path(), users).unwrap();
        let third = Domain::unique(Some(base.path()), None).unwrap();
        let err = third.create_root().unwrap_err();
        assert!(
            matches!(err, DomainError::NotPrivate { .. }) && err.to_string().contains("symlink"),
            "{err}"
        );
        assert_eq!(std::fs::read_dir(elsewhere.path()).unwrap().count(), 0);
        assert!(remove_stale(Some(base.path())).is_empty());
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
