//! Why no controller was designed: the error of the design and of the
//! sampled loop model it is designed on.

use core::fmt;

use dfacs_core::error::Num;
use dfacs_core::{Classified, Kind};

use super::riccati::RiccatiError;
use crate::linear::LinearizeError;
use crate::linear::discrete::DiscreteError;

/// Why no controller was designed.
#[derive(Clone, Debug, PartialEq)]
pub enum DesignError {
    /// A setting is not a positive finite number.
    Setting {
        /// The setting's name in the scenario (`sample_period`).
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// The design model could not be linearised.
    Linearize(LinearizeError),
    /// The design model could not be sampled.
    Discrete(DiscreteError),
    /// The regulator or the estimator equation.
    Riccati {
        /// Which equation: `regulator` or `estimator`.
        problem: &'static str,
        /// Why it has no stabilising solution.
        error: RiccatiError,
    },
    /// The closed loop has a pole on or outside the unit circle.
    Unstable {
        /// The largest closed-loop pole modulus.
        largest_modulus: f64,
    },
    /// The eigenvalue iteration failed.
    Eigen,
}

impl fmt::Display for DesignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DesignError::Setting { field, value } => {
                write!(
                    f,
                    "{field} must be positive and finite, got {}",
                    Num(*value)
                )
            }
            DesignError::Linearize(e) => write!(f, "linearisation: {e}"),
            DesignError::Discrete(e) => write!(f, "discretisation: {e}"),
            DesignError::Riccati { problem, error } => write!(f, "{problem}: {error}"),
            DesignError::Unstable { largest_modulus } => write!(
                f,
                "the designed closed loop is unstable (a pole of modulus {largest_modulus})"
            ),
            DesignError::Eigen => write!(f, "the closed-loop eigenvalues did not converge"),
        }
    }
}

impl std::error::Error for DesignError {}

impl Classified for DesignError {
    fn kind(&self) -> Kind {
        match self {
            DesignError::Setting { .. } | DesignError::Unstable { .. } => Kind::Input,
            DesignError::Linearize(e) => e.kind(),
            _ => Kind::Failure,
        }
    }
}
