//! Loop-at-a-time stability margins of the sampled closed loop, broken at
//! the plant input: for loop j, the other 16 loops closed, the return ratio
//! `l_j(z)` of input j around plant and controller
//! ([`super::loop_shapes`]), on the unit circle up to the Nyquist frequency. The phase margin is read
//! where `|l_j| = 1`; the gain margins where `l_j` crosses the negative
//! real axis: upward (how much more gain) where `|l_j| < 1` and downward
//! (how much less) where `|l_j| > 1`, which open-loop unstable loops (the
//! destabilising test-mass stiffness) have.

use nalgebra::Complex;

use super::loop_model::{LoopError, SampledPlant};
use super::loop_shapes::{LoopShapes, frequencies, loop_shapes};
use super::state_space::StateSpace;

/// One loop's margins; `None` where the curve has no such crossing.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct LoopMargins {
    /// The loop's input (`F_T_1`, ...).
    pub input: String,
    /// Gain crossover with the smallest phase margin [rad/s].
    pub crossover: Option<f64>,
    /// Smallest phase margin over the gain crossovers [deg].
    pub phase_margin_deg: Option<f64>,
    /// Smallest upward gain margin [dB].
    pub gain_margin_up_db: Option<f64>,
    /// Smallest downward gain margin [dB].
    pub gain_margin_down_db: Option<f64>,
}

/// Each loop's margins, in the order of the controller's outputs, for
/// `controller` closing the loop on `plant` (whose inputs are its outputs).
pub fn loop_margins(
    plant: &SampledPlant,
    controller: &StateSpace,
) -> Result<Vec<LoopMargins>, LoopError> {
    Ok(margins(&loop_shapes(
        plant,
        controller,
        &frequencies(plant.ts),
    )?))
}

/// Each loop's margins read off its return ratio.
pub fn margins(shapes: &LoopShapes) -> Vec<LoopMargins> {
    shapes
        .inputs
        .iter()
        .zip(&shapes.l)
        .map(|(input, l)| {
            let points: Vec<(f64, Complex<f64>)> = shapes
                .omega
                .iter()
                .zip(l)
                .filter(|(_, l)| !l.re.is_nan())
                .map(|(w, l)| (*w, *l))
                .collect();
            margins_of(input, &points)
        })
        .collect()
}

/// Margins from a sampled curve `(w, l(w))`, crossings by linear
/// interpolation between neighbouring samples.
fn margins_of(input: &str, points: &[(f64, Complex<f64>)]) -> LoopMargins {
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
    for pair in points.windows(2) {
        let [(w0, l0), (w1, l1)] = [pair[0], pair[1]];
        let (m0, m1) = (l0.norm().ln(), l1.norm().ln());
        if (m0 <= 0.0) != (m1 <= 0.0) {
            let s = m0 / (m0 - m1);
            let l = l0 + (l1 - l0) * s;
            let pm = 180.0 + l.arg().to_degrees();
            let pm = if pm > 180.0 { pm - 360.0 } else { pm };
            if out.phase_margin_deg.is_none_or(|p| pm.abs() < p.abs()) {
                out.phase_margin_deg = Some(pm);
                out.crossover = Some(w0 + (w1 - w0) * s);
            }
        }
        // Crossing the negative real axis.
        if (l0.im <= 0.0) != (l1.im <= 0.0) {
            let s = l0.im / (l0.im - l1.im);
            let l = l0 + (l1 - l0) * s;
            if l.re < 0.0 {
                let db = 20.0 * l.re.abs().log10();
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
        let points: Vec<(f64, Complex<f64>)> = (1..20000)
            .map(|i| {
                let w = f64::from(i) / 20000.0 * std::f64::consts::PI / ts;
                let z = Complex::from_polar(1.0, w * ts);
                (w, Complex::new(k, 0.0) / (z * (z - 1.0)))
            })
            .collect();
        let m = margins_of("test", &points);
        let wc = 2.0 * (k / 2.0f64).asin() / ts;
        let pm = 90.0 - (1.5 * wc * ts).to_degrees();
        assert!((m.crossover.unwrap() - wc).abs() < 1e-3 * wc, "{m:?}");
        assert!((m.phase_margin_deg.unwrap() - pm).abs() < 1e-2, "{m:?}");
        let gm = -20.0 * k.log10();
        assert!((m.gain_margin_up_db.unwrap() - gm).abs() < 1e-3, "{m:?}");
        assert_eq!(m.gain_margin_down_db, None);
    }
}
