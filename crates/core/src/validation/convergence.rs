//! The RK4 step swept over case 1's year (`dfacs validate --convergence`),
//! and the order of the two paths' difference fitted where it is above the
//! relative path's rounding floor.

use dfacs_physics::double_double::DoubleDouble;

use super::run::{CaseError, run_case};
use super::scenario::{CASES, Case, CaseMethod};

/// The swept steps \[s\], halving down to where the floor shows.
pub const STEPS: [f64; 7] = [80000.0, 40000.0, 20000.0, 10000.0, 5000.0, 2500.0, 1250.0];

/// Points count as above the floor where they exceed it this many times.
const ABOVE_FLOOR: f64 = 10.0;

/// One step of the sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SweepPoint {
    /// The RK4 step \[s\].
    pub step_s: f64,
    /// Largest difference of the two paths' test-mass positions r_M \[m\].
    pub tm_position_difference_m: f64,
    /// Largest difference of the two paths' test-mass velocities v_M [m/s].
    pub tm_velocity_difference_m_per_s: f64,
    /// Largest difference of the two paths' spacecraft positions r_s \[m\].
    pub spacecraft_position_difference_m: f64,
}

/// The sweep and its fit.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Convergence {
    /// One point per step of [`STEPS`], in that order.
    pub points: Vec<SweepPoint>,
    /// Least-squares slope of log(difference) over log(step), on the points
    /// more than ten times above the floor.
    pub tm_position_order: f64,
    /// The same slope for the spacecraft position difference.
    pub spacecraft_position_order: f64,
    /// The smallest TM position difference of the sweep \[m\].
    pub tm_position_floor_m: f64,
    /// Largest |r_M| of any test mass over all steps (relative path) \[m\].
    pub largest_tm_offset_m: f64,
    /// How many points the TM position fit used.
    pub points_fitted: usize,
}

/// Slope of log y over log x, fitted where y > ABOVE_FLOOR * min(y).
fn fitted_order(x: &[f64], y: &[f64]) -> (f64, usize) {
    let floor = y.iter().copied().fold(f64::INFINITY, f64::min);
    let pts: Vec<(f64, f64)> = x
        .iter()
        .zip(y)
        .filter(|(_, y)| **y > ABOVE_FLOOR * floor)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    #[allow(clippy::cast_precision_loss)] // a handful of points
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    (sxy / sxx, pts.len())
}

/// Runs the sweep; `progress` sees each step's label (`RK4 1000 s`), the
/// path and the fraction done of it. An error names the step as case 1.
pub fn sweep(mut progress: impl FnMut(&str, &str, f64)) -> Result<Convergence, (u8, CaseError)> {
    let mut points = Vec::new();
    let mut largest: f64 = 0.0;
    for step in STEPS {
        let case = Case {
            integrator: CaseMethod::Rk4 { step },
            ..CASES[0]
        };
        let label = format!("RK4 {step} s");
        let r = run_case::<DoubleDouble>(&case, |path, f| progress(&label, path, f))
            .map_err(|e| (1, e))?;
        largest = largest.max(r.largest_tm_offset);
        points.push(SweepPoint {
            step_s: step,
            tm_position_difference_m: r.tm_position(),
            tm_velocity_difference_m_per_s: r.tm_velocity(),
            spacecraft_position_difference_m: r.max_of("r_s"),
        });
    }
    let steps: Vec<f64> = points.iter().map(|p| p.step_s).collect();
    let tm: Vec<f64> = points.iter().map(|p| p.tm_position_difference_m).collect();
    let sc: Vec<f64> = points
        .iter()
        .map(|p| p.spacecraft_position_difference_m)
        .collect();
    let (tm_order, fitted) = fitted_order(&steps, &tm);
    let (sc_order, _) = fitted_order(&steps, &sc);
    Ok(Convergence {
        tm_position_floor_m: tm.iter().copied().fold(f64::INFINITY, f64::min),
        points,
        tm_position_order: tm_order,
        spacecraft_position_order: sc_order,
        largest_tm_offset_m: largest,
        points_fitted: fitted,
    })
}
