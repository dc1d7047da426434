//! The files of a run folder: the time history as CSV and `.npz`, and
//! `run.json`, which traces every figure to its inputs.
//!
//! Every file is written to `NAME.partial` and renamed when complete, so a
//! file under its final name is always whole. The folder holds an
//! `INCOMPLETE` marker from the start of the run until everything is
//! written; a run that fails (or is killed) leaves it in place, holding the
//! reason where there is one. A failed run still writes the history up to
//! the failure and a `run.json` whose `status` says so.

pub mod npz;
mod record;
mod table;

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

pub use record::{FileNote, ModelHash, RunRecord, Status, Work, model_hash};
pub use table::{columns, write_csv, write_npz};

/// The marker of a run folder whose files are not all written.
pub const INCOMPLETE: &str = "INCOMPLETE";

/// Writes `path` through `PATH.partial`, renamed into place once `write`
/// has succeeded and the data is flushed: a file under its final name is
/// always whole.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>,
) -> io::Result<()> {
    let partial = partial_path(path);
    let result = (|| {
        let mut out = BufWriter::new(File::create(&partial)?);
        write(&mut out)?;
        out.into_inner()
            .map_err(io::IntoInnerError::into_error)?
            .sync_all()
    })();
    match result {
        Ok(()) => fs::rename(&partial, path),
        Err(e) => {
            // The partial file is useless; its absence is the clearer state.
            let _ = fs::remove_file(&partial);
            Err(e)
        }
    }
}

/// `NAME.partial` next to `path`.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".partial");
    path.with_file_name(name)
}

/// A run folder in the making.
pub struct RunFolder {
    dir: PathBuf,
}

impl RunFolder {
    /// Creates `dir` (and its parents) and marks it incomplete.
    pub fn create(dir: &Path) -> io::Result<Self> {
        fs::create_dir_all(dir)?;
        let folder = RunFolder {
            dir: dir.to_path_buf(),
        };
        folder.mark_incomplete("run in progress, or interrupted\n")?;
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
