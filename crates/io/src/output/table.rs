//! The time history as a table: one row per output time, the columns `t`
//! and the 43 state entries, each named with its unit (`r_M1.3 [m]`).

use std::io::{self, BufWriter};
use std::path::Path;

use dfacs_core::blocks::{self, containing};
use dfacs_core::layout::names;
use dfacs_core::simulate::History;
use dfacs_core::state::NX;

use super::{npz, write_atomic};

/// The column headers: `t [s]` and each state entry as `NAME [UNIT]`.
pub fn columns() -> Vec<String> {
    let mut out = vec!["t [s]".to_owned()];
    for (i, name) in names::X.iter().enumerate() {
        let unit = containing(&blocks::X, i).map_or("", |b| b.unit);
        out.push(format!("{name} [{unit}]"));
    }
    out
}

/// The history as CSV with a header row; numbers in shortest
/// round-trip form, in exponent notation (`1.7320508075688772e9`).
pub fn write_csv(path: &Path, history: &History) -> io::Result<()> {
    write_atomic(path, |out: &mut BufWriter<_>| {
        let mut csv = csv::Writer::from_writer(out);
        csv.write_record(columns())?;
        let mut row = Vec::with_capacity(NX + 1);
        for (t, x) in history.t.iter().zip(&history.x) {
            row.clear();
            row.push(format!("{t:e}"));
            row.extend(x.iter().map(|v| format!("{v:e}")));
            csv.write_record(&row)?;
        }
        csv.flush()
    })
}

/// The history as `.npz`: `t` (N,) [s] and `x` (N, 43), row i the state at `t[i]`.
pub fn write_npz(path: &Path, history: &History) -> io::Result<()> {
    let rows = history.t.len() as u64;
    // The rows as they lie in memory: no copy of the history.
    let x = history.x.as_flattened();
    write_atomic(path, |out| {
        npz::write(
            out,
            &[
                npz::Array {
                    name: "t",
                    shape: &[rows],
                    data: &history.t,
                },
                npz::Array {
                    name: "x",
                    shape: &[rows, NX as u64],
                    data: x,
                },
            ],
            &[],
        )
        .map(drop)
    })
}
