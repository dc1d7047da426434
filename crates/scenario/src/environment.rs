//! What acts on the spacecraft besides its control, and where its test
//! masses may go: `[noise]`, `[[disturbance]]`, `[housing]`.

use dfacs_core::error::Num;
use dfacs_core::inputs::{ConstantDisturbance, DisturbanceModel, SolarRadiationPressure};
use dfacs_core::state::{NU, NW};
use serde::{Deserialize, Serialize};

use crate::error::{FieldError, finite};
use crate::named::{DisturbanceBlocks, InputBlocks, NamedBlocks};

/// `[noise]`: white noise of one-sided ASD per entry, drawn at each
/// control sample and held over it.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    /// Seed of the ChaCha8 generator: equal seeds give equal runs.
    pub seed: u64,
    /// Actuator noise added to u, by block [unit of u / sqrt(Hz)].
    #[serde(default, skip_serializing_if = "NamedBlocks::is_empty")]
    pub u: NamedBlocks<InputBlocks>,
    /// External noise added to w, by block [unit of w / sqrt(Hz)].
    #[serde(default, skip_serializing_if = "NamedBlocks::is_empty")]
    pub w: NamedBlocks<DisturbanceBlocks>,
}

impl NoiseSpec {
    /// The one-sided ASD on each entry of u and of w, zero where none.
    pub fn asd(&self) -> ([f64; NU], [f64; NW]) {
        (self.u.flat(), self.w.flat())
    }
}

/// `[[disturbance]]`, by `type`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
pub enum DisturbanceSpec {
    /// A constant w, by block (`F_DS`, `M_DS`, `F_DM1`, ..., `tau_D2`).
    Constant {
        /// The disturbance, by block.
        w: NamedBlocks<DisturbanceBlocks>,
    },
    /// Solar radiation pressure on a Sun-facing panel.
    Srp {
        /// Panel area [m^2].
        area: f64,
        /// Specular reflectivity [0, 1].
        reflectivity: f64,
        /// Centre of pressure from the spacecraft CoM, SRF [m].
        #[serde(default)]
        centre_of_pressure: [f64; 3],
    },
}

/// `[housing]`: the test-mass gaps, for the warning when a test mass
/// leaves its housing (the model has no contact).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Housing {
    /// Gap between a centred test mass and its electrode housing along the
    /// ORF axes x, y, z [m].
    pub gap: [f64; 3],
}

impl Default for Housing {
    /// LPF: 4.0 mm along x; 2.9 mm, the smaller of the y/z values (docs/parameters.md).
    fn default() -> Self {
        Housing {
            gap: [4.0e-3, 2.9e-3, 2.9e-3],
        }
    }
}

impl DisturbanceSpec {
    pub(crate) fn build(&self) -> Result<Box<dyn DisturbanceModel>, FieldError> {
        match self {
            DisturbanceSpec::Constant { w } => {
                let w: [f64; NW] = w.flat();
                finite("w", &w)?;
                Ok(Box::new(ConstantDisturbance(w)))
            }
            DisturbanceSpec::Srp {
                area,
                reflectivity,
                centre_of_pressure,
            } => {
                if !(*area >= 0.0 && area.is_finite()) {
                    return Err((
                        "area".into(),
                        format!("must be non-negative and finite, got {}", Num(*area)),
                    ));
                }
                if !(0.0..=1.0).contains(reflectivity) {
                    return Err((
                        "reflectivity".into(),
                        format!("must be within [0, 1], got {}", Num(*reflectivity)),
                    ));
                }
                finite("centre_of_pressure", centre_of_pressure)?;
                Ok(Box::new(SolarRadiationPressure {
                    area: *area,
                    reflectivity: *reflectivity,
                    centre_of_pressure: *centre_of_pressure,
                }))
            }
        }
    }
}
