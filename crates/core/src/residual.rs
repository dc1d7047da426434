//! The figure of merit of a closed-loop run, logged while it flies: the
//! residual acceleration of each test mass along each ORF axis at every
//! control sample, and how far each test mass strayed in its housing. Its
//! spectra against the requirement are `dfacs-analysis`'s.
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
    /// Sample instants \[s\].
    pub t: Vec<f64>,
    /// `F_M / m_M` per test mass and ORF axis [m/s^2].
    pub total: [[Vec<f64>; 3]; ASSEMBLIES],
    /// `(F_E + F_C) / m_M` per test mass and ORF axis [m/s^2].
    pub coupling: [[Vec<f64>; 3]; ASSEMBLIES],
    /// Largest |r_M| per ORF axis over the samples, per test mass \[m\].
    pub max_offset: [[f64; 3]; ASSEMBLIES],
}

impl ResidualLog {
    /// Values held per control sample: t, and the total and coupling
    /// accelerations of each test mass on three axes.
    pub const VALUES_PER_SAMPLE: usize = 1 + 2 * 3 * ASSEMBLIES;

    /// A log with room for `samples` samples, so that a run's log is sized
    /// once rather than regrown.
    pub fn with_capacity(samples: usize) -> Self {
        let series =
            || core::array::from_fn(|_| core::array::from_fn(|_| Vec::with_capacity(samples)));
        ResidualLog {
            t: Vec::with_capacity(samples),
            total: series(),
            coupling: series(),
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
        self.t.push(sample.t);
        let residual = l.residual_acceleration(params.m_m);
        for (i, ((total, coupling), tm)) in self
            .total
            .iter_mut()
            .zip(&mut self.coupling)
            .zip(&l.assemblies)
            .enumerate()
        {
            for axis in 0..3 {
                total[axis].push(residual[3 * i + axis]);
                coupling[axis].push(tm.f_i[axis] / params.m_m);
            }
        }
        for (max, tm) in self.max_offset.iter_mut().zip(&x.tm) {
            for (m, r) in max.iter_mut().zip(tm.r_m) {
                *m = m.max(r.abs());
            }
        }
    }
}
