//! The loop shapes of a sampled loop at the plant input, on the unit
//! circle `z = e^(i w Ts)` up to the Nyquist frequency, for any
//! [`StateSpace`] controller on a [`SampledPlant`] with its delays. With
//! `G(z) = K(z) P(z)` (the plant input fed back to itself, `u = G u`):
//!
//! - the return ratio of loop j, broken at input j with the others closed,
//!   `L_j = -(G_jj + G_jr (I - G_rr)^-1 G_rj)`;
//! - the input sensitivity `S = (I - G)^-1`, of a disturbance added at the
//!   plant input to the input, and the complementary sensitivity
//!   `T = -G (I - G)^-1`, of it to the controller's command; their
//!   diagonals per loop.
//!
//! The three are computed each its own way, so `S_j + T_j = 1` and
//! `S_j = 1 / (1 + L_j)` (the Schur complement) check the arithmetic.

use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::{Complex, DMatrix};

use super::eigen::eigenvalues;
use super::loop_model::{LoopError, SampledPlant, read_by};
use super::state_space::StateSpace;

/// Frequencies per decade of the loop shapes and the margins read off them.
const PER_DECADE: usize = 400;
/// Lowest frequency [rad/s]: below the slowest loop dynamics (the
/// test-mass stiffness at 1.4e-3 rad/s) by two decades.
const LOWEST: f64 = 1e-5;

pub(crate) type CMatrix = DMatrix<Complex<f64>>;

pub(crate) fn complex(m: &DMatrix<f64>) -> CMatrix {
    m.map(|v| Complex::new(v, 0.0))
}

/// `C (z I - A)^-1 B + D` at `z`; `None` if z is a pole. A system without
/// states (a static gain) is its `D` (nalgebra's LU solve panics on an
/// empty system).
pub(crate) fn response(
    a: &CMatrix,
    b: &CMatrix,
    c: &CMatrix,
    d: &CMatrix,
    z: Complex<f64>,
) -> Option<CMatrix> {
    let n = a.nrows();
    if n == 0 {
        return Some(d.clone());
    }
    let shifted = CMatrix::identity(n, n) * z - a;
    Some(c * shifted.lu().solve(b)? + d)
}

/// `PER_DECADE` log-spaced frequencies from `LOWEST` to below the Nyquist
/// frequency of period `ts` [rad/s].
fn base_frequencies(ts: f64) -> Vec<f64> {
    let nyquist = std::f64::consts::PI / ts;
    let decades = (nyquist / LOWEST).log10();
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let n = (decades * PER_DECADE as f64).ceil() as usize;
    #[allow(clippy::cast_precision_loss)]
    (0..n)
        .map(|k| LOWEST * 10f64.powf(decades * k as f64 / n as f64))
        .collect()
}

/// How many frequencies the loop shapes of period `ts` take at least
/// (the log grid; each lightly damped pole adds 82): the analysis's cost
/// is this many solves of the loop's size.
pub fn grid_size(ts: f64) -> usize {
    base_frequencies(ts).len()
}

/// A pole whose resonance is narrower than this share of its frequency is
/// resolved by points of its own (the grid's step is 0.6%).
const NARROW: f64 = 1e-2;
/// Relative offsets from a narrow pole's frequency, per decade, over
/// `NEAR_POLE_DECADES` decades down from `NARROW` (to 1e-7) on each side.
const NEAR_POLE_PER_DECADE: i32 = 8;
const NEAR_POLE_DECADES: i32 = 5;

/// The frequencies of the loop shapes and margins [rad/s]: the log grid,
/// and around each lightly damped pole of the plant or the controller
/// (undamped optical-assembly modes: `|l|` is infinite there, with a
/// crossing each side, closer than the grid's step) points geometrically
/// closer to it.
pub fn frequencies(plant: &SampledPlant, controller: &StateSpace) -> Result<Vec<f64>, LoopError> {
    let ts = plant.ts;
    let mut omega = base_frequencies(ts);
    let nyquist = std::f64::consts::PI / ts;
    for a in [&plant.a, &controller.a] {
        for z in eigenvalues(a).ok_or(LoopError::Eigen)? {
            let w = z.arg().abs() / ts;
            let width = (1.0 - z.norm()).abs() / ts;
            if z.im > 0.0 && w > LOWEST && w < nyquist && width < NARROW * w {
                for k in 0..=NEAR_POLE_DECADES * NEAR_POLE_PER_DECADE {
                    let decades = f64::from(k) / f64::from(NEAR_POLE_PER_DECADE);
                    let offset = NARROW * 10f64.powf(-decades);
                    omega.extend([w * (1.0 - offset), w * (1.0 + offset)]);
                }
            }
        }
    }
    omega.retain(|w| *w < nyquist);
    omega.sort_by(f64::total_cmp);
    omega.dedup();
    Ok(omega)
}

/// Return ratio of loop j with the others closed, from `G`.
fn return_ratio(g: &CMatrix, j: usize) -> Option<Complex<f64>> {
    let n = g.nrows();
    if n == 1 {
        // No other loop to close (and nalgebra's LU solve panics on an
        // empty system).
        return Some(-g[(0, 0)]);
    }
    let rest: Vec<usize> = (0..n).filter(|&i| i != j).collect();
    let g_rr = g.select_rows(&rest).select_columns(&rest);
    let g_rj = g.select_rows(&rest).column(j).into_owned();
    let g_jr = g.row(j).select_columns(&rest);
    let closed = (CMatrix::identity(n - 1, n - 1) - g_rr).lu().solve(&g_rj)?;
    Some(-(g[(j, j)] + (g_jr * closed)[(0, 0)]))
}

/// `G(e^(i w Ts)) = K P` of a controller on a plant, at any frequency.
pub struct OpenLoop {
    plant: [CMatrix; 4],
    controller: [CMatrix; 4],
    ts: f64,
}

impl OpenLoop {
    /// The open loop of `controller` reading `plant`; an error where the
    /// controller reads a signal the plant does not measure.
    pub fn new(plant: &SampledPlant, controller: &StateSpace) -> Result<Self, LoopError> {
        let cy = read_by(plant, controller)?;
        let zero = DMatrix::zeros(cy.nrows(), controller.outputs.len());
        Ok(Self {
            plant: [&plant.a, &plant.b, &cy, &zero].map(complex),
            controller: [&controller.a, &controller.b, &controller.c, &controller.d].map(complex),
            ts: plant.ts,
        })
    }

    /// `G` at `w` [rad/s]; `None` at a pole.
    pub fn at(&self, w: f64) -> Option<CMatrix> {
        let z = Complex::from_polar(1.0, w * self.ts);
        let [a, b, c, d] = &self.plant;
        let [ac, bc, cc, dc] = &self.controller;
        Some(response(ac, bc, cc, dc, z)? * response(a, b, c, d, z)?)
    }

    /// Loop j's return ratio at `w` [rad/s].
    pub fn return_ratio(&self, j: usize, w: f64) -> Option<Complex<f64>> {
        return_ratio(&self.at(w)?, j)
    }
}

/// Each loop's `L`, `S` and `T` at each frequency; NaN where the frequency
/// is a pole of the plant, the controller or the closed loop.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopShapes {
    /// Sample period \[s\].
    pub ts: f64,
    /// [rad/s]
    pub omega: Vec<f64>,
    /// The loops, by the plant input they break at (`F_T_1`, ...).
    pub inputs: Vec<String>,
    /// The return ratio `L` of each loop with the others closed,
    /// `[loop][frequency]`.
    pub l: Vec<Vec<Complex<f64>>>,
    /// The sensitivity `S`, the diagonal of `(I - G)^-1`, `[loop][frequency]`.
    pub s: Vec<Vec<Complex<f64>>>,
    /// The complementary sensitivity `T = 1 - S`, `[loop][frequency]`.
    pub t: Vec<Vec<Complex<f64>>>,
}

/// `Err(Interrupted)` once `stop` is set: the analysis's loops over
/// frequencies poll it at each one.
pub(crate) fn poll(stop: &AtomicBool) -> Result<(), LoopError> {
    if stop.load(Ordering::Relaxed) {
        Err(LoopError::Interrupted)
    } else {
        Ok(())
    }
}

/// The loop shapes of `open_loop` (the loops `inputs`) at `omega` [rad/s];
/// `Err(Interrupted)` once `stop` is found set (polled at each frequency).
pub fn loop_shapes(
    open_loop: &OpenLoop,
    inputs: &[String],
    omega: &[f64],
    stop: &AtomicBool,
) -> Result<LoopShapes, LoopError> {
    let loops = inputs.len();
    let nan = Complex::new(f64::NAN, f64::NAN);
    let curves = || -> Vec<Vec<Complex<f64>>> {
        (0..loops)
            .map(|_| Vec::with_capacity(omega.len()))
            .collect()
    };
    let mut shapes = LoopShapes {
        ts: open_loop.ts,
        omega: omega.to_vec(),
        inputs: inputs.to_vec(),
        l: curves(),
        s: curves(),
        t: curves(),
    };
    let identity = CMatrix::identity(loops, loops);
    for &w in omega {
        poll(stop)?;
        let g = open_loop.at(w);
        let sensitivity = g.as_ref().and_then(|g| (&identity - g).lu().try_inverse());
        for j in 0..loops {
            let l = g.as_ref().and_then(|g| return_ratio(g, j));
            shapes.l[j].push(l.unwrap_or(nan));
            let (s, t) = match (&g, &sensitivity) {
                (Some(g), Some(s)) => (s[(j, j)], -(g.row(j) * s.column(j))[(0, 0)]),
                _ => (nan, nan),
            };
            shapes.s[j].push(s);
            shapes.t[j].push(t);
        }
    }
    Ok(shapes)
}
