//! The adaptive driver shared by Dormand-Prince 5(4) and DOP853: error norm,
//! PI step-size control (Hairer, Norsett & Wanner, Solving ODEs I, II.4),
//! output times, faults.

use super::dop853::Dop853;
use super::dopri5::Dopri5;
use super::pair::{Adaptive, Pair};
use super::{
    IntegrationError, OdeSystem, Stats, Stopped, check_finite, check_interrupt, is_after, stopped,
};
use crate::scalar::Real;

/// Which embedded pair to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Dormand-Prince 5(4), FSAL, with 4th-order dense output.
    DormandPrince5,
    /// Dormand-Prince 8(5,3); output times are hit by the steps themselves.
    Dop853,
}

/// Integrates from `t0` to `t_end`; `observe` sees the state at each of
/// `outputs` (sorted, within [t0, t_end]). Returns the final state, or
/// the error with the work done up to it.
#[allow(clippy::too_many_arguments)]
pub fn integrate_adaptive<T: Real, const N: usize>(
    system: &mut impl OdeSystem<T, N>,
    method: Method,
    settings: &Adaptive<N>,
    t0: T,
    x0: [T; N],
    t_end: T,
    outputs: &[T],
    observe: impl FnMut(T, &[T; N]),
) -> Result<([T; N], Stats), Stopped> {
    let mut stats = Stats::default();
    let result = match method {
        Method::DormandPrince5 => drive(
            &mut Dopri5::new(),
            system,
            settings,
            t0,
            x0,
            t_end,
            outputs,
            observe,
            &mut stats,
        ),
        Method::Dop853 => drive(
            &mut Dop853::new(),
            system,
            settings,
            t0,
            x0,
            t_end,
            outputs,
            observe,
            &mut stats,
        ),
    };
    stopped(result.map(|x| (x, stats)), stats)
}

#[allow(clippy::too_many_arguments)]
fn drive<T: Real, const N: usize, P: Pair<T, N>>(
    pair: &mut P,
    system: &mut impl OdeSystem<T, N>,
    settings: &Adaptive<N>,
    t0: T,
    x0: [T; N],
    t_end: T,
    outputs: &[T],
    mut observe: impl FnMut(T, &[T; N]),
    stats: &mut Stats,
) -> Result<[T; N], IntegrationError> {
    settings.validate()?;
    if !is_after(t_end, t0) {
        return Err(IntegrationError::InvalidSettings(format!(
            "need t_end > t0, got {:e}..{:e} s",
            t0.to_f64(),
            t_end.to_f64()
        )));
    }
    let sorted = outputs.windows(2).all(|w| w[0] <= w[1]);
    if !sorted || outputs.iter().any(|&o| o < t0 || o > t_end) {
        return Err(IntegrationError::InvalidSettings(
            "output times must be sorted and within the span".into(),
        ));
    }
    check_finite(system, t0, &x0)?;
    let mut x = x0;
    let mut t = t0;
    let mut f = system.derivative(t, &x);
    stats.rhs_evaluations += 1;
    check_finite(system, t, &f)?;
    let mut next_output = 0;
    while next_output < outputs.len() && outputs[next_output] <= t0 {
        observe(t0, &x);
        next_output += 1;
    }

    // A first step below the floor is tried at the floor: whether it fails
    // is then known from an attempt, which names the entry that limits it.
    let mut h = match settings.initial_step {
        Some(h) => h,
        None => {
            let (h, evaluations) = initial_step::<T, N, P>(system, settings, t, &x, &f);
            stats.rhs_evaluations += evaluations;
            h
        }
    }
    .max(settings.min_step)
    .min(settings.max_step);
    let expo = 1.0 / f64::from(P::ORDER + 1) - P::BETA * P::BETA_WEIGHT;
    let mut previous_error: f64 = 1e-4;
    let mut rejections: u32 = 0;
    let mut rejected_last = false;
    // The entry with the largest error in the last attempt.
    let mut limiting = 0;

    while t < t_end {
        if stats.accepted + stats.rejected >= settings.max_steps {
            return Err(IntegrationError::TooManySteps {
                t: t.to_f64(),
                steps: stats.accepted + stats.rejected,
            });
        }
        // The step ends exactly on t_end, or on the next output time for a
        // pair without dense output.
        let mut target = t_end;
        if !P::DENSE && next_output < outputs.len() && outputs[next_output] < target {
            target = outputs[next_output];
        }
        let lands = T::from_f64(h) >= target - t;
        let step = if lands { target - t } else { T::from_f64(h) };
        if step.to_f64() < settings.min_step && !lands {
            return Err(IntegrationError::StepTooSmall {
                t: t.to_f64(),
                step: step.to_f64(),
                floor: settings.min_step,
                entry: system.entry_name(limiting),
            });
        }

        let attempt = pair.attempt(system, settings, t, &x, &f, step);
        stats.rhs_evaluations += P::EVALUATIONS;
        let error = if attempt.error.is_nan() {
            f64::INFINITY
        } else {
            attempt.error
        };
        let fac11 = error.powf(expo);
        limiting = attempt.worst;
        if error <= 1.0 {
            let t_new = if lands { target } else { t + step };
            let mut x_new = attempt.x_new;
            check_finite(system, t_new, &x_new)?;
            system.project(&mut x_new);
            // Output times inside the step, from the dense output or exactly.
            while next_output < outputs.len() && outputs[next_output] <= t_new {
                let tau = outputs[next_output];
                if tau == t_new {
                    observe(tau, &x_new);
                } else {
                    let mut x_tau = pair.interpolate((tau - t) / step);
                    system.project(&mut x_tau);
                    observe(tau, &x_tau);
                }
                next_output += 1;
            }
            t = t_new;
            x = x_new;
            f = attempt.f_new;
            check_finite(system, t, &f)?;
            stats.accepted += 1;
            rejections = 0;
            // PI control, no growth right after a rejection.
            let fac = (fac11 / previous_error.powf(P::BETA) / 0.9)
                .clamp(1.0 / P::FAC_MAX, 1.0 / P::FAC_MIN);
            let mut h_new = step.to_f64() / fac;
            if rejected_last {
                h_new = h_new.min(step.to_f64());
            }
            previous_error = error.max(1e-4);
            rejected_last = false;
            h = h_new.min(settings.max_step);
            check_interrupt(system, t)?;
        } else {
            stats.rejected += 1;
            rejections += 1;
            if rejections > settings.max_rejections {
                return Err(IntegrationError::TooManyRejections {
                    t: t.to_f64(),
                    count: rejections,
                    entry: system.entry_name(limiting),
                });
            }
            rejected_last = true;
            h = step.to_f64() / (fac11 / 0.9).min(1.0 / P::FAC_MIN);
            if !h.is_finite() || h < settings.min_step {
                return Err(IntegrationError::StepTooSmall {
                    t: t.to_f64(),
                    step: h,
                    floor: settings.min_step,
                    entry: system.entry_name(limiting),
                });
            }
        }
    }
    Ok(x)
}

/// Hairer's starting step: from the sizes of x, f and an estimate of f'.
/// Returns the step and the evaluations it took.
fn initial_step<T: Real, const N: usize, P: Pair<T, N>>(
    system: &mut impl OdeSystem<T, N>,
    settings: &Adaptive<N>,
    t: T,
    x: &[T; N],
    f: &[T; N],
) -> (f64, u64) {
    let as_f64 = |v: &[T; N]| -> [f64; N] { core::array::from_fn(|i| v[i].to_f64()) };
    let d0 = settings.norm(&as_f64(x), x, x);
    let d1 = settings.norm(&as_f64(f), x, x);
    let h0 = if d0 < 1e-10 || d1 < 1e-10 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    let hh = T::from_f64(h0);
    let x1: [T; N] = core::array::from_fn(|i| x[i] + hh * f[i]);
    let f1 = system.derivative(t + hh, &x1);
    let diff: [f64; N] = core::array::from_fn(|i| (f1[i] - f[i]).to_f64());
    let d2 = settings.norm(&diff, x, x) / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(1.0 / f64::from(P::ORDER + 1))
    };
    ((100.0 * h0).min(h1), 1)
}
