//! The force and torque model of docs/model.md section 5: the internal
//! loads of each assembly (coupling of eq. 21, electrostatic actuation, OA
//! drive and flexure) and what the pivots pass on to the spacecraft. Both
//! the reference (relative path) and the absolute path use it.

use nalgebra::{Matrix3, Vector3};

use crate::linalg::{lift, lift_matrix};
use crate::params::Params;
use crate::rotation::{matrix, r3, small_angles};
use crate::scalar::Real;
use crate::state::{ASSEMBLIES, Control, Disturbance, State, quaternion, vector};

/// All loads of one evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Loads<T: Real> {
    /// `F_S`: force on the spacecraft (SRF).
    pub f_s: Vector3<T>,
    /// `M_S`: torque on the spacecraft about its CoM (SRF).
    pub m_s: Vector3<T>,
    /// Per assembly, index 0 for assembly 1.
    pub assemblies: [AssemblyLoads<T>; ASSEMBLIES],
}

/// One assembly's geometry and loads (section 5), ORF_i components.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AssemblyLoads<T: Real> {
    /// `T_O^S = R3(gamma_i0 + zeta_i)`.
    pub t_os: Matrix3<T>,
    /// `b_S,i` (SRF).
    pub b_s: Vector3<T>,
    /// `rho = b_M + r_M`, TM position from the pivot.
    pub rho: Vector3<T>,
    /// `F_I = F_E + F_C`, internal force on the TM.
    pub f_i: Vector3<T>,
    /// `F_M = F_I + F_DM`, total force on the TM.
    pub f_m: Vector3<T>,
    /// `M_M = M_I + M_DM`, total torque on the TM about its CoM.
    pub m_m: Vector3<T>,
    /// `tau_R = -(M_I + rho x F_I)`, reaction of the TM on the OA about the pivot.
    pub tau_r: Vector3<T>,
    /// `tau_d = tau - k_p zeta - c_p dzeta`, drive on the OA from S.
    pub tau_d: T,
    /// `tau_OA = e3.tau_R + tau_d + tau_D`, axial torque on the OA.
    pub tau_oa: T,
}

/// Rows of the residual acceleration: each test mass's three ORF axes.
pub const RESIDUALS: usize = 3 * ASSEMBLIES;

impl<T: Real> Loads<T> {
    /// The residual acceleration `F_M / m_M` of each test mass along its
    /// ORF axes, row `3 i + axis` for assembly i + 1: the quantity a
    /// drag-free requirement bounds.
    pub fn residual_acceleration(&self, m_m: f64) -> [T; RESIDUALS] {
        let mass = T::from_f64(m_m);
        core::array::from_fn(|r| self.assemblies[r / 3].f_m[r % 3] / mass)
    }
}

/// The loads at state `x` with inputs `u`, `w`.
pub fn loads<T: Real>(
    x: &State<T>,
    u: &Control<T>,
    w: &Disturbance<T>,
    p: &Params<f64>,
) -> Loads<T> {
    let e3 = Vector3::<T>::z();
    let assemblies = core::array::from_fn(|i| assembly_loads(i, x, u, w, p));
    // The pivots pass on the reaction force and the across-axis torque.
    let mut f_s = vector(u.f_t) + vector(w.f_ds);
    let mut m_s = vector(u.m_t) + vector(w.m_ds);
    for l in &assemblies {
        let f_pivot = -(l.t_os * l.f_i);
        let tau_across = l.tau_r - e3 * l.tau_r.z;
        f_s += f_pivot;
        m_s += l.b_s.cross(&f_pivot) + l.t_os * tau_across - e3 * l.tau_d;
    }
    Loads {
        f_s,
        m_s,
        assemblies,
    }
}

fn assembly_loads<T: Real>(
    i: usize,
    x: &State<T>,
    u: &Control<T>,
    w: &Disturbance<T>,
    p: &Params<f64>,
) -> AssemblyLoads<T> {
    let (a, tm, oa) = (&p.assemblies[i], &x.tm[i], &x.oa[i]);
    let (r, v, q) = (vector(tm.r_m), vector(tm.v_m), quaternion(tm.q_m));
    let theta = small_angles(&q);
    let dtheta = matrix(&q) * vector(tm.w_m);
    // Coupling, eq. 21.
    let f_c = lift_matrix::<T>(&a.s_tt) * r
        + lift_matrix::<T>(&a.s_rt) * theta
        + lift_matrix::<T>(&a.d_tt) * v;
    let m_c = lift_matrix::<T>(&a.s_tr) * r
        + lift_matrix::<T>(&a.s_rr) * theta
        + lift_matrix::<T>(&a.d_rr) * dtheta;
    let f_i = vector(u.tm[i].f_e) + f_c;
    let m_i = vector(u.tm[i].m_e) + m_c;
    let rho = lift::<T>(&a.b_m) + r;
    let tau_r = -(m_i + rho.cross(&f_i));
    let tau_d = u.oa[i].tau - T::from_f64(a.k_p) * oa.zeta - T::from_f64(a.c_p) * oa.dzeta;
    AssemblyLoads {
        t_os: r3(T::from_f64(a.gamma0) + oa.zeta),
        b_s: lift(&a.b_s),
        rho,
        f_i,
        f_m: f_i + vector(w.tm[i].f_dm),
        m_m: m_i + vector(w.tm[i].m_dm),
        tau_r,
        tau_d,
        tau_oa: tau_r.z + tau_d + w.oa[i].tau_d,
    }
}
