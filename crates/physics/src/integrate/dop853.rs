//! Dormand-Prince 8(5,3) (Hairer, Norsett & Wanner, Solving ODEs I, II.10;
//! the coefficients of their DOP853). Without dense output: steps land on
//! the output times.

use super::pair::{Adaptive, Attempt, Pair};
use super::{OdeSystem, combine};
use crate::scalar::Real;

const STAGES: usize = 12;

/// Nodes c_2..c_12 (c_1 = 0).
const C: [&str; STAGES - 1] = [
    "0.526001519587677318785587544488e-01",
    "0.789002279381515978178381316732e-01",
    "0.118350341907227396726757197510",
    "0.281649658092772603273242802490",
    "0.333333333333333333333333333333",
    "0.25",
    "0.307692307692307692307692307692",
    "0.651282051282051282051282051282",
    "0.6",
    "0.857142857142857142857142857142",
    "1.0",
];

/// The non-zero a_ij of stages 2..12 as (i, j, value), 0-based.
const A: [(usize, usize, &str); 50] = [
    (1, 0, "5.26001519587677318785587544488e-2"),
    (2, 0, "1.97250569845378994544595329183e-2"),
    (2, 1, "5.91751709536136983633785987549e-2"),
    (3, 0, "2.95875854768068491816892993775e-2"),
    (3, 2, "8.87627564304205475450678981324e-2"),
    (4, 0, "2.41365134159266685502369798665e-1"),
    (4, 2, "-8.84549479328286085344864962717e-1"),
    (4, 3, "9.24834003261792003115737966543e-1"),
    (5, 0, "3.7037037037037037037037037037e-2"),
    (5, 3, "1.70828608729473871279604482173e-1"),
    (5, 4, "1.25467687566822425016691814123e-1"),
    (6, 0, "3.7109375e-2"),
    (6, 3, "1.70252211019544039314978060272e-1"),
    (6, 4, "6.02165389804559606850219397283e-2"),
    (6, 5, "-1.7578125e-2"),
    (7, 0, "3.70920001185047927108779319836e-2"),
    (7, 3, "1.70383925712239993810214054705e-1"),
    (7, 4, "1.07262030446373284651809199168e-1"),
    (7, 5, "-1.53194377486244017527936158236e-2"),
    (7, 6, "8.27378916381402288758473766002e-3"),
    (8, 0, "6.24110958716075717114429577812e-1"),
    (8, 3, "-3.36089262944694129406857109825"),
    (8, 4, "-8.68219346841726006818189891453e-1"),
    (8, 5, "2.75920996994467083049415600797e1"),
    (8, 6, "2.01540675504778934086186788979e1"),
    (8, 7, "-4.34898841810699588477366255144e1"),
    (9, 0, "4.77662536438264365890433908527e-1"),
    (9, 3, "-2.48811461997166764192642586468"),
    (9, 4, "-5.90290826836842996371446475743e-1"),
    (9, 5, "2.12300514481811942347288949897e1"),
    (9, 6, "1.52792336328824235832596922938e1"),
    (9, 7, "-3.32882109689848629194453265587e1"),
    (9, 8, "-2.03312017085086261358222928593e-2"),
    (10, 0, "-9.3714243008598732571704021658e-1"),
    (10, 3, "5.18637242884406370830023853209"),
    (10, 4, "1.09143734899672957818500254654"),
    (10, 5, "-8.14978701074692612513997267357"),
    (10, 6, "-1.85200656599969598641566180701e1"),
    (10, 7, "2.27394870993505042818970056734e1"),
    (10, 8, "2.49360555267965238987089396762"),
    (10, 9, "-3.0467644718982195003823669022"),
    (11, 0, "2.27331014751653820792359768449"),
    (11, 3, "-1.05344954667372501984066689879e1"),
    (11, 4, "-2.00087205822486249909675718444"),
    (11, 5, "-1.79589318631187989172765950534e1"),
    (11, 6, "2.79488845294199600508499808837e1"),
    (11, 7, "-2.85899827713502369474065508674"),
    (11, 8, "-8.87285693353062954433549289258"),
    (11, 9, "1.23605671757943030647266201528e1"),
    (11, 10, "6.43392746015763530355970484046e-1"),
];

/// The 8th-order weights b_1..b_12.
const B: [&str; STAGES] = [
    "5.42937341165687622380535766363e-2",
    "0",
    "0",
    "0",
    "0",
    "4.45031289275240888144113950566",
    "1.89151789931450038304281599044",
    "-5.8012039600105847814672114227",
    "3.1116436695781989440891606237e-1",
    "-1.52160949662516078556178806805e-1",
    "2.01365400804030348374776537501e-1",
    "4.47106157277725905176885569043e-2",
];

/// The 3rd-order weights that differ from B: (stage, bhh).
const BHH: [(usize, &str); 3] = [
    (0, "0.244094488188976377952755905512"),
    (8, "0.733846688281611857341361741547"),
    (11, "0.220588235294117647058823529412e-1"),
];

/// The 5th-order error weights.
const E5: [&str; STAGES] = [
    "0.1312004499419488073250102996e-1",
    "0",
    "0",
    "0",
    "0",
    "-0.1225156446376204440720569753e1",
    "-0.4957589496572501915214079952",
    "0.1664377182454986536961530415e1",
    "-0.3503288487499736816886487290",
    "0.3341791187130174790297318841",
    "0.8192320648511571246570742613e-1",
    "-0.2235530786388629525884427845e-1",
];

/// A coefficient in the working type. The literals above all parse (a unit
/// test checks it); NaN would surface as a non-finite-state error.
fn dec<T: Real>(s: &str) -> T {
    T::from_decimal(s).unwrap_or(T::from_f64(f64::NAN))
}

pub(super) struct Dop853<T> {
    c: [T; STAGES - 1],
    a: [(usize, usize, T); A.len()],
    b: [T; STAGES],
    e3: [T; STAGES],
    e5: [T; STAGES],
}

impl<T: Real> Dop853<T> {
    pub(super) fn new() -> Self {
        let b: [T; STAGES] = B.map(dec);
        let mut e3 = b;
        for (i, bhh) in BHH {
            e3[i] = b[i] - dec(bhh);
        }
        Dop853 {
            c: C.map(dec),
            a: A.map(|(i, j, s)| (i, j, dec(s))),
            b,
            e3,
            e5: E5.map(dec),
        }
    }
}

impl<T: Real, const N: usize> Pair<T, N> for Dop853<T> {
    const EVALUATIONS: u64 = 12;
    const ORDER: i32 = 7;
    const BETA: f64 = 0.0;
    const BETA_WEIGHT: f64 = 0.2;
    const FAC_MIN: f64 = 0.333;
    const FAC_MAX: f64 = 6.0;
    const DENSE: bool = false;

    fn attempt(
        &mut self,
        system: &mut impl OdeSystem<T, N>,
        settings: &Adaptive<N>,
        t: T,
        x: &[T; N],
        k1: &[T; N],
        h: T,
    ) -> Attempt<T, N> {
        let mut k = [[T::zero(); N]; STAGES];
        k[0] = *k1;
        for stage in 1..STAGES {
            let terms = self
                .a
                .iter()
                .filter(|(i, _, _)| *i == stage)
                .map(|&(_, j, a)| (a, &k[j]));
            let x_stage = combine(x, h, terms);
            k[stage] = system.derivative(t + self.c[stage - 1] * h, &x_stage);
        }
        let weighted = |w: &[T; STAGES]| -> [T; N] {
            combine(&[T::zero(); N], h, w.iter().zip(&k).map(|(w, k)| (*w, k)))
        };
        let increment = weighted(&self.b);
        let x_new: [T; N] = core::array::from_fn(|i| x[i] + increment[i]);
        let err5 = weighted(&self.e5);
        let err3 = weighted(&self.e3);
        let f_new = system.derivative(t + h, &x_new);

        // Hairer's blend of the 5th- and 3rd-order estimates.
        let scaled = |e: &[T; N]| -> f64 {
            (0..N)
                .map(|i| {
                    let sk = settings.atol[i]
                        + settings.rtol * x[i].to_f64().abs().max(x_new[i].to_f64().abs());
                    (e[i].to_f64() / sk).powi(2)
                })
                .sum()
        };
        let (e5, e3) = (scaled(&err5), scaled(&err3));
        let error = if e5 == 0.0 && e3 == 0.0 {
            0.0
        } else {
            e5 / ((e5 + 0.01 * e3) * N as f64).sqrt()
        };
        let err5_f64: [f64; N] = core::array::from_fn(|i| err5[i].to_f64());
        Attempt {
            worst: settings.worst(&err5_f64, x, &x_new),
            x_new,
            f_new,
            error,
        }
    }

    fn interpolate(&self, _theta: T) -> [T; N] {
        // Never called: DENSE is false, so steps land on output times.
        [T::from_f64(f64::NAN); N]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coefficients_parse_and_are_consistent() {
        let m = Dop853::<f64>::new();
        assert!(
            m.c.iter()
                .chain(&m.b)
                .chain(&m.e3)
                .chain(&m.e5)
                .all(|v| v.is_finite())
        );
        // Consistency: the weights sum to one, each row of A to its node.
        assert!((m.b.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        for stage in 1..STAGES {
            let row: f64 =
                m.a.iter()
                    .filter(|(i, _, _)| *i == stage)
                    .map(|(_, _, a)| a)
                    .sum();
            assert!((row - m.c[stage - 1]).abs() < 1e-14, "row {stage}");
        }
    }
}
