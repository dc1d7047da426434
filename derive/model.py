"""The relative DFACS dynamics of docs/model.md sections 2-6, built in CasADi SX.

Each function below is one building block of the specification; `rhs`
composes them. Section and equation numbers refer to docs/model.md.
"""

import math

import casadi as ca

from layout import CONTROL, DISTURBANCE, PARAMS, STATE, View

SQRT3 = math.sqrt(3.0)
E3 = ca.DM([0.0, 0.0, 1.0])


# --- algebra -----------------------------------------------------------------

def rot3(angle):
    """R3(g): rotation about the third axis (section 2)."""
    c, s = ca.cos(angle), ca.sin(angle)
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


def quat_to_matrix(q):
    """T_B^A of the Hamilton quaternion q of B relative to A, built from q/|q|."""
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    s = 2.0 / (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    return ca.vertcat(
        ca.horzcat(1 - s * (q2 * q2 + q3 * q3), s * (q1 * q2 - q0 * q3), s * (q1 * q3 + q0 * q2)),
        ca.horzcat(s * (q1 * q2 + q0 * q3), 1 - s * (q1 * q1 + q3 * q3), s * (q2 * q3 - q0 * q1)),
        ca.horzcat(s * (q1 * q3 - q0 * q2), s * (q2 * q3 + q0 * q1), 1 - s * (q1 * q1 + q2 * q2)),
    )


def quat_rate(q, w):
    """Eq. 9: dq = 1/2 q (x) (0, w), w the body rate in body components."""
    qv = q[1:4]
    return 0.5 * ca.vertcat(-ca.dot(qv, w), q[0] * w + ca.cross(qv, w))


def inv3(m):
    """Inverse of a general 3x3 matrix by its adjugate."""
    cof = ca.SX(3, 3)
    for r in range(3):
        for c in range(3):
            r1, r2 = [k for k in range(3) if k != r]
            c1, c2 = [k for k in range(3) if k != c]
            cof[r, c] = (-1) ** (r + c) * (m[r1, c1] * m[r2, c2] - m[r1, c2] * m[r2, c1])
    det = m[0, 0] * cof[0, 0] + m[0, 1] * cof[0, 1] + m[0, 2] * cof[0, 2]
    return cof.T / det


def gravity_difference(mu_over_r3, d, r):
    """g(r + d) - g(r) without cancellation: Battin's f(q) form of Encke's method.

    Valid in any frame: d and r in the same components, mu_over_r3 = mu/|r|^3.
    """
    q = ca.dot(d, d + 2 * r) / ca.dot(r, r)
    s = 1 + q
    s32 = s * ca.sqrt(s)
    f = q * (3 + 3 * q + q * q) / (1 + s32)
    return -mu_over_r3 / s32 * (d - f * r)


# --- frames (section 2) --------------------------------------------------------

def formation_frame(t, prm):
    """FRF relative to LVLH and the frame rates of eqs. 3-4.

    Returns T_C^L, w_C (FRF rate relative to IRF, C components), dw_C, and the
    virtual centre's position r_O in C components (|r_O| = a).
    """
    n = ca.sqrt(prm.mu / prm.a**3)
    e_a = ca.DM([0.5, 0.0, SQRT3 / 2])
    e_b = ca.DM([0.0, -1.0, 0.0])
    p_matrix = ca.horzcat(e_a, e_b, ca.cross(e_a, e_b))
    t_cl = ca.mtimes(p_matrix, rot3(prm.psi_0 + n * t))
    w_li_in_c = ca.mtimes(t_cl.T, ca.vertcat(0, 0, n))
    w_cl = ca.vertcat(0, 0, n)
    w_c = w_cl + w_li_in_c  # eq. 3
    dw_c = -ca.cross(w_cl, w_li_in_c)  # eq. 4
    r_o = ca.mtimes(t_cl.T, ca.vertcat(prm.a, 0, 0))
    return n, t_cl, w_c, dw_c, r_o


# --- forces and torques (section 5) -------------------------------------------

def assembly_loads(asm, tm, joint, actuation, drive, external, external_oa):
    """Internal and external loads of one assembly, all in ORF_i."""
    t_mo = quat_to_matrix(tm.q_m)
    theta = 2 * tm.q_m[1:4] / ca.norm_2(tm.q_m)
    dtheta = ca.mtimes(t_mo, tm.w_m)
    f_c = ca.mtimes(asm.s_tt, tm.r_m) + ca.mtimes(asm.s_rt, theta) + ca.mtimes(asm.d_tt, tm.v_m)
    m_c = ca.mtimes(asm.s_tr, tm.r_m) + ca.mtimes(asm.s_rr, theta) + ca.mtimes(asm.d_rr, dtheta)
    f_i, m_i = actuation.f_e + f_c, actuation.m_e + m_c
    rho = asm.b_m + tm.r_m
    tau_r = -(m_i + ca.cross(rho, f_i))
    tau_drive = drive.tau - asm.k_p * joint.zeta - asm.c_p * joint.dzeta
    f_dm, m_dm, tau_d_ext = external.f_dm, external.m_dm, external_oa.tau_d
    return {
        "T_MO": t_mo,
        "rho": rho,
        "F_I": f_i,
        "F_M": f_i + f_dm,
        "M_M": m_i + m_dm,
        "tau_R": tau_r,
        "tau_d": tau_drive,
        "tau_OA": tau_r[2] + tau_drive + tau_d_ext,
    }


def spacecraft_loads(f_t, m_t, f_ds, m_ds, assemblies):
    """F_S, M_S in SRF: the pivots pass on the reaction force and the across-axis torque."""
    f_s, m_s = f_t + f_ds, m_t + m_ds
    for asm, t_os, loads in assemblies:
        f_i_in_s = ca.mtimes(t_os, loads["F_I"])
        tau_r = loads["tau_R"]
        across_axis = tau_r - tau_r[2] * E3
        f_s = f_s - f_i_in_s
        m_s = m_s + ca.cross(asm.b_s, -f_i_in_s) + ca.mtimes(t_os, across_axis) - loads["tau_d"] * E3
    return f_s, m_s


# --- the relative equations (section 6) ----------------------------------------

def oa_acceleration(j_oa, tau_oa, w_oi, w_g, t_so, dw_si, w_si):
    """Item 2: ddzeta and dw_OI, projected on the pivot axis."""
    c = ca.mtimes(t_so, dw_si) - ca.cross(w_g, ca.mtimes(t_so, w_si))
    ddzeta = (tau_oa - ca.cross(w_oi, ca.mtimes(j_oa, w_oi))[2] - ca.mtimes(j_oa, c)[2]) / j_oa[2, 2]
    return ddzeta, ddzeta * E3 + c


def rhs(t, x, u, w, p):
    """f(t, x, u, w, p) of docs/model.md section 6."""
    matrix = lambda entries: ca.reshape(entries, 3, 3).T  # row-major
    prm = PARAMS.view(p, matrix)
    xv, uv, wv = STATE.view(x, matrix), CONTROL.view(u, matrix), DISTURBANCE.view(w, matrix)

    n, t_cl, w_c, dw_c, r_o_in_c = formation_frame(t, prm)
    r_s, v_s, q_s, w_s = xv.r_s, xv.v_s, xv.q_s, xv.w_s
    t_sc = quat_to_matrix(q_s)
    t_cs = t_sc.T
    w_si = w_s + ca.mtimes(t_cs, w_c)  # eq. 6

    # Per assembly: frames, rates and loads.
    per_asm = []
    for i, asm in enumerate(prm.assemblies):
        tm, joint = xv.tm[i], xv.oa[i]
        t_os = rot3(asm.gamma0 + joint.zeta)
        loads = assembly_loads(asm, tm, joint, uv.tm[i], uv.oa[i], wv.tm[i], wv.oa[i])
        per_asm.append((asm, t_os, loads))

    f_s, m_s = spacecraft_loads(uv.f_t, uv.m_t, wv.f_ds, wv.m_ds, per_asm)

    # 1. Spacecraft angular acceleration.
    dw_si = ca.mtimes(inv3(prm.j_s), m_s - ca.cross(w_si, ca.mtimes(prm.j_s, w_si)))

    # 3. Spacecraft orbit (eq. 5), gravity difference in FRF components.
    a_s_grav = gravity_difference(n * n, r_s, r_o_in_c)
    a_s_thrust = f_s / prm.m_s
    dv_s = (a_s_grav + ca.mtimes(t_sc, a_s_thrust)
            - ca.cross(w_c, ca.cross(w_c, r_s)) - ca.cross(dw_c, r_s) - 2 * ca.cross(w_c, v_s))

    # 4. Spacecraft attitude (eqs. 7-9).
    dw_s = dw_si + ca.cross(w_s, ca.mtimes(t_cs, w_c)) - ca.mtimes(t_cs, dw_c)
    dq_s = quat_rate(q_s, w_s)

    # Spacecraft position from the Sun, SRF components; its distance cubed.
    r_sun_to_s_in_c = r_o_in_c + r_s
    r_sun_to_s_in_s = ca.mtimes(t_cs, r_sun_to_s_in_c)
    dist2 = ca.dot(r_sun_to_s_in_c, r_sun_to_s_in_c)
    mu_over_r3 = prm.mu / (dist2 * ca.sqrt(dist2))

    rate = View()
    rate.r_s, rate.v_s, rate.q_s, rate.w_s = v_s, dv_s, dq_s, dw_s
    rate.tm, rate.oa = [], []
    for i, (asm, t_os, loads) in enumerate(per_asm):
        tm, dzeta = xv.tm[i], xv.oa[i].dzeta
        t_so = t_os.T
        t_mo, rho = loads["T_MO"], loads["rho"]
        t_om = t_mo.T
        w_g = dzeta * E3
        w_oi = w_g + ca.mtimes(t_so, w_si)  # eq. 13
        w_mi = tm.w_m + ca.mtimes(t_om, w_oi)  # eq. 17

        # 2. Optical assembly.
        ddzeta, dw_oi = oa_acceleration(asm.j_oa, loads["tau_OA"], w_oi, w_g, t_so, dw_si, w_si)

        # 5. TM orbit (eq. 12), gravity difference in ORF components.
        d_in_o = ca.mtimes(t_so, asm.b_s) + rho
        a_m_grav = gravity_difference(mu_over_r3, d_in_o, ca.mtimes(t_so, r_sun_to_s_in_s))
        dv_m = (a_m_grav + loads["F_M"] / prm.m_m - ca.mtimes(t_so, a_s_thrust)
                - ca.mtimes(t_so, ca.cross(dw_si, asm.b_s)
                            + ca.cross(w_si, ca.cross(w_si, asm.b_s)))
                - 2 * ca.cross(w_oi, tm.v_m) - ca.cross(dw_oi, rho) - ca.cross(w_oi, ca.cross(w_oi, rho)))

        # 6. TM attitude (eqs. 15-16), with the w_g term the paper drops.
        dw_m = (ca.mtimes(inv3(prm.j_m), ca.mtimes(t_om, loads["M_M"]) - ca.cross(w_mi, ca.mtimes(prm.j_m, w_mi)))
                + ca.cross(tm.w_m, ca.mtimes(t_om, w_oi)) - ca.mtimes(t_om, dw_oi))

        tm_rate, joint_rate = View(), View()
        tm_rate.r_m, tm_rate.v_m, tm_rate.q_m, tm_rate.w_m = tm.v_m, dv_m, quat_rate(tm.q_m, tm.w_m), dw_m
        joint_rate.zeta, joint_rate.dzeta = dzeta, ddzeta
        rate.tm.append(tm_rate)
        rate.oa.append(joint_rate)

    return ca.vertcat(*STATE.pack(rate))
