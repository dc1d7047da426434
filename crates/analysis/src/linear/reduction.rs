//! The reduced 40-state form: each attitude quaternion of x (43 states)
//! replaced by a three-component small-angle error about the operating
//! attitude.
//!
//! Convention (body-frame error): for an attitude `q` and its operating
//! value `q_op` (unit), the error quaternion is `dq = q_op* (x) q/|q|` and
//! the error angle is `dth = 2 vec(dq)`, docs/model.md section 5's small-angle
//! map applied to `dq`. So `q = q_op (x) (sqrt(1 - |dth|^2/4), dth/2)`
//! exactly, `T_B^A = T_op (I + [dth x])` to first order, and for a test mass
//! at `q_op = (1, 0, 0, 0)` `dth` is the `theta` of the coupling model.
//!
//! The chain rule gives the linear maps between the two forms:
//! `x = x_op + T dx_r` (43 x 40: the derivative of the embedding, quaternion
//! columns `1/2 q_op (x) (0, e_k)`) and `dx_r = T+ dx` (40 x 43: the
//! derivative of the error map at `q_op`, rows `2 vec(q_op* (x) e_j)`), with
//! `T+ T = I`. Then `A_r = T+ A T`, `B_r = T+ B`, `E_r = T+ E`, `c_r = T+ c`
//! are the exact Jacobians of the reduced dynamics `d(dx_r)/dt`: the error
//! map's curvature contributes nothing because quaternion rates are
//! tangent to the sphere (`q_op . dq/dt = 0`).

use core::fmt;
use core::ops::Range;

use dfacs_core::blocks::{self, Kind};
use dfacs_core::layout::names;
use dfacs_core::state::{NX, X_QUATERNIONS};
use nalgebra::{DMatrix, DVector, Quaternion, Vector3};

use super::{Affine, Signal};

/// Length of the reduced state: each quaternion's four entries become three
/// small angles.
pub const NR: usize = NX - X_QUATERNIONS.len();

/// How far an operating quaternion may be from unit length.
pub const UNIT_TOLERANCE: f64 = 1e-12;

/// A named block of the reduced state.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ReducedBlock {
    /// The angles' name of a quaternion block of x (`dth_s`, `dth_M1`),
    /// else the block's own.
    pub name: &'static str,
    /// Indices in the reduced state.
    pub range: Range<usize>,
    /// The block of x it comes from (`q_s` for `dth_s`).
    pub source: &'static str,
    /// Indices of that block in x.
    pub full: Range<usize>,
    /// SI unit of the entries.
    pub unit: &'static str,
}

impl ReducedBlock {
    /// Whether this is an attitude error standing for a quaternion.
    pub fn is_attitude(&self) -> bool {
        self.full.len() == 4
    }
}

/// The blocks of the reduced state, one per block of x in its order; they
/// tile `0..NR`.
pub fn reduced_blocks() -> Vec<ReducedBlock> {
    let mut at = 0;
    blocks::X
        .iter()
        .map(|b| {
            let (name, len, unit) = match (b.kind, b.angles) {
                (Kind::Quaternion, Some(angles)) => (angles, 3, "rad"),
                _ => (b.name, b.len, b.unit),
            };
            let block = ReducedBlock {
                name,
                range: at..at + len,
                source: b.name,
                full: blocks::range(b),
                unit,
            };
            at += len;
            block
        })
        .collect()
}

/// Names and units of the reduced state: an attitude error's entries are
/// `dth_s.1` to `.3`, other entries keep their names in x.
pub fn reduced_states() -> Vec<Signal> {
    let mut states = Vec::with_capacity(NR);
    for block in reduced_blocks() {
        if block.is_attitude() {
            for k in 0..3 {
                states.push(Signal::new(format!("{}_{}", block.name, k + 1), block.unit));
            }
        } else {
            for i in block.full.clone() {
                states.push(Signal::new(blocks::entry_name(&names::X, i), block.unit));
            }
        }
    }
    states
}

/// The reduced block that `block` of x becomes.
pub fn reduced_block(block: &blocks::Block) -> Option<ReducedBlock> {
    reduced_blocks()
        .into_iter()
        .find(|r| r.source == block.name)
}

/// Why the reduction cannot be built.
#[derive(Clone, Debug, PartialEq)]
pub enum ReductionError {
    /// An operating quaternion is not of unit length.
    NotUnit {
        /// The quaternion's block, `q_s` or `q_M1`.
        block: &'static str,
        /// Its norm.
        norm: f64,
    },
}

impl fmt::Display for ReductionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ReductionError::NotUnit { block, norm } => write!(
                f,
                "operating quaternion {block} has length {norm}, not 1 (within {UNIT_TOLERANCE:e})"
            ),
        }
    }
}

impl std::error::Error for ReductionError {}

/// The maps between the full and the reduced state at one operating state.
#[derive(Clone, Debug, PartialEq)]
pub struct Reduction {
    /// `T` (43 x 40): `x = x_op + T dx_r` to first order.
    pub t: DMatrix<f64>,
    /// `T+` (40 x 43): `dx_r = T+ (x - x_op)` to first order; `T+ T = I`.
    pub t_pinv: DMatrix<f64>,
    /// Names and units of the reduced state.
    pub states: Vec<Signal>,
    x_op: [f64; NX],
}

fn quaternion_at(x: &[f64; NX], at: usize) -> Quaternion<f64> {
    Quaternion::new(x[at], x[at + 1], x[at + 2], x[at + 3])
}

fn flat(q: &Quaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

/// The basis quaternion `e_j` (scalar first).
fn basis(j: usize) -> Quaternion<f64> {
    let mut c = [0.0; 4];
    c[j] = 1.0;
    Quaternion::new(c[0], c[1], c[2], c[3])
}

impl Reduction {
    /// The maps at the operating state `x_op`, whose quaternions must be unit.
    pub fn at(x_op: &[f64; NX]) -> Result<Self, ReductionError> {
        let mut t = DMatrix::zeros(NX, NR);
        let mut t_pinv = DMatrix::zeros(NR, NX);
        for block in reduced_blocks() {
            if block.is_attitude() {
                let q_op = quaternion_at(x_op, block.full.start);
                let norm = q_op.norm();
                if norm.is_nan() || (norm - 1.0).abs() > UNIT_TOLERANCE {
                    return Err(ReductionError::NotUnit {
                        block: block.source,
                        norm,
                    });
                }
                let conj = q_op.conjugate();
                for k in 0..3 {
                    // d q / d dth_k = 1/2 q_op (x) (0, e_k)
                    let column = flat(&(q_op * basis(k + 1) * 0.5));
                    for (i, v) in column.into_iter().enumerate() {
                        t[(block.full.start + i, block.range.start + k)] = v;
                    }
                    // d dth_k / d q_j = 2 vec(q_op* (x) e_j)_k
                    for j in 0..4 {
                        t_pinv[(block.range.start + k, block.full.start + j)] =
                            2.0 * flat(&(conj * basis(j)))[k + 1];
                    }
                }
            } else {
                for (r, i) in block.range.clone().zip(block.full.clone()) {
                    t[(i, r)] = 1.0;
                    t_pinv[(r, i)] = 1.0;
                }
            }
        }
        Ok(Self {
            t,
            t_pinv,
            states: reduced_states(),
            x_op: *x_op,
        })
    }

    /// The reduced model `T+ A T`, `T+ B`, `T+ E`, `T+ c`.
    pub fn reduce(&self, full: &Affine) -> Affine {
        Affine {
            a: &self.t_pinv * &full.a * &self.t,
            b: &self.t_pinv * &full.b,
            e: &self.t_pinv * &full.e,
            c: &self.t_pinv * &full.c,
            states: self.states.clone(),
        }
    }

    /// The nonlinear error coordinates of `x`: `x - x_op` outside the
    /// attitudes, `dth = 2 vec(q_op* (x) q/|q|)` for each attitude.
    pub fn error_coordinates(&self, x: &[f64; NX]) -> DVector<f64> {
        let mut dx = DVector::zeros(NR);
        for block in reduced_blocks() {
            if block.is_attitude() {
                let q = quaternion_at(x, block.full.start);
                let dq = quaternion_at(&self.x_op, block.full.start).conjugate() * q / q.norm();
                for (k, v) in [dq.i, dq.j, dq.k].into_iter().enumerate() {
                    dx[block.range.start + k] = 2.0 * v;
                }
            } else {
                for (r, i) in block.range.clone().zip(block.full.clone()) {
                    dx[r] = x[i] - self.x_op[i];
                }
            }
        }
        dx
    }

    /// The state with error coordinates `dx_r`, the inverse of
    /// [`Reduction::error_coordinates`]: attitudes
    /// `q_op (x) (sqrt(1 - |dth|^2/4), dth/2)`, so each `|dth|` must be below 2.
    /// `None` if `dx_r` is not of length 40 or an angle is too large.
    pub fn embed(&self, dx_r: &DVector<f64>) -> Option<[f64; NX]> {
        if dx_r.len() != NR {
            return None;
        }
        let mut x = self.x_op;
        for block in reduced_blocks() {
            if block.is_attitude() {
                let half =
                    Vector3::from_iterator(dx_r.rows(block.range.start, 3).iter().copied()) * 0.5;
                let scalar = (1.0 - half.norm_squared()).sqrt();
                if scalar.is_nan() {
                    return None;
                }
                let q = quaternion_at(&self.x_op, block.full.start)
                    * Quaternion::from_parts(scalar, half);
                x[block.full.clone()].copy_from_slice(&flat(&q));
            } else {
                for (r, i) in block.range.clone().zip(block.full.clone()) {
                    x[i] += dx_r[r];
                }
            }
        }
        Some(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dfacs_core::params::Params;
    use dfacs_core::state::nominal;

    #[test]
    fn blocks_tile_the_reduced_state() {
        let blocks = reduced_blocks();
        let mut next = 0;
        for b in &blocks {
            assert_eq!(b.range.start, next, "{}", b.name);
            assert_eq!(
                b.range.len(),
                if b.is_attitude() { 3 } else { b.full.len() }
            );
            next = b.range.end;
        }
        assert_eq!(next, NR);
        let names: Vec<&str> = blocks
            .iter()
            .filter(|b| b.is_attitude())
            .map(|b| b.name)
            .collect();
        let mut sorted = names.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, ["dth_M1", "dth_M2", "dth_s"]);
    }

    #[test]
    fn names_units_and_maps_at_the_nominal_state() {
        let x = nominal(&Params::taiji()).to_flat();
        let r = Reduction::at(&x).expect("unit quaternions");
        assert_eq!(r.states.len(), NR);
        let reduced = |name: &str| {
            let block = blocks::find(&blocks::X, name).expect("a block of x");
            reduced_block(block).expect("reduced").range.start
        };
        let (dth_s, q_s) = (reduced("q_s"), dfacs_core::layout::index::x::Q_S);
        assert_eq!(r.states[dth_s], Signal::new("dth_s_1", "rad"));
        assert_eq!(r.states[reduced("r_M1")], Signal::new("r_M1_1", "m"));
        assert_eq!(r.states[reduced("dzeta2")], Signal::new("dzeta2", "rad/s"));
        // q_s = (0, 0, 1, 0): a small rotation dth about body axis 1 moves
        // q by q_s (x) (0, dth/2, 0, 0) = (0, 0, 0, -dth/2) in (q0, q1, q2, q3).
        assert_eq!(r.t[(q_s + 3, dth_s)], -0.5);
        assert_eq!(r.t_pinv[(dth_s, q_s + 3)], -2.0);
    }

    #[test]
    fn refuses_a_non_unit_operating_quaternion() {
        let mut x = nominal(&Params::taiji()).to_flat();
        let q_m1 = dfacs_core::layout::index::x::Q_M1;
        x[q_m1] = 1.1;
        assert!(matches!(
            Reduction::at(&x),
            Err(ReductionError::NotUnit { block: "q_M1", .. })
        ));
        x[q_m1] = f64::NAN;
        assert!(Reduction::at(&x).is_err());
    }
}
