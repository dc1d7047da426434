//! Dormand-Prince 5(4) (Dormand & Prince 1980) with Hairer's 4th-order
//! continuous extension (DOPRI5's CONTD5).

use super::pair::{Adaptive, Attempt, Pair};
use super::{OdeSystem, combine};
use crate::scalar::Real;

/// The pair's coefficients in the working type, and the last step's dense output.
pub(super) struct Dopri5<T, const N: usize> {
    c: [T; 5],
    a: [[T; 6]; 6],
    /// Error weights e_i = b_i - b*_i of stages 1, 3, 4, 5, 6, 7.
    e: [T; 6],
    /// Dense output weights of stages 1, 3, 4, 5, 6, 7.
    d: [T; 6],
    /// Coefficients of the last accepted step's interpolant.
    rcont: [[T; N]; 5],
}

impl<T: Real, const N: usize> Dopri5<T, N> {
    pub(super) fn new() -> Self {
        let r = T::ratio;
        let z = T::zero();
        Dopri5 {
            c: [r(1, 5), r(3, 10), r(4, 5), r(8, 9), r(1, 1)],
            a: [
                [r(1, 5), z, z, z, z, z],
                [r(3, 40), r(9, 40), z, z, z, z],
                [r(44, 45), r(-56, 15), r(32, 9), z, z, z],
                [
                    r(19372, 6561),
                    r(-25360, 2187),
                    r(64448, 6561),
                    r(-212, 729),
                    z,
                    z,
                ],
                [
                    r(9017, 3168),
                    r(-355, 33),
                    r(46732, 5247),
                    r(49, 176),
                    r(-5103, 18656),
                    z,
                ],
                [
                    r(35, 384),
                    z,
                    r(500, 1113),
                    r(125, 192),
                    r(-2187, 6784),
                    r(11, 84),
                ],
            ],
            e: [
                r(71, 57600),
                r(-71, 16695),
                r(71, 1920),
                r(-17253, 339200),
                r(22, 525),
                r(-1, 40),
            ],
            d: [
                r(-12715105075, 11282082432),
                r(87487479700, 32700410799),
                r(-10690763975, 1880347072),
                r(701980252875, 199316789632),
                r(-1453857185, 822651844),
                r(69997945, 29380423),
            ],
            rcont: [[z; N]; 5],
        }
    }
}

impl<T: Real, const N: usize> Pair<T, N> for Dopri5<T, N> {
    const EVALUATIONS: u64 = 6;
    const ORDER: i32 = 4;
    const BETA: f64 = 0.04;
    const BETA_WEIGHT: f64 = 0.75;
    const FAC_MIN: f64 = 0.2;
    const FAC_MAX: f64 = 10.0;
    const DENSE: bool = true;

    fn attempt(
        &mut self,
        system: &mut impl OdeSystem<T, N>,
        settings: &Adaptive<N>,
        t: T,
        x: &[T; N],
        k1: &[T; N],
        h: T,
    ) -> Attempt<T, N> {
        let (a, c) = (&self.a, &self.c);
        let k2 = system.derivative(t + c[0] * h, &combine(x, h, [(a[0][0], k1)]));
        let k3 = system.derivative(
            t + c[1] * h,
            &combine(x, h, [(a[1][0], k1), (a[1][1], &k2)]),
        );
        let k4 = system.derivative(
            t + c[2] * h,
            &combine(x, h, [(a[2][0], k1), (a[2][1], &k2), (a[2][2], &k3)]),
        );
        let k5 = system.derivative(
            t + c[3] * h,
            &combine(
                x,
                h,
                [
                    (a[3][0], k1),
                    (a[3][1], &k2),
                    (a[3][2], &k3),
                    (a[3][3], &k4),
                ],
            ),
        );
        let k6 = system.derivative(
            t + h,
            &combine(
                x,
                h,
                [
                    (a[4][0], k1),
                    (a[4][1], &k2),
                    (a[4][2], &k3),
                    (a[4][3], &k4),
                    (a[4][4], &k5),
                ],
            ),
        );
        let b = &a[5];
        let x_new = combine(
            x,
            h,
            [
                (b[0], k1),
                (b[2], &k3),
                (b[3], &k4),
                (b[4], &k5),
                (b[5], &k6),
            ],
        );
        let k7 = system.derivative(t + h, &x_new);

        let e = &self.e;
        let zero = [T::zero(); N];
        let err = combine(
            &zero,
            h,
            [
                (e[0], k1),
                (e[1], &k3),
                (e[2], &k4),
                (e[3], &k5),
                (e[4], &k6),
                (e[5], &k7),
            ],
        );
        let err_f64: [f64; N] = core::array::from_fn(|i| err[i].to_f64());
        let error = settings.norm(&err_f64, x, &x_new);
        let worst = settings.worst(&err_f64, x, &x_new);

        let d = &self.d;
        let dense = combine(
            &zero,
            h,
            [
                (d[0], k1),
                (d[1], &k3),
                (d[2], &k4),
                (d[3], &k5),
                (d[4], &k6),
                (d[5], &k7),
            ],
        );
        let ydiff: [T; N] = core::array::from_fn(|i| x_new[i] - x[i]);
        let bspl: [T; N] = core::array::from_fn(|i| h * k1[i] - ydiff[i]);
        self.rcont = [
            *x,
            ydiff,
            bspl,
            core::array::from_fn(|i| ydiff[i] - h * k7[i] - bspl[i]),
            dense,
        ];
        Attempt {
            x_new,
            f_new: k7,
            error,
            worst,
        }
    }

    fn interpolate(&self, theta: T) -> [T; N] {
        let theta1 = T::from_f64(1.0) - theta;
        let r = &self.rcont;
        core::array::from_fn(|i| {
            r[0][i] + theta * (r[1][i] + theta1 * (r[2][i] + theta * (r[3][i] + theta1 * r[4][i])))
        })
    }
}
