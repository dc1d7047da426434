//! The four outputs of a fused evaluation (f and its Jacobians' nonzeros)
//! and their agreement to rounding with another evaluation's: the tests of
//! the generated code against CasADi's C and CasADi's evaluator share it.

use dfacs_core::model::dense_from_ccs;
use dfacs_core::state::{NU, NW, NX};
use dfacs_generated::rhs_and_jacobians as fused;
use nalgebra::{DMatrix, SMatrix};

use super::{jacobian_error, max_block_scaled_error};

/// f and the nonzeros of df/dx, df/du, df/dw, as `rhs_and_jacobians`
/// writes them (the separate functions write the same sparsities).
pub struct Fused {
    pub xdot: [f64; NX],
    pub jx: [f64; fused::JAC_X_NNZ],
    pub ju: [f64; fused::JAC_U_NNZ],
    pub jw: [f64; fused::JAC_W_NNZ],
}

/// How far two evaluations may differ: f per state block (relative to the
/// block's largest entry), each Jacobian column per row block with a floor
/// of `jacobian_floor` times the row block's largest entry.
pub struct Bounds {
    pub rhs: f64,
    pub jacobian: f64,
    pub jacobian_floor: f64,
}

impl Fused {
    pub fn zeros() -> Self {
        Fused {
            xdot: [0.0; NX],
            jx: [0.0; fused::JAC_X_NNZ],
            ju: [0.0; fused::JAC_U_NNZ],
            jw: [0.0; fused::JAC_W_NNZ],
        }
    }

    /// The four outputs, named, in the order `rhs_and_jacobians` writes them.
    pub fn outputs(&self) -> [(&'static str, &[f64]); 4] {
        [
            ("xdot", &self.xdot),
            ("jac_x", &self.jx),
            ("jac_u", &self.ju),
            ("jac_w", &self.jw),
        ]
    }

    pub fn outputs_mut(&mut self) -> [&mut [f64]; 4] {
        [&mut self.xdot, &mut self.jx, &mut self.ju, &mut self.jw]
    }

    pub fn dense(&self) -> [DMatrix<f64>; 3] {
        let x: SMatrix<f64, NX, NX> =
            dense_from_ccs(&fused::JAC_X_COLIND, &fused::JAC_X_ROW, &self.jx);
        let u: SMatrix<f64, NX, NU> =
            dense_from_ccs(&fused::JAC_U_COLIND, &fused::JAC_U_ROW, &self.ju);
        let w: SMatrix<f64, NX, NW> =
            dense_from_ccs(&fused::JAC_W_COLIND, &fused::JAC_W_ROW, &self.jw);
        [
            DMatrix::from_column_slice(NX, NX, x.as_slice()),
            DMatrix::from_column_slice(NX, NU, u.as_slice()),
            DMatrix::from_column_slice(NX, NW, w.as_slice()),
        ]
    }
}

/// The largest scaled differences (f, Jacobians) of `got` from `want`,
/// asserting `bounds`.
pub fn agreement(got: &Fused, want: &Fused, bounds: &Bounds, what: &str) -> (f64, f64) {
    let (e_rhs, block, i) = max_block_scaled_error(&got.xdot, &want.xdot);
    assert!(
        e_rhs <= bounds.rhs,
        "{what}: xdot[{i}] ({block}) off by {e_rhs:.2e}"
    );
    let mut e_jac = 0.0_f64;
    for (name, (g, w)) in ["x", "u", "w"]
        .into_iter()
        .zip(got.dense().iter().zip(want.dense().iter()))
    {
        let (e, row, col) = jacobian_error(g, w, bounds.jacobian_floor);
        assert!(
            e <= bounds.jacobian,
            "{what}: df/d{name}[{row}, {col}] off by {e:.2e}"
        );
        e_jac = e_jac.max(e);
    }
    (e_rhs, e_jac)
}
