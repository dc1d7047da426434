//! Modal analysis: eigenvalues of A with frequency, damping or e-folding
//! time, each labelled by the degrees of freedom that carry its energy.
//!
//! Eigenvalues and eigenvectors come from faer's eigendecomposition of the
//! balanced matrix: a diagonal similarity by powers of two, exact, which
//! evens out rows and columns whose units differ by many decades, without
//! which the slow (orbital, 1e-7 rad/s) eigenvalues of a matrix with unit
//! entries (dr/dt = v) lose several digits. (nalgebra's Schur iteration has
//! no exceptional shifts and stalls on blocks of this model, such as the
//! spacecraft attitude block with its quartet +-a +-ib.) A mode is labelled by the
//! share of each degree of freedom in `rate^H M rate + |lambda|^2 pos^H M pos`,
//! with M its mass or inertia: twice the kinetic energy for an oscillation,
//! and a measure that compares metres and radians physically.

use core::fmt;
use core::ops::Range;

use dfacs_core::blocks::{self, Block};
use dfacs_core::params::Params;
use dfacs_core::state::ASSEMBLIES;
use nalgebra::linalg::balancing;
use nalgebra::{Complex, DMatrix, DVector};

use super::Affine;
use super::reduction::reduced_block;

/// A mechanical degree of freedom of the reduced state.
#[derive(Clone, Debug, PartialEq)]
pub struct Dof {
    /// `S translation`, `TM1 attitude`, `OA2 angle`, ...
    pub name: String,
    /// Its coordinates in the reduced state.
    pub position: Range<usize>,
    /// Their rates.
    pub rate: Range<usize>,
    /// Mass or inertia matrix [kg or kg m^2], `position.len()` square.
    pub inertia: DMatrix<f64>,
}

/// The reduced-state range of the x block `select` picks, if there is one.
fn range_of(select: impl Fn(&Block) -> bool) -> Option<Range<usize>> {
    let block = blocks::X.iter().find(|b| select(b))?;
    reduced_block(block).map(|r| r.range)
}

/// A block of the group `group`, instance `instance`, member `key`.
fn member(group: &'static str, instance: usize, key: &'static str) -> impl Fn(&Block) -> bool {
    move |b| {
        b.member
            .is_some_and(|m| m.group == group && m.instance == instance && m.key == key)
    }
}

fn named(name: &'static str) -> impl Fn(&Block) -> bool {
    move |b| b.name == name
}

/// The degrees of freedom of the reduced state: the spacecraft, each test
/// mass and each optical assembly about its pivot axis. A degree of freedom
/// whose blocks the layout lacks is left out (the test below sees it).
pub fn dofs(params: &Params<f64>) -> Vec<Dof> {
    let m3 = |rows: &[[f64; 3]; 3]| DMatrix::from_fn(3, 3, |r, c| rows[r][c]);
    let mass = |m: f64| DMatrix::identity(3, 3) * m;
    let mut out = Vec::new();
    let mut dof =
        |name: String, position: Option<Range<usize>>, rate: Option<Range<usize>>, inertia| {
            if let (Some(position), Some(rate)) = (position, rate) {
                out.push(Dof {
                    name,
                    position,
                    rate,
                    inertia,
                });
            }
        };
    dof(
        "S translation".into(),
        range_of(named("r_s")),
        range_of(named("v_s")),
        mass(params.m_s),
    );
    dof(
        "S attitude".into(),
        range_of(named("q_s")),
        range_of(named("w_s")),
        m3(&params.j_s),
    );
    for i in 1..=ASSEMBLIES {
        let tm = |key| range_of(member("tm", i, key));
        dof(
            format!("TM{i} translation"),
            tm("r_M"),
            tm("v_M"),
            mass(params.m_m),
        );
        dof(
            format!("TM{i} attitude"),
            tm("q_M"),
            tm("w_M"),
            m3(&params.j_m),
        );
    }
    for (i, a) in (1..=ASSEMBLIES).zip(&params.assemblies) {
        let oa = |key| range_of(member("oa", i, key));
        let axial = DMatrix::from_element(1, 1, a.j_oa[2][2]);
        dof(format!("OA{i} angle"), oa("zeta"), oa("dzeta"), axial);
    }
    out
}

/// One eigenvalue of A with its eigenvector and labels.
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    /// The eigenvalue [rad/s].
    pub eigenvalue: Complex<f64>,
    /// The eigenvector (unit 2-norm, largest entry real and positive).
    pub vector: DVector<Complex<f64>>,
    /// Share of each degree of freedom (name, fraction), largest first.
    pub shares: Vec<(String, f64)>,
    /// The state entry with the largest share (a position coordinate).
    pub dominant: String,
}

/// What an eigenvalue means in the time domain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Behaviour {
    /// A complex pair: `frequency` \[Hz\], `damping` ratio `-re/|lambda|`.
    Oscillation {
        /// `|im| / 2 pi` \[Hz\].
        frequency: f64,
        /// `-re / |lambda|`, negative for a growing oscillation.
        damping: f64,
    },
    /// A real eigenvalue: `e-folding` time `1/|re|` \[s\], growing if `re > 0`.
    Exponential {
        /// `1 / |re|` \[s\].
        e_folding: f64,
        /// Whether `re > 0`.
        growing: bool,
    },
    /// Exactly zero.
    Neutral,
}

impl Mode {
    /// What the eigenvalue means in the time domain.
    pub fn behaviour(&self) -> Behaviour {
        let l = self.eigenvalue;
        if l.im != 0.0 {
            Behaviour::Oscillation {
                frequency: l.im.abs() / core::f64::consts::TAU,
                damping: -l.re / l.norm(),
            }
        } else if l.re != 0.0 {
            Behaviour::Exponential {
                e_folding: 1.0 / l.re.abs(),
                growing: l.re > 0.0,
            }
        } else {
            Behaviour::Neutral
        }
    }

    /// The degrees of freedom with at least `min` of the share, as
    /// `TM1 translation 62%, TM2 translation 37%`.
    pub fn label(&self, min: f64) -> String {
        let parts: Vec<String> = self
            .shares
            .iter()
            .filter(|(_, s)| *s >= min)
            .map(|(name, s)| format!("{name} {:.0}%", 100.0 * s))
            .collect();
        parts.join(", ")
    }
}

/// Why the modal analysis failed.
#[derive(Clone, Debug, PartialEq)]
pub enum ModalError {
    /// A is not square, or has a NaN or infinity.
    InvalidMatrix,
    /// The eigendecomposition did not converge.
    NoConvergence,
}

impl fmt::Display for ModalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModalError::InvalidMatrix => write!(f, "A must be square and finite"),
            ModalError::NoConvergence => write!(f, "the eigendecomposition did not converge"),
        }
    }
}

impl std::error::Error for ModalError {}

/// All eigenvalues of `model.a`, ordered by modulus, with eigenvectors and
/// their shares among `dofs`.
pub fn analyse(model: &Affine, dofs: &[Dof]) -> Result<Vec<Mode>, ModalError> {
    let a = &model.a;
    if !a.is_square() || a.iter().any(|v| !v.is_finite()) {
        return Err(ModalError::InvalidMatrix);
    }
    let n = a.nrows();
    let mut balanced = a.clone();
    // A = D balanced D^-1, so eigenvectors are D times the balanced ones.
    let d = balancing::balance_parlett_reinsch(&mut balanced);
    let evd = faer::Mat::from_fn(n, n, |i, j| balanced[(i, j)])
        .eigen()
        .map_err(|_| ModalError::NoConvergence)?;
    let (values, vectors) = (evd.S().column_vector(), evd.U());
    let mut modes: Vec<Mode> = (0..n)
        .map(|k| {
            let l = values[k];
            let v = normalised(DVector::from_fn(n, |i, _| vectors[(i, k)] * d[i]));
            let (shares, dominant) = shares(&v, l, dofs, &model.states);
            Mode {
                eigenvalue: l,
                vector: v,
                shares,
                dominant,
            }
        })
        .collect();
    modes.sort_by(|x, y| {
        let (x, y) = (x.eigenvalue, y.eigenvalue);
        x.norm()
            .total_cmp(&y.norm())
            .then(x.re.total_cmp(&y.re))
            .then(x.im.total_cmp(&y.im))
    });
    Ok(modes)
}

/// Unit 2-norm with the largest entry real and positive.
fn normalised(v: DVector<Complex<f64>>) -> DVector<Complex<f64>> {
    let peak = v
        .iter()
        .copied()
        .max_by(|x, y| x.norm().total_cmp(&y.norm()))
        .unwrap_or(Complex::new(1.0, 0.0));
    let phase = peak.conj() / peak.norm();
    let v = v * phase;
    let size = v.norm();
    v / Complex::new(size, 0.0)
}

/// Shares of each degree of freedom, and the dominant position coordinate.
fn shares(
    v: &DVector<Complex<f64>>,
    lambda: Complex<f64>,
    dofs: &[Dof],
    states: &[super::Signal],
) -> (Vec<(String, f64)>, String) {
    let l2 = lambda.norm_sqr();
    let form = |r: &Range<usize>, m: &DMatrix<f64>| -> f64 {
        let x = v.rows(r.start, r.len());
        let mc = m.map(|e| Complex::new(e, 0.0));
        (x.adjoint() * mc * x)[(0, 0)].re
    };
    let mut raw: Vec<f64> = dofs
        .iter()
        .map(|d| form(&d.rate, &d.inertia) + l2 * form(&d.position, &d.inertia))
        .collect();
    if raw.iter().sum::<f64>() <= 0.0 {
        // A neutral mode with no motion: positions alone.
        raw = dofs.iter().map(|d| form(&d.position, &d.inertia)).collect();
    }
    let total: f64 = raw.iter().sum();
    let mut out: Vec<(String, f64)> = dofs
        .iter()
        .zip(&raw)
        .map(|(d, e)| (d.name.clone(), if total > 0.0 { e / total } else { 0.0 }))
        .collect();
    out.sort_by(|x, y| y.1.total_cmp(&x.1));
    let mut dominant = (String::new(), -1.0);
    for dof in dofs {
        for (k, (p, r)) in dof.position.clone().zip(dof.rate.clone()).enumerate() {
            let e = dof.inertia[(k, k)] * (v[r].norm_sqr() + l2 * v[p].norm_sqr());
            if e > dominant.1 {
                dominant = (states.get(p).map_or(String::new(), |s| s.name.clone()), e);
            }
        }
    }
    (out, dominant.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::NR;

    #[test]
    fn dofs_cover_each_reduced_state_once() {
        let mut seen = [0; NR];
        for d in dofs(&Params::taiji()) {
            assert_eq!(d.position.len(), d.rate.len(), "{}", d.name);
            assert_eq!(d.inertia.shape(), (d.position.len(), d.position.len()));
            for i in d.position.clone().chain(d.rate.clone()) {
                seen[i] += 1;
            }
        }
        assert_eq!(seen, [1; NR]);
    }
}
