//! Integrators generic over the state size and the scalar: classic RK4 with a
//! fixed step, Dormand-Prince 5(4) with PI step-size control and dense
//! output, and Dormand-Prince 8(5,3) (DOP853) for reference runs.
//!
//! Coefficients are built in the working type (rationals through
//! [`Real::ratio`], DOP853's from their decimal strings), so a run in
//! extended precision does not inherit f64's rounding of them.

mod adaptive;
mod dop853;
mod dopri5;
mod pair;
mod rk4;

use std::fmt;

pub use adaptive::{Method, integrate_adaptive};
pub use pair::Adaptive;
pub use rk4::{integrate_rk4, rk4_step};

use crate::error::{Classified, Kind, Num};
use crate::scalar::Real;

/// A system of ordinary differential equations dx/dt = f(t, x).
pub trait OdeSystem<T: Real, const N: usize> {
    /// dx/dt at (t, x).
    fn derivative(&mut self, t: T, x: &[T; N]) -> [T; N];
    /// Brings an accepted state back onto its manifold (unit quaternions).
    fn project(&self, _x: &mut [T; N]) {}
    /// Whether the run is to stop (an interrupt); asked after every
    /// accepted step.
    fn interrupted(&self) -> bool {
        false
    }
    /// The name of state entry `i`, for error messages.
    fn entry_name(&self, i: usize) -> String {
        format!("x[{i}]")
    }
}

/// Work done by a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Evaluations of the right-hand side.
    pub rhs_evaluations: u64,
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps (adaptive methods).
    pub rejected: u64,
}

/// Why a run stopped early.
#[derive(Clone, Debug, PartialEq)]
pub enum IntegrationError {
    /// A state entry became NaN or infinite.
    NonFinite {
        /// Time of the step that produced it [s].
        t: f64,
        /// The entry's name (`r_M1_3`).
        entry: String,
    },
    /// The step size fell below its floor; `entry` limited it.
    StepTooSmall {
        /// Time of the last accepted step [s].
        t: f64,
        /// The step the error control asked for [s].
        step: f64,
        /// The smallest step allowed there [s].
        floor: f64,
        /// The entry whose error limited the step.
        entry: String,
    },
    /// Too many rejected steps in a row; `entry` limited them.
    TooManyRejections {
        /// Time of the last accepted step [s].
        t: f64,
        /// Rejections in a row.
        count: u32,
        /// The entry whose error rejected the last attempt.
        entry: String,
    },
    /// [`OdeSystem::interrupted`] asked to stop; `t` is the last accepted step.
    Interrupted {
        /// Time of the last accepted step [s].
        t: f64,
    },
    /// The step budget was used up before the end time.
    TooManySteps {
        /// Time reached [s].
        t: f64,
        /// The steps taken, the budget.
        steps: u64,
    },
    /// The settings cannot give a run (non-positive step, reversed span, ...).
    InvalidSettings(String),
}

impl fmt::Display for IntegrationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IntegrationError::NonFinite { t, entry } => {
                write!(
                    f,
                    "state entry {entry} became non-finite at t = {} s",
                    Num(*t)
                )
            }
            IntegrationError::StepTooSmall {
                t,
                step,
                floor,
                entry,
            } => write!(
                f,
                "step size {} s fell below its floor {} s at t = {} s, limited by {entry}",
                Num(*step),
                Num(*floor),
                Num(*t)
            ),
            IntegrationError::TooManyRejections { t, count, entry } => {
                write!(
                    f,
                    "{count} rejected steps in a row at t = {} s, limited by {entry}",
                    Num(*t)
                )
            }
            IntegrationError::Interrupted { t } => {
                write!(f, "interrupted after the step to t = {} s", Num(*t))
            }
            IntegrationError::TooManySteps { t, steps } => {
                write!(f, "step budget of {steps} used up at t = {} s", Num(*t))
            }
            IntegrationError::InvalidSettings(why) => {
                write!(f, "invalid integrator settings: {why}")
            }
        }
    }
}

impl std::error::Error for IntegrationError {}

/// A run that stopped early, with the work it did up to there.
#[derive(Clone, Debug, PartialEq)]
pub struct Stopped {
    /// Why it stopped.
    pub error: IntegrationError,
    /// The work done up to there.
    pub stats: Stats,
}

impl fmt::Display for Stopped {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.error.fmt(f)
    }
}

impl std::error::Error for Stopped {}

impl From<Stopped> for IntegrationError {
    fn from(s: Stopped) -> Self {
        s.error
    }
}

impl Classified for Stopped {
    fn kind(&self) -> Kind {
        self.error.kind()
    }
}

/// `result`'s error with the work `stats` done up to it.
fn stopped<V>(result: Result<V, IntegrationError>, stats: Stats) -> Result<V, Stopped> {
    result.map_err(|error| Stopped { error, stats })
}

impl Classified for IntegrationError {
    fn kind(&self) -> Kind {
        match self {
            IntegrationError::Interrupted { .. } => Kind::Interrupted,
            IntegrationError::InvalidSettings(_) => Kind::Input,
            _ => Kind::Failure,
        }
    }
}

/// The first non-finite entry of `x`, as an error at time `t`.
fn check_finite<T: Real, const N: usize>(
    system: &impl OdeSystem<T, N>,
    t: T,
    x: &[T; N],
) -> Result<(), IntegrationError> {
    match x.iter().position(|v| !v.to_f64().is_finite()) {
        Some(i) => Err(IntegrationError::NonFinite {
            t: t.to_f64(),
            entry: system.entry_name(i),
        }),
        None => Ok(()),
    }
}

/// [`IntegrationError::Interrupted`] at `t` where the system asks to stop.
fn check_interrupt<T: Real, const N: usize>(
    system: &impl OdeSystem<T, N>,
    t: T,
) -> Result<(), IntegrationError> {
    if system.interrupted() {
        Err(IntegrationError::Interrupted { t: t.to_f64() })
    } else {
        Ok(())
    }
}

/// `a > b`, false where either is NaN.
fn is_after<T: Real>(a: T, b: T) -> bool {
    a.partial_cmp(&b) == Some(core::cmp::Ordering::Greater)
}

/// `x + h * sum_j a_j k_j` over the stages with non-zero coefficients, the
/// sum taken in stage order, in stage-major loops over the entries (which
/// vectorise). The terms are an array or an iterator, so that no step
/// collects them into an allocation.
fn combine<'k, T: Real, const N: usize>(
    x: &[T; N],
    h: T,
    terms: impl IntoIterator<Item = (T, &'k [T; N])>,
) -> [T; N] {
    let mut s = [T::zero(); N];
    for (a, k) in terms {
        for (s, k) in s.iter_mut().zip(k.iter()) {
            *s += a * *k;
        }
    }
    core::array::from_fn(|i| x[i] + h * s[i])
}
