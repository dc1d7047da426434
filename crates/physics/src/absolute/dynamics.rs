//! The inertial Newton-Euler equations of docs/model.md section 7 (path 2):
//! spacecraft and test masses under two-body gravity and the loads of the
//! force module, the OA about its pivot as in section 6.2.

use nalgebra::Vector3;

use super::transform::{JointFrame, to_relative};
use crate::forces;
use crate::gravity::gravity;
use crate::inputs::Inputs;
use crate::integrate::OdeSystem;
use crate::linalg::{inverse, lift_matrix};
use crate::params::Params;
use crate::rotation::{matrix, rate};
use crate::scalar::Real;
use crate::state::{Control, Disturbance, NX, State, normalize_quaternions, quaternion, vector};

/// The absolute path as an ODE system in the working precision `T`.
///
/// The loads come from the force module fed the relative state, rounded to
/// f64: the same function of the same kind of state as in the relative
/// path. Everything geometric (positions from the Sun, frames, gravity,
/// the Newton-Euler equations) is in `T`.
pub struct AbsolutePath<'a, I: Inputs> {
    /// The model parameters, in f64 as the scenario gives them.
    pub params: &'a Params<f64>,
    /// Where (u, w) come from at each evaluation.
    pub inputs: I,
}

impl<T: Real, I: Inputs> OdeSystem<T, NX> for AbsolutePath<'_, I> {
    fn derivative(&mut self, t: T, abs: &[T; NX]) -> [T; NX] {
        derivative(t, abs, self.params, &mut self.inputs)
    }

    fn project(&self, x: &mut [T; NX]) {
        // q_SI, q_MI sit in the relative layout's quaternion slots.
        normalize_quaternions(x);
    }

    fn entry_name(&self, i: usize) -> String {
        // The absolute state uses the relative layout's slots.
        format!(
            "absolute {}",
            crate::blocks::entry_name(&dfacs_layout::names::X, i)
        )
    }
}

/// dX/dt of the absolute state X at time t.
pub fn derivative<T: Real>(
    t: T,
    abs: &[T; NX],
    p: &Params<f64>,
    inputs: &mut impl Inputs,
) -> [T; NX] {
    let rel = to_relative(t, abs, p);
    let rel_f64 = rel.map(T::to_f64);
    let (u, w) = inputs.at(t.to_f64(), &rel_f64);
    let loads = forces::loads(
        &State::from_flat(&rel_f64),
        &Control::from_flat(&u),
        &Disturbance::from_flat(&w),
        p,
    );
    let lift3 = |v: Vector3<f64>| v.map(T::from_f64);

    let mu = T::from_f64(p.mu);
    let e3 = Vector3::new(T::zero(), T::zero(), T::one());
    let a_state = State::from_flat(abs);
    let rel_state = State::from_flat(&rel);
    let (r_si, q_si, w_si) = (
        vector(a_state.r_s),
        quaternion(a_state.q_s),
        vector(a_state.w_s),
    );
    let t_si = matrix(&q_si);
    let j_s = lift_matrix::<T>(&p.j_s);

    // Spacecraft: m_S a_S = m_S g + T_S^I F_S; J_S dw_SI = M_S - w_SI x J_S w_SI.
    let a_si = gravity(mu, &r_si) + t_si * (lift3(loads.f_s) / T::from_f64(p.m_s));
    let dw_si = inverse(&j_s) * (lift3(loads.m_s) - w_si.cross(&(j_s * w_si)));

    // NaN where nothing below writes: a block this arbiter does not know
    // shows as NaN, never as a silently wrong rate.
    let mut dx = State::from_flat(&[T::from_f64(f64::NAN); NX]);
    dx.r_s = a_state.v_s;
    dx.v_s = a_si.into();
    dx.q_s = rate(&q_si, &w_si).into();
    dx.w_s = dw_si.into();

    let j_m = lift_matrix::<T>(&p.j_m);
    let j_m_inv = inverse(&j_m);
    for (i, l) in loads.assemblies.iter().enumerate() {
        let tm = &a_state.tm[i];
        let joint = JointFrame::of(&a_state.oa[i], &p.assemblies[i]);
        let t_mo = matrix(&quaternion(rel_state.tm[i].q_m));
        let w_mi = vector(tm.w_m);

        // Test mass: m_M a_M = m_M g + T_O^I F_M; J_M dw_MI = T_O^M M_M - w_MI x J_M w_MI.
        let a_mi =
            gravity(mu, &vector(tm.r_m)) + t_si * joint.t_os * (lift3(l.f_m) / T::from_f64(p.m_m));
        let dw_mi = j_m_inv * (t_mo.transpose() * lift3(l.m_m) - w_mi.cross(&(j_m * w_mi)));

        // OA about its pivot axis (section 6.2).
        let j_oa = lift_matrix::<T>(&p.assemblies[i].j_oa);
        let w_oi = joint.w_oi(&w_si);
        let c = joint.carried_acceleration(&w_si, &dw_si);
        let ddzeta =
            (T::from_f64(l.tau_oa) - e3.dot(&w_oi.cross(&(j_oa * w_oi))) - e3.dot(&(j_oa * c)))
                / j_oa[(2, 2)];

        let out = &mut dx.tm[i];
        out.r_m = tm.v_m;
        out.v_m = a_mi.into();
        out.q_m = rate(&quaternion(tm.q_m), &w_mi).into();
        out.w_m = dw_mi.into();
        dx.oa[i].zeta = joint.dzeta;
        dx.oa[i].dzeta = ddzeta;
    }
    dx.to_flat()
}

/// Total momenta (IRF) of an absolute state: spacecraft (its mass includes
/// the OAs), test masses and the OAs' spin about their own centres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Momenta<T: Real> {
    /// `m_S v_S + sum m_M v_M` [kg m/s].
    pub linear: Vector3<T>,
    /// About the Sun (the IRF origin): `sum m r x v` plus the spins
    /// `T_S^I J_S w_SI`, `T_M^I J_M w_MI` and `T_O^I J_OA w_OI` [kg m^2/s].
    pub angular: Vector3<T>,
}

/// The momenta of the absolute state `abs`.
pub fn momenta<T: Real>(abs: &[T; NX], p: &Params<f64>) -> Momenta<T> {
    let (m_s, m_m) = (T::from_f64(p.m_s), T::from_f64(p.m_m));
    let a = State::from_flat(abs);
    let (r_s, v_s, w_si) = (vector(a.r_s), vector(a.v_s), vector(a.w_s));
    let t_si = matrix(&quaternion(a.q_s));
    let mut linear = v_s * m_s;
    let mut angular = r_s.cross(&v_s) * m_s + t_si * (lift_matrix::<T>(&p.j_s) * w_si);
    for (i, tm) in a.tm.iter().enumerate() {
        let (r_m, v_m) = (vector(tm.r_m), vector(tm.v_m));
        let t_mi = matrix(&quaternion(tm.q_m));
        linear += v_m * m_m;
        angular += r_m.cross(&v_m) * m_m + t_mi * (lift_matrix::<T>(&p.j_m) * vector(tm.w_m));
        let joint = JointFrame::of(&a.oa[i], &p.assemblies[i]);
        let j_oa = lift_matrix::<T>(&p.assemblies[i].j_oa);
        angular += t_si * joint.t_os * (j_oa * joint.w_oi(&w_si));
    }
    Momenta { linear, angular }
}

/// What Assumption 3 (docs/model.md section 1) drops, summed over the OAs
/// (IRF): the across-axis part of `J_OA dw_OI + w_OI x J_OA w_OI`, the
/// torque the pivot exerts on the OA with no reaction on the spacecraft.
/// With no external loads it is the rate of change of
/// [`Momenta::angular`]; `dx` is [`derivative`] at `abs`.
pub fn neglected_oa_torque<T: Real>(abs: &[T; NX], dx: &[T; NX], p: &Params<f64>) -> Vector3<T> {
    let (a, rates) = (State::from_flat(abs), State::from_flat(dx));
    let (w_si, dw_si) = (vector(a.w_s), vector(rates.w_s));
    let t_si = matrix(&quaternion(a.q_s));
    let mut total = Vector3::zeros();
    for (i, joint_state) in a.oa.iter().enumerate() {
        let joint = JointFrame::of(joint_state, &p.assemblies[i]);
        let j_oa = lift_matrix::<T>(&p.assemblies[i].j_oa);
        let w_oi = joint.w_oi(&w_si);
        let mut dw_oi = joint.carried_acceleration(&w_si, &dw_si);
        dw_oi[2] += rates.oa[i].dzeta;
        let mut load = j_oa * dw_oi + w_oi.cross(&(j_oa * w_oi));
        load[2] = T::zero();
        total += t_si * joint.t_os * load;
    }
    total
}
