//! `[integrator]`: the method, its step or tolerances, and their defaults.

use dfacs_core::blocks::{self, Block, Kind};
use dfacs_core::error::Num;
use dfacs_core::integrate::{Adaptive, Method};
use dfacs_core::simulate::Integrator;
use serde::{Deserialize, Serialize};

use crate::error::{FieldError, positive};
use crate::limits::Limits;
use crate::named::{NamedBlocks, StateBlocks};

/// Which integrator runs the scenario.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MethodName {
    /// Classic RK4 with a fixed step.
    Rk4,
    /// Dormand-Prince 5(4), adaptive.
    #[default]
    Dopri5,
    /// Dormand-Prince 8(5,3), adaptive.
    Dop853,
}

/// `[integrator]`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorSpec {
    #[serde(default)]
    /// The method (default dopri5).
    pub method: MethodName,
    /// RK4: the largest step [s]. Steps are equal between consecutive
    /// output and sample instants.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step: Option<f64>,
    /// Adaptive: relative tolerance (default [`DEFAULT_RTOL`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rtol: Option<f64>,
    /// Adaptive: absolute tolerance per state block, in the block's unit
    /// (defaults in [`default_atol`]).
    #[serde(default, skip_serializing_if = "NamedBlocks::is_empty")]
    pub atol: NamedBlocks<StateBlocks>,
    /// Adaptive: the largest step [s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_step: Option<f64>,
}

/// Default relative tolerance of the adaptive methods.
pub const DEFAULT_RTOL: f64 = 1e-10;

/// Default absolute tolerance of a state block, in its unit: far below the
/// scale of each block (positions of 1.7e9 m, test-mass offsets of
/// micrometres, angles of microradians); `None` for a block the defaults do
/// not know (a scenario must then give it).
pub fn default_atol(block: &Block) -> Option<f64> {
    if block.kind == Kind::Quaternion {
        return Some(1e-12);
    }
    Some(match blocks::key(block) {
        "r_s" => 1e-3,
        "v_s" => 1e-9,
        "r_M" | "zeta" => 1e-12,
        "w_s" | "v_M" | "w_M" | "dzeta" => 1e-15,
        _ => return None,
    })
}

impl IntegratorSpec {
    /// The spec with its defaults filled in, and the driver's integrator.
    pub(crate) fn build(
        &self,
        limits: &Limits,
        notes: &mut Vec<String>,
    ) -> Result<(IntegratorSpec, Integrator), FieldError> {
        let field = |f: &str| format!("integrator.{f}");
        if self.method == MethodName::Rk4 {
            let Some(step) = self.step else {
                return Err((field("step"), "required with method = \"rk4\"".into()));
            };
            positive(step).map_err(|m| (field("step"), m))?;
            for (name, given) in [
                ("rtol", self.rtol.is_some()),
                ("atol", !self.atol.is_empty()),
                ("max_step", self.max_step.is_some()),
            ] {
                if given {
                    notes.push(format!("integrator.{name} is not used by rk4"));
                }
            }
            let spec = IntegratorSpec {
                method: MethodName::Rk4,
                step: Some(step),
                rtol: None,
                atol: NamedBlocks::default(),
                max_step: None,
            };
            return Ok((spec, Integrator::Rk4 { step }));
        }
        if self.step.is_some() {
            notes.push(
                "integrator.step is used by rk4 only; adaptive methods choose their steps".into(),
            );
        }
        let rtol = self.rtol.unwrap_or(DEFAULT_RTOL);
        positive(rtol).map_err(|m| (field("rtol"), m))?;
        let mut atol_blocks = NamedBlocks::<StateBlocks>::default();
        for block in &blocks::X {
            let name = field(&format!("atol.{}", block.name));
            let value = match self.atol.get(block.name) {
                Some(v) => v.first().copied().unwrap_or(f64::NAN),
                None => default_atol(block).ok_or_else(|| {
                    (
                        name.clone(),
                        "has no default for this block: give one".to_owned(),
                    )
                })?,
            };
            positive(value).map_err(|m| (name, m))?;
            atol_blocks.entries.push((*block, vec![value; block.len]));
        }
        let mut settings = Adaptive::new(rtol, atol_blocks.flat());
        if let Some(h) = self.max_step {
            positive(h).map_err(|m| (field("max_step"), m))?;
            if h < settings.min_step {
                return Err((
                    field("max_step"),
                    format!(
                        "must be at least the step floor {} s, got {} s",
                        Num(settings.min_step),
                        Num(h)
                    ),
                ));
            }
            settings.max_step = h;
        }
        // The limit is a positive finite count.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let budget = limits.steps as u64;
        settings.max_steps = budget;
        let method = match self.method {
            MethodName::Dop853 => Method::Dop853,
            _ => Method::DormandPrince5,
        };
        let spec = IntegratorSpec {
            method: self.method,
            step: None,
            rtol: Some(rtol),
            atol: atol_blocks,
            max_step: self.max_step,
        };
        Ok((
            spec,
            Integrator::Adaptive {
                method,
                settings: Box::new(settings),
            },
        ))
    }
}
