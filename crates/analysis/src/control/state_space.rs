//! A discrete controller as state-space matrices with named signals, the
//! form every controller is flown in (the built-in LQG included):
//! `xc[k+1] = Ac xc[k] + Bc y[k] + cc`, `u[k] = Cc xc[k] + Dc y[k]`, at the
//! sample period `Ts`, y the named measurements (deviations from the
//! nominal, in the linear model's output names) and u the named actuator
//! commands (signal names of u, `F_T_1`). `cc` is the constant term a
//! controller carries when its model has the plant's affine term (zero for
//! a controller built from the linear model alone).

use core::fmt;

use dfacs_core::blocks::signal_name;
use dfacs_core::error::{Echo, Num};
use nalgebra::{DMatrix, DVector};

/// Most controller states, inputs or outputs (a full LQG with delay states
/// has about a hundred states).
pub const MAX_SIZE: usize = 2000;

/// A discrete state-space controller.
#[derive(Clone, Debug, PartialEq)]
pub struct StateSpace {
    /// `Ac`, state to next state.
    pub a: DMatrix<f64>,
    /// `Bc`, measurements to next state.
    pub b: DMatrix<f64>,
    /// `Cc`, state to commands.
    pub c: DMatrix<f64>,
    /// `Dc`, measurements to commands.
    pub d: DMatrix<f64>,
    /// The constant term of the state update.
    pub affine: DVector<f64>,
    /// Sample period \[s\].
    pub ts: f64,
    /// The measurement each column of `b` and `d` takes.
    pub inputs: Vec<String>,
    /// The entry of u each row of `c` and `d` commands.
    pub outputs: Vec<String>,
    /// What each state is (`xhat_r_M1_1`); empty for a controller whose
    /// file names none, [`Self::state_names`] then gives `xc_1`, `xc_2`, ...
    pub states: Vec<String>,
}

/// Why a controller is refused: the field and the rule.
#[derive(Clone, Debug, PartialEq)]
pub struct StateSpaceError {
    /// `Ac`, `Ts`, `input_names[3]`, ...
    pub field: String,
    /// The rule it breaks, with the value given.
    pub message: String,
}

impl fmt::Display for StateSpaceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.field, self.message)
    }
}

impl std::error::Error for StateSpaceError {}

fn refuse(field: &str, message: String) -> StateSpaceError {
    StateSpaceError {
        field: field.to_owned(),
        message,
    }
}

impl StateSpace {
    /// States, inputs, outputs.
    pub fn size(&self) -> (usize, usize, usize) {
        (self.a.nrows(), self.inputs.len(), self.outputs.len())
    }

    /// Checks shapes, finiteness, the period and the names (unique, in
    /// signal-name spelling).
    pub fn check(&self) -> Result<(), StateSpaceError> {
        let (n, m, p) = (self.a.nrows(), self.inputs.len(), self.outputs.len());
        for (what, count) in [("states", n), ("inputs", m), ("outputs", p)] {
            if count > MAX_SIZE {
                return Err(refuse(
                    what,
                    format!("{count}, more than the {MAX_SIZE} a controller may have"),
                ));
            }
        }
        if p == 0 {
            return Err(refuse(
                "output_names",
                "a controller commands at least one input".into(),
            ));
        }
        for (name, m_, rows, cols) in [
            ("Ac", &self.a, n, n),
            ("Bc", &self.b, n, m),
            ("Cc", &self.c, p, n),
            ("Dc", &self.d, p, m),
        ] {
            if m_.shape() != (rows, cols) {
                return Err(refuse(
                    name,
                    format!(
                        "must be {rows} x {cols} ({n} states, {m} inputs, {p} outputs), got {} x {}",
                        m_.nrows(),
                        m_.ncols()
                    ),
                ));
            }
            if let Some(k) = m_.iter().position(|v| !v.is_finite()) {
                let (i, j) = (k % rows.max(1), k / rows.max(1));
                return Err(refuse(
                    &format!("{name}[{i}, {j}]"),
                    format!("not a finite number ({})", Num(m_[k])),
                ));
            }
        }
        if self.affine.len() != n {
            return Err(refuse(
                "cc",
                format!(
                    "must have {n} entries (one per state), got {}",
                    self.affine.len()
                ),
            ));
        }
        if let Some(k) = self.affine.iter().position(|v| !v.is_finite()) {
            return Err(refuse(
                &format!("cc[{k}]"),
                format!("not a finite number ({})", Num(self.affine[k])),
            ));
        }
        if !(self.ts > 0.0 && self.ts.is_finite()) {
            return Err(refuse(
                "Ts",
                format!("must be positive and finite, got {} s", Num(self.ts)),
            ));
        }
        if !self.states.is_empty() && self.states.len() != n {
            return Err(refuse(
                "state_names",
                format!(
                    "names {} states, the controller has {n} (rows of Ac)",
                    self.states.len()
                ),
            ));
        }
        for (field, names) in [
            ("input_names", &self.inputs),
            ("output_names", &self.outputs),
            ("state_names", &self.states),
        ] {
            for (k, name) in names.iter().enumerate() {
                if names[..k].contains(name) {
                    return Err(refuse(
                        &format!("{field}[{k}]"),
                        format!("`{}` is named twice", Echo(name)),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The names in signal-name spelling: a file of the previous release
    /// that spells `F_T.1` is read as `F_T_1`.
    #[must_use]
    pub fn with_signal_names(mut self) -> Self {
        for name in self
            .inputs
            .iter_mut()
            .chain(self.outputs.iter_mut())
            .chain(self.states.iter_mut())
        {
            *name = signal_name(name);
        }
        self
    }

    /// The name of each state: its own, or `xc_1`, `xc_2`, ... where the
    /// controller names none.
    pub fn state_names(&self) -> Vec<String> {
        if self.states.is_empty() {
            (1..=self.a.nrows()).map(|k| format!("xc_{k}")).collect()
        } else {
            self.states.clone()
        }
    }
}
