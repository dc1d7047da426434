//! The nominal operating point (docs/model.md section 8) and f there, as a table.

use std::fmt::Write;

use dfacs_layout::names;

use crate::model::Model;
use crate::params::Params;
use crate::state::{NU, NW, NX, STATE_BLOCKS, State};

/// The state, f(0, x0, 0, 0) and units at the operating point of `params`.
pub fn table(params: &Params) -> String {
    let x = State::nominal(params).to_array();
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
        let unit = STATE_BLOCKS
            .iter()
            .find(|b| b.range.contains(&i))
            .map_or("", |b| b.unit);
        let _ = writeln!(
            out,
            "{:<8} {:>24.16e} {:>24.16e}  {unit}",
            names::X[i],
            x[i],
            xdot[i]
        );
    }
    out
}
