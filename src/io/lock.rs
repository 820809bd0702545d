//! The exclusive lock of a run folder: `run`, `run --force` and `resume` hold it while they
//! write the folder, so that a second process (a second `resume`, a `resume` of a live run, a
//! `--force` into a folder being written) is refused, naming the folder, instead of mixing
//! two runs in one folder. It is an advisory lock (`File::try_lock`, flock(2)) on the folder
//! itself, opened as a file: the kernel releases it when the process dies, however it dies,
//! and the folder holds no lock file (its files stay the run's own; nothing to clean up).
//! flock locks belong to an open file, so a second `RunFolder` of one folder in the same
//! process is refused too: drop the first.

use std::fs::File;
use std::path::Path;

/// A held lock (released when dropped).
#[derive(Debug)]
pub struct FolderLock {
    _dir: File,
}

impl FolderLock {
    /// Locks the folder `dir` (which exists); `Err` says it is in use, or why it cannot be locked.
    pub fn acquire(dir: &Path) -> Result<FolderLock, String> {
        let file =
            File::open(dir).map_err(|e| format!("cannot lock the run folder {}: {e}", dir.display()))?;
        if !file.metadata().is_ok_and(|m| m.is_dir()) {
            return Err(format!("{} is not a folder", dir.display()));
        }
        lock(&file, dir)?;
        Ok(FolderLock { _dir: file })
    }
}

#[cfg(cheerios_file_lock)]
#[allow(clippy::incompatible_msrv)] // built only where File::try_lock is stable (build.rs)
fn lock(file: &File, dir: &Path) -> Result<(), String> {
    // A lock is held by an open file, which a child forked by another thread of this process
    // shares until its exec (a few ms): try for a moment before calling the folder in use.
    let mut result = file.try_lock();
    for _ in 0..50 {
        if !matches!(result, Err(std::fs::TryLockError::WouldBlock)) {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
        result = file.try_lock();
    }
    match result {
        Ok(()) => Ok(()),
        Err(std::fs::TryLockError::WouldBlock) => Err(format!(
            "the run folder {} is in use by another cheerios process (it holds the folder's lock): wait \
             for it to end, or choose another folder",
            dir.display()
        )),
        // A file system without locks (some network mounts): run unlocked, as before.
        Err(std::fs::TryLockError::Error(e)) if e.kind() == std::io::ErrorKind::Unsupported => Ok(()),
        Err(std::fs::TryLockError::Error(e)) => {
            Err(format!("cannot lock the run folder {}: {e}", dir.display()))
        }
    }
}

#[cfg(not(cheerios_file_lock))]
fn lock(_file: &File, _dir: &Path) -> Result<(), String> {
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A second lock of a locked folder is refused naming the folder; once the first is
    /// dropped, the folder can be locked again, and no file was left in it.
    #[cfg(cheerios_file_lock)]
    #[test]
    fn a_locked_folder_is_refused_until_released() {
        let dir = tempfile::tempdir().unwrap();
        let first = FolderLock::acquire(dir.path()).unwrap();
        let err = FolderLock::acquire(dir.path()).unwrap_err();
        assert!(err.contains("in use") && err.contains(&dir.path().display().to_string()), "{err}");
        drop(first);
        let again = FolderLock::acquire(dir.path()).unwrap();
        drop(again);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
