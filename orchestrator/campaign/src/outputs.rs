//! A campaign's outputs written all or none: a full disk leaves neither a
//! temporary file nor a table without its twin.

use std::io::Write;
use std::path::PathBuf;

use swarm_results::{AtomicFile, ResultsError, commit_all};

/// Writes every file (each atomically) or, if one cannot be written, none:
/// each is written out in full beside its name, then all are committed
/// together ([`commit_all`]: synced before any is renamed), and an
/// uncommitted [`AtomicFile`] removes its temporary when it is dropped.
pub fn write_all_or_none(files: &[(PathBuf, &[u8])]) -> Result<(), ResultsError> {
    let mut written = Vec::with_capacity(files.len());
    for (path, bytes) in files {
        let mut file = AtomicFile::create(path)?;
        file.write_all(bytes)
            .map_err(|e| ResultsError::write(path, e))?;
        written.push(file);
    }
    commit_all(written)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_that_cannot_be_written_leaves_none_of_the_set() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("table.md");
        let b = dir.path().join("no-such-folder/table.csv");
        let err = write_all_or_none(&[(a.clone(), b"md"), (b, b"csv")]).unwrap_err();
        assert!(err.to_string().contains("table.csv"), "{err}");
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert!(left.is_empty(), "{left:?}");
        let c = dir.path().join("table.csv");
        write_all_or_none(&[(a.clone(), b"md"), (c.clone(), b"csv")]).unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), b"md");
        assert_eq!(std::fs::read(&c).unwrap(), b"csv");
    }
}
