//! Rule 1 of issue 28 (no hang): the matrix exponential behind every
//! zero-order hold does bounded work, and a sample time or a model that
//! would make the discretisation meaningless is refused before any work.
#![allow(
    clippy::expect_used,
    clippy::unwrap_used,
    reason = "a test fails by panicking, with what broke"
)]

use std::sync::mpsc;
use std::time::Duration;

use dfacs_analysis::linear::discrete::{DiscreteError, zoh};
use dfacs_analysis::linear::expm::{MAX_SQUARINGS, NORM_BOUND, expm, squarings};
use dfacs_analysis::linear::{OperatingPoint, linearize};
use dfacs_core::params::Params;
use nalgebra::DMatrix;

/// `zoh` of the nominal model at `ts`, on a thread given `seconds`: `None`
/// where it has not returned by then (the old exponential never did).
fn zoh_within(ts: f64, seconds: u64) -> Option<Result<(), DiscreteError>> {
    let (send, receive) = mpsc::channel();
    std::thread::spawn(move || {
        let p = Params::taiji();
        let lin = linearize(&p, &OperatingPoint::nominal(&p, 0.0)).expect("linearises");
        let _ = send.send(zoh(&lin.reduced, ts).map(|_| ()));
    });
    receive.recv_timeout(Duration::from_secs(seconds)).ok()
}

/// The squarings are bounded by construction: at most `MAX_SQUARINGS`
/// over every norm the routine takes, and that bound is what scaling the
/// largest norm under the Padé approximant's reach needs.
#[test]
fn the_exponential_takes_a_bounded_number_of_squarings() {
    let mut norm = 1e-3;
    while norm <= NORM_BOUND {
        assert!(squarings(norm) <= MAX_SQUARINGS, "{norm}");
        norm *= 1.7;
    }
    assert_eq!(squarings(NORM_BOUND), MAX_SQUARINGS);
    assert!(squarings(NORM_BOUND / 4.0) < MAX_SQUARINGS);
    // Past the bound it refuses, at once.
    let huge = DMatrix::from_element(3, 3, 1e40);
    assert!(expm(&huge).is_err());
    assert!(expm(&DMatrix::from_element(2, 2, f64::NAN)).is_err());
}

/// The exponential is the exponential: a rotation by 10 rad (four
/// squarings) and a decay, against their closed forms.
#[test]
fn the_exponential_matches_closed_forms() {
    let w = 10.0_f64;
    let rotation = DMatrix::from_row_slice(2, 2, &[0.0, w, -w, 0.0]);
    let e = expm(&rotation).expect("within the bound");
    let want = DMatrix::from_row_slice(2, 2, &[w.cos(), w.sin(), -w.sin(), w.cos()]);
    assert!((e - want).amax() < 1e-14);
    let decay = DMatrix::from_row_slice(2, 2, &[-1e3, 0.0, 0.0, -2.0]);
    let e = expm(&decay).expect("within the bound");
    assert!((e[(1, 1)] / (-2.0_f64).exp() - 1.0).abs() < 1e-12);
    assert!(e[(0, 0)].abs() < 1e-300 && e[(0, 1)] == 0.0);
}

/// `dfacs linearize --ts 1e40` hung: the exponential's count overflowed to
/// `u64::MAX` squarings. Now the sample time is refused before any work,
/// with the bound and the model's rate.
#[test]
fn a_sample_time_past_the_bound_is_refused_at_once() {
    let refused = zoh_within(1e40, 20).expect("returns within 20 s");
    let e = refused.expect_err("refused");
    assert!(matches!(e, DiscreteError::TooFast { .. }), "{e:?}");
    let message = e.to_string();
    assert!(
        message.contains("1e40 s") && message.contains("1e9"),
        "{message}"
    );
    // Just inside the bound it is computed, within the same bounded work.
    assert!(zoh_within(1e3, 20).expect("returns").is_ok());
}

/// On the nominal model's `A Ts` (0.1 s) the exponential agrees with
/// nalgebra's (scaling and squaring with a Padé approximant of degree up
/// to 13, which docs/linear-models.md checked against an 80-digit Taylor
/// evaluation), entry by entry relative to the largest entry of its
/// column.
#[test]
fn the_exponential_agrees_with_nalgebras_on_the_model() {
    let p = Params::taiji();
    let lin = linearize(&p, &OperatingPoint::nominal(&p, 0.0)).expect("linearises");
    let m = &lin.reduced.a * 0.1;
    let (ours, theirs) = (expm(&m).expect("within the bound"), m.exp());
    let mut worst = 0.0_f64;
    for (a, b) in ours.column_iter().zip(theirs.column_iter()) {
        let scale = b.amax().max(f64::MIN_POSITIVE);
        worst = worst.max((a - b).amax() / scale);
    }
    assert!(worst < 1e-13, "{worst:e}");
}
