//! Classic fourth-order Runge-Kutta with a fixed step.

use super::{IntegrationError, OdeSystem, Stats, check_finite, combine, is_after};
use crate::real::Real;

/// Integrates from `t0` to `t_end` with steps of `h`; the last step is
/// shorter where needed to end exactly on `t_end`. Step k starts at
/// `t0 + k h` (no accumulated rounding of t). `observe` sees the initial
/// state and every accepted state.
pub fn integrate_rk4<T: Real, const N: usize>(
    system: &mut impl OdeSystem<T, N>,
    t0: T,
    x0: [T; N],
    t_end: T,
    h: T,
    mut observe: impl FnMut(T, &[T; N]),
) -> Result<([T; N], Stats), IntegrationError> {
    if !is_after(h, T::zero()) || !is_after(t_end, t0) {
        return Err(IntegrationError::InvalidSettings(format!(
            "RK4 needs a positive step and t_end > t0 (step {:e} s, span {:e}..{:e} s)",
            h.to_f64(),
            t0.to_f64(),
            t_end.to_f64()
        )));
    }
    let half = T::ratio(1, 2);
    let sixth = T::ratio(1, 6);
    let two = T::from_f64(2.0);
    let mut stats = Stats::default();
    let mut x = x0;
    let mut t = t0;
    check_finite(system, t, &x)?;
    observe(t, &x);
    let mut k: u64 = 0;
    while t < t_end {
        k += 1;
        // u64 -> f64 is exact below 2^53 steps.
        #[allow(clippy::cast_precision_loss)]
        let next = t0 + T::from_f64(k as f64) * h;
        let t_next = if next < t_end { next } else { t_end };
        let dt = t_next - t;
        let k1 = system.derivative(t, &x);
        let k2 = system.derivative(
            t + half * dt,
            &combine(&x, half * dt, [(T::from_f64(1.0), &k1)]),
        );
        let k3 = system.derivative(
            t + half * dt,
            &combine(&x, half * dt, [(T::from_f64(1.0), &k2)]),
        );
        let k4 = system.derivative(t_next, &combine(&x, dt, [(T::from_f64(1.0), &k3)]));
        stats.rhs_evaluations += 4;
        x = combine(
            &x,
            dt * sixth,
            [
                (T::from_f64(1.0), &k1),
                (two, &k2),
                (two, &k3),
                (T::from_f64(1.0), &k4),
            ],
        );
        system.project(&mut x);
        t = t_next;
        check_finite(system, t, &x)?;
        stats.accepted += 1;
        observe(t, &x);
    }
    Ok((x, stats))
}
