//! The generated model as an ODE system: one plant for every use of the
//! generated right-hand side (the simulation driver, the validation's
//! relative path, the benchmarks, the no-panic proof), with its inputs, the
//! renormalisation of its quaternions and an optional stop flag.

use std::sync::atomic::{AtomicBool, Ordering};

use dfacs_generated as generated;
use dfacs_physics::blocks;
use dfacs_physics::inputs::Inputs;
use dfacs_physics::integrate::OdeSystem;
use dfacs_physics::layout::names;
use dfacs_physics::params::{NP, Params};
use dfacs_physics::state::{NU, NW, NX, renormalize_quaternions};

/// Which input vector an entry is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputVector {
    /// The control input u.
    U,
    /// The disturbance input w.
    W,
}

/// A NaN or infinite input entry met at a finite state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputFault {
    /// Time of the evaluation that met it \[s\].
    pub t: f64,
    /// Which input vector the entry is in.
    pub vector: InputVector,
    /// The entry's index in its vector.
    pub entry: usize,
    /// The entry's value there (NaN or infinite).
    pub value: f64,
}

impl InputFault {
    /// The entry's name, `u.F_T_2` or `w.tau_D1`: its vector and signal name.
    pub fn name(&self) -> String {
        let (vector, list): (&str, &[&str]) = match self.vector {
            InputVector::U => ("u", &names::U),
            InputVector::W => ("w", &names::W),
        };
        format!("{vector}.{}", blocks::entry_name(list, self.entry))
    }
}

/// The largest `| |q|^2 - 1 |` a quaternion of the state keeps without
/// renormalisation: four roundings. The right-hand side uses `q/|q|`, so
/// the norm changes nothing; dividing a quaternion already unit to rounding
/// would only round its direction, and over a run those roundings add up
/// (docs/model.md section 2).
pub const QUATERNION_NORM_TOLERANCE: f64 = 4.0 * f64::EPSILON;

/// f(t, x, u, w, p) of the generated model, driven by `inputs`.
pub struct Plant<'a, I: Inputs> {
    /// The parameters, flattened once.
    p: [f64; NP],
    /// Where (u, w) come from at each evaluation of f.
    pub inputs: I,
    stop: Option<&'a AtomicBool>,
    fault: Option<InputFault>,
}

impl<'a, I: Inputs> Plant<'a, I> {
    /// The plant of parameters `params` driven by `inputs`, with no stop flag.
    pub fn new(params: &Params<f64>, inputs: I) -> Self {
        Plant {
            p: params.to_flat(),
            inputs,
            stop: None,
            fault: None,
        }
    }

    /// The plant, stopping after the step at which `stop` is found set.
    #[must_use]
    pub fn with_stop(self, stop: &'a AtomicBool) -> Self {
        Plant {
            stop: Some(stop),
            ..self
        }
    }

    /// The non-finite input of the latest evaluation at a finite state, if
    /// it had one (and forgets it). f is NaN there, so the integrator stops
    /// or rejects the step; a later evaluation at a finite state (a smaller
    /// retry) clears it, so a failing run reports the input that spoilt its
    /// last step.
    pub fn take_fault(&mut self) -> Option<InputFault> {
        self.fault.take()
    }
}

/// f(t, x, u, w, p) of the generated model at flat parameters: the one
/// place the runtime calls the generated right-hand side.
pub fn rhs(t: f64, x: &[f64; NX], u: &[f64; NU], w: &[f64; NW], p: &[f64; NP]) -> [f64; NX] {
    let mut xdot = [0.0; NX];
    generated::rhs(t, x, u, w, p, &mut xdot);
    xdot
}

/// Whether every entry is finite: a fold without an early exit and one
/// comparison per entry (false for NaN), which vectorises; a search for
/// the first entry does not, and took 4 % of an RK4 run's time in three
/// searches per evaluation.
fn all_finite(values: &[f64]) -> bool {
    values
        .iter()
        .fold(true, |all, v| all & (v.abs() < f64::INFINITY))
}

fn first_non_finite(values: &[f64]) -> Option<(usize, f64)> {
    if all_finite(values) {
        return None;
    }
    values
        .iter()
        .position(|v| !v.is_finite())
        .map(|i| (i, values[i]))
}

impl<I: Inputs> OdeSystem<f64, NX> for Plant<'_, I> {
    fn derivative(&mut self, t: f64, x: &[f64; NX]) -> [f64; NX] {
        let (u, w): ([f64; NU], [f64; NW]) = self.inputs.at(t, x);
        // Inputs of a finite state only: a spoilt stage state is the
        // integrator's to report.
        if all_finite(x) {
            let fault = |vector, (entry, value)| InputFault {
                t,
                vector,
                entry,
                value,
            };
            self.fault = first_non_finite(&u)
                .map(|e| fault(InputVector::U, e))
                .or_else(|| first_non_finite(&w).map(|e| fault(InputVector::W, e)));
            if self.fault.is_some() {
                return [f64::NAN; NX];
            }
        }
        rhs(t, x, &u, &w, &self.p)
    }

    fn project(&self, x: &mut [f64; NX]) {
        renormalize_quaternions(x, QUATERNION_NORM_TOLERANCE);
    }

    fn interrupted(&self) -> bool {
        self.stop.is_some_and(|s| s.load(Ordering::Relaxed))
    }

    fn entry_name(&self, i: usize) -> String {
        names::X
            .get(i)
            .map_or(format!("x[{i}]"), |n| blocks::signal_name(n))
    }
}
