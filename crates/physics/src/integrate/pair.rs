//! What the adaptive driver and each embedded pair share: the settings of
//! an adaptive run with its error norm, one attempted step, and the
//! [`Pair`] trait that Dormand-Prince 5(4) and DOP853 implement.

use super::{IntegrationError, OdeSystem};
use crate::error::Num;
use crate::scalar::Real;

/// Settings of an adaptive run.
#[derive(Clone, Debug, PartialEq)]
pub struct Adaptive<const N: usize> {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance per state entry, in its unit: positions of 1e9 m
    /// and test-mass offsets of 1e-6 m need their own.
    pub atol: [f64; N],
    /// First step [s]; `None` chooses it from the derivatives.
    pub initial_step: Option<f64>,
    /// Largest step [s].
    pub max_step: f64,
    /// The run fails when the step falls below this [s].
    pub min_step: f64,
    /// Accepted plus rejected steps allowed.
    pub max_steps: u64,
    /// Rejections in a row allowed.
    pub max_rejections: u32,
}

impl<const N: usize> Adaptive<N> {
    /// Tolerances with generous defaults for the rest.
    pub fn new(rtol: f64, atol: [f64; N]) -> Self {
        Adaptive {
            rtol,
            atol,
            initial_step: None,
            max_step: f64::INFINITY,
            min_step: 1e-9,
            max_steps: 100_000_000,
            max_rejections: 100,
        }
    }

    pub(super) fn validate(&self) -> Result<(), IntegrationError> {
        let bad = |why: String| Err(IntegrationError::InvalidSettings(why));
        if !(self.rtol > 0.0 && self.rtol.is_finite()) {
            return bad(format!(
                "rtol must be positive and finite, got {}",
                Num(self.rtol)
            ));
        }
        if let Some(i) = self.atol.iter().position(|a| !(*a > 0.0 && a.is_finite())) {
            return bad(format!(
                "atol[{i}] must be positive and finite, got {}",
                Num(self.atol[i])
            ));
        }
        if self.min_step.is_nan()
            || self.min_step <= 0.0
            || self.max_step.is_nan()
            || self.max_step < self.min_step
        {
            return bad(format!(
                "need 0 < min_step <= max_step, got {} and {}",
                Num(self.min_step),
                Num(self.max_step)
            ));
        }
        match self.initial_step {
            Some(h) if !(h > 0.0 && h.is_finite()) => {
                bad(format!("initial_step must be positive, got {}", Num(h)))
            }
            _ => Ok(()),
        }
    }

    /// `e_i` weighted by atol + rtol max(|x_i|, |y_i|).
    fn weighted<T: Real>(&self, e: &[f64; N], x: &[T; N], y: &[T; N], i: usize) -> f64 {
        e[i] / (self.atol[i] + self.rtol * x[i].to_f64().abs().max(y[i].to_f64().abs()))
    }

    /// Weighted RMS norm of `e`.
    pub(super) fn norm<T: Real>(&self, e: &[f64; N], x: &[T; N], y: &[T; N]) -> f64 {
        let sum: f64 = (0..N).map(|i| self.weighted(e, x, y, i).powi(2)).sum();
        (sum / N as f64).sqrt()
    }

    /// The entry with the largest weighted error: what limits the step. A
    /// NaN error is the largest (it is what made the norm NaN).
    pub(super) fn worst<T: Real>(&self, e: &[f64; N], x: &[T; N], y: &[T; N]) -> usize {
        let size = |i: usize| {
            let w = self.weighted(e, x, y, i).abs();
            if w.is_nan() { f64::INFINITY } else { w }
        };
        (0..N)
            .max_by(|&a, &b| size(a).total_cmp(&size(b)))
            .unwrap_or(0)
    }
}

/// One attempted step of an embedded pair.
pub(super) struct Attempt<T, const N: usize> {
    pub x_new: [T; N],
    /// f(t + h, x_new): the first stage of the next step (FSAL).
    pub f_new: [T; N],
    /// Weighted error norm; the step is accepted where it is at most 1.
    pub error: f64,
    /// The state entry with the largest weighted error.
    pub worst: usize,
}

/// An embedded Runge-Kutta pair, its controller constants and dense output.
pub(super) trait Pair<T: Real, const N: usize> {
    /// Stage evaluations per step (the FSAL stage counted in the next step).
    const EVALUATIONS: u64;
    /// Order used for the initial step and the error exponent.
    const ORDER: i32;
    /// Controller: exponent 1/(ORDER+1) - BETA * BETA_WEIGHT on the error,
    /// BETA on the previous error; the step changes by a factor within
    /// [FAC_MIN, FAC_MAX].
    const BETA: f64;
    const BETA_WEIGHT: f64;
    const FAC_MIN: f64;
    const FAC_MAX: f64;
    /// Whether `interpolate` works; otherwise steps land on output times.
    const DENSE: bool;

    fn attempt(
        &mut self,
        system: &mut impl OdeSystem<T, N>,
        settings: &Adaptive<N>,
        t: T,
        x: &[T; N],
        f: &[T; N],
        h: T,
    ) -> Attempt<T, N>;

    /// The state at `t + theta h` of the last accepted step, 0 <= theta <= 1.
    fn interpolate(&self, theta: T) -> [T; N];
}
