//! The force and torque inputs of a simulation: the control input u and the
//! disturbance input w (docs/model.md section 4) as functions of time and of the
//! relative state, through two traits and their implementations.
//!
//! - [`ControlLaw`]: u from (t, x). [`ConstantControl`] and [`LinearFeedback`]
//!   implement it; a simulation driver samples a law and holds u between
//!   samples ([`ZeroOrderHold`]), or evaluates it continuously.
//! - [`DisturbanceModel`]: w from (t, x, p), evaluated wherever the
//!   integrator evaluates f (a physical force follows the state).
//!   [`ConstantDisturbance`], [`SolarRadiationPressure`] and their sum
//!   [`Disturbances`] implement it.
//!
//! The solar radiation pressure geometry is generic over the scalar
//! ([`sun_to_spacecraft`], [`srp_load`]), so that dual numbers and wider
//! types can run it.

use core::ops::Range;

use nalgebra::{Quaternion, RealField, Vector3};

use crate::params::Params;
use crate::rotation::{formation_plane, r3, rotation_matrix, small_angles};
use crate::state::{NU, NW, NX};

/// A control law: u from the time and the relative state.
pub trait ControlLaw {
    /// u at (t, x). `&mut` so that a law may keep state between samples.
    fn control(&mut self, t: f64, x: &[f64; NX]) -> [f64; NU];
}

/// A disturbance model: w from the time, the relative state and the
/// parameters. Models are stateless (`&self`): a driver evaluates them
/// inside integrator stages, including rejected ones.
pub trait DisturbanceModel {
    /// w at (t, x).
    fn disturbance(&self, t: f64, x: &[f64; NX], params: &Params) -> [f64; NW];
}

/// A constant control input.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstantControl(pub [f64; NU]);

impl ControlLaw for ConstantControl {
    fn control(&mut self, _t: f64, _x: &[f64; NX]) -> [f64; NU] {
        self.0
    }
}

/// A constant disturbance input.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstantDisturbance(pub [f64; NW]);

impl DisturbanceModel for ConstantDisturbance {
    fn disturbance(&self, _t: f64, _x: &[f64; NX], _params: &Params) -> [f64; NW] {
        self.0
    }
}

/// The sum of several disturbance models (disturbances superpose).
#[derive(Default)]
pub struct Disturbances(pub Vec<Box<dyn DisturbanceModel>>);

impl DisturbanceModel for Disturbances {
    fn disturbance(&self, t: f64, x: &[f64; NX], params: &Params) -> [f64; NW] {
        let mut w = [0.0; NW];
        for model in &self.0 {
            for (sum, term) in w.iter_mut().zip(model.disturbance(t, x, params)) {
                *sum += term;
            }
        }
        w
    }
}

/// What a feedback term reads from the state.
#[derive(Clone, Debug, PartialEq)]
pub enum Feature {
    /// `x[range] - x_ref[range]` (a vector block, or a joint angle or rate).
    Offset(Range<usize>),
    /// The small-angle attitude error `2 vec(q_ref* (x) q)` of the
    /// quaternion at `x[at..at + 4]` from the reference's, taken on the
    /// short way round (`q0 >= 0`) [rad].
    Attitude { at: usize },
}

impl Feature {
    /// Number of entries the feature has.
    pub(crate) fn len(&self) -> usize {
        match self {
            Feature::Offset(range) => range.len(),
            Feature::Attitude { .. } => 3,
        }
    }

    fn value(&self, x: &[f64; NX], x_ref: &[f64; NX]) -> Vec<f64> {
        match self {
            Feature::Offset(range) => range.clone().map(|i| x[i] - x_ref[i]).collect(),
            Feature::Attitude { at } => {
                let q = |v: &[f64; NX]| Quaternion::new(v[*at], v[at + 1], v[at + 2], v[at + 3]);
                attitude_error(&q(x_ref), &q(x)).iter().copied().collect()
            }
        }
    }
}

/// The small-angle attitude error `2 vec(q_ref* (x) q)` of `q` from
/// `q_ref`, in the body frame of `q_ref`, taken on the short way round
/// (`q0 >= 0`: `q` and `-q` are one attitude) [rad].
pub fn attitude_error(q_ref: &Quaternion<f64>, q: &Quaternion<f64>) -> Vector3<f64> {
    let mut error = q_ref.conjugate() * q;
    if error.w < 0.0 {
        error = -error;
    }
    small_angles(&error)
}

/// One term of a linear feedback: `u[input] += gain * feature(x)`.
#[derive(Clone, Debug, PartialEq)]
pub struct FeedbackTerm {
    /// Entries of u the term adds to.
    pub input: Range<usize>,
    /// What it reads from x.
    pub feature: Feature,
    /// Row-major `input.len() x feature.len()` gain, in the units of u per
    /// unit of the feature.
    pub gain: Vec<f64>,
}

/// Linear state feedback about a reference state:
/// `u = u0 + sum_k G_k feature_k(x - x_ref)`. A law of the relative state
/// alone, as the DFACS sensors measure it (test-mass offsets from their
/// housings, attitude from star trackers).
#[derive(Clone, Debug, PartialEq)]
pub struct LinearFeedback {
    /// Constant part of u.
    pub u0: [f64; NU],
    /// The state the features are measured from (the nominal operating point).
    pub x_ref: [f64; NX],
    /// The terms; each gain has `input.len() * feature.len()` entries.
    pub terms: Vec<FeedbackTerm>,
}

impl ControlLaw for LinearFeedback {
    fn control(&mut self, _t: f64, x: &[f64; NX]) -> [f64; NU] {
        let mut u = self.u0;
        for term in &self.terms {
            let feature = term.feature.value(x, &self.x_ref);
            for (row, i) in term.input.clone().enumerate() {
                let gains = term.gain.iter().skip(row * feature.len());
                u[i] += gains.zip(&feature).map(|(g, f)| g * f).sum::<f64>();
            }
        }
        u
    }
}

impl<L: ControlLaw + ?Sized> ControlLaw for Box<L> {
    fn control(&mut self, t: f64, x: &[f64; NX]) -> [f64; NU] {
        (**self).control(t, x)
    }
}

/// A control law sampled every `period` seconds from t = 0 and held in
/// between. The driver calls [`ZeroOrderHold::sample`] at the sample
/// instants [`ZeroOrderHold::instant`] with the accepted state there, and
/// reads [`ZeroOrderHold::held`] inside integrator stages.
pub struct ZeroOrderHold<L> {
    law: L,
    period: f64,
    held: [f64; NU],
}

impl<L: ControlLaw> ZeroOrderHold<L> {
    /// Holds zero until the first sample.
    pub fn new(law: L, period: f64) -> Self {
        Self {
            law,
            period,
            held: [0.0; NU],
        }
    }

    /// Sample instant k, `k T` (no accumulated rounding).
    #[allow(clippy::cast_precision_loss)] // exact below 2^53 samples
    pub fn instant(&self, k: u64) -> f64 {
        k as f64 * self.period
    }

    /// Evaluates the law at a sample instant and holds the result.
    pub fn sample(&mut self, t: f64, x: &[f64; NX]) {
        self.held = self.law.control(t, x);
    }

    /// The held input.
    pub fn held(&self) -> &[f64; NU] {
        &self.held
    }

    /// The sample period [s].
    pub fn period(&self) -> f64 {
        self.period
    }
}

/// Solar radiation pressure at 1 AU, `P = Phi / c` with the solar constant
/// Phi = 1361 W/m^2 [N/m^2] (docs/parameters.md).
pub const SOLAR_PRESSURE_1AU: f64 = 4.54e-6;
/// The astronomical unit (IAU 2012) [m].
pub const ASTRONOMICAL_UNIT: f64 = 1.495978707e11;

/// A flat panel that faces the Sun (normal incidence), the spacecraft's
/// solar array, with specular reflection: absorbed and reflected photons
/// push it along the Sun line with `P A (1 + reflectivity)`.
#[derive(Clone, Debug, PartialEq)]
pub struct SolarRadiationPressure {
    /// Panel area [m^2].
    pub area: f64,
    /// Specular reflectivity, 0 (black) to 1 (mirror) [1].
    pub reflectivity: f64,
    /// Centre of pressure from the spacecraft centre of mass, SRF [m]; the
    /// torque is `r_cp x F`.
    pub centre_of_pressure: Vector3<f64>,
}

/// The Sun-to-spacecraft vector `r_S^I` in SRF components at time t, from
/// the relative state (docs/model.md sections 2-3): `r_S^I = r_O^I + T_C^I r_s`,
/// so in FRF components `T_L^C (a, 0, 0) + r_s`, then `T_C^S` from `q_s`.
/// It never forms heliocentric inertial coordinates.
pub fn sun_to_spacecraft<T: RealField + Copy>(
    t: T,
    r_s: &Vector3<T>,
    q_s: &Quaternion<T>,
    p: &Params,
) -> Vector3<T> {
    let real = |v: f64| nalgebra::convert::<f64, T>(v);
    // T_C^L = P R3(psi_0 + n t).
    let t_cl = formation_plane::<T>() * r3(real(p.psi_0) + real(p.n()) * t);
    let centre = t_cl.transpose() * Vector3::new(real(p.a), T::zero(), T::zero());
    rotation_matrix(q_s).transpose() * (centre + r_s)
}

/// Force and torque on the spacecraft (SRF) of the panel `srp` at
/// `sun_to_sc` (SRF) from the Sun: force `P (1 AU / r)^2 A (1 + rho)` along
/// the anti-Sun direction, torque `r_cp x F`.
pub fn srp_load<T: RealField + Copy>(
    sun_to_sc: &Vector3<T>,
    srp: &SolarRadiationPressure,
) -> (Vector3<T>, Vector3<T>) {
    let real = |v: f64| nalgebra::convert::<f64, T>(v);
    let r = sun_to_sc.norm();
    let au_over_r = real(ASTRONOMICAL_UNIT) / r;
    let magnitude =
        real(SOLAR_PRESSURE_1AU * srp.area * (1.0 + srp.reflectivity)) * au_over_r * au_over_r;
    let force = sun_to_sc * (magnitude / r);
    let torque = srp.centre_of_pressure.map(real).cross(&force);
    (force, torque)
}

impl DisturbanceModel for SolarRadiationPressure {
    fn disturbance(&self, t: f64, x: &[f64; NX], params: &Params) -> [f64; NW] {
        let r_s = Vector3::new(x[0], x[1], x[2]);
        let q_s = Quaternion::new(x[6], x[7], x[8], x[9]);
        let (force, torque) = srp_load(&sun_to_spacecraft(t, &r_s, &q_s, params), self);
        // F_DS and M_DS, the first six entries of w.
        let mut w = [0.0; NW];
        w[..3].copy_from_slice(force.as_slice());
        w[3..6].copy_from_slice(torque.as_slice());
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::State;

    #[test]
    fn feedback_adds_gain_times_offset() {
        let p = Params::taiji();
        let x_ref = State::nominal(&p).to_array();
        let mut law = LinearFeedback {
            u0: [1.0; NU],
            x_ref,
            terms: vec![FeedbackTerm {
                input: 6..8,
                feature: Feature::Offset(13..16),
                gain: vec![1.0, 2.0, 3.0, -1.0, 0.0, 0.5],
            }],
        };
        let mut x = x_ref;
        x[13] += 1e-6;
        x[15] += 2e-6;
        let u = law.control(0.0, &x);
        assert_eq!(u[6], 1.0 + (1e-6 + 6e-6));
        assert_eq!(u[7], 1.0);
        assert_eq!(u[8], 1.0);
    }

    #[test]
    fn attitude_feature_is_the_small_angle_error_either_sign() {
        let p = Params::taiji();
        let x_ref = State::nominal(&p).to_array();
        let feature = Feature::Attitude { at: 6 };
        // A 1 mrad turn about SRF 2 after the nominal attitude.
        let q_ref = Quaternion::new(x_ref[6], x_ref[7], x_ref[8], x_ref[9]);
        let turn = Quaternion::new((5e-4f64).cos(), 0.0, (5e-4f64).sin(), 0.0);
        for sign in [1.0, -1.0] {
            let q = q_ref * turn * sign;
            let mut x = x_ref;
            x[6..10].copy_from_slice(&[q.w, q.i, q.j, q.k]);
            let e = feature.value(&x, &x_ref);
            assert!(e[0].abs() < 1e-18 && e[2].abs() < 1e-18, "{e:?}");
            assert!((e[1] - 2.0 * (5e-4f64).sin()).abs() < 1e-18, "{e:?}");
        }
    }

    #[test]
    fn disturbances_sum() {
        let p = Params::taiji();
        let x = State::nominal(&p).to_array();
        let mut a = [0.0; NW];
        a[18] = 1.0;
        let sum = Disturbances(vec![
            Box::new(ConstantDisturbance(a)),
            Box::new(ConstantDisturbance(a)),
        ]);
        assert_eq!(sum.disturbance(0.0, &x, &p)[18], 2.0);
    }
}
