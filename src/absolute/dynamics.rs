//! The inertial Newton-Euler equations of docs/model.md section 7 (path 2):
//! spacecraft and test masses under two-body gravity and the loads of the
//! force module, the OA about its pivot as in section 6.2.

use nalgebra::Vector3;

use super::algebra::{gravity, inverse, lift, lift_matrix, quat_rate, quat_to_matrix};
use super::transform::{Joint, put, slot, to_relative, vec3, vec4};
use crate::forces;
use crate::integrate::OdeSystem;
use crate::params::Params;
use crate::real::Real;
use crate::relative::{Inputs, normalize_quaternions};
use crate::state::{Control, Disturbance, NX, State};

/// The absolute path as an ODE system in the working precision `T`.
///
/// The loads come from the force module fed the relative state, rounded to
/// f64: the same function of the same kind of state as in the relative
/// path. Everything geometric (positions from the Sun, frames, gravity,
/// the Newton-Euler equations) is in `T`.
pub struct AbsolutePath<'a, I: Inputs> {
    pub params: &'a Params,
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
            dfacs_layout::names::X.get(i).copied().unwrap_or("?")
        )
    }
}

/// dX/dt of the absolute state X at time t.
pub fn derivative<T: Real>(t: T, abs: &[T; NX], p: &Params, inputs: &mut impl Inputs) -> [T; NX] {
    let rel = to_relative(t, abs, p);
    let rel_f64 = rel.map(T::to_f64);
    let (u, w) = inputs.at(t.to_f64(), &rel_f64);
    let state = State::from_array(&rel_f64);
    let (control, disturbance) = (Control::from_array(&u), Disturbance::from_array(&w));
    let loads = forces::loads(&state, &control, &disturbance, p);

    let mu = T::from_f64(p.mu);
    let e3 = Vector3::new(T::zero(), T::zero(), T::one());
    let r_si = vec3(abs, slot::R_S);
    let q_si = vec4(abs, slot::Q_S);
    let w_si = vec3(abs, slot::W_S);
    let t_si = quat_to_matrix(&q_si);
    let j_s = lift_matrix::<T>(&p.j_s);

    // Spacecraft: m_S a_S = m_S g + T_S^I F_S; J_S dw_SI = M_S - w_SI x J_S w_SI.
    let a_si = gravity(mu, &r_si) + t_si * (lift::<T>(&loads.f_s) / T::from_f64(p.m_s));
    let dw_si = inverse(&j_s) * (lift::<T>(&loads.m_s) - w_si.cross(&(j_s * w_si)));

    let mut dx = [T::zero(); NX];
    put(&mut dx, slot::R_S, vec3(abs, slot::V_S).as_slice());
    put(&mut dx, slot::V_S, a_si.as_slice());
    put(&mut dx, slot::Q_S, quat_rate(&q_si, &w_si).as_slice());
    put(&mut dx, slot::W_S, dw_si.as_slice());

    let j_m = lift_matrix::<T>(&p.j_m);
    let j_m_inv = inverse(&j_m);
    for (i, l) in loads.assemblies.iter().enumerate() {
        let at = slot::TM[i];
        let joint = Joint::of(abs, i, p);
        let t_mo = quat_to_matrix(&vec4(&rel, at + 6));
        let w_mi = vec3(abs, at + 10);

        // Test mass: m_M a_M = m_M g + T_O^I F_M; J_M dw_MI = T_O^M M_M - w_MI x J_M w_MI.
        let a_mi = gravity(mu, &vec3(abs, at))
            + t_si * joint.t_os * (lift::<T>(&l.f_m) / T::from_f64(p.m_m));
        let dw_mi = j_m_inv * (t_mo.transpose() * lift::<T>(&l.m_m) - w_mi.cross(&(j_m * w_mi)));

        // OA about its pivot axis (section 6.2).
        let j_oa = lift_matrix::<T>(&p.assemblies[i].j_oa);
        let w_oi = joint.w_oi(&w_si);
        let c = joint.carried_acceleration(&w_si, &dw_si);
        let ddzeta =
            (T::from_f64(l.tau_oa) - e3.dot(&w_oi.cross(&(j_oa * w_oi))) - e3.dot(&(j_oa * c)))
                / j_oa[(2, 2)];

        put(&mut dx, at, vec3(abs, at + 3).as_slice());
        put(&mut dx, at + 3, a_mi.as_slice());
        put(
            &mut dx,
            at + 6,
            quat_rate(&vec4(abs, at + 6), &w_mi).as_slice(),
        );
        put(&mut dx, at + 10, dw_mi.as_slice());
        dx[slot::OA[i]] = joint.dzeta;
        dx[slot::OA[i] + 1] = ddzeta;
    }
    dx
}

impl<T: Real> Joint<T> {
    /// `T_S^O dw_SI - w_g x T_S^O w_SI`: the OA's angular acceleration
    /// (ORF) apart from `ddzeta e3`, carried by the spacecraft.
    fn carried_acceleration(&self, w_si: &Vector3<T>, dw_si: &Vector3<T>) -> Vector3<T> {
        let t_so = self.t_os.transpose();
        let w_g = Vector3::new(T::zero(), T::zero(), self.dzeta);
        t_so * dw_si - w_g.cross(&(t_so * w_si))
    }
}

/// Total momenta (IRF) of an absolute state: spacecraft (its mass includes
/// the OAs), test masses and the OAs' spin about their own centres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Momenta<T: Real> {
    /// `m_S v_S + m_M (v_M1 + v_M2)` [kg m/s].
    pub linear: Vector3<T>,
    /// About the Sun (the IRF origin): `sum m r x v` plus the spins
    /// `T_S^I J_S w_SI`, `T_M^I J_M w_MI` and `T_O^I J_OA w_OI` [kg m^2/s].
    pub angular: Vector3<T>,
}

/// The momenta of the absolute state `abs`.
pub fn momenta<T: Real>(abs: &[T; NX], p: &Params) -> Momenta<T> {
    let (m_s, m_m) = (T::from_f64(p.m_s), T::from_f64(p.m_m));
    let (r_s, v_s) = (vec3(abs, slot::R_S), vec3(abs, slot::V_S));
    let w_si = vec3(abs, slot::W_S);
    let t_si = quat_to_matrix(&vec4(abs, slot::Q_S));
    let mut linear = v_s * m_s;
    let mut angular = r_s.cross(&v_s) * m_s + t_si * (lift_matrix::<T>(&p.j_s) * w_si);
    for (i, &at) in slot::TM.iter().enumerate() {
        let (r_m, v_m) = (vec3(abs, at), vec3(abs, at + 3));
        let t_mi = quat_to_matrix(&vec4(abs, at + 6));
        linear += v_m * m_m;
        angular += r_m.cross(&v_m) * m_m + t_mi * (lift_matrix::<T>(&p.j_m) * vec3(abs, at + 10));
        let joint = Joint::of(abs, i, p);
        let j_oa = lift_matrix::<T>(&p.assemblies[i].j_oa);
        angular += t_si * joint.t_os * (j_oa * joint.w_oi(&w_si));
    }
    Momenta { linear, angular }
}

/// What Assumption 3 (docs/model.md section 1) drops, summed over the OAs (IRF):
/// the across-axis part of `J_OA dw_OI + w_OI x J_OA w_OI`, the torque the
/// pivot exerts on the OA with no reaction on the spacecraft. With no
/// external loads it is the rate of change of [`Momenta::angular`]; `dx` is
/// [`derivative`] at `abs`.
pub fn neglected_oa_torque<T: Real>(abs: &[T; NX], dx: &[T; NX], p: &Params) -> Vector3<T> {
    let w_si = vec3(abs, slot::W_S);
    let dw_si = vec3(dx, slot::W_S);
    let t_si = quat_to_matrix(&vec4(abs, slot::Q_S));
    let mut total = Vector3::zeros();
    for i in 0..2 {
        let joint = Joint::of(abs, i, p);
        let j_oa = lift_matrix::<T>(&p.assemblies[i].j_oa);
        let w_oi = joint.w_oi(&w_si);
        let mut dw_oi = joint.carried_acceleration(&w_si, &dw_si);
        dw_oi[2] += dx[slot::OA[i] + 1];
        let mut load = j_oa * dw_oi + w_oi.cross(&(j_oa * w_oi));
        load[2] = T::zero();
        total += t_si * joint.t_os * load;
    }
    total
}
