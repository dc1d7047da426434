//! Why an assessment was refused: the error of the rule and of the binning.

use core::fmt;

use dfacs_core::error::Num;

/// Why an assessment was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum ComplianceError {
    /// An input's `field` (`band`, `curve.level`, `curve.table[3]`,
    /// `alpha`, `spectrum.bins[2]`, ...) breaks `rule`.
    Field {
        /// The input's path, as above.
        field: String,
        /// The rule it breaks, with the value given.
        rule: String,
    },
    /// No bin's centre lies in the band.
    NoBinInBand {
        /// The requirement's band, (low, high) \[Hz\].
        band: (f64, f64),
        /// The centres of the spectrum's lowest and highest bins \[Hz\]
        /// (`None`: no bin at all).
        resolved: Option<(f64, f64)>,
    },
}

impl ComplianceError {
    pub(super) fn field(field: &str, rule: &str) -> Self {
        ComplianceError::Field {
            field: field.to_owned(),
            rule: rule.to_owned(),
        }
    }
}

impl fmt::Display for ComplianceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ComplianceError::Field { field, rule } => write!(f, "{field}: {rule}"),
            ComplianceError::NoBinInBand { band, resolved } => {
                write!(
                    f,
                    "no spectrum bin lies in the band {} to {} Hz",
                    Num(band.0),
                    Num(band.1)
                )?;
                match resolved {
                    Some((low, high)) => write!(
                        f,
                        ": the run resolves {} to {} Hz (its length sets the lowest, its \
                         sample rate the highest)",
                        Num(*low),
                        Num(*high)
                    ),
                    None => Ok(()),
                }
            }
        }
    }
}

impl std::error::Error for ComplianceError {}
