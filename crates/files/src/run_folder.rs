//! The run folder: one run's files, the time history as CSV and `.npz`,
//! and `run.json`, which traces every figure to its inputs.
//!
//! A run folder belongs to one run. [`RunFolder::create`] locks it (a
//! second run into it is refused while the first holds it), then clears a
//! previous run's files, so that nothing of an older run is ever mixed with
//! a new one; a folder holding files that are not a run's is refused
//! untouched. Every file is written to a hidden partial file unique to the
//! process and renamed when complete, so a file under its final name is
//! always whole. The folder holds an `INCOMPLETE` marker from the start of
//! the run until everything is written; a run that fails (or is killed)
//! leaves it in place, holding the reason where there is one. A failed run
//! still writes the history up to the failure and a `run.json` whose
//! `status` says so.

use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use dfacs_core::error::Echo;
use dfacs_core::{Classified, Kind};

use crate::atomic::write_atomic;

/// The marker of a run folder whose files are not all written.
pub const INCOMPLETE: &str = "INCOMPLETE";

/// Why a run folder cannot be taken.
#[derive(Debug)]
pub enum FolderError {
    /// Another run holds it.
    InUse(PathBuf),
    /// It holds `entry`, which is not a run's: refused untouched.
    Foreign {
        /// The folder.
        dir: PathBuf,
        /// The entry that is not a run's.
        entry: String,
    },
    /// The file system refused.
    Io(io::Error),
}

impl std::fmt::Display for FolderError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FolderError::InUse(dir) => write!(
                f,
                "the run folder {} is in use by another run; choose another with --output",
                dir.display()
            ),
            FolderError::Foreign { dir, entry } => write!(
                f,
                "{} holds {}, which is not a run's file: a run folder is new, empty or an \
                 earlier run's; choose another with --output",
                dir.display(),
                Echo(entry)
            ),
            FolderError::Io(e) => write!(f, "cannot take the run folder: {e}"),
        }
    }
}

impl std::error::Error for FolderError {}

impl Classified for FolderError {
    /// Every case is the folder the user named, refused before the run.
    fn kind(&self) -> Kind {
        Kind::Input
    }
}

/// A run folder in the making, locked for this run while it lives.
pub struct RunFolder {
    dir: PathBuf,
    /// The advisory lock on the folder itself, released with the process.
    _lock: File,
}

impl RunFolder {
    /// Creates `dir` (and its parents), locks it, clears an earlier run's
    /// files from it and marks it incomplete. An earlier run's folder is
    /// one with `run.json` or `INCOMPLETE` and no subfolder.
    pub fn create(dir: &Path) -> Result<Self, FolderError> {
        let at = |e: io::Error| {
            FolderError::Io(io::Error::new(e.kind(), format!("{}: {e}", dir.display())))
        };
        fs::create_dir_all(dir).map_err(at)?;
        let lock = File::open(dir).map_err(at)?;
        lock.try_lock().map_err(|e| match e {
            fs::TryLockError::WouldBlock => FolderError::InUse(dir.to_path_buf()),
            fs::TryLockError::Error(e) => at(e),
        })?;
        let mut files = Vec::new();
        let mut foreign = None;
        for entry in fs::read_dir(dir).map_err(at)? {
            let entry = entry.map_err(at)?;
            let name = entry.file_name().to_string_lossy().into_owned();
            if entry.file_type().map_err(at)?.is_dir() {
                foreign.get_or_insert(name.clone());
            }
            files.push((name, entry.path()));
        }
        let earlier_run = files
            .iter()
            .any(|(n, _)| n == "run.json" || n == INCOMPLETE);
        if let Some((name, _)) = files.first()
            && !earlier_run
        {
            foreign.get_or_insert(name.clone());
        }
        if let Some(entry) = foreign {
            return Err(FolderError::Foreign {
                dir: dir.to_path_buf(),
                entry,
            });
        }
        let folder = RunFolder {
            dir: dir.to_path_buf(),
            _lock: lock,
        };
        // The marker first: a folder being cleared is already incomplete.
        folder
            .mark_incomplete("run in progress, or interrupted\n")
            .map_err(FolderError::Io)?;
        for (name, path) in files.iter().filter(|(n, _)| n != INCOMPLETE) {
            fs::remove_file(path)
                .map_err(|e| FolderError::Io(io::Error::new(e.kind(), format!("{name}: {e}"))))?;
        }
        Ok(folder)
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// `NAME` in the folder.
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// (Re)writes the marker with `why`.
    pub fn mark_incomplete(&self, why: &str) -> io::Result<()> {
        write_atomic(&self.path(INCOMPLETE), |w| w.write_all(why.as_bytes()))
    }

    /// Removes the marker: every file is written.
    pub fn complete(self) -> io::Result<()> {
        fs::remove_file(self.path(INCOMPLETE))
    }
}
