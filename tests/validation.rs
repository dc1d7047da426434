//! The paper's two-path validation against the goals: every case below the
//! paper's table 2, the adaptive cases at the relative path's f64 floor,
//! and RK4's fourth-order law. Year-long runs: run in release mode.

use dfacs_core::double_double::DoubleDouble;
use dfacs_core::validation::convergence::sweep;
use dfacs_core::validation::run_case;
use dfacs_core::validation::scenario::{CASES, CaseMethod};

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
    println!("{}", dfacs_io::validation::convergence_table(&c));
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
