//! The closed-loop DFACS of `scenarios/taiji-closed-loop.toml`: the LQG
//! design on the linear model (Riccati solutions against SciPy, closed-loop
//! poles, margins, loop shapes), and the linear and nonlinear closed loops'
//! responses to a small step. The nonlinear day it flies, judged, is the
//! run library's (`crates/run/tests/day.rs`).

#![allow(
    clippy::expect_used,
    clippy::unwrap_used,
    clippy::panic,
    reason = "a test fails loudly on a broken fixture or a failed design"
)]

use dfacs_test_support::default_atols;

use dfacs_analysis::control::design::Structure;
use dfacs_analysis::control::design::{Design, LqgSpec, design};
use dfacs_analysis::control::flight::Flight;
use dfacs_analysis::control::loop_shapes::{OpenLoop, frequencies, loop_shapes};
use dfacs_analysis::control::margins::loop_margins;
use dfacs_analysis::control::riccati::solve_dare;
use dfacs_analysis::control::sensors::Sensors;
use dfacs_analysis::linear::discrete::zoh;
use dfacs_analysis::linear::{OperatingPoint, linearize};
use dfacs_core::blocks;
use dfacs_core::inputs::{ConstantDisturbance, Disturbances, ZeroOrderHold};
use dfacs_core::integrate::{Adaptive, Method};
use dfacs_core::params::Params;
use dfacs_core::simulate::{ControlInput, Integrator, Simulation, simulate};
use dfacs_core::state::{Disturbance, NW, NX};
use dfacs_run::{Format, Resolution, Source};
use dfacs_scenario::Scenario;
use nalgebra::{Complex, DMatrix, DVector};

const SCENARIO: &str = include_str!("../../../scenarios/taiji-closed-loop.toml");

fn scenario() -> Scenario {
    Resolution::of(&Source::Text {
        text: SCENARIO,
        format: Format::Toml,
        origin: "taiji-closed-loop.toml",
        folder: std::path::Path::new(""),
    })
    .expect("the shipped scenario resolves")
    .scenario
}

fn spec() -> LqgSpec {
    let c = scenario()
        .controller
        .expect("the scenario flies the LQG controller");
    LqgSpec {
        sample_period: c.sample_period.expect("a period"),
        bandwidth: c.bandwidth.expect("bandwidths"),
        estimator_ratio: c.estimator_ratio.expect("a ratio"),
        limits: c.limits.expect("limits"),
    }
}

/// The shipped design's loops on exact measurements without delay.
fn shipped_design() -> Design {
    let p = Params::taiji();
    design(&p, &spec(), &Sensors::exact(&Structure::of(&p)), 0)
        .expect("the shipped design succeeds")
}

/// The design flown on exact measurements, saturating at its limits.
fn flight(d: &Design) -> Flight {
    let limits = d
        .structure
        .inputs
        .iter()
        .map(|i| d.spec.limit(i.actuator))
        .collect();
    Flight::new(
        d.controller.clone(),
        &Sensors::exact(&d.structure),
        d.reduction.clone(),
        limits,
        0,
    )
    .expect("flies")
}

fn to_json(m: &DMatrix<f64>) -> serde_json::Value {
    m.row_iter()
        .map(|r| r.iter().copied().collect::<Vec<f64>>())
        .collect::<Vec<_>>()
        .into()
}

/// scipy.linalg.solve_discrete_are on the design model's A with column-
/// normalised B, `Q = C'C + 1e-6 I`, `R = I`: a 34-state problem with the
/// model's unstable stiffness modes and near-unit-circle poles.
#[test]
fn the_riccati_solution_matches_scipy() {
    let d = shipped_design();
    let a = d.model.a.clone();
    let mut b = d.model.b.clone();
    for mut col in b.column_iter_mut() {
        let norm = col.norm();
        col /= norm;
    }
    let nd = d.structure.states.len();
    let q = d.model.measure.transpose() * &d.model.measure + DMatrix::identity(nd, nd) * 1e-6;
    let r = DMatrix::identity(b.ncols(), b.ncols());
    let x = solve_dare(&a, &b, &q, &r).expect("solves");
    let request =
        serde_json::json!({"a": to_json(&a), "b": to_json(&b), "q": to_json(&q), "r": to_json(&r)});
    let script = r#"
import json, sys
import numpy as np
from scipy.linalg import solve_discrete_are
m = json.load(sys.stdin)
x = solve_discrete_are(*(np.array(m[k]) for k in "abqr"))
print(json.dumps(x.tolist()))
"#;
    let out = dfacs_test_support::python(script, &request.to_string());
    let rows: Vec<Vec<f64>> = serde_json::from_slice(&out).expect("JSON from python");
    let scipy = DMatrix::from_row_iterator(nd, nd, rows.into_iter().flatten());
    let difference = (&x - &scipy).norm() / scipy.norm();
    println!("|X - X_scipy| / |X_scipy| = {difference:e}");
    // SciPy's QZ method and the doubling agree to the solution's own
    // conditioning; 1e-8 is far above rounding and far below any error.
    assert!(difference < 1e-8, "{difference:e}");
}

fn sorted(mut v: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
    v.sort_by(|x, y| x.norm().total_cmp(&y.norm()).then(x.im.total_cmp(&y.im)));
    v
}

/// Eigenvalues by nalgebra's Schur form: a route independent of the faer
/// decomposition the design used.
fn eigenvalues(m: &DMatrix<f64>) -> Vec<Complex<f64>> {
    sorted(m.clone().complex_eigenvalues().iter().copied().collect())
}

/// Separation: the poles of plant and LQG controller together are those
/// of the regulator, `A - B K`, and of the estimator error,
/// `A - A L C`. (Their stability needs no assert here: `design` refuses a
/// loop with a pole on or outside the unit circle.)
#[test]
fn the_closed_loop_poles_are_the_regulator_and_estimator_poles() {
    let d = shipped_design();
    let (a, b, c) = (&d.model.a, &d.model.b, &d.model.measure);
    let regulator = eigenvalues(&(a - b * &d.gain));
    let estimator = eigenvalues(&(a - a * &d.estimator * c));
    let expected = sorted([regulator, estimator].concat());
    assert_eq!(d.closed_loop.len(), 2 * d.structure.states.len());
    for (got, want) in d.closed_loop.iter().zip(&expected) {
        assert!((got - want).norm() < 1e-9, "{got} vs {want}");
    }
}

/// Every loop, broken at the plant input with the others closed, keeps
/// the classical 30 deg of phase and 6 dB of gain, and crosses over near
/// the bandwidth it was weighted for.
#[test]
fn every_loop_has_margins_and_crosses_over_near_its_bandwidth() {
    let d = shipped_design();
    let b = &d.spec.bandwidth;
    for m in loop_margins(&d.model, &d.controller).expect("margins") {
        println!("{m:?}");
        let pm = m.phase_margin_deg.expect("a gain crossover");
        let gm = m
            .gain_margin_up_db
            .expect("a phase crossover below Nyquist");
        assert!(pm >= 30.0 && gm >= 6.0, "{m:?}");
        let w = match m
            .input
            .rsplit_once('_')
            .map_or(m.input.as_str(), |(b, _)| b)
        {
            "F_T" => b.drag_free,
            "M_T" => b.spacecraft_attitude,
            "F_E2" => b.suspension,
            "M_E1" | "M_E2" => b.tm_attitude,
            _ => b.oa,
        };
        let wc = m.crossover.expect("a gain crossover");
        assert!((0.5 * w..=2.0 * w).contains(&wc), "{m:?} for {w} rad/s");
    }
}

/// Each loop's shapes at the plant input, computed three ways, agree:
/// `S + T = 1` and `S (1 + L) = 1` wherever they are finite.
#[test]
fn the_loop_shapes_are_one_loop() {
    let d = shipped_design();
    let open_loop = OpenLoop::new(&d.model, &d.controller).expect("a loop");
    let omega = frequencies(&d.model, &d.controller).expect("frequencies");
    let never = std::sync::atomic::AtomicBool::new(false);
    let shapes = loop_shapes(&open_loop, &d.controller.outputs, &omega, &never).expect("shapes");
    let mut finite = 0;
    for j in 0..shapes.inputs.len() {
        for ((l, s), t) in shapes.l[j].iter().zip(&shapes.s[j]).zip(&shapes.t[j]) {
            if l.re.is_nan() {
                continue;
            }
            finite += 1;
            let one = Complex::new(1.0, 0.0);
            assert!(
                (s + t - one).norm() < 1e-9,
                "{}: S {s} T {t}",
                shapes.inputs[j]
            );
            assert!(
                (s * (one + l) - one).norm() < 1e-8,
                "{}: S {s} L {l}",
                shapes.inputs[j]
            );
        }
    }
    assert_eq!(finite, shapes.inputs.len() * shapes.omega.len());
}

/// One closed-loop run of `span` seconds from the nominal state with a
/// constant `w`, the state at every control sample.
fn nonlinear_response(d: &Design, w: [f64; NW], span: f64) -> Vec<[f64; NX]> {
    let params = Params::taiji();
    let period = d.spec.sample_period;
    // Tolerances far below the response (tens of nanometres): atol a
    // thousandth of the scenario default.
    let atol = default_atols().map(|a| a * 1e-3);
    let disturbances = Disturbances(vec![Box::new(ConstantDisturbance(w))]);
    let outcome = simulate(
        Simulation {
            params: &params,
            x0: d.x_op,
            span,
            output_interval: period,
            integrator: Integrator::Adaptive {
                method: Method::DormandPrince5,
                settings: Box::new(Adaptive::new(1e-12, atol)),
            },
            control: ControlInput::Sampled(ZeroOrderHold::new(Box::new(flight(d)), period)),
            disturbances: &disturbances,
            noise: None,
            on_sample: None,
            record_inputs: false,
        },
        &mut |_| {},
    );
    assert!(outcome.error.is_none(), "{:?}", outcome.error);
    outcome.history.x
}

/// The linear closed loop's response to a constant force `step` [N] on
/// the spacecraft along SRF x: the design model with the force's E
/// column, the same hold, and the controller's recursion written out here.
fn linear_response(d: &Design, step: f64, samples: usize) -> Vec<DVector<f64>> {
    let params = Params::taiji();
    let lin = linearize(&params, &OperatingPoint::nominal(&params, 0.0)).expect("linearises");
    let rows = &d.structure.states;
    let f_ds = blocks::find(&blocks::W, "F_DS")
        .expect("the spacecraft force")
        .start;
    let mut model = lin.reduced.clone();
    model.a = model.a.select_rows(rows).select_columns(rows);
    model.b = model.b.select_rows(rows);
    model.e = model.e.select_rows(rows).columns(f_ds, 1).into_owned();
    model.c = model.c.select_rows(rows);
    model.states = rows.iter().map(|&r| model.states[r].clone()).collect();
    let discrete = zoh(&model, d.spec.sample_period).expect("discretises");
    assert_eq!(discrete.a, d.model.a, "the design's own discrete A");
    let (a, b, c) = (&d.model.a, &d.model.b, &d.model.measure);
    let mut dx = DVector::zeros(rows.len());
    let mut predicted = DVector::zeros(rows.len());
    let mut response = Vec::with_capacity(samples);
    for _ in 0..samples {
        response.push(dx.clone());
        let filtered = &predicted + &d.estimator * (c * &dx - c * &predicted);
        let du = -(&d.gain * &filtered);
        dx = a * &dx + b * &du + &discrete.e * step;
        predicted = a * filtered + b * du;
    }
    response
}

/// Per block that a step moves: the largest |linear| response and the
/// largest |nonlinear - linear| difference, nonlinear being the run with
/// the step minus the run without (which removes the operating point's
/// own drift).
fn step_differences(d: &Design, step: f64, span: f64) -> Vec<(&'static str, f64, f64)> {
    let mut w = Disturbance::from_flat(&[0.0; NW]);
    w.f_ds[0] = step;
    let with_step = nonlinear_response(d, w.to_flat(), span);
    let without = nonlinear_response(d, [0.0; NW], span);
    let linear = linear_response(d, step, with_step.len());
    let design_rows = |x: &[f64; NX]| {
        d.reduction
            .error_coordinates(x)
            .select_rows(&d.structure.states)
    };
    // The design-state rows of a block of x.
    let range = |name: &str| {
        let block = blocks::find(&blocks::X, name).expect("a block of x");
        let reduced = dfacs_analysis::linear::reduction::reduced_block(block).expect("reduced");
        let first = d
            .structure
            .states
            .iter()
            .position(|&r| r == reduced.range.start)
            .expect("a design state");
        first..first + reduced.range.len()
    };
    ["r_M1", "v_M1", "r_M2", "v_M2"]
        .into_iter()
        .map(|name| (name, range(name)))
        .map(|(name, range)| {
            let (mut peak, mut worst) = (0.0f64, 0.0f64);
            for ((xs, x0), l) in with_step.iter().zip(&without).zip(&linear) {
                let response = design_rows(xs) - design_rows(x0);
                for i in range.clone() {
                    peak = peak.max(l[i].abs());
                    worst = worst.max((response[i] - l[i]).abs());
                }
            }
            println!("{step:e} N, {name}: peak {peak:.3e}, largest difference {worst:.3e} ({:.2e} of the peak)", worst / peak);
            (name, peak, worst)
        })
        .collect()
}

/// A 20 uN step of force on the spacecraft along SRF x (a fifth of the
/// thrust authority, so nothing saturates), sample by sample over 300 s.
/// What is left between the two closed loops is second order: relative to
/// the peak it is about the offsets over the 0.1 m lever arms (3e-6 for
/// TM_2's 0.34 um) or rounding, and it halves with the step where it is
/// above rounding.
#[test]
fn linear_and_nonlinear_closed_loops_answer_a_small_step_alike() {
    let d = shipped_design();
    let span = 300.0;
    let full = step_differences(&d, 2e-5, span);
    let half = step_differences(&d, 1e-5, span);
    for ((name, peak, worst), (_, half_peak, half_worst)) in full.iter().zip(&half) {
        assert!(
            *peak > 0.0 && *worst < 1e-6 * peak,
            "{name}: {worst:e} of {peak:e}"
        );
        assert!(
            (half_peak / peak - 0.5).abs() < 1e-6,
            "{name}: linear scaling"
        );
        // Above rounding (1e-8 of the peak), a second-order difference
        // relative to the peak halves with the step.
        if *worst > 1e-8 * peak {
            let ratio = (worst / peak) / (half_worst / half_peak);
            assert!(
                (1.6..2.4).contains(&ratio),
                "{name}: relative difference ratio {ratio}"
            );
        }
    }
}

/// The LQG's states are named by what each estimates, in the layout of the
/// sampled plant (`loop_model::with_delays`): the design states, then each
/// computation-delay stage of every command, stage after stage.
#[test]
fn the_lqg_names_its_states() {
    let p = Params::taiji();
    let structure = Structure::of(&p);
    let d = design(&p, &spec(), &Sensors::exact(&structure), 2).expect("designs");
    let lin = linearize(&p, &OperatingPoint::nominal(&p, 0.0)).expect("linearises");
    let c = &d.controller;
    let want: Vec<String> = structure
        .states
        .iter()
        .map(|&r| format!("xhat_{}", lin.reduced.states[r].name))
        .chain((1..=2).flat_map(|stage| {
            c.outputs
                .iter()
                .map(move |u| format!("xhat_delay_{u}_{stage}"))
        }))
        .collect();
    assert_eq!(c.states, want);
    assert_eq!(c.states.len(), c.a.nrows());
    assert!(c.states.contains(&"xhat_r_M1_1".to_owned()));
    assert!(c.check().is_ok());
}
