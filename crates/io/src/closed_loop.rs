//! The closed-loop part of a run folder, written when the scenario flies
//! the LQG controller: `controller.json` (the design: gains, closed-loop
//! poles, margins per loop), `residual.npz` (TM_1's residual acceleration
//! at every control sample), `asd.csv` and the `asd` plots against the
//! requirement.

use std::io::{self, Write};
use std::path::Path;

use dfacs_analysis::closed_loop::{BAND, ControllerRecord, NoiseReport, REQUIREMENT_ASD};
use dfacs_core::residual::ResidualLog;

use crate::output::{npz, write_atomic};

/// Writes `controller.json`.
pub fn write_controller(path: &Path, record: &ControllerRecord<'_>) -> io::Result<()> {
    write_atomic(path, |out| {
        serde_json::to_writer_pretty(&mut *out, record).map_err(io::Error::other)?;
        writeln!(out)
    })
}

/// Writes `asd.csv`: frequency, both ASDs and the requirement in its band.
pub fn write_spectra(path: &Path, report: &NoiseReport) -> io::Result<()> {
    write_atomic(path, |out| {
        writeln!(
            out,
            "frequency [Hz],total [m/s^2/sqrt(Hz)],coupling [m/s^2/sqrt(Hz)],requirement [m/s^2/sqrt(Hz)]"
        )?;
        for ((f, total), coupling) in report
            .total
            .frequency
            .iter()
            .zip(&report.total.asd)
            .zip(&report.coupling.asd)
        {
            let requirement = if (BAND.0..=BAND.1).contains(f) {
                format!("{REQUIREMENT_ASD:e}")
            } else {
                String::new()
            };
            writeln!(out, "{f:e},{total:e},{coupling:e},{requirement}")?;
        }
        Ok(())
    })
}

/// Writes `residual.npz`: `t`, `total` and `coupling` at every sample.
pub fn write_log(path: &Path, log: &ResidualLog) -> io::Result<()> {
    let n = log.t.len() as u64;
    write_atomic(path, |out| {
        npz::write(
            out,
            &[
                npz::Array {
                    name: "t",
                    shape: &[n],
                    data: &log.t,
                },
                npz::Array {
                    name: "total",
                    shape: &[n],
                    data: &log.total,
                },
                npz::Array {
                    name: "coupling",
                    shape: &[n],
                    data: &log.coupling,
                },
            ],
            &[],
        )
        .map(drop)
    })
}
