//! The paper's two-path validation against the goals: every case below the
//! paper's table 2, the adaptive cases at the relative path's f64 floor,
//! and RK4's fourth-order law. Year-long runs: run in release mode.

#![allow(
    clippy::expect_used,
    clippy::unwrap_used,
    clippy::panic,
    reason = "a test fails loudly on a failed run"
)]

use dfacs_core::double_double::DoubleDouble;
use dfacs_core::integrate::integrate_rk4;
use dfacs_core::plant::Plant;
use dfacs_core::state::State;
use dfacs_core::validation::convergence::sweep;
use dfacs_core::validation::scenario::{self, CASES, CaseMethod, YEAR};
use dfacs_core::validation::{arbiter_state, run_case};

#[test]
fn every_case_beats_the_paper_and_adaptive_cases_reach_the_f64_floor() {
    for case in &CASES {
        let r = run_case::<DoubleDouble>(case, |_, _| {}).expect("case runs");
        let (dr, dv) = (r.tm_position(), r.tm_velocity());
        println!(
            "case {}: dr {dr:.3e} m (paper {:.3e}), dv {dv:.3e} m/s (paper {:.3e}), largest |r_M| {:.3e} m",
            case.number, case.paper_position, case.paper_velocity, r.largest_tm_offset
        );
        assert!(
            dr < case.paper_position && dv < case.paper_velocity,
            "case {}",
            case.number
        );
        if case.integrator == CaseMethod::DormandPrince {
            assert!(
                dr <= 1e-11 * r.largest_tm_offset,
                "case {}: {dr:e} m",
                case.number
            );
        }
        if case.number == 5 {
            assert!(dr <= 1e-9 && dv <= 1e-15, "case 5: {dr:e} m, {dv:e} m/s");
        }
    }
}

#[test]
fn rk4_differences_follow_the_fourth_order_law() {
    let c = sweep(|_, _, _| {}).expect("sweep runs");
    // The sweep, shown when an assertion below fails.
    println!("{c:#?}");
    assert!(
        c.points_fitted >= 3,
        "{} points above the floor",
        c.points_fitted
    );
    assert!(
        (3.7..=4.3).contains(&c.tm_position_order),
        "order {}",
        c.tm_position_order
    );
    assert!((3.7..=4.3).contains(&c.spacecraft_position_order));
}

/// Case 1's RK4 (1000 s steps, one of 600 s) in f64 against the DOP853
/// arbiter alone. RK4's own error there is 1.7e-8 m and the f64 right-hand
/// side's rounding about 2e-8 m (docs/benchmarks.md, "Accuracy"); a state
/// summed plainly (CasADi's 'rk': 8.6e-7 m) or a rounding of q_S's
/// direction per step (4e-7 m) would take the test masses beyond 1e-7 m.
#[test]
fn case_1_rk4_does_not_accumulate_rounding() {
    let reference = State::from_flat(&arbiter_state::<DoubleDouble>(YEAR).expect("arbiter runs"));
    let params = scenario::params();
    let mut plant = Plant::new(&params, scenario::inputs());
    let (x, _) = integrate_rk4(
        &mut plant,
        0.0,
        scenario::initial_state(&params),
        YEAR,
        1000.0,
        |_, _| {},
    )
    .expect("case 1 runs");
    let x = State::from_flat(&x);
    for (tm, reference) in x.tm.iter().zip(&reference.tm) {
        let d: f64 = (0..3)
            .map(|i| (tm.r_m[i] - reference.r_m[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(d < 1e-7, "TM position {d:e} m from the arbiter");
    }
}
