//! The linear models against the nonlinear model: the reduction's maps, the
//! reduced Jacobian against central differences of the nonlinear reduced
//! dynamics, the discrete form against integration with held inputs, and
//! the linear prediction of perturbed nonlinear runs, whose error shrinks
//! as the square of the perturbation.
#![allow(
    clippy::expect_used,
    reason = "a test fails by panicking, with what broke"
)]

use dfacs_analysis::linear::discrete::zoh;
use dfacs_analysis::linear::reduction::reduced_blocks;
use dfacs_analysis::linear::{Affine, Linearization, NR, OperatingPoint, linearize};
use dfacs_core::inputs::ConstantInputs;
use dfacs_core::integrate::{OdeSystem, integrate_rk4};
use dfacs_core::model::Model;
use dfacs_core::params::Params;
use dfacs_core::plant::Plant;
use dfacs_core::state::{NU, NW, NX};
use nalgebra::{DMatrix, DVector, Quaternion};

fn nominal() -> (Params<f64>, Linearization) {
    let p = Params::taiji();
    let lin = linearize(&p, &OperatingPoint::nominal(&p, 0.0)).expect("linearises");
    (p, lin)
}

/// A perturbation of the reduced state with a physical size per block and
/// mixed signs, so that every state and coupling is excited.
fn perturbation() -> DVector<f64> {
    let size = |name: &str| match name {
        "r_s" => 1e3,
        "v_s" => 1e-4,
        "dth_s" => 1e-4,
        "w_s" => 1e-6,
        "r_M1" | "r_M2" => 1e-6,
        "v_M1" | "v_M2" => 1e-8,
        "dth_M1" | "dth_M2" => 1e-4,
        "w_M1" | "w_M2" => 1e-6,
        "zeta1" | "zeta2" => 1e-3,
        _ => 1e-5,
    };
    let mut d = DVector::zeros(NR);
    for block in reduced_blocks() {
        for (k, i) in block.range.clone().enumerate() {
            let sign = [1.0, -0.7, 0.45][k % 3] * if i % 2 == 0 { 1.0 } else { -1.0 };
            d[i] = size(block.name) * sign;
        }
    }
    d
}

/// Small inputs: 10 uN and 1 uN m on the spacecraft, 0.1 nN and 0.1 pN m on
/// the test masses, 1 uN m on the drives; disturbances a tenth of that.
fn inputs() -> ([f64; NU], [f64; NW]) {
    let scale = [1e-5, 1e-6, 1e-10, 1e-13, 1e-10, 1e-13];
    let u: [f64; NU] = core::array::from_fn(|i| {
        let s = scale.get(i / 3).copied().unwrap_or(1e-6);
        s * [1.0, -0.6, 0.3][i % 3]
    });
    let w = u.map(|v| -0.1 * v);
    (u, w)
}

#[test]
fn reduction_maps_are_inverse() {
    let (_, lin) = nominal();
    let r = &lin.reduction;
    let identity = &r.t_pinv * &r.t;
    assert_eq!(identity, DMatrix::identity(NR, NR));
    // At a general unit attitude T+ T = I to rounding.
    let mut x = lin.point.x;
    let q = Quaternion::new(0.3, -0.5, 0.7, 0.1).normalize();
    let q_s = dfacs_core::layout::index::x::Q_S;
    x[q_s..q_s + 4].copy_from_slice(&[q.w, q.i, q.j, q.k]);
    let general = dfacs_analysis::linear::Reduction::at(&x).expect("unit quaternion");
    let e = (&general.t_pinv * &general.t - DMatrix::identity(NR, NR)).amax();
    assert!(e < 4.0 * f64::EPSILON, "{e:e}");
    // The nonlinear maps are exact inverses.
    let d = perturbation() * 100.0;
    let back = r.error_coordinates(&r.embed(&d).expect("angles below 2"));
    let scale = d.amax();
    assert!(
        (back - &d).amax() < 1e-15 * scale.max(1.0),
        "embed/error round trip"
    );
}

/// Time derivative of the error coordinates along the nonlinear model:
/// `d(dth)/dt = 2 vec(q_op* (x) dq/dt)/|q| - dth (q . dq/dt)/|q|^2`.
fn reduced_rhs(lin: &Linearization, p: &Params<f64>, dx_r: &DVector<f64>) -> DVector<f64> {
    let x = lin.reduction.embed(dx_r).expect("small angles");
    let pt = &lin.point;
    let xdot = Model::Generated.rhs(pt.t, &x, &pt.u, &pt.w, p);
    let mut out = DVector::zeros(NR);
    for block in reduced_blocks() {
        if block.is_attitude() {
            let at = block.full.start;
            let quat = |v: &[f64; NX]| Quaternion::new(v[at], v[at + 1], v[at + 2], v[at + 3]);
            let (q, dq, q_op) = (quat(&x), quat(&xdot), quat(&pt.x));
            let n2 = q.norm_squared();
            let lead = q_op.conjugate() * dq * (2.0 / n2.sqrt());
            let err = q_op.conjugate() * q * (2.0 / n2.sqrt());
            let radial = q.dot(&dq) / n2;
            for (k, (l, e)) in [(lead.i, err.i), (lead.j, err.j), (lead.k, err.k)]
                .into_iter()
                .enumerate()
            {
                out[block.range.start + k] = l - e * radial;
            }
        } else {
            for (r, i) in block.range.clone().zip(block.full.clone()) {
                out[r] = xdot[i];
            }
        }
    }
    out
}

/// Central-difference steps per block: small enough that the truncation
/// `h^2 f'''` is negligible, large enough that rounding `eps |f| / h` is
/// too (the spacecraft's position sits at 1.7e9 m, where f's tidal terms
/// cancel 86:1, so it takes kilometre steps).
fn steps() -> DVector<f64> {
    let mut h = DVector::zeros(NR);
    for block in reduced_blocks() {
        let size = match block.name {
            "r_s" => 1e3,
            "v_s" => 1e-6,
            "r_M1" | "r_M2" => 1e-9,
            "v_M1" | "v_M2" => 1e-11,
            "dth_s" | "dth_M1" | "dth_M2" | "zeta1" | "zeta2" => 1e-6,
            _ => 1e-8,
        };
        h.rows_mut(block.range.start, block.range.len()).fill(size);
    }
    h
}

/// `A_r` is the Jacobian of the nonlinear reduced dynamics: central
/// differences of `reduced_rhs` agree with each column to 1e-8 of each
/// row's largest response to the steps.
#[test]
fn reduced_jacobian_matches_central_differences() {
    let (p, lin) = nominal();
    let steps = steps();
    let a = &lin.reduced.a;
    // Row scale: the largest response of each row to the steps.
    let response = DMatrix::from_fn(NR, NR, |i, j| (a[(i, j)] * steps[j]).abs());
    let row_scale: Vec<f64> = (0..NR).map(|i| response.row(i).max()).collect();
    let mut worst = (0.0, 0, 0);
    for j in 0..NR {
        let mut e = DVector::zeros(NR);
        e[j] = steps[j];
        let diff = (reduced_rhs(&lin, &p, &e) - reduced_rhs(&lin, &p, &(-&e))) / 2.0;
        for i in 0..NR {
            if row_scale[i] == 0.0 {
                assert_eq!(diff[i], 0.0, "row {i} col {j}");
                continue;
            }
            let err = (diff[i] - a[(i, j)] * steps[j]).abs() / row_scale[i];
            if err > worst.0 {
                worst = (err, i, j);
            }
        }
    }
    let (err, i, j) = worst;
    assert!(
        err < 1e-8,
        "{err:e} at d({})/d({})",
        lin.reduced.states[i].name,
        lin.reduced.states[j].name
    );
}

/// The affine linear model as an ODE with inputs held over each sample.
struct Held<'a> {
    model: &'a Affine,
    drive: DVector<f64>,
}

impl OdeSystem<f64, NR> for Held<'_> {
    fn derivative(&mut self, _t: f64, x: &[f64; NR]) -> [f64; NR] {
        let dx = &self.model.a * DVector::from_column_slice(x) + &self.drive;
        core::array::from_fn(|i| dx[i])
    }
}

fn drive(model: &Affine, du: &[f64; NU], dw: &[f64; NW], affine: bool) -> DVector<f64> {
    let c = if affine {
        model.c.clone()
    } else {
        DVector::zeros(NR)
    };
    &model.b * DVector::from_column_slice(du) + &model.e * DVector::from_column_slice(dw) + c
}

/// The zero-order-hold model steps exactly as the continuous one integrated
/// with the inputs held: over 50 samples with inputs changing at each,
/// RK4 at Ts/100 (local error (h |lambda|)^5 ~ 1e-22) agrees to 1e-11 of
/// each state's excursion.
#[test]
fn discrete_form_is_the_continuous_one_with_held_inputs() {
    let (_, lin) = nominal();
    let model = &lin.reduced;
    let ts = 0.1;
    let d = zoh(model, ts).expect("discretises");
    let (u, w) = inputs();
    let mut xk = perturbation();
    let mut xc = perturbation();
    let mut worst = 0.0_f64;
    for k in 0..50 {
        let s = [1.0, -2.0, 0.5, 3.0][k % 4];
        let (du, dw) = (u.map(|v| v * s), w.map(|v| -v * s));
        let next = &d.a * &xk
            + &d.b * DVector::from_column_slice(&du)
            + &d.e * DVector::from_column_slice(&dw)
            + &d.c;
        let mut held = Held {
            model,
            drive: drive(model, &du, &dw, true),
        };
        let start: [f64; NR] = core::array::from_fn(|i| xc[i]);
        let t = k as f64 * ts;
        let (end, _) =
            integrate_rk4(&mut held, t, start, t + ts, ts / 100.0, |_, _| {}).expect("integrates");
        xc = DVector::from_column_slice(&end);
        xk = next;
        for i in 0..NR {
            let scale = xc[i].abs().max(perturbation()[i].abs());
            worst = worst.max((xk[i] - xc[i]).abs() / scale);
        }
    }
    assert!(worst < 1e-11, "{worst:e}");
}

/// Perturbed nonlinear runs minus the unperturbed one against the linear
/// prediction, over 500 s with RK4 at 1 s (the same steps for both, so the
/// integration error cancels to first order). The error, per state relative
/// to its excursion, shrinks as eps^2; the frozen-time model's own error
/// (the frame turns by n t = 1e-4 rad) is linear in eps but far smaller.
#[test]
fn linear_prediction_error_shrinks_quadratically() {
    let (p, lin) = nominal();
    let model = &lin.reduced;
    let (u, w) = inputs();
    let (span, h) = (500.0, 1.0);
    let run_nonlinear = |eps: f64| {
        let x0 = lin.reduction.embed(&(perturbation() * eps)).expect("small");
        let mut plant = Plant::new(
            &p,
            ConstantInputs {
                u: u.map(|v| v * eps),
                w: w.map(|v| v * eps),
            },
        );
        let mut out = Vec::new();
        integrate_rk4(&mut plant, 0.0, x0, span, h, |_, x| {
            out.push(lin.reduction.error_coordinates(x));
        })
        .expect("integrates");
        out
    };
    let run_linear = |eps: f64| {
        let mut held = Held {
            model,
            drive: drive(model, &u.map(|v| v * eps), &w.map(|v| v * eps), false),
        };
        let d = perturbation() * eps;
        let start: [f64; NR] = core::array::from_fn(|i| d[i]);
        let mut out = Vec::new();
        integrate_rk4(&mut held, 0.0, start, span, h, |_, x| {
            out.push(DVector::from_column_slice(x));
        })
        .expect("integrates");
        out
    };
    let reference = run_nonlinear(0.0);
    let full_linear = run_linear(1.0);
    let excursion: Vec<f64> = (0..NR)
        .map(|i| full_linear.iter().map(|x| x[i].abs()).fold(0.0, f64::max))
        .collect();
    let error = |eps: f64| {
        let (nl, li) = (run_nonlinear(eps), run_linear(eps));
        let mut worst = (0.0_f64, 0);
        for ((x, r), l) in nl.iter().zip(&reference).zip(&li) {
            for i in 0..NR {
                let e = (x[i] - r[i] - l[i]).abs() / excursion[i];
                if e > worst.0 {
                    worst = (e, i);
                }
            }
        }
        worst
    };
    let errors: Vec<(f64, usize)> = [1.0, 0.5, 0.25].iter().map(|&e| error(e)).collect();
    println!("errors (relative to the eps = 1 excursion): {errors:?}");
    for pair in errors.windows(2) {
        let order = (pair[0].0 / pair[1].0).log2();
        assert!(
            (1.8..2.2).contains(&order),
            "order {order} from {pair:?} (worst state {})",
            model.states[pair[0].1].name
        );
    }
}

/// From the operating point itself the affine term predicts the drift
/// that c drives (the formation is not a two-body solution): the nonlinear
/// run from x0 follows `integral of e^(A s) c` to the frozen-time error.
#[test]
fn affine_term_predicts_the_drift_from_the_operating_point() {
    let (p, lin) = nominal();
    let model = &lin.reduced;
    let (span, h) = (2000.0, 1.0);
    let mut plant = Plant::new(
        &p,
        ConstantInputs {
            u: [0.0; NU],
            w: [0.0; NW],
        },
    );
    let mut nonlinear = Vec::new();
    integrate_rk4(&mut plant, 0.0, lin.point.x, span, h, |_, x| {
        nonlinear.push(lin.reduction.error_coordinates(x));
    })
    .expect("integrates");
    let mut held = Held {
        model,
        drive: model.c.clone(),
    };
    let mut linear = Vec::new();
    integrate_rk4(&mut held, 0.0, [0.0; NR], span, h, |_, x| {
        linear.push(DVector::from_column_slice(x));
    })
    .expect("integrates");
    // Per block, relative to the block's largest drift: a component that
    // the drift reaches only through the frame's turning (of relative size
    // n t) is not something a frozen-time model can be asked to get right.
    let mut worst = (0.0_f64, "");
    for block in reduced_blocks() {
        let drift = nonlinear
            .iter()
            .flat_map(|x| {
                x.rows(block.range.start, block.range.len())
                    .iter()
                    .map(|v| v.abs())
                    .collect::<Vec<_>>()
            })
            .fold(0.0, f64::max);
        if drift == 0.0 {
            continue;
        }
        for (x, l) in nonlinear.iter().zip(&linear) {
            for i in block.range.clone() {
                let e = (x[i] - l[i]).abs() / drift;
                if e > worst.0 {
                    worst = (e, block.name);
                }
            }
        }
    }
    println!("worst drift error, relative to the block's drift: {worst:?}");
    let frozen = dfacs_core::frames::mean_motion::<f64>(&p) * span;
    assert!(worst.0 < frozen, "{worst:?} vs n t = {frozen:e}");
}
