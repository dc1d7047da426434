//! Typed state, control and disturbance of the DFACS model and their flat
//! layouts (docs/model.md section 4).
//!
//! The structs are generic over the scalar so that the reference model runs
//! on `f64` and on dual numbers alike; `State` alone means `State<f64>`.
//! Quaternions are Hamilton, scalar first: `Quaternion::new(q0, q1, q2, q3)`
//! (nalgebra's `w, i, j, k`). Flat vectors always store `q0` first.

use core::ops::Range;

use nalgebra::{Quaternion, SVector, Scalar, Vector3};

use crate::params::Params;

/// Length of the state vector x.
pub const NX: usize = 43;
/// Length of the control input u.
pub const NU: usize = 20;
/// Length of the disturbance input w.
pub const NW: usize = 20;

/// A named block of the flat state vector.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Block {
    /// Name as in docs/model.md section 4 (`r_s`, `q_M1`, `dzeta2`, ...).
    pub name: &'static str,
    /// Indices of the block in x.
    pub range: Range<usize>,
    /// SI unit of the block's entries.
    pub unit: &'static str,
}

const fn block(name: &'static str, start: usize, end: usize, unit: &'static str) -> Block {
    Block {
        name,
        range: start..end,
        unit,
    }
}

/// The 16 named blocks of x, in layout order. They tile `0..NX`.
pub const STATE_BLOCKS: [Block; 16] = [
    block("r_s", 0, 3, "m"),
    block("v_s", 3, 6, "m/s"),
    block("q_s", 6, 10, "1"),
    block("w_s", 10, 13, "rad/s"),
    block("r_M1", 13, 16, "m"),
    block("v_M1", 16, 19, "m/s"),
    block("q_M1", 19, 23, "1"),
    block("w_M1", 23, 26, "rad/s"),
    block("r_M2", 26, 29, "m"),
    block("v_M2", 29, 32, "m/s"),
    block("q_M2", 32, 36, "1"),
    block("w_M2", 36, 39, "rad/s"),
    block("zeta1", 39, 40, "rad"),
    block("dzeta1", 40, 41, "rad/s"),
    block("zeta2", 41, 42, "rad"),
    block("dzeta2", 42, 43, "rad/s"),
];

/// Offsets of the per-test-mass blocks in x (TM_1, TM_2).
const TM_BASE: [usize; 2] = [13, 26];
/// Offsets of the per-joint blocks in x (OA_1, OA_2).
const OA_BASE: [usize; 2] = [39, 41];

fn vec3<T: Scalar, const N: usize>(v: &SVector<T, N>, at: usize) -> Vector3<T> {
    v.fixed_rows::<3>(at).into_owned()
}

fn quat<T: Scalar, const N: usize>(v: &SVector<T, N>, at: usize) -> Quaternion<T> {
    // Flat layout is scalar first.
    let [q0, q1, q2, q3] = v.fixed_rows::<4>(at).into_owned().into();
    Quaternion::new(q0, q1, q2, q3)
}

fn pair<T: Scalar, const N: usize>(v: &SVector<T, N>, at: usize) -> [T; 2] {
    v.fixed_rows::<2>(at).into_owned().into()
}

fn put_vec3<T: Scalar, const N: usize>(v: &mut SVector<T, N>, at: usize, a: &Vector3<T>) {
    v.fixed_rows_mut::<3>(at).copy_from(a);
}

fn put_quat<T: Scalar, const N: usize>(v: &mut SVector<T, N>, at: usize, q: &Quaternion<T>) {
    // nalgebra stores (i, j, k, w); the flat layout is (w, i, j, k).
    let [i, j, k, w]: [T; 4] = q.coords.clone().into();
    v.fixed_rows_mut::<4>(at)
        .copy_from(&nalgebra::Vector4::new(w, i, j, k));
}

fn put_pair<T: Scalar, const N: usize>(v: &mut SVector<T, N>, at: usize, a: &T, b: &T) {
    v.fixed_rows_mut::<2>(at)
        .copy_from(&nalgebra::Vector2::new(a.clone(), b.clone()));
}

/// State of test mass TM_i, all relative to its optical assembly frame ORF_i.
#[derive(Clone, Debug, PartialEq)]
pub struct TestMass<T: Scalar = f64> {
    /// `r_M,i`: TM centre of mass from the housing centre, ORF_i [m].
    pub r: Vector3<T>,
    /// `v_M,i`: time derivative of `r` in ORF_i [m/s].
    pub v: Vector3<T>,
    /// `q_M,i`: attitude of MRF_i relative to ORF_i (gives `T_M^O`) [1].
    pub q: Quaternion<T>,
    /// `w_M,i`: angular velocity of MRF_i relative to ORF_i, MRF_i [rad/s].
    pub w: Vector3<T>,
}

/// Joint state of optical assembly OA_i about the pivot axis S3 = O3.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint<T: Scalar = f64> {
    /// `zeta_i`: angle from the nominal `gamma_i0` [rad].
    pub zeta: T,
    /// `dzeta_i`: its rate [rad/s].
    pub dzeta: T,
}

/// The relative state x (43 entries). As a right-hand side it holds dx/dt
/// in the same slots (then `q_s`, `q` hold quaternion rates).
#[derive(Clone, Debug, PartialEq)]
pub struct State<T: Scalar = f64> {
    /// Spacecraft centre of mass from the virtual formation centre, FRF [m].
    pub r_s: Vector3<T>,
    /// Time derivative of `r_s` in FRF [m/s].
    pub v_s: Vector3<T>,
    /// Attitude of SRF relative to FRF (gives `T_S^C`) [1].
    pub q_s: Quaternion<T>,
    /// Angular velocity of SRF relative to FRF, SRF [rad/s].
    pub w_s: Vector3<T>,
    /// Test masses TM_1, TM_2 (index 0 = TM_1).
    pub tm: [TestMass<T>; 2],
    /// Optical-assembly joints OA_1, OA_2 (index 0 = OA_1).
    pub oa: [Joint<T>; 2],
}

impl<T: Scalar> State<T> {
    /// Unpacks the flat layout of docs/model.md section 4.
    pub fn from_vector(x: &SVector<T, NX>) -> Self {
        let tm = TM_BASE.map(|b| TestMass {
            r: vec3(x, b),
            v: vec3(x, b + 3),
            q: quat(x, b + 6),
            w: vec3(x, b + 10),
        });
        let oa = OA_BASE.map(|b| {
            let [zeta, dzeta] = pair(x, b);
            Joint { zeta, dzeta }
        });
        Self {
            r_s: vec3(x, 0),
            v_s: vec3(x, 3),
            q_s: quat(x, 6),
            w_s: vec3(x, 10),
            tm,
            oa,
        }
    }

    /// Packs into the flat layout of docs/model.md section 4.
    pub fn to_vector(&self) -> SVector<T, NX> {
        let mut x = SVector::from_element(self.r_s.x.clone());
        put_vec3(&mut x, 0, &self.r_s);
        put_vec3(&mut x, 3, &self.v_s);
        put_quat(&mut x, 6, &self.q_s);
        put_vec3(&mut x, 10, &self.w_s);
        for (b, tm) in TM_BASE.into_iter().zip(&self.tm) {
            put_vec3(&mut x, b, &tm.r);
            put_vec3(&mut x, b + 3, &tm.v);
            put_quat(&mut x, b + 6, &tm.q);
            put_vec3(&mut x, b + 10, &tm.w);
        }
        for (b, oa) in OA_BASE.into_iter().zip(&self.oa) {
            put_pair(&mut x, b, &oa.zeta, &oa.dzeta);
        }
        x
    }
}

impl State<f64> {
    /// From the flat array (docs/model.md section 4 layout).
    pub fn from_array(x: &[f64; NX]) -> Self {
        Self::from_vector(&SVector::from(*x))
    }

    /// To the flat array (docs/model.md section 4 layout).
    pub fn to_array(&self) -> [f64; NX] {
        self.to_vector().into()
    }

    /// The nominal operating point of spacecraft 1 (docs/model.md section 8):
    /// `r_s = (L/sqrt(3), 0, 0)`, `q_s = (0, 0, 1, 0)`, test masses centred
    /// and aligned, everything else zero.
    pub fn nominal(p: &Params) -> Self {
        let zero = Vector3::zeros();
        let tm = TestMass {
            r: zero,
            v: zero,
            q: Quaternion::new(1.0, 0.0, 0.0, 0.0),
            w: zero,
        };
        let oa = Joint {
            zeta: 0.0,
            dzeta: 0.0,
        };
        // sqrt(L^2/3): one rounding in the square root, unlike L/sqrt(3).
        let radius = (p.arm_length * p.arm_length / 3.0).sqrt();
        Self {
            r_s: Vector3::new(radius, 0.0, 0.0),
            v_s: zero,
            q_s: Quaternion::new(0.0, 0.0, 1.0, 0.0),
            w_s: zero,
            tm: [tm.clone(), tm],
            oa: [oa.clone(), oa],
        }
    }
}

/// Control input u (20 entries).
#[derive(Clone, Debug, PartialEq)]
pub struct Control<T: Scalar = f64> {
    /// `F_T`: thrust force on the spacecraft, SRF [N].
    pub f_t: Vector3<T>,
    /// `M_T`: thrust torque on the spacecraft about its CoM, SRF [N m].
    pub m_t: Vector3<T>,
    /// `F_E,i`: electrostatic force on TM_i, ORF_i [N].
    pub f_e: [Vector3<T>; 2],
    /// `M_E,i`: electrostatic torque on TM_i about its CoM, ORF_i [N m].
    pub m_e: [Vector3<T>; 2],
    /// `tau_i`: drive-motor torque on OA_i about the pivot axis [N m].
    pub tau: [T; 2],
}

/// Disturbance input w (20 entries). External loads: no reaction on S.
#[derive(Clone, Debug, PartialEq)]
pub struct Disturbance<T: Scalar = f64> {
    /// `F_DS`: disturbance force on the spacecraft, SRF [N].
    pub f_ds: Vector3<T>,
    /// `M_DS`: disturbance torque on the spacecraft about its CoM, SRF [N m].
    pub m_ds: Vector3<T>,
    /// `F_DM,i`: disturbance force on TM_i, ORF_i [N].
    pub f_dm: [Vector3<T>; 2],
    /// `M_DM,i`: disturbance torque on TM_i about its CoM, ORF_i [N m].
    pub m_dm: [Vector3<T>; 2],
    /// `tau_D,i`: disturbance torque on OA_i about the pivot axis [N m].
    pub tau_d: [T; 2],
}

/// The common flat layout of u and w: S force 0-2, S torque 3-5, TM_1 force
/// 6-8, TM_1 torque 9-11, TM_2 force 12-14, TM_2 torque 15-17, OA 18, 19.
type Loads<T> = (
    Vector3<T>,
    Vector3<T>,
    [Vector3<T>; 2],
    [Vector3<T>; 2],
    [T; 2],
);

fn unpack_loads<T: Scalar>(v: &SVector<T, NU>) -> Loads<T> {
    (
        vec3(v, 0),
        vec3(v, 3),
        [vec3(v, 6), vec3(v, 12)],
        [vec3(v, 9), vec3(v, 15)],
        pair(v, 18),
    )
}

fn pack_loads<T: Scalar>(
    f_s: &Vector3<T>,
    m_s: &Vector3<T>,
    f_m: &[Vector3<T>; 2],
    m_m: &[Vector3<T>; 2],
    oa: &[T; 2],
) -> SVector<T, NU> {
    let ([f1, f2], [m1, m2], [oa1, oa2]) = (f_m, m_m, oa);
    let mut v = SVector::from_element(oa1.clone());
    put_vec3(&mut v, 0, f_s);
    put_vec3(&mut v, 3, m_s);
    put_vec3(&mut v, 6, f1);
    put_vec3(&mut v, 9, m1);
    put_vec3(&mut v, 12, f2);
    put_vec3(&mut v, 15, m2);
    put_pair(&mut v, 18, oa1, oa2);
    v
}

impl<T: Scalar> Control<T> {
    /// Unpacks the flat layout of u.
    pub fn from_vector(u: &SVector<T, NU>) -> Self {
        let (f_t, m_t, f_e, m_e, tau) = unpack_loads(u);
        Self {
            f_t,
            m_t,
            f_e,
            m_e,
            tau,
        }
    }

    /// Packs into the flat layout of u.
    pub fn to_vector(&self) -> SVector<T, NU> {
        pack_loads(&self.f_t, &self.m_t, &self.f_e, &self.m_e, &self.tau)
    }
}

impl<T: Scalar> Disturbance<T> {
    /// Unpacks the flat layout of w.
    pub fn from_vector(w: &SVector<T, NW>) -> Self {
        let (f_ds, m_ds, f_dm, m_dm, tau_d) = unpack_loads(w);
        Self {
            f_ds,
            m_ds,
            f_dm,
            m_dm,
            tau_d,
        }
    }

    /// Packs into the flat layout of w.
    pub fn to_vector(&self) -> SVector<T, NW> {
        pack_loads(&self.f_ds, &self.m_ds, &self.f_dm, &self.m_dm, &self.tau_d)
    }
}

impl Control<f64> {
    /// No control: all entries zero.
    pub fn zero() -> Self {
        Self::from_vector(&SVector::zeros())
    }

    /// From the flat array.
    pub fn from_array(u: &[f64; NU]) -> Self {
        Self::from_vector(&SVector::from(*u))
    }

    /// To the flat array.
    pub fn to_array(&self) -> [f64; NU] {
        self.to_vector().into()
    }
}

impl Disturbance<f64> {
    /// No disturbance: all entries zero.
    pub fn zero() -> Self {
        Self::from_vector(&SVector::zeros())
    }

    /// From the flat array.
    pub fn from_array(w: &[f64; NW]) -> Self {
        Self::from_vector(&SVector::from(*w))
    }

    /// To the flat array.
    pub fn to_array(&self) -> [f64; NW] {
        self.to_vector().into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp<const N: usize>() -> [f64; N] {
        core::array::from_fn(|i| i as f64 + 0.5)
    }

    #[test]
    fn blocks_tile_the_state() {
        let mut next = 0;
        for b in &STATE_BLOCKS {
            assert_eq!(b.range.start, next, "{}", b.name);
            next = b.range.end;
        }
        assert_eq!(next, NX);
    }

    #[test]
    fn flat_round_trips() {
        let x = ramp::<NX>();
        let s = State::from_array(&x);
        assert_eq!(s.to_array(), x);
        assert_eq!(s.q_s.w, x[6]);
        assert_eq!(s.tm[1].q.w, x[32]);
        assert_eq!(s.tm[1].w.z, x[38]);
        assert_eq!(s.oa[1].dzeta, x[42]);
        let u = ramp::<NU>();
        let c = Control::from_array(&u);
        assert_eq!(c.to_array(), u);
        assert_eq!(c.m_e[0].x, u[9]);
        assert_eq!(c.f_e[1].z, u[14]);
        let d = Disturbance::from_array(&u);
        assert_eq!(d.to_array(), u);
        assert_eq!(d.tau_d[1], u[19]);
    }
}
