//! The force and torque inputs of a simulation: the control input u and the
//! disturbance input w (docs/model.md section 4) as functions of time and
//! of the relative state.
//!
//! - [`Inputs`]: (u, w) at (t, x), what an ODE system of the model asks for;
//!   [`ConstantInputs`] implements it.
//! - [`ControlLaw`]: u from (t, x). [`ConstantControl`] and
//!   [`LinearFeedback`] implement it; a driver samples a law and holds u
//!   between samples ([`ZeroOrderHold`]), or evaluates it continuously.
//! - [`DisturbanceModel`]: w from (t, x, p), evaluated wherever the
//!   integrator evaluates f (a physical force follows the state).
//!   [`ConstantDisturbance`], [`SolarRadiationPressure`] and their sum
//!   [`Disturbances`] implement it.
//!
//! The solar radiation pressure geometry is generic over the scalar
//! ([`sun_to_spacecraft`], [`srp_load`]), so that dual numbers and wider
//! types can run it.

use core::ops::Range;

use nalgebra::{Vector3, Vector4};

use crate::frames::Formation;
use crate::linalg::lift;
use crate::params::Params;
use crate::rotation::{attitude_error, matrix};
use crate::scalar::Real;
use crate::state::{Disturbance, NU, NW, NX, State, quaternion, vector};

/// The inputs at time t as seen from the relative state: (u, w).
pub trait Inputs {
    /// (u, w) at time `t` \[s\] and relative state `x`.
    fn at(&mut self, t: f64, x: &[f64; NX]) -> ([f64; NU], [f64; NW]);
}

/// Inputs that do not change.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantInputs {
    /// The control input, in the layout of u.
    pub u: [f64; NU],
    /// The disturbance input, in the layout of w.
    pub w: [f64; NW],
}

impl Inputs for ConstantInputs {
    fn at(&mut self, _t: f64, _x: &[f64; NX]) -> ([f64; NU], [f64; NW]) {
        (self.u, self.w)
    }
}

/// A control law: u from the time and the relative state.
pub trait ControlLaw {
    /// u at (t, x). `&mut` so that a law may keep state between samples.
    fn control(&mut self, t: f64, x: &[f64; NX]) -> [f64; NU];

    /// What the law holds after its latest evaluation, for a driver that
    /// logs it (measurements, commands, its own state); empty by default.
    fn telemetry(&self) -> &[f64] {
        &[]
    }
}

/// A disturbance model: w from the time, the relative state and the
/// parameters. Models are stateless (`&self`): a driver evaluates them
/// inside integrator stages, including rejected ones.
pub trait DisturbanceModel {
    /// w at (t, x).
    fn disturbance(&self, t: f64, x: &[f64; NX], params: &Params<f64>) -> [f64; NW];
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
    fn disturbance(&self, _t: f64, _x: &[f64; NX], _params: &Params<f64>) -> [f64; NW] {
        self.0
    }
}

/// The sum of several disturbance models (disturbances superpose).
#[derive(Default)]
pub struct Disturbances(pub Vec<Box<dyn DisturbanceModel>>);

impl DisturbanceModel for Disturbances {
    fn disturbance(&self, t: f64, x: &[f64; NX], params: &Params<f64>) -> [f64; NW] {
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
    /// short way round (`q0 >= 0`) \[rad\].
    Attitude {
        /// Index in x of the quaternion's scalar part `q0`.
        at: usize,
    },
}

impl Feature {
    /// Number of entries the feature has.
    pub fn len(&self) -> usize {
        match self {
            Feature::Offset(range) => range.len(),
            Feature::Attitude { .. } => 3,
        }
    }

    /// Whether it has no entries (an empty offset).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn value(&self, x: &[f64; NX], x_ref: &[f64; NX]) -> Vec<f64> {
        match self {
            Feature::Offset(range) => range.clone().map(|i| x[i] - x_ref[i]).collect(),
            Feature::Attitude { at } => {
                let q = |v: &[f64; NX]| {
                    v.get(*at..*at + 4)
                        .map_or(Vector4::from_element(f64::NAN), Vector4::from_column_slice)
                };
                attitude_error(&q(x_ref), &q(x)).iter().copied().collect()
            }
        }
    }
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
                if let Some(slot) = u.get_mut(i) {
                    *slot += gains.zip(&feature).map(|(g, f)| g * f).sum::<f64>();
                }
            }
        }
        u
    }
}

impl<L: ControlLaw + ?Sized> ControlLaw for Box<L> {
    fn control(&mut self, t: f64, x: &[f64; NX]) -> [f64; NU] {
        (**self).control(t, x)
    }

    fn telemetry(&self) -> &[f64] {
        (**self).telemetry()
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

    /// The sample period \[s\].
    pub fn period(&self) -> f64 {
        self.period
    }

    /// The law held.
    pub fn law(&self) -> &L {
        &self.law
    }
}

/// Solar radiation pressure at 1 AU, `P = Phi / c` with the solar constant
/// Phi = 1361 W/m^2 [N/m^2] (docs/parameters.md).
pub const SOLAR_PRESSURE_1AU: f64 = 4.54e-6;
/// The astronomical unit (IAU 2012) \[m\], the distance of [`SOLAR_PRESSURE_1AU`].
pub const ASTRONOMICAL_UNIT: f64 = 1.495978707e11;

/// A flat panel that faces the Sun (normal incidence), the spacecraft's
/// solar array, with specular reflection: absorbed and reflected photons
/// push it along the Sun line with `P A (1 + reflectivity)`.
#[derive(Clone, Debug, PartialEq)]
pub struct SolarRadiationPressure {
    /// Panel area [m^2].
    pub area: f64,
    /// Specular reflectivity, 0 (black) to 1 (mirror) \[1\].
    pub reflectivity: f64,
    /// Centre of pressure from the spacecraft centre of mass, SRF \[m\]; the
    /// torque is `r_cp x F`.
    pub centre_of_pressure: [f64; 3],
}

/// The Sun-to-spacecraft vector `r_S^I` in SRF components at time t, from
/// the relative state (docs/model.md sections 2-3): `r_S^I = r_O^I + T_C^I
/// r_s`, so in FRF components `T_L^C (a, 0, 0) + r_s`, then `T_C^S` from
/// `q_s`. It never forms heliocentric inertial coordinates.
pub fn sun_to_spacecraft<T: Real>(t: T, x: &State<T>, p: &Params<f64>) -> Vector3<T> {
    let centre = Formation::at(t, p).r_o;
    matrix(&quaternion(x.q_s)).transpose() * (centre + vector(x.r_s))
}

/// Force and torque on the spacecraft (SRF) of the panel `srp` at
/// `sun_to_sc` (SRF) from the Sun: force `P (1 AU / r)^2 A (1 + rho)` along
/// the anti-Sun direction, torque `r_cp x F`.
pub fn srp_load<T: Real>(
    sun_to_sc: &Vector3<T>,
    srp: &SolarRadiationPressure,
) -> (Vector3<T>, Vector3<T>) {
    let r = sun_to_sc.dot(sun_to_sc).sqrt();
    let au_over_r = T::from_f64(ASTRONOMICAL_UNIT) / r;
    let magnitude = T::from_f64(SOLAR_PRESSURE_1AU * srp.area * (1.0 + srp.reflectivity))
        * au_over_r
        * au_over_r;
    let force = sun_to_sc * (magnitude / r);
    let torque = lift::<T>(&srp.centre_of_pressure).cross(&force);
    (force, torque)
}

impl DisturbanceModel for SolarRadiationPressure {
    fn disturbance(&self, t: f64, x: &[f64; NX], params: &Params<f64>) -> [f64; NW] {
        let (force, torque) = srp_load(&sun_to_spacecraft(t, &State::from_flat(x), params), self);
        // On the spacecraft: F_DS and M_DS.
        let mut w = Disturbance::from_flat(&[0.0; NW]);
        w.f_ds = force.into();
        w.m_ds = torque.into();
        w.to_flat()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blocks::{self, find};
    use crate::rotation::{from_rotation_vector, mul};
    use crate::state::nominal;

    fn start(blocks: &'static [blocks::Block], name: &str) -> usize {
        find(blocks, name).expect("a block of the layout").start
    }

    #[test]
    fn feedback_adds_gain_times_offset() {
        let p = Params::taiji();
        let x_ref = nominal(&p).to_flat();
        let (e1, r1) = (start(&blocks::U, "F_E1"), start(&blocks::X, "r_M1"));
        let mut law = LinearFeedback {
            u0: [1.0; NU],
            x_ref,
            terms: vec![FeedbackTerm {
                input: e1..e1 + 2,
                feature: Feature::Offset(r1..r1 + 3),
                gain: vec![1.0, 2.0, 3.0, -1.0, 0.0, 0.5],
            }],
        };
        let mut x = x_ref;
        x[r1] += 1e-6;
        x[r1 + 2] += 2e-6;
        let u = law.control(0.0, &x);
        assert_eq!(u[e1], 1.0 + (1e-6 + 6e-6));
        assert_eq!(u[e1 + 1], 1.0);
        assert_eq!(u[e1 + 2], 1.0);
    }

    #[test]
    fn attitude_feature_is_the_small_angle_error_either_sign() {
        let p = Params::taiji();
        let x_ref = nominal(&p).to_flat();
        let at = start(&blocks::X, "q_s");
        let feature = Feature::Attitude { at };
        // A 1 mrad turn about SRF 2 after the nominal attitude.
        let q_ref = Vector4::from_column_slice(&x_ref[at..at + 4]);
        let turn = from_rotation_vector(&Vector3::new(0.0, 1e-3, 0.0));
        for sign in [1.0, -1.0] {
            let q = mul(&q_ref, &turn) * sign;
            let mut x = x_ref;
            x[at..at + 4].copy_from_slice(q.as_slice());
            let e = feature.value(&x, &x_ref);
            assert!(e[0].abs() < 1e-18 && e[2].abs() < 1e-18, "{e:?}");
            assert!((e[1] - 2.0 * (5e-4f64).sin()).abs() < 1e-18, "{e:?}");
        }
    }

    #[test]
    fn disturbances_sum() {
        let p = Params::taiji();
        let x = nominal(&p).to_flat();
        let tau = start(&blocks::W, "tau_D2");
        let mut a = [0.0; NW];
        a[tau] = 1.0;
        let sum = Disturbances(vec![
            Box::new(ConstantDisturbance(a)),
            Box::new(ConstantDisturbance(a)),
        ]);
        assert_eq!(sum.disturbance(0.0, &x, &p)[tau], 2.0);
    }
}
