//! Every file of the folders is written whole or not at all: through a
//! hidden partial file unique to the process, renamed into place when
//! complete.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// Writes `path` through a partial file beside it, renamed into place
/// once `write` has succeeded and the data is flushed: a file under its
/// final name is always whole. Errors name the file.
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
            .sync_all()?;
        fs::rename(&partial, path)
    })();
    result.map_err(|e| {
        // The partial file is useless; its absence is the clearer state.
        let _ = fs::remove_file(&partial);
        io::Error::new(e.kind(), format!("{}: {e}", path.display()))
    })
}

/// Writes `value` as pretty JSON and a newline, atomically
/// ([`write_atomic`]): every JSON record of the folders.
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> io::Result<()> {
    write_atomic(path, |out| {
        serde_json::to_writer_pretty(&mut *out, value).map_err(io::Error::other)?;
        writeln!(out)
    })
}

/// `.NAME.PID.partial` next to `path`: hidden, and unique to this process.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut name = std::ffi::OsString::from(".");
    name.push(path.file_name().unwrap_or_default());
    name.push(format!(".{}.partial", std::process::id()));
    path.with_file_name(name)
}

/// Fails, before any work, where `path` cannot be written: its folder is
/// missing or refuses a new file.
pub fn check_writable(path: &Path) -> io::Result<()> {
    let probe = partial_path(path);
    File::create(&probe)
        .and_then(|_| fs::remove_file(&probe))
        .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", path.display())))
}
