//! The shipped closed-loop day (`scenarios/taiji-closed-loop.toml`) flown
//! and judged by the run library, as every door flies it: bounded, inside
//! the gaps, what the loops add to TM_1's acceleration below the
//! requirement, each residual as the linear noise budget predicts unless a
//! command acting on it saturated, and the loop stable on the truth model.

#![allow(
    clippy::expect_used,
    reason = "a test's helpers fail the test as its body does, by panicking"
)]

use std::sync::atomic::AtomicBool;

use dfacs_analysis::closed_loop::{BINS_PER_DECADE, BudgetReport};
use dfacs_analysis::compliance::log_bin;
use dfacs_run::{Flown, FlyOptions, Format, Prepared, Source, Stability};

const SCENARIO: &str = include_str!("../../../scenarios/taiji-closed-loop.toml");

/// A closed-loop day of scenario `toml` on the nonlinear model, complete.
fn fly_day(toml: &str) -> Flown {
    let source = Source::Text {
        text: toml,
        format: Format::Toml,
        origin: "taiji-closed-loop.toml",
        folder: std::path::Path::new(""),
    };
    let flown = Prepared::new(&source).expect("prepares").fly(FlyOptions {
        progress: &mut |_| {},
        stop: &AtomicBool::new(false),
        per_sample: false,
    });
    assert!(flown.outcome.error.is_none(), "{:?}", flown.outcome.error);
    flown
}

fn print_agreement(report: &BudgetReport) {
    for (a, s) in report.agreement.iter().zip(&report.saturated) {
        println!(
            "{}: {} of {} bins inside; saturated {s:?}",
            a.output,
            a.inside,
            a.bins.len()
        );
    }
}

#[test]
fn the_closed_loop_day_stays_in_the_gaps_and_within_the_noise_budget() {
    let flown = fly_day(SCENARIO);
    let verdict = flown.judge();
    // Samples at k T for k = 0 .. 863999; the span's end starts no sample.
    assert_eq!(flown.residual.t.len(), 864_000);
    let gap = flown.resolved.housing.gap;
    assert_eq!(verdict.excursions.len(), 2);
    for (tm, e) in verdict.excursions.iter().enumerate() {
        // The excursion is the log's own largest offset.
        assert_eq!(e.offset, flown.residual.max_offset[tm]);
        for (axis, (offset, gap)) in e.offset.iter().zip(gap).enumerate() {
            println!("TM{} axis {axis}: {offset:.3e} m of {gap:.1e}", tm + 1);
            assert!(*offset < 1e-2 * gap, "TM{}: {e:?}", tm + 1);
        }
    }
    let Stability::Stable { largest_modulus } = verdict.stability else {
        panic!("{:?}", verdict.stability);
    };
    assert!(largest_modulus < 1.0);
    assert!(verdict.warnings.is_empty(), "{:?}", verdict.warnings);
    let judged = flown.judged.as_ref().expect("a requirement");
    let report = verdict
        .compliance
        .as_ref()
        .expect("judged")
        .as_ref()
        .expect("a day is long enough");
    let tm1_x = report.axes.first().expect("TM1 x is judged");
    // What the loops add (sensing noise, delay, coupling) stays below the
    // requirement in every log bin of the band.
    let (low, high) = judged.requirement.band;
    let coupling = log_bin(&tm1_x.coupling, BINS_PER_DECADE).expect("bins");
    for bin in coupling
        .bins
        .iter()
        .filter(|b| (low..=high).contains(&b.frequency))
    {
        let req = judged.requirement.curve.asd(bin.frequency);
        assert!(
            bin.asd < req,
            "coupling {} over {req} at {} Hz",
            bin.asd,
            bin.frequency
        );
    }
    println!("{:?}", tm1_x.verdict.worst_ratio);

    let budget = verdict
        .budget
        .as_ref()
        .expect("judged")
        .as_ref()
        .expect("a time-invariant loop, a day long enough");
    print_agreement(budget);
    assert_eq!(budget.agreement.len(), 6);
    for (a, s) in budget.agreement.iter().zip(&budget.saturated) {
        assert!(a.agrees || !s.is_empty(), "{a:?}");
    }
    // TM_1 flies free along x: its whole residual is the budget's.
    assert!(budget.agreement.iter().take(3).all(|a| a.agrees));
}

/// The same day with actuators that never saturate: the nonlinear
/// residuals of both test masses on every axis are the linear budget's.
#[test]
fn an_unsaturated_day_is_its_noise_budget() {
    let unlimited = SCENARIO
        .replace("electrostatic_force = 1e-9 ", "electrostatic_force = 1e-6 ")
        .replace("thrust_force = 1e-4 ", "thrust_force = 1e-2 ");
    assert_ne!(unlimited, SCENARIO);
    let flown = fly_day(&unlimited);
    let verdict = flown.judge();
    assert!(
        verdict.saturated.iter().all(|(_, s)| *s == 0.0),
        "{:?}",
        verdict.saturated
    );
    let budget = verdict
        .budget
        .as_ref()
        .expect("judged")
        .as_ref()
        .expect("a budget");
    print_agreement(budget);
    assert_eq!(budget.agreement.len(), 6);
    assert!(budget.agreement.iter().all(|a| a.agrees));
}
