//! The model's runtime parameters (docs/model.md section 4): the generated
//! typed view [`Params`] (a field per block of `derive/layout.py`, the
//! assemblies as a list), the embedded Taiji default with the source of
//! every value (docs/parameters.md), and the admissibility rule declared
//! beside each block, checked by [`validate`]; partial [`Overrides`] by
//! block.

use core::fmt;

use nalgebra::Matrix3;

use crate::blocks::{self, Block, entries, entries_mut, path};
use crate::error::{Classified, Kind, Num};
pub use dfacs_layout::params::{DECLARED, Declared, Rule};
pub use dfacs_layout::{Assembly, NP, Params};

/// Relative asymmetry allowed in an inertia matrix.
pub const SYMMETRY_TOLERANCE: f64 = 1e-12;

/// Why a parameter set is refused. `field` is the block's path, e.g.
/// `assemblies[1].J_OA`.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamError {
    /// A value is NaN or infinite.
    NotFinite {
        /// The block's path.
        field: String,
    },
    /// A value that must be positive is not.
    NotPositive {
        /// The block's path.
        field: String,
        /// The value refused, in the block's unit.
        value: f64,
    },
    /// A value that must be at least zero is not.
    Negative {
        /// The block's path.
        field: String,
        /// The value refused, in the block's unit.
        value: f64,
    },
    /// An inertia matrix is not symmetric.
    NotSymmetric {
        /// The block's path.
        field: String,
        /// `max |J - J^T|` relative to `max |J|`.
        relative_asymmetry: f64,
    },
    /// An inertia matrix is not positive definite.
    NotPositiveDefinite {
        /// The block's path.
        field: String,
    },
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotFinite { field } => write!(f, "parameter `{field}` is not finite"),
            Self::NotPositive { field, value } => {
                write!(
                    f,
                    "parameter `{field}` must be positive, got {}",
                    Num(*value)
                )
            }
            Self::Negative { field, value } => write!(
                f,
                "parameter `{field}` must be non-negative (a passive element), got {}",
                Num(*value)
            ),
            Self::NotSymmetric {
                field,
                relative_asymmetry,
            } => write!(
                f,
                "parameter `{field}` is not symmetric (relative asymmetry {relative_asymmetry:e})"
            ),
            Self::NotPositiveDefinite { field } => {
                write!(f, "parameter `{field}` is not positive definite")
            }
        }
    }
}

impl std::error::Error for ParamError {}

impl Classified for ParamError {
    fn kind(&self) -> Kind {
        Kind::Input
    }
}

/// Each parameter block with its declared rule, in layout order.
fn declared() -> impl Iterator<Item = (&'static Block, Rule)> {
    DECLARED
        .iter()
        .filter_map(|d| blocks::P.get(d.block).map(|b| (b, d.rule)))
}

/// Checks that the model is defined at these parameters, by the rule each
/// block declares: every value finite (all blocks first), then `positive`
/// blocks, then `nonnegative` blocks, then `inertia` blocks symmetric (to [`SYMMETRY_TOLERANCE`]
/// relative) and positive definite.
pub fn validate(p: &Params<f64>) -> Result<(), ParamError> {
    let flat = p.to_flat();
    for (block, _) in declared() {
        if entries(&flat, block).iter().any(|v| !v.is_finite()) {
            return Err(ParamError::NotFinite { field: path(block) });
        }
    }
    for (block, _) in declared().filter(|(_, rule)| *rule == Rule::Positive) {
        if let Some(&value) = entries(&flat, block).iter().find(|v| **v <= 0.0) {
            return Err(ParamError::NotPositive {
                field: path(block),
                value,
            });
        }
    }
    for (block, _) in declared().filter(|(_, rule)| *rule == Rule::NonNegative) {
        if let Some(&value) = entries(&flat, block).iter().find(|v| **v < 0.0) {
            return Err(ParamError::Negative {
                field: path(block),
                value,
            });
        }
    }
    for (block, _) in declared().filter(|(_, rule)| *rule == Rule::Inertia) {
        check_inertia(path(block), &Matrix3::from_row_slice(entries(&flat, block)))?;
    }
    Ok(())
}

fn check_inertia(field: String, m: &Matrix3<f64>) -> Result<(), ParamError> {
    let scale = m.amax();
    let asymmetry = (m - m.transpose()).amax();
    if asymmetry > SYMMETRY_TOLERANCE * scale {
        return Err(ParamError::NotSymmetric {
            field,
            relative_asymmetry: asymmetry / scale,
        });
    }
    if nalgebra::Cholesky::new(*m).is_none() {
        return Err(ParamError::NotPositiveDefinite { field });
    }
    Ok(())
}

/// Partial parameters: new values for some blocks, in the order given; the
/// readers of the parameter files check names and lengths.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides(pub Vec<(&'static Block, Vec<f64>)>);

impl Overrides {
    /// `base` with the given blocks replaced, validated.
    pub fn apply(&self, base: &Params<f64>) -> Result<Params<f64>, ParamError> {
        let mut flat = base.to_flat();
        for (block, values) in &self.0 {
            for (slot, v) in entries_mut(&mut flat, block).iter_mut().zip(values) {
                *slot = *v;
            }
        }
        let p = Params::from_flat(&flat);
        validate(&p)?;
        Ok(p)
    }

    /// Whether no block is given.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rejects(p: &Params<f64>, field: &str) -> ParamError {
        match validate(p) {
            Ok(()) => panic!("accepted an invalid {field}"),
            Err(e) => {
                assert!(e.to_string().contains(&format!("`{field}`")), "{e}");
                e
            }
        }
    }

    #[test]
    fn taiji_is_valid_and_matches_its_sources() {
        let p = Params::taiji();
        assert_eq!(validate(&p), Ok(()));
        let [a1, a2] = &p.assemblies;
        let g = core::f64::consts::PI / 6.0;
        let ulp = f64::EPSILON * 0.1;
        assert!((a1.b_s[0] - 0.1 * g.cos()).abs() <= ulp);
        assert!((a1.b_s[1] - 0.1 * g.sin()).abs() <= ulp);
        assert_eq!(a2.b_s[1], -a1.b_s[1]);
        assert_eq!(a1.s_tt[2][2], 1.96 * 4.6759e-6);
        assert_eq!(a2.s_tr[2][0], 6.912e-4 * 7.4642e-6);
        assert_eq!((a1.gamma0, a2.gamma0), (g, -g));
        assert!((crate::frames::mean_motion::<f64>(&p) - 1.991e-7).abs() < 1e-10);
        // Every value has a source.
        assert_eq!(DECLARED.len(), blocks::P.len());
        assert!(DECLARED.iter().all(|d| !d.source.trim().is_empty()));
    }

    #[test]
    fn validate_rejects_non_positive_masses_and_lengths() {
        for (field, value) in [("m_S", 0.0), ("m_M", -1.0), ("mu", 0.0), ("L", -3.0)] {
            let mut p = Params::taiji();
            match field {
                "m_S" => p.m_s = value,
                "m_M" => p.m_m = value,
                "mu" => p.mu = value,
                _ => p.arm_length = value,
            }
            let e = rejects(&p, field);
            assert!(matches!(e, ParamError::NotPositive { .. }));
        }
    }

    #[test]
    fn validate_rejects_non_finite_values() {
        let mut p = Params::taiji();
        p.assemblies[1].s_rt[0][2] = f64::NAN;
        assert!(matches!(
            rejects(&p, "assemblies[1].S_RT"),
            ParamError::NotFinite { .. }
        ));
        let mut p = Params::taiji();
        p.psi_0 = f64::INFINITY;
        rejects(&p, "psi_0");
    }

    #[test]
    fn validate_rejects_bad_inertias() {
        let mut p = Params::taiji();
        p.j_s[0][1] = 1.0;
        assert!(matches!(
            rejects(&p, "J_S"),
            ParamError::NotSymmetric { .. }
        ));
        let mut p = Params::taiji();
        p.j_m[2][2] = -6.912e-4;
        assert!(matches!(
            rejects(&p, "J_M"),
            ParamError::NotPositiveDefinite { .. }
        ));
        // Symmetric, positive diagonal, but indefinite.
        let mut p = Params::taiji();
        p.assemblies[1].j_oa[0][1] = 2.0;
        p.assemblies[1].j_oa[1][0] = 2.0;
        assert!(matches!(
            rejects(&p, "assemblies[1].J_OA"),
            ParamError::NotPositiveDefinite { .. }
        ));
        // Asymmetry within the relative tolerance passes.
        let mut p = Params::taiji();
        p.j_s[0][1] = 1e-11;
        assert_eq!(validate(&p), Ok(()));
    }

    #[test]
    fn overrides_replace_blocks_and_validate() {
        let block = |name| blocks::find(&blocks::P, name).expect("a parameter block");
        let o = Overrides(vec![
            (block("m_S"), vec![500.0]),
            (block("oa2.k_p"), vec![0.5]),
            (block("oa2.b_S"), vec![1.0, 2.0, 3.0]),
        ]);
        let base = Params::taiji();
        let p = o.apply(&base).expect("valid");
        assert_eq!(p.m_s, 500.0);
        assert_eq!(p.assemblies[1].k_p, 0.5);
        assert_eq!(p.assemblies[1].b_s, [1.0, 2.0, 3.0]);
        assert_eq!(p.assemblies[0], base.assemblies[0]);
        assert_eq!(p.mu, base.mu);
        let bad = Overrides(vec![(block("m_M"), vec![-2.0])]);
        assert!(matches!(
            bad.apply(&base),
            Err(ParamError::NotPositive { .. })
        ));
    }
}
