//! `dfacs nominal`: the nominal operating point (docs/model.md section 8)
//! and f there, as a table.

use std::fmt::Write;

use dfacs_core::blocks::{self, containing};
use dfacs_core::layout::names;
use dfacs_core::model::Model;
use dfacs_core::params::Params;
use dfacs_core::state::{NU, NW, NX, nominal};

/// The state, f(0, x0, 0, 0) and units at the operating point of `params`.
pub fn table(params: &Params<f64>) -> String {
    let x = nominal(params).to_flat();
    let xdot = Model::Generated.rhs(0.0, &x, &[0.0; NU], &[0.0; NW], params);
    let mut out = String::new();
    // Writing to a String cannot fail.
    let _ = writeln!(
        out,
        "Taiji operating point (docs/model.md section 8), t = 0, zero inputs: f is not zero there,\n\
         since the CW-designed formation is not a solution of the two-body problem.\n"
    );
    let _ = writeln!(out, "{:<8} {:>24} {:>24}  unit of x", "state", "x", "xdot");
    for i in 0..NX {
        let unit = containing(&blocks::X, i).map_or("", |b| b.unit);
        let _ = writeln!(
            out,
            "{:<8} {:>24.16e} {:>24.16e}  {unit}",
            blocks::entry_name(&names::X, i),
            x[i],
            xdot[i]
        );
    }
    out
}
