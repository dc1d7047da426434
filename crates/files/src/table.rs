//! The time history as a table: one row per output time; the columns `t`,
//! the 43 state entries, and, where the run recorded them, u as applied
//! (held command, saturation and actuator noise) and w, then a flown
//! controller's telemetry: the measurements as it took them (`y_*`), its
//! commands before saturation (`u_command_*`), its state (`xc_*`) and how
//! many samples each command was saturated in the interval ending at the
//! row (`saturated_*`). Each column is a signal name with its unit
//! (`r_M1_3 [m]`, `u_command_F_T_1 [N]`).

use std::borrow::Cow;
use std::io::{self, BufWriter};
use std::path::Path;

use dfacs_analysis::control::flight::TelemetryLayout;
use dfacs_analysis::linear::{Signal, disturbances, full_states, inputs};
use dfacs_core::simulate::History;

use crate::atomic::write_atomic;
use crate::npz;

/// A group of columns: its key in `.npz`, the prefix of its CSV headers,
/// its signals and its values per row.
struct Group<'a> {
    key: &'static str,
    prefix: &'static str,
    signals: Vec<Signal>,
    values: Box<dyn Fn(usize) -> &'a [f64] + 'a>,
    /// All rows as they lie in memory, where they do (no copy for `.npz`).
    contiguous: Option<&'a [f64]>,
}

impl<'a> Group<'a> {
    /// All `rows` rows, row-major: borrowed where they lie in memory so,
    /// gathered from the rows otherwise (the telemetry's groups).
    fn all_rows(&self, rows: usize) -> Cow<'a, [f64]> {
        match self.contiguous {
            Some(all) => Cow::Borrowed(all),
            None => Cow::Owned(
                (0..rows)
                    .flat_map(|i| (self.values)(i).iter().copied())
                    .collect(),
            ),
        }
    }
}

/// The history and what its telemetry holds.
pub struct Table<'a> {
    /// The time history.
    pub history: &'a History,
    /// What a flown law's telemetry holds, where one flew.
    pub telemetry: Option<&'a TelemetryLayout>,
    /// Saturation counts per interval, derived from the running totals.
    saturated: Vec<f64>,
}

impl<'a> Table<'a> {
    /// The table of `history` with its telemetry as `telemetry` says.
    pub fn new(history: &'a History, telemetry: Option<&'a TelemetryLayout>) -> Self {
        let mut saturated = Vec::new();
        if let Some(layout) = telemetry.filter(|_| history.telemetry_width > 0) {
            let mut previous = vec![0.0; layout.commands.len()];
            for row in history.telemetry.chunks_exact(history.telemetry_width) {
                for (k, total) in layout.saturated_totals(row).iter().enumerate() {
                    saturated.push(total - previous[k]);
                    previous[k] = *total;
                }
            }
        }
        Self {
            history,
            telemetry,
            saturated,
        }
    }

    fn rows(&self) -> usize {
        self.history.t.len()
    }

    fn groups(&self) -> Vec<Group<'_>> {
        let h = self.history;
        let mut groups = vec![Group {
            key: "x",
            prefix: "",
            signals: full_states(),
            values: Box::new(move |i| h.x.get(i).map_or(&[][..], |r| &r[..])),
            contiguous: Some(h.x.as_flattened()),
        }];
        if h.u.len() == h.t.len() {
            groups.push(Group {
                key: "u",
                prefix: "",
                signals: inputs(),
                values: Box::new(move |i| h.u.get(i).map_or(&[][..], |r| &r[..])),
                contiguous: Some(h.u.as_flattened()),
            });
            groups.push(Group {
                key: "w",
                prefix: "",
                signals: disturbances(),
                values: Box::new(move |i| h.w.get(i).map_or(&[][..], |r| &r[..])),
                contiguous: Some(h.w.as_flattened()),
            });
        }
        let width = h.telemetry_width;
        if let Some(layout) = self.telemetry.filter(|l| width > 0 && l.width() == width) {
            let (m, p, n) = (
                layout.measurements.len(),
                layout.commands.len(),
                layout.states.len(),
            );
            let row = move |i: usize, from: usize, len: usize| {
                h.telemetry
                    .get(i * width + from..i * width + from + len)
                    .unwrap_or(&[])
            };
            groups.push(Group {
                key: "y",
                prefix: "y_",
                signals: layout.measurements.clone(),
                values: Box::new(move |i| row(i, 0, m)),
                contiguous: None,
            });
            groups.push(Group {
                key: "u_command",
                prefix: "u_command_",
                signals: layout.commands.clone(),
                values: Box::new(move |i| row(i, m, p)),
                contiguous: None,
            });
            groups.push(Group {
                key: "xc",
                prefix: "xc_",
                signals: layout.states.clone(),
                values: Box::new(move |i| row(i, m + p, n)),
                contiguous: None,
            });
            let saturated = &self.saturated;
            groups.push(Group {
                key: "saturated",
                prefix: "saturated_",
                signals: layout
                    .commands
                    .iter()
                    .map(|s| Signal::new(s.name.clone(), "samples"))
                    .collect(),
                values: Box::new(move |i| saturated.get(i * p..(i + 1) * p).unwrap_or(&[])),
                contiguous: None,
            });
        }
        groups
    }

    /// Each group but `t` as `(key, signals, values)`, the values an
    /// (N, k) row-major copy: what `.npz` holds, for callers that hand the
    /// arrays on (the Python binding).
    pub fn arrays(&self) -> Vec<(&'static str, Vec<Signal>, Vec<f64>)> {
        let rows = self.rows();
        self.groups()
            .into_iter()
            .map(|g| {
                let values = g.all_rows(rows).into_owned();
                (g.key, g.signals, values)
            })
            .collect()
    }

    /// The column headers: `t [s]` and each entry as `NAME [UNIT]`.
    pub fn columns(&self) -> Vec<String> {
        let mut out = vec!["t [s]".to_owned()];
        for g in self.groups() {
            for s in &g.signals {
                out.push(format!("{}{} [{}]", g.prefix, s.name, s.unit));
            }
        }
        out
    }

    /// The history as CSV with a header row; numbers in shortest
    /// round-trip form, in exponent notation (`1.7320508075688772e9`).
    pub fn write_csv(&self, path: &Path) -> io::Result<()> {
        let groups = self.groups();
        write_atomic(path, |out: &mut BufWriter<_>| {
            let mut csv = csv::Writer::from_writer(out);
            csv.write_record(self.columns())?;
            let mut row: Vec<String> = Vec::new();
            for (i, t) in self.history.t.iter().enumerate() {
                row.clear();
                row.push(format!("{t:e}"));
                for g in &groups {
                    row.extend((g.values)(i).iter().map(|v| format!("{v:e}")));
                }
                csv.write_record(&row)?;
            }
            csv.flush()
        })
    }

    /// The history as `.npz`: `t` (N,) [s] and one (N, k) array per group
    /// (`x`, `u`, `w`, `y`, `u_command`, `xc`, `saturated`), row i at
    /// `t[i]`, with `NAME_names` and `NAME_units` text arrays.
    pub fn write_npz(&self, path: &Path) -> io::Result<()> {
        let rows = self.rows();
        let groups = self.groups();
        let shapes: Vec<[u64; 2]> = groups
            .iter()
            .map(|g| [rows as u64, g.signals.len() as u64])
            .collect();
        let gathered: Vec<Cow<'_, [f64]>> = groups.iter().map(|g| g.all_rows(rows)).collect();
        let t_shape = [rows as u64];
        let mut arrays = vec![npz::Array {
            name: "t",
            shape: &t_shape,
            data: &self.history.t,
        }];
        for ((g, shape), flat) in groups.iter().zip(&shapes).zip(&gathered) {
            arrays.push(npz::Array {
                name: g.key,
                shape,
                data: flat,
            });
        }
        let lists: Vec<(String, Vec<String>, [u64; 1])> = groups
            .iter()
            .flat_map(|g| {
                let n = [g.signals.len() as u64];
                [
                    (
                        format!("{}_names", g.key),
                        g.signals.iter().map(|s| s.name.clone()).collect(),
                        n,
                    ),
                    (
                        format!("{}_units", g.key),
                        g.signals.iter().map(|s| s.unit.clone()).collect(),
                        n,
                    ),
                ]
            })
            .collect();
        let texts: Vec<npz::Text<'_>> = lists
            .iter()
            .map(|(name, values, shape)| npz::Text {
                name,
                shape,
                values,
            })
            .collect();
        write_atomic(path, |out| npz::write(out, &arrays, &texts).map(drop))
    }
}

/// The columns of a history of t and x only.
pub fn columns() -> Vec<String> {
    Table::new(&History::default(), None).columns()
}
