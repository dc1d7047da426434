//! The force and torque model of docs/model.md section 5: the internal loads of
//! each assembly (coupling of eq. 21, electrostatic actuation, OA drive and
//! flexure) and what the pivots pass on to the spacecraft. Both the
//! reference (relative path) and the absolute path use it.

use nalgebra::{Matrix3, RealField, Vector3};

use crate::params::{Assembly, Params};
use crate::rotation::{r3, rotation_matrix, small_angles};
use crate::state::{Control, Disturbance, Joint, State, TestMass};

/// An f64 parameter in the scalar type.
pub(crate) fn real<T: RealField + Copy>(v: f64) -> T {
    nalgebra::convert(v)
}

fn real_vec<T: RealField + Copy>(v: &Vector3<f64>) -> Vector3<T> {
    v.map(real)
}

pub(crate) fn real_mat<T: RealField + Copy>(m: &Matrix3<f64>) -> Matrix3<T> {
    m.map(real)
}

/// All loads of one evaluation.
pub struct Loads<'a, T: RealField> {
    /// `F_S`: force on the spacecraft (SRF).
    pub f_s: Vector3<T>,
    /// `M_S`: torque on the spacecraft about its CoM (SRF).
    pub m_s: Vector3<T>,
    /// Assemblies 1 and 2.
    pub assemblies: [AssemblyLoads<'a, T>; 2],
}

/// The loads at state `x` with inputs `u`, `w`.
pub fn loads<'a, T: RealField + Copy>(
    x: &'a State<T>,
    u: &'a Control<T>,
    w: &'a Disturbance<T>,
    p: &'a Params,
) -> Loads<'a, T> {
    let e3 = Vector3::<T>::z();
    let assemblies = ports(x, u, w, p).map(assembly_loads);
    // The pivots pass on the reaction force and the across-axis torque.
    let mut f_s = u.f_t + w.f_ds;
    let mut m_s = u.m_t + w.m_ds;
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

/// What one assembly i sees of (x, u, w, p).
pub struct Port<'a, T: RealField> {
    pub a: &'a Assembly,
    pub tm: &'a TestMass<T>,
    pub oa: &'a Joint<T>,
    /// `F_E,i`, `M_E,i`, `tau_i`.
    pub f_e: &'a Vector3<T>,
    pub m_e: &'a Vector3<T>,
    pub tau: T,
    /// `F_DM,i`, `M_DM,i`, `tau_D,i`.
    pub f_dm: &'a Vector3<T>,
    pub m_dm: &'a Vector3<T>,
    pub tau_dist: T,
}

fn ports<'a, T: RealField + Copy>(
    x: &'a State<T>,
    u: &'a Control<T>,
    w: &'a Disturbance<T>,
    p: &'a Params,
) -> [Port<'a, T>; 2] {
    let [a1, a2] = &p.assemblies;
    let [tm1, tm2] = &x.tm;
    let [oa1, oa2] = &x.oa;
    let ([fe1, fe2], [me1, me2], [tau1, tau2]) = (&u.f_e, &u.m_e, u.tau);
    let ([fd1, fd2], [md1, md2], [td1, td2]) = (&w.f_dm, &w.m_dm, w.tau_d);
    [
        Port {
            a: a1,
            tm: tm1,
            oa: oa1,
            f_e: fe1,
            m_e: me1,
            tau: tau1,
            f_dm: fd1,
            m_dm: md1,
            tau_dist: td1,
        },
        Port {
            a: a2,
            tm: tm2,
            oa: oa2,
            f_e: fe2,
            m_e: me2,
            tau: tau2,
            f_dm: fd2,
            m_dm: md2,
            tau_dist: td2,
        },
    ]
}

/// One assembly's geometry and loads (section 5), ORF_i components.
pub struct AssemblyLoads<'a, T: RealField> {
    pub port: Port<'a, T>,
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

fn assembly_loads<T: RealField + Copy>(port: Port<'_, T>) -> AssemblyLoads<'_, T> {
    let (a, tm, oa) = (port.a, port.tm, port.oa);
    let theta = small_angles(&tm.q);
    let dtheta = rotation_matrix(&tm.q) * tm.w;
    // Coupling, eq. 21.
    let f_c = real_mat::<T>(&a.s_tt) * tm.r
        + real_mat::<T>(&a.s_rt) * theta
        + real_mat::<T>(&a.d_tt) * tm.v;
    let m_c = real_mat::<T>(&a.s_tr) * tm.r
        + real_mat::<T>(&a.s_rr) * theta
        + real_mat::<T>(&a.d_rr) * dtheta;
    let f_i = port.f_e + f_c;
    let m_i = port.m_e + m_c;
    let rho = real_vec::<T>(&a.b_m) + tm.r;
    let tau_r = -(m_i + rho.cross(&f_i));
    let tau_d = port.tau - real::<T>(a.k_p) * oa.zeta - real::<T>(a.c_p) * oa.dzeta;
    AssemblyLoads {
        t_os: r3(real::<T>(a.gamma0) + oa.zeta),
        b_s: real_vec(&a.b_s),
        rho,
        f_i,
        f_m: f_i + port.f_dm,
        m_m: m_i + port.m_dm,
        tau_r,
        tau_d,
        tau_oa: tau_r.z + tau_d + port.tau_dist,
        port,
    }
}
