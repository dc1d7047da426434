//! The relative path: the generated model as an ODE system in f64, with its
//! inputs and the renormalisation of its quaternions.

use dfacs_generated as generated;

use crate::integrate::OdeSystem;
use crate::params::{NP, Params};
use crate::state::{NU, NW, NX};

/// The inputs at time t as seen from the relative state: (u, w).
pub trait Inputs {
    fn at(&mut self, t: f64, x: &[f64; NX]) -> ([f64; NU], [f64; NW]);
}

/// Inputs that do not change.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantInputs {
    pub u: [f64; NU],
    pub w: [f64; NW],
}

impl Inputs for ConstantInputs {
    fn at(&mut self, _t: f64, _x: &[f64; NX]) -> ([f64; NU], [f64; NW]) {
        (self.u, self.w)
    }
}

/// Where the quaternion blocks start: generated constants, so that the
/// optimiser drops the bounds checks (a search of the block table by name
/// kept them, and with them a panic path in every integrator step;
/// `checks/no-panic`).
const QUATERNIONS: [usize; 3] = dfacs_layout::blocks::X_QUATERNIONS;

/// Renormalises the quaternion blocks of a 43-entry state in place.
pub fn normalize_quaternions<T: crate::real::Real>(x: &mut [T; NX]) {
    for at in QUATERNIONS {
        let q = &mut x[at..at + 4];
        let norm = q.iter().fold(T::zero(), |s, &v| s + v * v).sqrt();
        q.iter_mut().for_each(|v| *v /= norm);
    }
}

/// f(t, x, u, w, p) of the generated model, driven by `inputs`.
pub struct RelativePath<I: Inputs> {
    p: [f64; NP],
    pub inputs: I,
}

impl<I: Inputs> RelativePath<I> {
    pub fn new(params: &Params, inputs: I) -> Self {
        RelativePath {
            p: params.to_flat(),
            inputs,
        }
    }
}

impl<I: Inputs> OdeSystem<f64, NX> for RelativePath<I> {
    fn derivative(&mut self, t: f64, x: &[f64; NX]) -> [f64; NX] {
        let (u, w) = self.inputs.at(t, x);
        let mut xdot = [0.0; NX];
        generated::rhs(t, x, &u, &w, &self.p, &mut xdot);
        xdot
    }

    fn project(&self, x: &mut [f64; NX]) {
        normalize_quaternions(x);
    }

    fn entry_name(&self, i: usize) -> String {
        dfacs_layout::names::X
            .get(i)
            .copied()
            .unwrap_or("?")
            .to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::QUATERNIONS;
    use crate::state::STATE_BLOCKS;

    #[test]
    fn the_quaternion_starts_are_the_q_blocks() {
        let q_blocks: Vec<(usize, usize)> = STATE_BLOCKS
            .iter()
            .filter(|b| b.name.starts_with("q_"))
            .map(|b| (b.range.start, b.range.len()))
            .collect();
        assert_eq!(q_blocks, QUATERNIONS.map(|at| (at, 4)).to_vec());
    }
}
