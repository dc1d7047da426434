//! Loop-at-a-time stability margins of the sampled closed loop, broken at
//! the plant input: for loop j, the other 16 loops closed, the return ratio
//! `l_j(z)` of input j around plant and controller
//! ([`super::loop_shapes`]), on the unit circle up to the Nyquist frequency. The phase margin is read
//! where `|l_j| = 1`; the gain margins where `l_j` crosses the negative
//! real axis: upward (how much more gain) where `|l_j| < 1` and downward
//! (how much less) where `|l_j| > 1`, which open-loop unstable loops (the
//! destabilising test-mass stiffness) have.

use std::sync::atomic::AtomicBool;

use nalgebra::Complex;

use super::loop_model::{LoopError, SampledPlant};
use super::loop_shapes::{LoopShapes, OpenLoop, frequencies, loop_shapes, poll};
use super::state_space::StateSpace;

/// Bisection steps refining a crossing on the exact response: the
/// bracket, one grid step, shrinks by 2^-40.
const REFINE_STEPS: usize = 40;

/// One loop's margins; `None` where the curve has no such crossing.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct LoopMargins {
    /// The loop's input (`F_T_1`, ...).
    pub input: String,
    /// Gain crossover with the smallest phase margin [rad/s].
    pub crossover: Option<f64>,
    /// Smallest phase margin over the gain crossovers \[deg\].
    pub phase_margin_deg: Option<f64>,
    /// Smallest upward gain margin \[dB\].
    pub gain_margin_up_db: Option<f64>,
    /// Smallest downward gain margin \[dB\].
    pub gain_margin_down_db: Option<f64>,
}

/// Each loop's margins, in the order of the controller's outputs, for
/// `controller` closing the loop on `plant` (whose inputs are its outputs).
pub fn loop_margins(
    plant: &SampledPlant,
    controller: &StateSpace,
) -> Result<Vec<LoopMargins>, LoopError> {
    let open_loop = OpenLoop::new(plant, controller)?;
    let omega = frequencies(plant, controller)?;
    let never = AtomicBool::new(false);
    let shapes = loop_shapes(&open_loop, &controller.outputs, &omega, &never)?;
    margins(&shapes, &open_loop, &never)
}

/// Each loop's margins: its crossings found on `shapes`' grid and refined
/// on `open_loop`'s exact response; `Err(Interrupted)` once `stop` is
/// found set (polled at each loop).
pub fn margins(
    shapes: &LoopShapes,
    open_loop: &OpenLoop,
    stop: &AtomicBool,
) -> Result<Vec<LoopMargins>, LoopError> {
    shapes
        .inputs
        .iter()
        .zip(&shapes.l)
        .enumerate()
        .map(|(j, (input, l))| {
            let points: Vec<(f64, Complex<f64>)> = shapes
                .omega
                .iter()
                .zip(l)
                .filter(|(_, l)| !l.re.is_nan())
                .map(|(w, l)| (*w, *l))
                .collect();
            poll(stop)?;
            Ok(margins_of(input, &points, &|w| {
                open_loop.return_ratio(j, w)
            }))
        })
        .collect()
}

/// The root of `f` in `[w0, w1]`, where `f(w0) = f0` and `f` at `w1` has the
/// other sign, by bisection on the exact curve `l`; where `l` has a pole
/// inside, the bracket's linear interpolation.
fn refine(
    (w0, f0): (f64, f64),
    (w1, f1): (f64, f64),
    l: &dyn Fn(f64) -> Option<Complex<f64>>,
    f: &dyn Fn(Complex<f64>) -> f64,
) -> (f64, Option<Complex<f64>>) {
    let (mut low, mut high, mut f_low) = (w0, w1, f0);
    for _ in 0..REFINE_STEPS {
        let mid = 0.5 * (low + high);
        let Some(value) = l(mid) else {
            return (w0 + (w1 - w0) * f0 / (f0 - f1), None);
        };
        let f_mid = f(value);
        if (f_mid <= 0.0) == (f_low <= 0.0) {
            (low, f_low) = (mid, f_mid);
        } else {
            high = mid;
        }
    }
    let w = 0.5 * (low + high);
    (w, l(w))
}

/// Margins from a sampled curve `(w, l(w))`, each crossing bracketed by
/// neighbouring samples and refined on the exact `l`.
fn margins_of(
    input: &str,
    points: &[(f64, Complex<f64>)],
    l: &dyn Fn(f64) -> Option<Complex<f64>>,
) -> LoopMargins {
    let mut out = LoopMargins {
        input: input.to_owned(),
        crossover: None,
        phase_margin_deg: None,
        gain_margin_up_db: None,
        gain_margin_down_db: None,
    };
    let min = |slot: &mut Option<f64>, v: f64| {
        if slot.is_none_or(|s| v < s) {
            *slot = Some(v);
        }
    };
    let log_magnitude = |l: Complex<f64>| l.norm().ln();
    let imaginary = |l: Complex<f64>| l.im;
    for pair in points.windows(2) {
        let [(w0, l0), (w1, l1)] = [pair[0], pair[1]];
        let (m0, m1) = (log_magnitude(l0), log_magnitude(l1));
        if (m0 <= 0.0) != (m1 <= 0.0) {
            let (w, at) = refine((w0, m0), (w1, m1), l, &log_magnitude);
            let at = at.unwrap_or_else(|| l0 + (l1 - l0) * (m0 / (m0 - m1)));
            let pm = 180.0 + at.arg().to_degrees();
            let pm = if pm > 180.0 { pm - 360.0 } else { pm };
            if out.phase_margin_deg.is_none_or(|p| pm.abs() < p.abs()) {
                out.phase_margin_deg = Some(pm);
                out.crossover = Some(w);
            }
        }
        // Crossing the negative real axis.
        if (l0.im <= 0.0) != (l1.im <= 0.0) {
            let (_, at) = refine((w0, l0.im), (w1, l1.im), l, &imaginary);
            let at = at.unwrap_or_else(|| l0 + (l1 - l0) * (l0.im / (l0.im - l1.im)));
            if at.re < 0.0 {
                let db = 20.0 * at.re.abs().log10();
                if db < 0.0 {
                    min(&mut out.gain_margin_up_db, -db);
                } else {
                    min(&mut out.gain_margin_down_db, db);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `l(z) = k / (z (z - 1))`, a sampled integrator behind one sample
    /// of delay: `|l| = k / (2 sin(w T / 2))`, phase `-(pi/2 + 3 w T / 2)`.
    /// So the gain crossover is at `2 sin(w T / 2) = k` and the phase
    /// crossover at `w T = pi/3`, where `|l| = k`.
    #[test]
    fn margins_of_a_delayed_sampled_integrator() {
        let (k, ts) = (0.5, 0.1);
        let l = |w: f64| {
            let z = Complex::from_polar(1.0, w * ts);
            Some(Complex::new(k, 0.0) / (z * (z - 1.0)))
        };
        // A coarse grid: the crossings are refined on the exact curve.
        let points: Vec<(f64, Complex<f64>)> = (1..200)
            .map(|i| {
                let w = f64::from(i) / 200.0 * std::f64::consts::PI / ts;
                (w, l(w).unwrap())
            })
            .collect();
        let m = margins_of("test", &points, &l);
        let wc = 2.0 * (k / 2.0f64).asin() / ts;
        let pm = 90.0 - (1.5 * wc * ts).to_degrees();
        assert!((m.crossover.unwrap() - wc).abs() < 1e-9 * wc, "{m:?}");
        assert!((m.phase_margin_deg.unwrap() - pm).abs() < 1e-8, "{m:?}");
        let gm = -20.0 * k.log10();
        assert!((m.gain_margin_up_db.unwrap() - gm).abs() < 1e-8, "{m:?}");
        assert_eq!(m.gain_margin_down_db, None);
    }
}
