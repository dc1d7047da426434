//! The figure of merit of a closed-loop run, logged while it flies: the
//! residual acceleration of TM_1 along its sensitive axis (ORF_1 x) at every
//! control sample, and how far each test mass strayed in its housing. Its
//! spectrum against the requirement is `dfacs-analysis`'s.
//!
//! The residual acceleration is the non-gravitational force on TM_1 per
//! unit mass, `F_M / m_M = (F_E + F_C + F_DM) / m_M` (docs/model.md section
//! 5): what a drag-free test mass must keep below the requirement. It is
//! logged at every control sample, where u and the noise change; between
//! samples only the coupling term moves, smoothly, at the loops'
//! bandwidths. Its "coupling" part `(F_E + F_C) / m_M` is what the
//! spacecraft and the loops add (stiffness times the offsets, electrostatic
//! actuation); the rest is the force noise injected on the test mass itself.

use dfacs_physics::forces::loads;
use dfacs_physics::params::Params;
use dfacs_physics::state::{ASSEMBLIES, Control, Disturbance, State};

use crate::simulate::Sample;

/// The samples of one run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ResidualLog {
    /// Sample instants [s].
    pub t: Vec<f64>,
    /// `F_M,x / m_M` of TM_1 [m/s^2].
    pub total: Vec<f64>,
    /// `(F_E + F_C)_x / m_M` of TM_1 [m/s^2].
    pub coupling: Vec<f64>,
    /// Largest |r_M| per ORF axis over the samples, per test mass [m].
    pub max_offset: [[f64; 3]; ASSEMBLIES],
}

impl ResidualLog {
    /// A log with room for `samples` samples, so that a run's log is sized
    /// once rather than regrown.
    pub fn with_capacity(samples: usize) -> Self {
        ResidualLog {
            t: Vec::with_capacity(samples),
            total: Vec::with_capacity(samples),
            coupling: Vec::with_capacity(samples),
            ..Self::default()
        }
    }

    /// Adds one control sample.
    pub fn record(&mut self, sample: &Sample<'_>, params: &Params<f64>) {
        let x = State::from_flat(sample.x);
        let l = loads(
            &x,
            &Control::from_flat(sample.u),
            &Disturbance::from_flat(sample.w),
            params,
        );
        let tm1 = &l.assemblies[0];
        self.t.push(sample.t);
        self.total.push(tm1.f_m.x / params.m_m);
        self.coupling.push(tm1.f_i.x / params.m_m);
        for (max, tm) in self.max_offset.iter_mut().zip(&x.tm) {
            for (m, r) in max.iter_mut().zip(tm.r_m) {
                *m = m.max(r.abs());
            }
        }
    }
}
