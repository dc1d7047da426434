//! The frequency-domain part of a closed-loop run folder: `loops.npz` (each
//! loop's return ratio, sensitivity and complementary sensitivity at the
//! plant input, as complex responses) and the noise budget,
//! `budget.npz` and `budget.json` (each source's share of each test
//! mass's residual acceleration, and the run's estimate against it).

use std::io;
use std::path::Path;

use dfacs_analysis::closed_loop::BudgetReport;
use dfacs_analysis::control::loop_shapes::LoopShapes;
use dfacs_analysis::control::noise_budget::{AGREEMENT_LEVEL, AGREEMENT_SHARE, Agreement};
use serde::Serialize;

use crate::atomic::{write_atomic, write_json};
use crate::npz;

/// Writes `loops.npz`: `frequency` [Hz] and `omega` [rad/s] (F,),
/// `L`, `S`, `T` (loops, F) complex, `loop_names` (loops,).
pub fn write_loops(path: &Path, shapes: &LoopShapes) -> io::Result<()> {
    let f = shapes.omega.len() as u64;
    let shape = [shapes.inputs.len() as u64, f];
    let frequency: Vec<f64> = shapes
        .omega
        .iter()
        .map(|w| w / (2.0 * std::f64::consts::PI))
        .collect();
    let [l, s, t] = [&shapes.l, &shapes.s, &shapes.t].map(|c| c.concat());
    write_atomic(path, |out| {
        npz::write_with_complex(
            out,
            &[
                npz::Array {
                    name: "frequency",
                    shape: &[f],
                    data: &frequency,
                },
                npz::Array {
                    name: "omega",
                    shape: &[f],
                    data: &shapes.omega,
                },
                npz::Array {
                    name: "Ts",
                    shape: &[],
                    data: &[shapes.ts],
                },
            ],
            &[
                npz::ComplexArray {
                    name: "L",
                    shape: &shape,
                    data: &l,
                },
                npz::ComplexArray {
                    name: "S",
                    shape: &shape,
                    data: &s,
                },
                npz::ComplexArray {
                    name: "T",
                    shape: &shape,
                    data: &t,
                },
            ],
            &[npz::Text {
                name: "loop_names",
                shape: &[shapes.inputs.len() as u64],
                values: &shapes.inputs,
            }],
        )
        .map(drop)
    })
}

/// Writes `budget.npz`: `frequency` (F,) [Hz]; `psd` (outputs, sources,
/// F) and `total` (outputs, F) [(m/s^2)^2/Hz]; the run's log bins
/// `bin_frequency` (B,), `measured_asd`, `predicted_asd` and `dof`
/// (outputs, B); `output_names`, `source_names`, `source_kinds`.
pub fn write_budget_npz(path: &Path, report: &BudgetReport) -> io::Result<()> {
    let b = &report.budget;
    let (outputs, sources, f) = (b.outputs.len(), b.sources.len(), b.frequency.len());
    let psd: Vec<f64> = b.psd.iter().flatten().flatten().copied().collect();
    let total: Vec<f64> = (0..outputs).flat_map(|r| b.total(r)).collect();
    let bin_frequency: Vec<f64> = report
        .measured
        .first()
        .map(|m| m.bins.iter().map(|b| b.frequency).collect())
        .unwrap_or_default();
    let per_bin = |pick: &dyn Fn(usize, usize) -> f64| -> Vec<f64> {
        (0..report.measured.len())
            .flat_map(|r| (0..bin_frequency.len()).map(move |k| (r, k)))
            .map(|(r, k)| pick(r, k))
            .collect()
    };
    let bin = |r: usize, k: usize| report.measured.get(r).and_then(|m| m.bins.get(k));
    let measured = per_bin(&|r, k| bin(r, k).map_or(f64::NAN, |b| b.asd));
    let dof = per_bin(&|r, k| bin(r, k).map_or(f64::NAN, |b| b.dof));
    let predicted = per_bin(&|r, k| {
        report
            .predicted
            .get(r)
            .and_then(|p| p.get(k))
            .map_or(f64::NAN, |v| v.sqrt())
    });
    let (names, kinds): (Vec<String>, Vec<String>) = b
        .sources
        .iter()
        .map(|(name, kind)| (name.clone(), kind.as_str().to_owned()))
        .unzip();
    let binned = [report.measured.len() as u64, bin_frequency.len() as u64];
    write_atomic(path, |out| {
        npz::write(
            out,
            &[
                npz::Array {
                    name: "frequency",
                    shape: &[f as u64],
                    data: &b.frequency,
                },
                npz::Array {
                    name: "psd",
                    shape: &[outputs as u64, sources as u64, f as u64],
                    data: &psd,
                },
                npz::Array {
                    name: "total",
                    shape: &[outputs as u64, f as u64],
                    data: &total,
                },
                npz::Array {
                    name: "bin_frequency",
                    shape: &[bin_frequency.len() as u64],
                    data: &bin_frequency,
                },
                npz::Array {
                    name: "measured_asd",
                    shape: &binned,
                    data: &measured,
                },
                npz::Array {
                    name: "predicted_asd",
                    shape: &binned,
                    data: &predicted,
                },
                npz::Array {
                    name: "dof",
                    shape: &binned,
                    data: &dof,
                },
            ],
            &[
                npz::Text {
                    name: "output_names",
                    shape: &[outputs as u64],
                    values: &b.outputs,
                },
                npz::Text {
                    name: "source_names",
                    shape: &[sources as u64],
                    values: &names,
                },
                npz::Text {
                    name: "source_kinds",
                    shape: &[sources as u64],
                    values: &kinds,
                },
            ],
        )
        .map(drop)
    })
}

/// A source's share of one residual's variance over the band.
#[derive(Serialize)]
struct Share<'a> {
    source: &'a str,
    /// Its PSD integrated over the band, over the total's.
    share: f64,
}

#[derive(Serialize)]
struct OutputBudget<'a> {
    output: &'a str,
    /// The RMS over the band of the budget's total [m/s^2].
    rms_in_band: f64,
    /// The sources by share, largest first.
    shares: Vec<Share<'a>>,
    agreement: Option<&'a Agreement>,
    /// The commands acting on this residual directly that saturated in
    /// the run, with their samples: the run is then not the linear loop.
    saturated: Vec<Saturated<'a>>,
}

#[derive(Serialize)]
struct Saturated<'a> {
    command: &'a str,
    samples: f64,
}

/// `budget.json`'s document.
#[derive(Serialize)]
pub struct BudgetFile<'a> {
    quantity: &'static str,
    model: &'static str,
    /// [Hz]
    band: (f64, f64),
    criterion: String,
    /// Whether every residual agrees with the run.
    agrees: bool,
    outputs: Vec<OutputBudget<'a>>,
}

/// Writes `budget.json`: per residual, each source's share over the band
/// and the run's agreement with the budget.
pub fn write_budget_json(path: &Path, report: &BudgetReport) -> io::Result<()> {
    write_json(path, &budget_document(report))
}

/// What `budget.json` holds of `report`.
pub fn budget_document(report: &BudgetReport) -> BudgetFile<'_> {
    let b = &report.budget;
    let outputs = b
        .outputs
        .iter()
        .enumerate()
        .map(|(r, output)| {
            let integrals = b.band_power(r, report.band);
            let total: f64 = integrals.iter().sum();
            let mut shares: Vec<Share<'_>> = b
                .sources
                .iter()
                .zip(&integrals)
                .map(|((source, _), v)| Share {
                    source,
                    share: v / total,
                })
                .collect();
            shares.sort_by(|x, y| y.share.total_cmp(&x.share));
            OutputBudget {
                output,
                rms_in_band: total.sqrt(),
                shares,
                agreement: report.agreement.iter().find(|a| a.output == *output),
                saturated: report.saturated.get(r).map_or_else(Vec::new, |s| {
                    s.iter()
                        .map(|(command, samples)| Saturated {
                            command,
                            samples: *samples,
                        })
                        .collect()
                }),
            }
        })
        .collect();
    BudgetFile {
        quantity: "residual acceleration F_M / m_M of each test mass along its ORF axes, \
                   one-sided PSD [(m/s^2)^2/Hz]",
        model: "the sampled closed loop (truth parameters, sensors, delays, the flown \
                controller) linearised at the nominal state, driven by each noise source as \
                the run injects it; no saturation, settling or deterministic force",
        band: report.band,
        criterion: format!(
            "the run agrees with the budget on a residual when at least {:.0}% of the \
             band's log bins hold an estimate inside the central {:.0}% chi-square(dof) \
             interval of the budget's PSD averaged over the bin's Welch frequencies",
            100.0 * AGREEMENT_SHARE,
            100.0 * AGREEMENT_LEVEL
        ),
        agrees: report.agreement.iter().all(|a| a.agrees),
        outputs,
    }
}
