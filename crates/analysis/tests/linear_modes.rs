//! The modes of the linear model against the physics that predicts them,
//! each prediction computed here from the parameters alone: the orbital
//! modes from the tidal tensor and the formation frame's rotation, the
//! spacecraft attitude modes from the torque-free composite body, the
//! test-mass stiffness modes from K = S_TT / m_M, and the flexure modes
//! of the optical assemblies.
#![allow(
    clippy::expect_used,
    reason = "a test's helpers fail the test as its body does, by panicking"
)]

use dfacs_analysis::linear::modes::{self, Mode};
use dfacs_analysis::linear::reduction::reduced_blocks;
use dfacs_analysis::linear::{Linearization, NR, OperatingPoint, linearize};
use dfacs_core::params::Params;
use dfacs_core::state::State;
use nalgebra::{Complex, DMatrix, Matrix3, Matrix6, Quaternion, UnitQuaternion, Vector3};

/// A parameter matrix (rows) as nalgebra's.
fn m(rows: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| rows[r][c])
}

/// A parameter vector as nalgebra's.
fn v(a: [f64; 3]) -> Vector3<f64> {
    Vector3::from(a)
}

/// The mean motion `n = sqrt(mu/a^3)`.
fn n_of(p: &Params<f64>) -> f64 {
    (p.mu / (p.a * p.a * p.a)).sqrt()
}

fn analyse(params: &Params<f64>, point: &OperatingPoint) -> (Linearization, Vec<Mode>) {
    let lin = linearize(params, point).expect("linearises");
    let modes = modes::analyse(&lin.reduced, &modes::dofs(params)).expect("modal analysis");
    (lin, modes)
}

/// Eigenvalues of the modes whose largest energy share is in one of `dofs`.
fn eigenvalues_of(modes: &[Mode], dofs: &[&str]) -> Vec<Complex<f64>> {
    modes
        .iter()
        .filter(|m| dofs.contains(&m.shares[0].0.as_str()))
        .map(|m| m.eigenvalue)
        .collect()
}

/// Asserts that `got` and `want` are the same multiset within `tol`,
/// pairing each wanted value with the nearest one left.
fn assert_same(got: &[Complex<f64>], want: &[Complex<f64>], tol: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: {got:?} vs {want:?}");
    let mut left = got.to_vec();
    for w in want {
        let (k, g) = left
            .iter()
            .copied()
            .enumerate()
            .min_by(|x, y| (x.1 - w).norm().total_cmp(&(y.1 - w).norm()))
            .expect("as many as wanted");
        assert!(
            (g - w).norm() < tol,
            "{what}: {g} vs {w}, |difference| {:e} (tolerance {tol:e})",
            (g - w).norm()
        );
        left.remove(k);
    }
}

/// Eigenvalues, in units of n, of `[[X, I], [Y, Z]]` (3x3 blocks, rates in
/// s^-1): the similarity with the second half divided by n makes every
/// block of order one.
fn eigenvalues_over_n(m: &DMatrix<f64>, n: f64) -> Vec<Complex<f64>> {
    let s = DMatrix::from_diagonal(&nalgebra::DVector::from_fn(
        6,
        |i, _| if i < 3 { 1.0 } else { n },
    ));
    let s_inv = DMatrix::from_diagonal(&nalgebra::DVector::from_fn(6, |i, _| {
        if i < 3 { 1.0 } else { 1.0 / n }
    }));
    eigenvalues(&(s_inv * m * s / n))
}

fn eigenvalues(m: &DMatrix<f64>) -> Vec<Complex<f64>> {
    faer::Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
        .eigenvalues()
        .expect("converges")
}

fn over_n(v: &[Complex<f64>], n: f64) -> Vec<Complex<f64>> {
    v.iter().map(|l| l / n).collect()
}

fn cross(v: &Vector3<f64>) -> Matrix3<f64> {
    v.cross_matrix()
}

/// `P = [e_a e_b e_a x e_b]` of docs/model.md section 2, by its columns.
fn formation_plane() -> Matrix3<f64> {
    let h = 3f64.sqrt() / 2.0;
    Matrix3::from_columns(&[
        Vector3::new(0.5, 0.0, h),
        Vector3::new(0.0, -1.0, 0.0),
        Vector3::new(h, 0.0, -0.5),
    ])
}

fn r3(g: f64) -> Matrix3<f64> {
    nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), g).into_inner()
}

/// The formation frame at time t: `T_L^C`, `w_C` and `dw_C` in C components
/// (docs/model.md eqs. 3, 4).
fn frame(p: &Params<f64>, t: f64) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
    let n = n_of(p);
    let t_lc = (formation_plane() * r3(p.psi_0 + n * t)).transpose();
    let w_cl = Vector3::new(0.0, 0.0, n);
    let w_li = t_lc * Vector3::new(0.0, 0.0, n);
    (t_lc, w_cl + w_li, -w_cl.cross(&w_li))
}

/// The tidal tensor `mu/r^3 (3 e e^T - I)` at the spacecraft, C components.
fn tidal_tensor(p: &Params<f64>, t: f64, r_s: &Vector3<f64>) -> Matrix3<f64> {
    let (t_lc, _, _) = frame(p, t);
    let r = t_lc * Vector3::new(p.a, 0.0, 0.0) + r_s;
    let e = r.normalize();
    (3.0 * e * e.transpose() - Matrix3::identity()) * (p.mu / r.norm().powi(3))
}

/// The relative orbit linearised by hand (docs/model.md section 6.3 with the
/// spacecraft free): `dv = (G - W^2 - dW) dr - 2 W dv`.
fn orbit_matrix(p: &Params<f64>, t: f64, r_s: &Vector3<f64>) -> Matrix6<f64> {
    let (_, w_c, dw_c) = frame(p, t);
    let w = cross(&w_c);
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&Matrix3::identity());
    m.fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&(tidal_tensor(p, t, r_s) - w * w - cross(&dw_c)));
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-2.0 * w));
    m
}

/// At the virtual centre the tidal tensor is the CW one, and in the formation
/// frame (tilted 60 deg, turning at n about its normal) the frozen-time
/// characteristic polynomial is lambda^2 (lambda^4 + 2 n^2 lambda^2 - 5 n^4):
/// eigenvalues 0 (twice, the along-track drift of CW), +-n sqrt(sqrt 6 - 1)
/// and +-i n sqrt(sqrt 6 + 1), at any time, since the frame turns at a
/// constant rate about an axis fixed in LVLH.
#[test]
fn orbital_modes_at_the_virtual_centre_are_multiples_of_n() {
    let p = Params::taiji();
    let n = n_of(&p);
    let s6 = 6f64.sqrt();
    let real = (s6 - 1.0).sqrt();
    let imag = (s6 + 1.0).sqrt();
    let want = [
        Complex::new(0.0, 0.0),
        Complex::new(0.0, 0.0),
        Complex::new(-real, 0.0),
        Complex::new(real, 0.0),
        Complex::new(0.0, -imag),
        Complex::new(0.0, imag),
    ];
    for t0 in [0.0, 1.0e6, -3.0e6] {
        let mut point = OperatingPoint::nominal(&p, t0);
        let mut x = State::from_flat(&point.x);
        x.r_s = [0.0; 3];
        point.x = x.to_flat();
        let (_, modes) = analyse(&p, &point);
        let got = over_n(&eigenvalues_of(&modes, &["S translation"]), n);
        // The double zero is a Jordan block, which rounding of relative
        // size eps splits by about sqrt(eps) ~ 1e-8 (in units of n).
        assert_same(&got, &want, 1e-6, &format!("lambda/n at t0 = {t0} s"));
    }
}

/// At the nominal position, 1.7e9 m from the centre, the tidal tensor
/// differs from CW's by O(R/a) = 1e-2: the double zero splits into
/// +-0.016 i n and the others move by about 1%. The model's block and its
/// eigenvalues equal the hand linearisation with the exact tensor there.
#[test]
fn orbital_modes_at_the_nominal_point_follow_the_tidal_tensor_there() {
    let p = Params::taiji();
    let n = n_of(&p);
    for t0 in [0.0, 2.5e6] {
        let point = OperatingPoint::nominal(&p, t0);
        let (lin, modes) = analyse(&p, &point);
        let r_s = Vector3::from(State::from_flat(&point.x).r_s);
        let hand = orbit_matrix(&p, t0, &r_s);
        // The (r_s, v_s) rows and columns of the reduced A, wherever the
        // layout puts them.
        let at: Vec<usize> = ["r_s", "v_s"]
            .iter()
            .flat_map(|name| {
                reduced_blocks()
                    .into_iter()
                    .find(|r| r.name == *name)
                    .expect("a reduced block")
                    .range
            })
            .collect();
        let block = lin.reduced.a.select_rows(&at).select_columns(&at);
        for i in 0..6 {
            for j in 0..6 {
                let scale = if i < 3 { 1.0 } else { n * n };
                assert!(
                    (block[(i, j)] - hand[(i, j)]).abs() <= 1e-9 * scale,
                    "t0 = {t0}: A[{i}][{j}] = {} vs {}",
                    block[(i, j)],
                    hand[(i, j)]
                );
            }
        }
        let want = eigenvalues_over_n(&DMatrix::from_column_slice(6, 6, hand.as_slice()), n);
        let got = over_n(&eigenvalues_of(&modes, &["S translation"]), n);
        assert_same(&got, &want, 1e-6, &format!("lambda/n at t0 = {t0} s"));
        // Still multiples of n to O(R/a): near the centre's values.
        let s6 = 6f64.sqrt();
        let centre = [0.0, 0.0, (s6 - 1.0).sqrt(), (s6 + 1.0).sqrt()];
        let radius = r_s.norm() / p.a;
        let mut moduli: Vec<f64> = got.iter().map(|l| l.norm()).collect();
        moduli.sort_by(f64::total_cmp);
        for (m, c) in moduli.iter().step_by(2).skip(1).zip(&centre[2..]) {
            assert!((m - c).abs() < 3.0 * radius, "{m} vs {c}, R/a = {radius:e}");
        }
        assert!(moduli[0] < 3.0 * radius.sqrt(), "{moduli:?}");
    }
}

/// Below the stiffness (1e-3 rad/s) and flexure (5e-2 rad/s) frequencies the
/// spacecraft, both test masses and both optical assemblies turn together as
/// one free body (no gravity-gradient torque on the spacecraft is modelled,
/// but the test masses feel the tidal field at their lever arms). In the
/// error angle `dth` of the spacecraft against the formation frame and
/// `y = dw_SI = w_s + W dth` (`W = [w0 x]`, `w0 = T_C^S w_C`, `|w0| = n`):
///   d(dth)/dt = -W dth + y
///   dy/dt     = (-[dw0 x] + J^-1 K_gg) dth + J^-1 N y
/// with J the composite inertia about the composite centre of mass (the OA
/// adds only its axial inertia, docs/model.md section 1), N the linearised
/// gyroscopic torque (the OA's only along its axis, section 6.2) and K_gg
/// the test masses' gravity-gradient torque. The six eigenvalues are
/// multiples of n set by the inertia ratios.
#[test]
fn attitude_modes_are_those_of_the_composite_body() {
    let p = Params::taiji();
    let n = n_of(&p);
    let point = OperatingPoint::nominal(&p, 0.0);
    let (_, modes) = analyse(&p, &point);
    let x = State::from_flat(&point.x);
    let q_s = Quaternion::new(x.q_s[0], x.q_s[1], x.q_s[2], x.q_s[3]);
    let t_sc = UnitQuaternion::from_quaternion(q_s)
        .to_rotation_matrix()
        .into_inner();
    let t_cs = t_sc.transpose();
    let (_, w_c, dw_c) = frame(&p, 0.0);
    let (w0, dw0) = (t_cs * w_c, t_cs * dw_c);
    let e3 = Vector3::z();

    // Point masses from the spacecraft centre of mass (SRF): S at 0, each
    // test mass at b_S + T_O^S b_M.
    let parallel = |r: &Vector3<f64>| Matrix3::identity() * r.norm_squared() - r * r.transpose();
    let tms: Vec<(Matrix3<f64>, Vector3<f64>)> = p
        .assemblies
        .iter()
        .map(|a| (r3(a.gamma0), v(a.b_s) + r3(a.gamma0) * v(a.b_m)))
        .collect();
    let total = p.m_s + 2.0 * p.m_m;
    let com = tms.iter().map(|(_, r)| r * p.m_m).sum::<Vector3<f64>>() / total;
    let masses: Vec<(f64, Vector3<f64>)> = std::iter::once((p.m_s, -com))
        .chain(tms.iter().map(|(_, r)| (p.m_m, r - com)))
        .collect();
    let rigid = m(&p.j_s)
        + tms
            .iter()
            .map(|(rot, _)| rot * m(&p.j_m) * rot.transpose())
            .sum::<Matrix3<f64>>()
        + masses
            .iter()
            .map(|(m, r)| parallel(r) * *m)
            .sum::<Matrix3<f64>>();
    let axial: f64 = p.assemblies.iter().map(|a| a.j_oa[2][2]).sum();
    let j = rigid + e3 * e3.transpose() * axial;
    // -d(w x J w) = ([J w0 x] - [w0 x] J) dw
    let gyro = |jm: &Matrix3<f64>, w: &Vector3<f64>| cross(&(jm * w)) - cross(w) * jm;
    let mut torque = gyro(&rigid, &w0);
    for a in &p.assemblies {
        let rot = r3(a.gamma0);
        torque +=
            e3 * e3.transpose() * gyro(&m(&a.j_oa), &(rot.transpose() * w0)) * rot.transpose();
    }
    // Tidal torque r x G r of each mass in S components: turning the body by
    // dth turns G relative to it.
    let g_s = t_cs * tidal_tensor(&p, 0.0, &v(x.r_s)) * t_sc;
    let k_gg: Matrix3<f64> = masses
        .iter()
        .map(|(m, r)| (cross(r) * cross(&(g_s * r)) - cross(r) * g_s * cross(r)) * *m)
        .sum();
    let j_inv = j.try_inverse().expect("inertia is invertible");
    let mut hand = DMatrix::zeros(6, 6);
    hand.view_mut((0, 0), (3, 3)).copy_from(&(-cross(&w0)));
    hand.view_mut((0, 3), (3, 3))
        .copy_from(&Matrix3::identity());
    hand.view_mut((3, 0), (3, 3))
        .copy_from(&(-cross(&dw0) + j_inv * k_gg));
    hand.view_mut((3, 3), (3, 3)).copy_from(&(j_inv * torque));
    let want = eigenvalues_over_n(&hand, n);
    let got = over_n(&eigenvalues_of(&modes, &["S attitude"]), n);
    // Neglected: quasi-static deflections of relative size n^2/K ~ 2e-8.
    assert_same(&got, &want, 1e-6, "lambda/n");
}

/// Eigenvalues of a symmetric 3x3, ascending.
fn symmetric_eigenvalues(m: &Matrix3<f64>) -> Vec<f64> {
    let mut v: Vec<f64> = m.symmetric_eigen().eigenvalues.iter().copied().collect();
    v.sort_by(f64::total_cmp);
    v
}

/// The squared eigenvalues of the test-mass translation modes: twelve real
/// eigenvalues in pairs of opposite sign (destabilising stiffness).
fn tm_translation_squares(modes: &[Mode]) -> Vec<f64> {
    let got = eigenvalues_of(modes, &["TM1 translation", "TM2 translation"]);
    assert_eq!(got.len(), 12, "{got:?}");
    assert!(got.iter().all(|l| l.im == 0.0), "real pole pairs: {got:?}");
    assert_eq!(got.iter().filter(|l| l.re > 0.0).count(), 6, "{got:?}");
    let mut squares: Vec<f64> = got.iter().map(|l| l.re * l.re).collect();
    squares.sort_by(f64::total_cmp);
    squares
}

/// With the coupling to rotation removed (`S_RT = S_TR = 0`, both housings
/// at the spacecraft's centre of mass), the test-mass translations obey, in
/// ORF_i, `r_i'' = K r_i + (1/m_S) T_S^Oi sum_j T_Oj^S S_TT,j r_j`: the
/// free spacecraft recoils from both forces. The modes are at
/// `lambda = +-sqrt(eig)` of that 6x6, to the frame and tidal terms of
/// relative size n^2/K ~ 2e-8 that it leaves out.
#[test]
fn tm_translation_modes_are_the_stiffness_roots_with_the_recoil() {
    let mut p = Params::taiji();
    for a in &mut p.assemblies {
        a.s_rt = [[0.0; 3]; 3];
        a.s_tr = [[0.0; 3]; 3];
        a.b_s = [0.0; 3];
        a.b_m = [0.0; 3];
    }
    let (_, modes) = analyse(&p, &OperatingPoint::nominal(&p, 0.0));
    let mut k6 = DMatrix::zeros(6, 6);
    for (i, ai) in p.assemblies.iter().enumerate() {
        for (j, aj) in p.assemblies.iter().enumerate() {
            let recoil = r3(ai.gamma0).transpose() * r3(aj.gamma0) * m(&aj.s_tt) / p.m_s;
            let own = if i == j {
                m(&aj.s_tt) / p.m_m
            } else {
                Matrix3::zeros()
            };
            k6.view_mut((3 * i, 3 * j), (3, 3))
                .copy_from(&(own + recoil));
        }
    }
    let mut want: Vec<f64> = eigenvalues(&k6).iter().map(|l| l.re).collect();
    want.sort_by(f64::total_cmp);
    let got = tm_translation_squares(&modes);
    let k_min = want.iter().copied().fold(f64::INFINITY, f64::min);
    let neglected = n_of(&p) * n_of(&p) / k_min;
    for (pair, w) in got.chunks(2).zip(&want) {
        for g in pair {
            assert!(
                (g / w - 1.0).abs() < 10.0 * neglected,
                "lambda^2 {g:e} vs {w:e}: {:e} (n^2/K = {neglected:e})",
                g / w - 1.0
            );
        }
    }
}

/// The Taiji default: each eigenvalue of `K_TT = S_TT / m_M` appears twice
/// (TM1, TM2) as `lambda^2`, moved by the couplings the test above removes,
/// no more than their first-order sizes: the recoil of the spacecraft from
/// both test masses `2 m_M / m_S`, its rotation under the force at the
/// lever arm `m_M |rho|^2 / J_S,min`, and the rotation-translation
/// stiffness `|K_RT| |K_TR| / (k gap)`, gap the distance to the rotational
/// stiffnesses `K_RR`.
#[test]
fn tm_translation_modes_of_the_default_are_near_sqrt_k() {
    let p = Params::taiji();
    let (_, modes) = analyse(&p, &OperatingPoint::nominal(&p, 0.0));
    let got = tm_translation_squares(&modes);
    let a = &p.assemblies[0];
    let b = &p.assemblies[1];
    assert_eq!(
        (a.s_tt, a.s_rt, a.s_tr, a.s_rr),
        (b.s_tt, b.s_rt, b.s_tr, b.s_rr)
    );
    let k = symmetric_eigenvalues(&(m(&a.s_tt) / p.m_m));
    let j_inv = m(&p.j_m).try_inverse().expect("invertible");
    let k_rr =
        symmetric_eigenvalues(&(0.5 * (j_inv * m(&a.s_rr) + (j_inv * m(&a.s_rr)).transpose())));
    let k_rt = (m(&a.s_rt) / p.m_m).norm();
    let k_tr = (j_inv * m(&a.s_tr)).norm();
    let lever = p
        .assemblies
        .iter()
        .map(|a| (v(a.b_s) + r3(a.gamma0) * v(a.b_m)).norm_squared())
        .fold(0.0, f64::max);
    let j_min = symmetric_eigenvalues(&m(&p.j_s))[0];
    let mut matched = [0; 3];
    for g in &got {
        let (i, kk) = k
            .iter()
            .enumerate()
            .min_by(|x, y| (g - x.1).abs().total_cmp(&(g - y.1).abs()))
            .expect("three stiffnesses");
        matched[i] += 1;
        let gap = k_rr
            .iter()
            .map(|r| (r - kk).abs())
            .fold(f64::INFINITY, f64::min);
        let bound = 2.0 * p.m_m / p.m_s + p.m_m * lever / j_min + k_rt * k_tr / (kk * gap);
        assert!(
            (g / kk - 1.0).abs() < bound,
            "lambda^2 {g:e} vs K {kk:e}: {:e}, bound {bound:e}",
            g / kk - 1.0
        );
    }
    // Each stiffness twice per sign: TM1 and TM2, growing and decaying.
    assert_eq!(matched, [4, 4, 4], "{got:?} vs {k:?}");
    let (low, high) = (got[0].sqrt(), got[11].sqrt());
    assert!(low > 1.3e-3 && high < 2.3e-3, "{low:e} .. {high:e} rad/s");
}

/// The optical assemblies on their flexures: the antisymmetric mode
/// (`zeta1 = -zeta2`, the spacecraft still) at `sqrt(k_p / J_OA,33)`, the
/// symmetric one at `sqrt(k_p (1/J_OA,33 + 2/J_S,33))` as the spacecraft
/// turns back. Far above the stiffness frequencies the test masses stay
/// behind, free; what that leaves out is of relative size
/// `(K/omega^2) (m_M |b_M|^2 / J_OA,33)` in omega^2.
#[test]
fn flexure_modes_of_the_optical_assemblies() {
    let p = Params::taiji();
    let (_, modes) = analyse(&p, &OperatingPoint::nominal(&p, 0.0));
    let a = &p.assemblies[0];
    assert_eq!((a.k_p, a.j_oa), (p.assemblies[1].k_p, p.assemblies[1].j_oa));
    let (k_p, j_oa) = (a.k_p, m(&a.j_oa)[(2, 2)]);
    let antisymmetric = (k_p / j_oa).sqrt();
    let symmetric = (k_p * (1.0 / j_oa + 2.0 / m(&p.j_s)[(2, 2)])).sqrt();
    let mut got = eigenvalues_of(&modes, &["OA1 angle", "OA2 angle"]);
    assert_eq!(got.len(), 4, "{got:?}");
    got.sort_by(|x, y| x.im.abs().total_cmp(&y.im.abs()));
    let k_max = symmetric_eigenvalues(&(m(&a.s_tt) / p.m_m))
        .into_iter()
        .chain(symmetric_eigenvalues(&(m(&a.s_rr) / m(&p.j_m)[(0, 0)])))
        .fold(0.0, f64::max);
    let neglected = k_max / antisymmetric.powi(2) * p.m_m * v(a.b_m).norm_squared() / j_oa;
    for (pair, w) in got.chunks(2).zip([antisymmetric, symmetric]) {
        for g in pair {
            assert!(g.re.abs() < 1e-9 * w, "undamped: {g}");
            assert!(
                (g.im.abs() / w - 1.0).abs() < neglected,
                "{g} vs {w}: {:e}, neglected {neglected:e}",
                g.im.abs() / w - 1.0
            );
        }
    }
}

/// Every eigenpair satisfies `A v = lambda v` to rounding, measured after
/// the diagonal similarity that balances A (the vectors have entries from
/// metres to radians per second, so the plain residual would compare
/// unlike things), and the eigenvalues of a real matrix come in conjugate
/// pairs.
#[test]
fn eigenpairs_satisfy_the_eigen_equation() {
    let p = Params::taiji();
    let (lin, modes) = analyse(&p, &OperatingPoint::nominal(&p, 0.0));
    assert_eq!(modes.len(), NR);
    let mut balanced = lin.reduced.a.clone();
    let d = nalgebra::linalg::balancing::balance_parlett_reinsch(&mut balanced);
    let a = balanced.map(|v| Complex::new(v, 0.0));
    let scale = balanced.norm();
    for m in &modes {
        let l = m.eigenvalue;
        let v = nalgebra::DVector::from_fn(d.len(), |i, _| m.vector[i] / d[i]);
        let residual = (&a * &v - &v * l).norm() / (scale * v.norm());
        assert!(residual < 1e-13, "lambda {l}: residual {residual:e}");
        assert!((m.vector.norm() - 1.0).abs() < 1e-14);
        assert!(
            modes.iter().any(|o| o.eigenvalue == l.conj()),
            "conjugate of {l}"
        );
    }
}
