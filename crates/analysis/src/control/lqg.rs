//! The LQG controller of [`super::design`] as a sampled control law on the
//! nonlinear model. At each sample it measures what the spacecraft would
//! measure on board (the spacecraft attitude relative to FRF, each test
//! mass's position and attitude relative to its housing, the OA angles;
//! no rates), updates its estimate of the 34 design states, commands
//! `du = -K dx+`, saturates each command at its actuator's authority, and
//! predicts the next state with the command it applied.

use dfacs_core::inputs::ControlLaw;
use dfacs_core::state::{NU, NX};
use nalgebra::DVector;

use super::design::Design;

/// The controller's state between samples.
pub struct Lqg {
    design: Design,
    /// Each loop input's authority, in the structure's order.
    limits: Vec<f64>,
    /// The estimate of the design state at the next sample, before its
    /// measurement (`dx-`).
    predicted: DVector<f64>,
}

impl Lqg {
    /// Starts from the estimate `dx- = 0` (the nominal state).
    pub fn new(design: Design) -> Self {
        let limits = design
            .structure
            .inputs
            .iter()
            .map(|i| design.spec.limit(i.actuator))
            .collect();
        let predicted = DVector::zeros(design.model.a.nrows());
        Self {
            design,
            limits,
            predicted,
        }
    }

    /// The on-board measurements at state `x`, in the structure's order:
    /// the reduced error coordinates (small-angle attitude errors, offsets).
    pub fn measure(&self, x: &[f64; NX]) -> DVector<f64> {
        let errors = self.design.reduction.error_coordinates(x);
        let s = &self.design.structure;
        DVector::from_iterator(
            s.measured.len(),
            s.measured
                .iter()
                .map(|m| s.states.get(m.index).map_or(f64::NAN, |&r| errors[r])),
        )
    }

    pub fn design(&self) -> &Design {
        &self.design
    }
}

impl ControlLaw for Lqg {
    fn control(&mut self, _t: f64, x: &[f64; NX]) -> [f64; NU] {
        let model = &self.design.model;
        let y = self.measure(x);
        let innovation = y - &model.measure * &self.predicted;
        let filtered = &self.predicted + &self.design.estimator * innovation;
        let mut du = -(&self.design.gain * &filtered);
        for (v, &limit) in du.iter_mut().zip(&self.limits) {
            *v = v.clamp(-limit, limit);
        }
        self.predicted = &model.a * filtered + &model.b * &du + &model.c;
        self.design.full_input(&du)
    }
}
