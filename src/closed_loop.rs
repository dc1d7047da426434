//! The closed-loop part of a run folder, written when the scenario flies
//! the LQG controller: `controller.json` (the design: gains, closed-loop
//! poles, margins per loop), `residual.npz` (TM_1's residual acceleration
//! at every control sample), `asd.csv` and the `asd` plots against the
//! requirement.

use std::fmt::Write as _;
use std::io::{self, Write};
use std::path::Path;

use nalgebra::{Complex, DMatrix};
use serde::Serialize;

use crate::control::design::{Design, LqgSpec};
use crate::control::margins::{LoopMargins, loop_margins};
use crate::output::{npz, write_atomic};
use crate::residual::{BAND, BandFigures, NoiseReport, REQUIREMENT_ASD, ResidualLog, analyse};

/// A margin and the loop it belongs to.
pub type LoopFigure<'a> = (f64, &'a str);

/// A pole: discrete `z` and its continuous equivalent `ln(z) / Ts`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Pole {
    pub re: f64,
    pub im: f64,
    pub modulus: f64,
    /// `ln(z) / Ts` [1/s].
    pub s_re: f64,
    pub s_im: f64,
}

/// `controller.json`.
#[derive(Clone, Debug, Serialize)]
pub struct ControllerRecord<'a> {
    pub spec: &'a LqgSpec,
    /// The loop inputs, order of the gain's rows.
    pub inputs: Vec<&'static str>,
    /// The design states, order of the gain's columns.
    pub states: Vec<String>,
    /// `du = -K dx+`, rows per input [input unit per state unit].
    pub gain: Vec<Vec<f64>>,
    /// `dx+ = dx- + L (y - C dx-)`, rows per state.
    pub estimator: Vec<Vec<f64>>,
    /// Plant and controller together, by modulus.
    pub closed_loop_poles: Vec<Pole>,
    /// The six orbit states' continuous-time eigenvalues (no loop acts
    /// on them) [1/s].
    pub orbit_eigenvalues: Vec<[f64; 2]>,
    pub margins: Vec<LoopMargins>,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

fn pole(z: Complex<f64>, ts: f64) -> Pole {
    let s = z.ln() / ts;
    Pole {
        re: z.re,
        im: z.im,
        modulus: z.norm(),
        s_re: s.re,
        s_im: s.im,
    }
}

impl<'a> ControllerRecord<'a> {
    pub fn new(design: &'a Design) -> Self {
        let ts = design.spec.sample_period;
        let states = design.reduction.states[crate::control::design::DESIGN_STATES]
            .iter()
            .map(|s| s.name.clone())
            .collect();
        Self {
            spec: &design.spec,
            inputs: Design::loop_names().to_vec(),
            states,
            gain: rows(&design.gain),
            estimator: rows(&design.estimator),
            closed_loop_poles: design.closed_loop.iter().map(|z| pole(*z, ts)).collect(),
            orbit_eigenvalues: design.orbit.iter().map(|l| [l.re, l.im]).collect(),
            margins: loop_margins(design),
        }
    }

    /// The smallest phase and upward gain margin over the loops, and the
    /// loops they belong to.
    pub fn worst_margins(&self) -> Option<(LoopFigure<'_>, LoopFigure<'_>)> {
        let pm = self
            .margins
            .iter()
            .filter_map(|m| m.phase_margin_deg.map(|v| (v, m.input)))
            .min_by(|a, b| a.0.total_cmp(&b.0))?;
        let gm = self
            .margins
            .iter()
            .filter_map(|m| m.gain_margin_up_db.map(|v| (v, m.input)))
            .min_by(|a, b| a.0.total_cmp(&b.0))?;
        Some((pm, gm))
    }
}

fn write_spectra(path: &Path, report: &NoiseReport) -> io::Result<()> {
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

fn write_log(path: &Path, log: &ResidualLog) -> io::Result<()> {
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
        )
        .map(drop)
    })
}

/// Writes the closed-loop files into `dir` (the spectra only when the run
/// is long enough for one); returns the summary lines.
pub fn write(
    dir: &Path,
    design: &Design,
    log: &ResidualLog,
    gap: &[f64; 3],
) -> Result<String, Box<dyn std::error::Error>> {
    let record = ControllerRecord::new(design);
    write_atomic(&dir.join("controller.json"), |out| {
        serde_json::to_writer_pretty(&mut *out, &record).map_err(io::Error::other)?;
        writeln!(out)
    })?;
    write_log(&dir.join("residual.npz"), log)?;
    let mut summary = String::new();
    let largest = design.closed_loop.last().map_or(0.0, |z| z.norm());
    writeln!(
        summary,
        "  LQG: {} closed-loop poles, largest modulus {largest:.6}",
        design.closed_loop.len()
    )?;
    if let Some(((pm, pm_loop), (gm, gm_loop))) = record.worst_margins() {
        writeln!(
            summary,
            "  smallest margins: phase {pm:.1} deg ({pm_loop}), gain {gm:.1} dB ({gm_loop})"
        )?;
    }
    for (tm, max) in log.max_offset.iter().enumerate() {
        let worst = (0..3)
            .map(|axis| (max[axis] / gap[axis], axis))
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap_or((0.0, 0));
        writeln!(
            summary,
            "  TM{} largest excursion: ({:.3e}, {:.3e}, {:.3e}) m; {:.2e} of the gap along {}",
            tm + 1,
            max[0],
            max[1],
            max[2],
            worst.0,
            ["x", "y", "z"][worst.1]
        )?;
    }
    let rate = 1.0 / design.spec.sample_period;
    match analyse(log, rate) {
        Ok(report) => {
            write_spectra(&dir.join("asd.csv"), &report)?;
            crate::residual::write_plot(dir, &report)?;
            let line = |name: &str, b: &BandFigures| {
                format!(
                    "  TM1 {name} ASD over 0.1-30 mHz: median {:.2}x, largest {:.2}x the requirement (at {:.2e} Hz)\n",
                    b.median_ratio, b.max_ratio, b.at_hz
                )
            };
            summary += &line("residual", &report.total_band);
            summary += &line("coupling", &report.coupling_band);
        }
        Err(e) => writeln!(summary, "  no spectrum: {e}")?,
    }
    Ok(summary)
}
