//! The integrators against closed-form solutions: RK4's order, the adaptive
//! pairs' accuracy and dense output on a Kepler orbit, and clean faults.
#![allow(
    clippy::expect_used,
    clippy::panic,
    reason = "a test fails by panicking, with what broke"
)]

use dfacs_physics::integrate::{
    Adaptive, IntegrationError, Method, OdeSystem, integrate_adaptive, integrate_rk4,
};

/// x'' = -x as a first-order system: x = cos t, v = -sin t.
struct Oscillator;

impl OdeSystem<f64, 2> for Oscillator {
    fn derivative(&mut self, _t: f64, x: &[f64; 2]) -> [f64; 2] {
        [x[1], -x[0]]
    }
}

/// A planar Kepler orbit with mu = 1, eccentricity 0.5, period 2 pi a^1.5.
struct Kepler;

impl OdeSystem<f64, 4> for Kepler {
    fn derivative(&mut self, _t: f64, s: &[f64; 4]) -> [f64; 4] {
        let r3 = (s[0] * s[0] + s[1] * s[1]).powf(1.5);
        [s[2], s[3], -s[0] / r3, -s[1] / r3]
    }
}

const E: f64 = 0.5;

/// Pericentre at (1 - e, 0) with a = 1.
fn kepler_start() -> [f64; 4] {
    [1.0 - E, 0.0, 0.0, ((1.0 + E) / (1.0 - E)).sqrt()]
}

/// Position at time t from Kepler's equation, solved by Newton's method.
fn kepler_position(t: f64) -> [f64; 2] {
    let mut ecc_anomaly = t;
    for _ in 0..50 {
        ecc_anomaly -= (ecc_anomaly - E * ecc_anomaly.sin() - t) / (1.0 - E * ecc_anomaly.cos());
    }
    [
        ecc_anomaly.cos() - E,
        (1.0 - E * E).sqrt() * ecc_anomaly.sin(),
    ]
}

#[test]
fn rk4_converges_at_fourth_order_and_ends_on_the_span() {
    let t_end = 10.3;
    let error = |h: f64| {
        let mut last_t = 0.0;
        let (x, stats) = integrate_rk4(&mut Oscillator, 0.0, [1.0, 0.0], t_end, h, |t, _| {
            last_t = t;
        })
        .expect("runs");
        assert_eq!(last_t, t_end);
        assert_eq!(stats.rhs_evaluations, 4 * stats.accepted);
        (x[0] - t_end.cos()).abs().max((x[1] + t_end.sin()).abs())
    };
    let errors: Vec<f64> = [0.2, 0.1, 0.05].iter().map(|&h| error(h)).collect();
    for pair in errors.windows(2) {
        let order = (pair[0] / pair[1]).log2();
        assert!((3.8..4.2).contains(&order), "observed order {order}");
    }
}

#[test]
fn adaptive_pairs_follow_a_kepler_orbit_to_their_tolerance() {
    let period = 2.0 * std::f64::consts::PI;
    let outputs: Vec<f64> = (0..=40)
        .map(|k| period * f64::from(k) / 40.0 * 3.0)
        .collect();
    for (method, rtol, allowed) in [
        (Method::DormandPrince5, 1e-10, 1e-7),
        (Method::Dop853, 1e-12, 1e-9),
    ] {
        let settings = Adaptive::new(rtol, [rtol; 4]);
        let mut worst: f64 = 0.0;
        let mut seen = 0;
        let (_, stats) = integrate_adaptive(
            &mut Kepler,
            method,
            &settings,
            0.0,
            kepler_start(),
            3.0 * period,
            &outputs,
            |t, s| {
                let [x, y] = kepler_position(t);
                worst = worst.max((s[0] - x).abs()).max((s[1] - y).abs());
                seen += 1;
            },
        )
        .expect("runs");
        assert_eq!(seen, outputs.len());
        assert!(
            worst < allowed,
            "{method:?}: error {worst:e} over three orbits"
        );
        println!("{method:?}: worst {worst:.2e}, {stats:?}");
    }
}

#[test]
fn tighter_tolerance_gives_a_smaller_error() {
    let run = |rtol: f64| {
        let settings = Adaptive::new(rtol, [rtol; 4]);
        let (s, _) = integrate_adaptive(
            &mut Kepler,
            Method::DormandPrince5,
            &settings,
            0.0,
            kepler_start(),
            7.0,
            &[],
            |_, _| {},
        )
        .expect("runs");
        let [x, y] = kepler_position(7.0);
        (s[0] - x).abs().max((s[1] - y).abs())
    };
    assert!(run(1e-11) < run(1e-7) / 100.0);
}

/// The state leaves the real numbers at t = 1: dx/dt = x^2, x(0) = 1.
struct BlowUp;

impl OdeSystem<f64, 1> for BlowUp {
    fn derivative(&mut self, _t: f64, x: &[f64; 1]) -> [f64; 1] {
        [x[0] * x[0]]
    }
    fn entry_name(&self, i: usize) -> String {
        format!("blow-up[{i}]")
    }
}

#[test]
fn a_singularity_stops_the_run_with_a_named_error() {
    let settings = Adaptive::new(1e-8, [1e-8]);
    for method in [Method::DormandPrince5, Method::Dop853] {
        let err = integrate_adaptive(
            &mut BlowUp,
            method,
            &settings,
            0.0,
            [1.0],
            2.0,
            &[],
            |_, _| {},
        )
        .expect_err("cannot pass t = 1");
        // The work up to the failure comes with it.
        assert!(
            err.stats.accepted > 0 && err.stats.rhs_evaluations > 0,
            "{err:?}"
        );
        match &err.error {
            IntegrationError::StepTooSmall { t, entry, .. }
            | IntegrationError::TooManyRejections { t, entry, .. } => {
                assert!((0.9..=1.0).contains(t) && entry == "blow-up[0]", "{err}")
            }
            IntegrationError::NonFinite { t, entry } => {
                assert!(*t <= 1.0 && entry == "blow-up[0]", "{err}")
            }
            other => panic!("unexpected {other}"),
        }
    }
    let err = integrate_rk4(&mut BlowUp, 0.0, [1.0], 2.0, 0.25, |_, _| {}).expect_err("blows up");
    assert!(
        matches!(err.error, IntegrationError::NonFinite { .. }),
        "{err}"
    );
    assert_eq!(err.stats.rhs_evaluations, 4 * err.stats.accepted + 4);
}

#[test]
fn bad_settings_are_refused() {
    let ok = Adaptive::new(1e-8, [1e-8; 2]);
    let run = |s: &Adaptive<2>, t_end: f64, outputs: &[f64]| {
        integrate_adaptive(
            &mut Oscillator,
            Method::DormandPrince5,
            s,
            0.0,
            [1.0, 0.0],
            t_end,
            outputs,
            |_, _| {},
        )
        .map_err(|s| s.error)
    };
    let mut bad = ok.clone();
    bad.rtol = f64::NAN;
    assert!(matches!(
        run(&bad, 1.0, &[]),
        Err(IntegrationError::InvalidSettings(_))
    ));
    let mut bad = ok.clone();
    bad.atol[1] = 0.0;
    assert!(matches!(
        run(&bad, 1.0, &[]),
        Err(IntegrationError::InvalidSettings(_))
    ));
    assert!(matches!(
        run(&ok, -1.0, &[]),
        Err(IntegrationError::InvalidSettings(_))
    ));
    assert!(matches!(
        run(&ok, 1.0, &[0.5, 0.2]),
        Err(IntegrationError::InvalidSettings(_))
    ));
    assert!(matches!(
        integrate_rk4(&mut Oscillator, 0.0, [1.0, 0.0], 1.0, 0.0, |_, _| {}).map_err(|s| s.error),
        Err(IntegrationError::InvalidSettings(_))
    ));
    assert!(matches!(
        integrate_rk4(&mut Oscillator, 0.0, [f64::NAN, 0.0], 1.0, 0.1, |_, _| {})
            .map_err(|s| s.error),
        Err(IntegrationError::NonFinite { .. })
    ));
}

/// Rotation at a constant rate about z: q(t) = (cos t/2, 0, 0, sin t/2).
struct Spin;

impl OdeSystem<f64, 4> for Spin {
    fn derivative(&mut self, _t: f64, q: &[f64; 4]) -> [f64; 4] {
        let w = 1.0;
        [
            -0.5 * q[3] * w,
            -0.5 * q[2] * w,
            0.5 * q[1] * w,
            0.5 * q[0] * w,
        ]
    }
    fn project(&self, q: &mut [f64; 4]) {
        let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        q.iter_mut().for_each(|v| *v /= n);
    }
}

#[test]
fn accepted_states_are_projected() {
    // RK4 alone does not keep |q| = 1; with the projection every observed
    // state is unit to rounding.
    let mut worst: f64 = 0.0;
    integrate_rk4(&mut Spin, 0.0, [1.0, 0.0, 0.0, 0.0], 100.0, 0.5, |_, q| {
        worst = worst.max((q.iter().map(|v| v * v).sum::<f64>() - 1.0).abs());
    })
    .expect("runs");
    assert!(worst < 1e-15, "{worst:e}");
}
