//! Every output file is written the same way: to a temporary name beside
//! its final one, synced, then renamed into place (and the folder synced),
//! so that a reader, a crash or an interrupted run never leaves half a
//! file under the real name. A file dropped before it is committed, or
//! whose commit fails (a full disk), leaves nothing behind.
//!
//! An output's path must be a regular file or nothing: a device, a fifo, a
//! socket or a folder there is refused, never replaced. A symlink is
//! followed to the regular file it names, which is replaced (the link
//! stays); a dangling one is refused.

use std::fs::File;
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};

use crate::ResultsError;

/// A file being written; it appears under its name only on [`commit`].
///
/// [`commit`]: AtomicFile::commit
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    out: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Starts writing `path` (its folder must exist): refused unless it is
    /// a regular file, nothing, or a symlink to a regular file.
    pub fn create(path: &Path) -> Result<Self, ResultsError> {
        let shown = path;
        let path = output_target(path)?;
        let name = path
            .file_name()
            .map_or_else(Default::default, |n| n.to_string_lossy());
        // The pid keeps two processes writing the same file apart until
        // one of them renames.
        let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
        // A new file, never one found there (a dead writer's of the same
        // pid is removed first; a symlink planted there is not followed).
        let open = || File::options().write(true).create_new(true).open(&tmp);
        let file = match open() {
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                std::fs::remove_file(&tmp).map_err(|e| ResultsError::write(shown, e))?;
                open()
            }
            other => other,
        }
        .map_err(|e| ResultsError::write(shown, e))?;
        Ok(Self {
            path,
            tmp,
            out: Some(BufWriter::new(file)),
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Flushes, syncs and renames the file into place; returns its path.
    pub fn commit(mut self) -> Result<PathBuf, ResultsError> {
        self.sync()?;
        self.rename()
    }

    /// Flushes and syncs the file under its temporary name: where a full
    /// disk shows. Dropped after this, it still leaves nothing.
    pub fn sync(&mut self) -> Result<(), ResultsError> {
        let err = |e| ResultsError::write(&self.path, e);
        let out = self.out.as_mut().expect("not committed");
        out.flush().map_err(err)?;
        out.get_ref().sync_all().map_err(err)
    }

    /// Renames a synced file into place; returns its path.
    pub fn rename(mut self) -> Result<PathBuf, ResultsError> {
        let err = |e| ResultsError::write(&self.path, e);
        std::fs::rename(&self.tmp, &self.path).map_err(err)?;
        self.out = None;
        // The rename is durable once the folder is.
        if let Some(dir) = self.path.parent().filter(|d| !d.as_os_str().is_empty()) {
            let _ = File::open(dir).and_then(|d| d.sync_all());
        }
        Ok(self.path.clone())
    }
}

/// Commits files together: all are synced first (a full disk fails one
/// before any is renamed), then all renamed. If a rename fails, the files
/// already renamed are removed, so a failure never leaves a partial set.
pub fn commit_all(files: Vec<AtomicFile>) -> Result<Vec<PathBuf>, ResultsError> {
    let mut files = files;
    for file in &mut files {
        file.sync()?;
    }
    let mut done = Vec::new();
    for file in files {
        match file.rename() {
            Ok(path) => done.push(path),
            Err(e) => {
                for path in &done {
                    let _ = std::fs::remove_file(path);
                }
                return Err(e);
            }
        }
    }
    Ok(done)
}

/// What kind of thing is at a path, in words.
fn kind_of(file_type: std::fs::FileType) -> &'static str {
    if file_type.is_file() {
        "a regular file"
    } else if file_type.is_dir() {
        "a folder"
    } else if file_type.is_char_device() {
        "a character device"
    } else if file_type.is_block_device() {
        "a block device"
    } else if file_type.is_fifo() {
        "a fifo (named pipe)"
    } else if file_type.is_socket() {
        "a socket"
    } else if file_type.is_symlink() {
        "a symlink"
    } else {
        "not a regular file"
    }
}

/// The file an output at `path` replaces: `path` itself, or the regular
/// file a symlink there names. Refused, naming what is there, when it is
/// anything but a regular file or nothing.
pub fn output_target(path: &Path) -> Result<PathBuf, ResultsError> {
    let refuse = |what: String| {
        ResultsError::bad_file(
            path,
            format!("{what}, not a regular file: an output is never written over one"),
        )
    };
    let meta = match std::fs::symlink_metadata(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(path.to_path_buf()),
        Err(e) => return Err(ResultsError::write(path, e)),
        Ok(meta) => meta,
    };
    if meta.file_type().is_file() {
        return Ok(path.to_path_buf());
    }
    if !meta.file_type().is_symlink() {
        return Err(refuse(format!("it is {}", kind_of(meta.file_type()))));
    }
    let link = std::fs::read_link(path).unwrap_or_default();
    match std::fs::metadata(path) {
        Err(_) => Err(ResultsError::bad_file(
            path,
            format!(
                "it is a symlink to {}, which does not exist: give the file itself",
                link.display()
            ),
        )),
        Ok(target) if target.file_type().is_file() => {
            std::fs::canonicalize(path).map_err(|e| ResultsError::write(path, e))
        }
        Ok(target) => Err(refuse(format!(
            "it is a symlink to {}, which is {}",
            link.display(),
            kind_of(target.file_type())
        ))),
    }
}

/// Refuses, before anything is written, any of `names` in `dir` that an
/// output could not be written to (see [`output_target`]).
pub fn check_outputs(dir: &Path, names: &[&str]) -> Result<(), ResultsError> {
    for name in names {
        output_target(&dir.join(name))?;
    }
    Ok(())
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.out.as_mut().expect("not committed").write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.out.as_mut().expect("not committed").flush()
    }
}

// MCAP writers seek back to patch their headers.
impl Seek for AtomicFile {
    fn seek(&mut self, pos: SeekFrom) -> std::io::Result<u64> {
        self.out.as_mut().expect("not committed").seek(pos)
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.out.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<PathBuf, ResultsError> {
    let mut file = AtomicFile::create(path)?;
    file.write_all(bytes)
        .map_err(|e| ResultsError::write(path, e))?;
    file.commit()
}

/// Creates `dir` if needed and checks that a file can be written in it,
/// so that a bad output folder is refused before anything starts.
pub fn prepare_dir(dir: &Path) -> Result<(), ResultsError> {
    let err = |e| ResultsError::write(dir, e);
    if let Ok(meta) = std::fs::symlink_metadata(dir) {
        let link = || std::fs::read_link(dir).unwrap_or_default();
        match std::fs::metadata(dir) {
            Err(_) => {
                return Err(ResultsError::bad_file(
                    dir,
                    format!(
                        "it is a symlink to {}, which does not exist: create that folder or give another",
                        link().display()
                    ),
                ));
            }
            Ok(target) if !target.is_dir() => {
                let what = kind_of(target.file_type());
                let what = match meta.file_type().is_symlink() {
                    true => format!("it is a symlink to {}, which is {what}", link().display()),
                    false => format!("it is {what}"),
                };
                return Err(ResultsError::bad_file(dir, format!("{what}, not a folder")));
            }
            Ok(_) => {}
        }
    }
    std::fs::create_dir_all(dir).map_err(err)?;
    let probe = dir.join(format!(".swarm-write-test.{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(err)?;
    std::fs::remove_file(&probe).map_err(err)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::FileTypeExt;

    fn names(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn a_file_appears_only_when_committed() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.csv");
        let mut file = AtomicFile::create(&path).unwrap();
        file.write_all(b"a,b\n").unwrap();
        assert!(!path.exists());
        assert_eq!(file.commit().unwrap(), path);
        assert_eq!(std::fs::read(&path).unwrap(), b"a,b\n");
        assert_eq!(names(dir.path()), ["out.csv"]);
    }

    #[test]
    fn a_file_dropped_uncommitted_leaves_nothing_and_keeps_the_old_one() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("summary.json");
        write_atomic(&path, b"old").unwrap();
        {
            let mut file = AtomicFile::create(&path).unwrap();
            file.write_all(b"new, half written").unwrap();
        }
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        assert_eq!(names(dir.path()), ["summary.json"]);
    }

    #[test]
    fn an_output_over_anything_but_a_regular_file_is_refused_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("fifo");
        assert!(
            std::process::Command::new("mkfifo")
                .arg(&fifo)
                .status()
                .unwrap()
                .success()
        );
        let folder = dir.path().join("folder");
        std::fs::create_dir(&folder).unwrap();
        let socket = dir.path().join("socket");
        let _listener = std::os::unix::net::UnixListener::bind(&socket).unwrap();
        for (path, what) in [
            (&fifo, "a fifo"),
            (&folder, "a folder"),
            (&socket, "a socket"),
        ] {
            let err = write_atomic(path, b"x").expect_err("refused");
            let text = err.to_string();
            assert!(
                text.contains(what) && text.contains(&*path.to_string_lossy()),
                "{text}"
            );
        }
        // Nothing was written, and what was there is still there.
        assert!(
            std::fs::symlink_metadata(&fifo)
                .unwrap()
                .file_type()
                .is_fifo()
        );
        assert_eq!(names(dir.path()), ["fifo", "folder", "socket"]);
        let link = dir.path().join("to-fifo");
        std::os::unix::fs::symlink(&fifo, &link).unwrap();
        let err = write_atomic(&link, b"x").expect_err("refused");
        assert!(err.to_string().contains("symlink to"), "{err}");
    }

    #[test]
    fn a_symlink_to_a_regular_file_is_followed_and_a_dangling_one_refused() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("real.json");
        std::fs::write(&target, b"old").unwrap();
        let link = dir.path().join("link.json");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        let dangling = dir.path().join("dangling.json");
        std::os::unix::fs::symlink(dir.path().join("nowhere"), &dangling).unwrap();
        let err = write_atomic(&dangling, b"x").expect_err("refused");
        assert!(err.to_string().contains("does not exist"), "{err}");
        let err = prepare_dir(&dangling).unwrap_err();
        assert!(err.to_string().contains("does not exist"), "{err}");
        let err = prepare_dir(&target).unwrap_err();
        assert!(
            err.to_string().contains("a regular file, not a folder"),
            "{err}"
        );
    }

    #[test]
    fn a_temporary_of_a_dead_writer_is_replaced_not_followed() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.csv");
        let victim = dir.path().join("victim");
        std::fs::write(&victim, b"keep").unwrap();
        let tmp = dir
            .path()
            .join(format!(".out.csv.{}.tmp", std::process::id()));
        std::os::unix::fs::symlink(&victim, &tmp).unwrap();
        write_atomic(&path, b"data").unwrap();
        assert_eq!(std::fs::read(&victim).unwrap(), b"keep");
        assert_eq!(std::fs::read(&path).unwrap(), b"data");
    }

    #[test]
    fn bad_folders_are_named() {
        let err = write_atomic(Path::new("/no/such/folder/x.json"), b"").unwrap_err();
        assert!(err.to_string().contains("/no/such/folder/x.json"), "{err}");
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("a-file");
        std::fs::write(&file, b"").unwrap();
        let err = prepare_dir(&file.join("sub")).unwrap_err();
        assert!(err.to_string().contains("a-file"), "{err}");
        prepare_dir(&dir.path().join("new/deeper")).unwrap();
    }
}
