//! Seeded random evaluation points (t, x, u, w, p): realistic magnitudes near
//! the Taiji operating point, and exaggerated ones (fast rates, large angles,
//! full inertias, strong couplings) that exercise every term of the model.

use std::f64::consts::PI;

use dfacs_core::params::{NP, Params};
use dfacs_core::state::{Control, Disturbance, NU, NW, NX, State};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// How far from the operating point a random point lies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Regime {
    Realistic,
    Exaggerated,
}

/// One evaluation point of f(t, x, u, w, p).
#[derive(Clone, Debug)]
pub struct Point {
    pub regime: Regime,
    pub t: f64,
    pub x: [f64; NX],
    pub u: [f64; NU],
    pub w: [f64; NW],
    pub params: Params<f64>,
}

/// `count` points from `seed`, alternating realistic and exaggerated.
pub fn points(seed: u64, count: usize) -> Vec<Point> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|k| {
            let regime = if k % 2 == 0 {
                Regime::Realistic
            } else {
                Regime::Exaggerated
            };
            point(&mut rng, regime)
        })
        .collect()
}

fn sym(rng: &mut impl Rng, scale: f64) -> f64 {
    scale * rng.random_range(-1.0..1.0)
}

fn vec3(rng: &mut impl Rng, scale: f64) -> Vector3<f64> {
    Vector3::new(sym(rng, scale), sym(rng, scale), sym(rng, scale))
}

fn mat3(rng: &mut impl Rng, scale: f64) -> Matrix3<f64> {
    Matrix3::from_fn(|_, _| sym(rng, scale))
}

fn rotation(rng: &mut impl Rng, max_angle: f64) -> UnitQuaternion<f64> {
    let axis = vec3(rng, 1.0);
    UnitQuaternion::from_scaled_axis(axis.normalize() * rng.random_range(0.0..max_angle))
}

/// A symmetric positive-definite inertia with eigenvalues in `lo..hi` about random axes.
fn inertia(rng: &mut impl Rng, lo: f64, hi: f64) -> Matrix3<f64> {
    let r = rotation(rng, PI).to_rotation_matrix().into_inner();
    let d = Matrix3::from_diagonal(&Vector3::from_fn(|_, _| rng.random_range(lo..hi)));
    let j = r * d * r.transpose();
    (j + j.transpose()) * 0.5
}

/// Row-major rows of a matrix, the typed views' matrix form.
fn rows(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    core::array::from_fn(|r| core::array::from_fn(|c| m[(r, c)]))
}

fn array3(v: Vector3<f64>) -> [f64; 3] {
    v.into()
}

/// Random parameters, each block drawn in the order of the original
/// layout (so that a seed gives the same point whatever the layout's order).
fn params(rng: &mut impl Rng, regime: Regime) -> Params<f64> {
    let big = regime == Regime::Exaggerated;
    let coupling = if big { 1e3 } else { 1.0 };
    let mut p = Params::from_flat(&[f64::NAN; NP]);
    p.mu = 1.32712440018e20 * (1.0 + sym(rng, 0.01));
    p.a = 1.495978707e11 * (1.0 + sym(rng, 0.1));
    p.arm_length = rng.random_range(1e9..5e9);
    p.theta_l0 = rng.random_range(0.0..2.0 * PI);
    p.psi_0 = rng.random_range(0.0..2.0 * PI);
    p.m_s = rng.random_range(300.0..800.0);
    p.j_s = rows(&if big {
        inertia(rng, 50.0, 600.0)
    } else {
        inertia(rng, 180.0, 230.0)
    });
    p.m_m = rng.random_range(1.5..2.5);
    p.j_m = rows(&if big {
        inertia(rng, 3e-4, 1.2e-3)
    } else {
        inertia(rng, 6.5e-4, 7.5e-4)
    });
    for (a, sign) in p.assemblies.iter_mut().zip([1.0, -1.0]) {
        a.b_s = array3(vec3(rng, 0.5));
        a.b_m = [rng.random_range(0.05..0.4), sym(rng, 0.05), sym(rng, 0.05)];
        a.gamma0 = sign * PI / 6.0 + sym(rng, 0.1);
        a.j_oa = rows(&inertia(rng, 0.3, 4.0));
        a.k_p = rng.random_range(0.0..0.1);
        a.c_p = rng.random_range(0.0..0.2);
        a.s_tt = rows(&(mat3(rng, 3e-6) * coupling)); // [N/m]
        a.s_rt = rows(&(mat3(rng, 1e-9) * coupling)); // [N/rad]
        a.s_tr = rows(&(mat3(rng, 1e-9) * coupling)); // [N m/m]
        a.s_rr = rows(&(mat3(rng, 1e-9) * coupling)); // [N m/rad]
        a.d_tt = rows(&(mat3(rng, 1e-10) * coupling)); // [N s/m]
        a.d_rr = rows(&(mat3(rng, 1e-13) * coupling)); // [N m s/rad]
    }
    p
}

fn quaternion_entries(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

fn point(rng: &mut impl Rng, regime: Regime) -> Point {
    let big = regime == Regime::Exaggerated;
    let params = params(rng, regime);
    let radius = params.arm_length / 3f64.sqrt();
    let phi = 2.0 * PI * f64::from(rng.random_range(0..3u8)) / 3.0;
    let nominal_r = Vector3::new(radius * phi.cos(), radius * phi.sin(), 0.0);
    let (dr, dv, max_angle, rate) = if big {
        (1e7, 10.0, PI, 0.3)
    } else {
        (1e4, 1e-2, 1e-3, 1e-6)
    };
    // SRF nominal of spacecraft 1 (S1 toward the centre, S3 = -C3), then a turn.
    let q_nominal = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(0.0, 0.0, 1.0, 0.0));
    let q_s = q_nominal * rotation(rng, max_angle);
    let (tm_r, tm_v, tm_angle, tm_rate) = if big {
        (2e-3, 1e-4, 0.5, 0.3)
    } else {
        (1e-6, 1e-9, 1e-5, 1e-7)
    };
    let (zeta, dzeta) = if big { (0.5, 0.3) } else { (0.02, 1e-8) };

    let mut x = State::from_flat(&[f64::NAN; NX]);
    x.r_s = array3(nominal_r + vec3(rng, dr));
    x.v_s = array3(vec3(rng, dv));
    x.q_s = quaternion_entries(&q_s);
    x.w_s = array3(vec3(rng, rate));
    for tm in &mut x.tm {
        tm.r_m = array3(vec3(rng, tm_r));
        tm.v_m = array3(vec3(rng, tm_v));
        tm.q_m = quaternion_entries(&rotation(rng, tm_angle));
        tm.w_m = array3(vec3(rng, tm_rate));
    }
    for oa in &mut x.oa {
        oa.zeta = sym(rng, zeta);
        oa.dzeta = sym(rng, dzeta);
    }

    let load = if big { 1e3 } else { 1.0 };
    // Spacecraft force and torque, per-TM force and torque, OA torques.
    let [us, ws] = [
        [1e-4, 1e-5, 1e-9, 1e-11, 1e-4],
        [5e-5, 1e-6, 1e-13, 1e-15, 1e-6],
    ];
    let mut u = Control::from_flat(&[f64::NAN; NU]);
    u.f_t = array3(vec3(rng, us[0] * load));
    u.m_t = array3(vec3(rng, us[1] * load));
    for tm in &mut u.tm {
        tm.f_e = array3(vec3(rng, us[2] * load));
        tm.m_e = array3(vec3(rng, us[3] * load));
    }
    for oa in &mut u.oa {
        oa.tau = sym(rng, us[4] * load);
    }
    let mut w = Disturbance::from_flat(&[f64::NAN; NW]);
    w.f_ds = array3(vec3(rng, ws[0] * load));
    w.m_ds = array3(vec3(rng, ws[1] * load));
    for tm in &mut w.tm {
        tm.f_dm = array3(vec3(rng, ws[2] * load));
        tm.m_dm = array3(vec3(rng, ws[3] * load));
    }
    for oa in &mut w.oa {
        oa.tau_d = sym(rng, ws[4] * load);
    }

    Point {
        regime,
        t: rng.random_range(0.0..3.2e7),
        x: x.to_flat(),
        u: u.to_flat(),
        w: w.to_flat(),
        params,
    }
}
