//! One interface to the two implementations of f(t, x, u, w, p), for single
//! evaluations: the generated code (the product) and the hand-written
//! reference (its independent check). Integration goes through
//! [`Plant`](crate::plant::Plant), which flattens the parameters once.

use dfacs_generated as generated;
use dfacs_physics::coverage::{self, Unimplemented};
use dfacs_physics::jacobian;
pub use dfacs_physics::jacobian::Jacobians;
use dfacs_physics::params::Params;
use dfacs_physics::reference;
use dfacs_physics::state::{NU, NW, NX};
use nalgebra::SMatrix;

use crate::plant;

/// Which implementation evaluates the model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Model {
    /// The code emitted from the CasADi derivation (`dfacs-generated`).
    #[default]
    Generated,
    /// The hand-written reference, Jacobians by dual numbers.
    Reference,
}

impl Model {
    /// Ok if this implementation holds every block of the generated layout
    /// (the reference refuses blocks added in derive/ alone).
    pub fn check(self) -> Result<(), Unimplemented> {
        match self {
            Model::Generated => Ok(()),
            Model::Reference => coverage::check("the reference"),
        }
    }

    /// xdot = f(t, x, u, w, p).
    pub fn rhs(
        self,
        t: f64,
        x: &[f64; NX],
        u: &[f64; NU],
        w: &[f64; NW],
        params: &Params<f64>,
    ) -> [f64; NX] {
        match self {
            Model::Generated => plant::rhs(t, x, u, w, &params.to_flat()),
            Model::Reference => reference::rhs(t, x, u, w, params),
        }
    }

    /// The exact Jacobians of f at (t, x, u, w).
    pub fn jacobians(
        self,
        t: f64,
        x: &[f64; NX],
        u: &[f64; NU],
        w: &[f64; NW],
        params: &Params<f64>,
    ) -> Jacobians {
        match self {
            Model::Generated => generated_jacobians(t, x, u, w, params),
            Model::Reference => jacobian::reference_jacobians(t, x, u, w, params),
        }
    }
}

/// The generated Jacobians, expanded from their compressed-column nonzeros.
fn generated_jacobians(
    t: f64,
    x: &[f64; NX],
    u: &[f64; NU],
    w: &[f64; NW],
    params: &Params<f64>,
) -> Jacobians {
    use generated::rhs_and_jacobians as fused;
    let p = params.to_flat();
    let mut xdot = [0.0; NX];
    let mut jx = [0.0; fused::JAC_X_NNZ];
    let mut ju = [0.0; fused::JAC_U_NNZ];
    let mut jw = [0.0; fused::JAC_W_NNZ];
    generated::rhs_and_jacobians(t, x, u, w, &p, &mut xdot, &mut jx, &mut ju, &mut jw);
    Jacobians {
        x: dense_from_ccs(&fused::JAC_X_COLIND, &fused::JAC_X_ROW, &jx),
        u: dense_from_ccs(&fused::JAC_U_COLIND, &fused::JAC_U_ROW, &ju),
        w: dense_from_ccs(&fused::JAC_W_COLIND, &fused::JAC_W_ROW, &jw),
    }
}

/// Each structural nonzero of a compressed-column sparsity and its values,
/// as (row, column, value); entries past `row` or `values` are left out.
pub fn ccs_entries<'a>(
    colind: &'a [usize],
    row: &'a [usize],
    values: &'a [f64],
) -> impl Iterator<Item = (usize, usize, f64)> + 'a {
    colind
        .windows(2)
        .enumerate()
        .flat_map(move |(col, bounds)| {
            (bounds[0]..bounds[1]).filter_map(move |k| Some((*row.get(k)?, col, *values.get(k)?)))
        })
}

/// A dense matrix from its compressed-column sparsity and nonzeros; entries
/// outside `R x C` or past `values` are left out.
pub fn dense_from_ccs<const R: usize, const C: usize>(
    colind: &[usize],
    row: &[usize],
    values: &[f64],
) -> SMatrix<f64, R, C> {
    let mut m = SMatrix::zeros();
    for (r, col, v) in ccs_entries(colind, row, values) {
        if r < R && col < C {
            m[(r, col)] = v;
        }
    }
    m
}
