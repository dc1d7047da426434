//! Runtime parameters of the DFACS model (docs/model.md section 4), the Taiji
//! default (docs/parameters.md), validation, the flat layout shared with the
//! generated code, and partial JSON overrides.

use core::fmt;

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// Number of flat parameters.
pub const NP: usize = 169;
/// Flat offset of assembly 1 and 2; each assembly takes 72 entries.
pub const ASSEMBLY_BASE: [usize; 2] = [25, 97];
/// Flat entries per assembly.
pub const ASSEMBLY_LEN: usize = 72;

/// Per optical assembly i (OA_i with its housing and TM_i).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Assembly {
    /// `b_S,i`: pivot position from the spacecraft CoM, SRF [m].
    #[serde(rename = "b_S", with = "vec3")]
    pub b_s: Vector3<f64>,
    /// `b_M,i`: housing centre from the pivot, ORF_i [m].
    #[serde(rename = "b_M", with = "vec3")]
    pub b_m: Vector3<f64>,
    /// `gamma_i0`: nominal OA angle, `T_O^S = R3(gamma_i0 + zeta_i)` [rad].
    pub gamma0: f64,
    /// `J_OA,i`: OA inertia about the pivot, ORF_i [kg m^2].
    #[serde(rename = "J_OA", with = "rows")]
    pub j_oa: Matrix3<f64>,
    /// `k_p,i`: flexure stiffness of the joint [N m/rad].
    pub k_p: f64,
    /// `c_p,i`: flexure damping of the joint [N m s/rad].
    pub c_p: f64,
    /// `S_TT,i`: force per TM displacement, ORF_i; positive destabilises [N/m].
    #[serde(rename = "S_TT", with = "rows")]
    pub s_tt: Matrix3<f64>,
    /// `S_RT,i`: force per TM small angle [N/rad].
    #[serde(rename = "S_RT", with = "rows")]
    pub s_rt: Matrix3<f64>,
    /// `S_TR,i`: torque per TM displacement [N m/m].
    #[serde(rename = "S_TR", with = "rows")]
    pub s_tr: Matrix3<f64>,
    /// `S_RR,i`: torque per TM small angle [N m/rad].
    #[serde(rename = "S_RR", with = "rows")]
    pub s_rr: Matrix3<f64>,
    /// `D_TT,i`: force per TM velocity [N s/m].
    #[serde(rename = "D_TT", with = "rows")]
    pub d_tt: Matrix3<f64>,
    /// `D_RR,i`: torque per TM angle rate `dtheta` [N m s/rad].
    #[serde(rename = "D_RR", with = "rows")]
    pub d_rr: Matrix3<f64>,
}

/// All runtime parameters. JSON names are docs/model.md's (`L`, `m_S`, `J_OA`, ...);
/// 3x3 matrices are three rows of three.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// Sun's gravitational parameter [m^3/s^2].
    pub mu: f64,
    /// Radius of the virtual centre's circular orbit [m].
    pub a: f64,
    /// Arm length `L`; the formation radius is `L/sqrt(3)` [m].
    #[serde(rename = "L")]
    pub arm_length: f64,
    /// `theta_L0`: `T_L^I = R3(theta_L0 + n t)` [rad].
    #[serde(rename = "theta_L0")]
    pub theta_l0: f64,
    /// `psi_0`: `T_C^L = P R3(psi_0 + n t)` [rad].
    pub psi_0: f64,
    /// `m_S`: spacecraft mass including both OAs [kg].
    #[serde(rename = "m_S")]
    pub m_s: f64,
    /// `J_S`: spacecraft inertia about its CoM, SRF [kg m^2].
    #[serde(rename = "J_S", with = "rows")]
    pub j_s: Matrix3<f64>,
    /// `m_M`: mass of each test mass [kg].
    #[serde(rename = "m_M")]
    pub m_m: f64,
    /// `J_M`: inertia of each test mass about its CoM, MRF [kg m^2].
    #[serde(rename = "J_M", with = "rows")]
    pub j_m: Matrix3<f64>,
    /// OA_1/TM_1 (index 0) and OA_2/TM_2 (index 1).
    pub assemblies: [Assembly; 2],
}

/// Serde as three rows of three.
mod rows {
    use nalgebra::Matrix3;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(m: &Matrix3<f64>, s: S) -> Result<S::Ok, S::Error> {
        super::to_rows(m).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Matrix3<f64>, D::Error> {
        <[[f64; 3]; 3]>::deserialize(d).map(|r| super::from_rows(&r))
    }
}

/// Serde as a list of three.
mod vec3 {
    use nalgebra::Vector3;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &Vector3<f64>, s: S) -> Result<S::Ok, S::Error> {
        <[f64; 3]>::from(*v).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vector3<f64>, D::Error> {
        <[f64; 3]>::deserialize(d).map(Vector3::from)
    }
}

fn to_rows(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    // nalgebra stores columns; its transpose's storage is the rows.
    m.transpose().data.0
}

fn from_rows(r: &[[f64; 3]; 3]) -> Matrix3<f64> {
    let [[a, b, c], [d, e, f], [g, h, i]] = *r;
    Matrix3::new(a, b, c, d, e, f, g, h, i)
}

impl Params {
    /// The embedded Taiji default (docs/parameters.md), spacecraft 1: the
    /// defaults declared with their sources beside the layout in
    /// `derive/layout.py`.
    pub fn taiji() -> Self {
        Self::from_flat(&dfacs_layout::params::TAIJI)
    }

    /// Mean motion of the virtual centre, `n = sqrt(mu/a^3)` [rad/s].
    pub fn n(&self) -> f64 {
        (self.mu / (self.a * self.a * self.a)).sqrt()
    }

    /// The flat layout shared with the generated code (names in
    /// [`PARAM_NAMES`]); matrices row-major.
    pub fn to_flat(&self) -> [f64; NP] {
        let mut out = [0.0; NP];
        let mut w = Writer {
            out: &mut out,
            at: 0,
        };
        w.put(self.mu);
        w.put(self.a);
        w.put(self.arm_length);
        w.put(self.theta_l0);
        w.put(self.psi_0);
        w.put(self.m_s);
        w.mat(&self.j_s);
        w.put(self.m_m);
        w.mat(&self.j_m);
        for asm in &self.assemblies {
            w.vec(&asm.b_s);
            w.vec(&asm.b_m);
            w.put(asm.gamma0);
            w.mat(&asm.j_oa);
            w.put(asm.k_p);
            w.put(asm.c_p);
            for m in [
                &asm.s_tt, &asm.s_rt, &asm.s_tr, &asm.s_rr, &asm.d_tt, &asm.d_rr,
            ] {
                w.mat(m);
            }
        }
        out
    }

    /// Inverse of [`Params::to_flat`]. Does not validate.
    pub fn from_flat(flat: &[f64; NP]) -> Self {
        let mut r = Reader { flat, at: 0 };
        let mu = r.take();
        let a = r.take();
        let arm_length = r.take();
        let theta_l0 = r.take();
        let psi_0 = r.take();
        let m_s = r.take();
        let j_s = r.mat();
        let m_m = r.take();
        let j_m = r.mat();
        let mut assembly = || Assembly {
            b_s: r.vec(),
            b_m: r.vec(),
            gamma0: r.take(),
            j_oa: r.mat(),
            k_p: r.take(),
            c_p: r.take(),
            s_tt: r.mat(),
            s_rt: r.mat(),
            s_tr: r.mat(),
            s_rr: r.mat(),
            d_tt: r.mat(),
            d_rr: r.mat(),
        };
        let first = assembly();
        let second = assembly();
        Self {
            mu,
            a,
            arm_length,
            theta_l0,
            psi_0,
            m_s,
            j_s,
            m_m,
            j_m,
            assemblies: [first, second],
        }
    }

    /// Checks that the model is defined at these parameters: every value
    /// finite; `mu`, `a`, `L`, `m_S`, `m_M` positive; `J_S`, `J_M`, `J_OA`
    /// symmetric (to 1e-12 relative) and positive definite.
    pub fn validate(&self) -> Result<(), ParamError> {
        let fields = self.fields();
        for (name, values) in &fields {
            if values.iter().any(|v| !v.is_finite()) {
                return Err(ParamError::NotFinite {
                    field: name.clone(),
                });
            }
        }
        for (name, value) in [
            ("mu", self.mu),
            ("a", self.a),
            ("L", self.arm_length),
            ("m_S", self.m_s),
            ("m_M", self.m_m),
        ] {
            if value <= 0.0 {
                return Err(ParamError::NotPositive {
                    field: name.to_owned(),
                    value,
                });
            }
        }
        let mut inertias = vec![("J_S".to_owned(), self.j_s), ("J_M".to_owned(), self.j_m)];
        for (i, asm) in self.assemblies.iter().enumerate() {
            inertias.push((format!("assemblies[{i}].J_OA"), asm.j_oa));
        }
        for (field, m) in inertias {
            check_inertia(field, &m)?;
        }
        Ok(())
    }

    /// Every field with its JSON path, for error messages.
    fn fields(&self) -> Vec<(String, Vec<f64>)> {
        let mat = |m: &Matrix3<f64>| m.iter().copied().collect::<Vec<_>>();
        let vec = |v: &Vector3<f64>| v.iter().copied().collect::<Vec<_>>();
        let mut out = vec![
            ("mu".to_owned(), vec![self.mu]),
            ("a".to_owned(), vec![self.a]),
            ("L".to_owned(), vec![self.arm_length]),
            ("theta_L0".to_owned(), vec![self.theta_l0]),
            ("psi_0".to_owned(), vec![self.psi_0]),
            ("m_S".to_owned(), vec![self.m_s]),
            ("J_S".to_owned(), mat(&self.j_s)),
            ("m_M".to_owned(), vec![self.m_m]),
            ("J_M".to_owned(), mat(&self.j_m)),
        ];
        for (i, asm) in self.assemblies.iter().enumerate() {
            let path = |f: &str| format!("assemblies[{i}].{f}");
            out.extend([
                (path("b_S"), vec(&asm.b_s)),
                (path("b_M"), vec(&asm.b_m)),
                (path("gamma0"), vec![asm.gamma0]),
                (path("J_OA"), mat(&asm.j_oa)),
                (path("k_p"), vec![asm.k_p]),
                (path("c_p"), vec![asm.c_p]),
                (path("S_TT"), mat(&asm.s_tt)),
                (path("S_RT"), mat(&asm.s_rt)),
                (path("S_TR"), mat(&asm.s_tr)),
                (path("S_RR"), mat(&asm.s_rr)),
                (path("D_TT"), mat(&asm.d_tt)),
                (path("D_RR"), mat(&asm.d_rr)),
            ]);
        }
        out
    }
}

impl Default for Params {
    fn default() -> Self {
        Self::taiji()
    }
}

/// Relative asymmetry allowed in an inertia matrix.
const SYMMETRY_TOLERANCE: f64 = 1e-12;

fn check_inertia(field: String, m: &Matrix3<f64>) -> Result<(), ParamError> {
    let scale = m.amax();
    let asymmetry = (m - m.transpose()).amax();
    if asymmetry > SYMMETRY_TOLERANCE * scale {
        return Err(ParamError::NotSymmetric {
            field,
            relative_asymmetry: asymmetry / scale,
        });
    }
    if nalgebra::Cholesky::new(*m).is_none() {
        return Err(ParamError::NotPositiveDefinite { field });
    }
    Ok(())
}

/// Sequential writer of the flat layout; never panics (a layout bug shows
/// in the round-trip test, not at run time).
struct Writer<'a> {
    out: &'a mut [f64; NP],
    at: usize,
}

impl Writer<'_> {
    fn put(&mut self, v: f64) {
        if let Some(slot) = self.out.get_mut(self.at) {
            *slot = v;
        }
        self.at += 1;
    }

    fn vec(&mut self, v: &Vector3<f64>) {
        v.iter().for_each(|&e| self.put(e));
    }

    fn mat(&mut self, m: &Matrix3<f64>) {
        to_rows(m).iter().flatten().for_each(|&e| self.put(e));
    }
}

/// Sequential reader of the flat layout; reads past the end give NaN.
struct Reader<'a> {
    flat: &'a [f64; NP],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self) -> f64 {
        let v = self.flat.get(self.at).copied().unwrap_or(f64::NAN);
        self.at += 1;
        v
    }

    fn vec(&mut self) -> Vector3<f64> {
        Vector3::new(self.take(), self.take(), self.take())
    }

    fn mat(&mut self) -> Matrix3<f64> {
        let mut r = [[0.0; 3]; 3];
        r.iter_mut().flatten().for_each(|e| *e = self.take());
        from_rows(&r)
    }
}

/// Why a parameter set is rejected. `field` is the JSON path, e.g.
/// `assemblies[1].J_OA`.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamError {
    /// A value is NaN or infinite.
    NotFinite { field: String },
    /// A value that must be positive is not.
    NotPositive { field: String, value: f64 },
    /// An inertia matrix is not symmetric.
    NotSymmetric {
        field: String,
        relative_asymmetry: f64,
    },
    /// An inertia matrix is not positive definite.
    NotPositiveDefinite { field: String },
    /// An override's `assemblies` list does not have two entries.
    AssemblyCount { found: usize },
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotFinite { field } => write!(f, "parameter `{field}` is not finite"),
            Self::NotPositive { field, value } => {
                write!(f, "parameter `{field}` must be positive, got {value}")
            }
            Self::NotSymmetric {
                field,
                relative_asymmetry,
            } => write!(
                f,
                "parameter `{field}` is not symmetric (relative asymmetry {relative_asymmetry:e})"
            ),
            Self::NotPositiveDefinite { field } => {
                write!(f, "parameter `{field}` is not positive definite")
            }
            Self::AssemblyCount { found } => write!(
                f,
                "parameter `assemblies` must list exactly 2 assemblies, got {found}"
            ),
        }
    }
}

impl std::error::Error for ParamError {}

/// A partial [`Assembly`]: the fields given replace the base's.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AssemblyOverride {
    #[serde(rename = "b_S")]
    pub b_s: Option<[f64; 3]>,
    #[serde(rename = "b_M")]
    pub b_m: Option<[f64; 3]>,
    pub gamma0: Option<f64>,
    #[serde(rename = "J_OA")]
    pub j_oa: Option<[[f64; 3]; 3]>,
    pub k_p: Option<f64>,
    pub c_p: Option<f64>,
    #[serde(rename = "S_TT")]
    pub s_tt: Option<[[f64; 3]; 3]>,
    #[serde(rename = "S_RT")]
    pub s_rt: Option<[[f64; 3]; 3]>,
    #[serde(rename = "S_TR")]
    pub s_tr: Option<[[f64; 3]; 3]>,
    #[serde(rename = "S_RR")]
    pub s_rr: Option<[[f64; 3]; 3]>,
    #[serde(rename = "D_TT")]
    pub d_tt: Option<[[f64; 3]; 3]>,
    #[serde(rename = "D_RR")]
    pub d_rr: Option<[[f64; 3]; 3]>,
}

/// A partial [`Params`] as read from JSON (the `dfacs rhs` input): the
/// fields given replace the base's; unknown fields are rejected.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParamsOverride {
    pub mu: Option<f64>,
    pub a: Option<f64>,
    #[serde(rename = "L")]
    pub arm_length: Option<f64>,
    #[serde(rename = "theta_L0")]
    pub theta_l0: Option<f64>,
    pub psi_0: Option<f64>,
    #[serde(rename = "m_S")]
    pub m_s: Option<f64>,
    #[serde(rename = "J_S")]
    pub j_s: Option<[[f64; 3]; 3]>,
    #[serde(rename = "m_M")]
    pub m_m: Option<f64>,
    #[serde(rename = "J_M")]
    pub j_m: Option<[[f64; 3]; 3]>,
    /// If given, exactly two entries (OA_1, OA_2), each partial.
    pub assemblies: Option<Vec<AssemblyOverride>>,
}

fn set<T>(slot: &mut T, value: Option<T>) {
    if let Some(v) = value {
        *slot = v;
    }
}

fn set_mat(slot: &mut Matrix3<f64>, value: Option<[[f64; 3]; 3]>) {
    set(slot, value.map(|r| from_rows(&r)));
}

fn set_vec(slot: &mut Vector3<f64>, value: Option<[f64; 3]>) {
    set(slot, value.map(Vector3::from));
}

impl AssemblyOverride {
    fn apply_to(self, a: &mut Assembly) {
        set_vec(&mut a.b_s, self.b_s);
        set_vec(&mut a.b_m, self.b_m);
        set(&mut a.gamma0, self.gamma0);
        set_mat(&mut a.j_oa, self.j_oa);
        set(&mut a.k_p, self.k_p);
        set(&mut a.c_p, self.c_p);
        set_mat(&mut a.s_tt, self.s_tt);
        set_mat(&mut a.s_rt, self.s_rt);
        set_mat(&mut a.s_tr, self.s_tr);
        set_mat(&mut a.s_rr, self.s_rr);
        set_mat(&mut a.d_tt, self.d_tt);
        set_mat(&mut a.d_rr, self.d_rr);
    }
}

impl ParamsOverride {
    /// `base` with the given fields replaced, validated.
    pub fn apply(self, base: Params) -> Result<Params, ParamError> {
        let mut p = base;
        set(&mut p.mu, self.mu);
        set(&mut p.a, self.a);
        set(&mut p.arm_length, self.arm_length);
        set(&mut p.theta_l0, self.theta_l0);
        set(&mut p.psi_0, self.psi_0);
        set(&mut p.m_s, self.m_s);
        set_mat(&mut p.j_s, self.j_s);
        set(&mut p.m_m, self.m_m);
        set_mat(&mut p.j_m, self.j_m);
        if let Some(list) = self.assemblies {
            let found = list.len();
            let [first, second]: [AssemblyOverride; 2] = list
                .try_into()
                .map_err(|_| ParamError::AssemblyCount { found })?;
            let [a1, a2] = &mut p.assemblies;
            first.apply_to(a1);
            second.apply_to(a2);
        }
        p.validate()?;
        Ok(p)
    }
}

/// Names of the flat parameters, in [`Params::to_flat`] order: the
/// generated crate's, which take them from the derivation's layout.
pub const PARAM_NAMES: [&str; NP] = dfacs_layout::names::P;

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp() -> [f64; NP] {
        core::array::from_fn(|i| i as f64 * 1.25 - 7.0)
    }

    #[test]
    fn flat_round_trips() {
        let flat = ramp();
        assert_eq!(Params::from_flat(&flat).to_flat(), flat);
        let p = Params::taiji();
        assert_eq!(Params::from_flat(&p.to_flat()), p);
    }

    #[test]
    fn flat_order_matches_names() {
        let p = Params::from_flat(&ramp());
        let flat = p.to_flat();
        let at = |name: &str| {
            let i = PARAM_NAMES.iter().position(|n| *n == name);
            flat[i.unwrap_or(usize::MAX)]
        };
        assert_eq!(at("L"), p.arm_length);
        assert_eq!(at("J_S.12"), p.j_s[(0, 1)]);
        assert_eq!(at("J_M.31"), p.j_m[(2, 0)]);
        let [a1, a2] = &p.assemblies;
        assert_eq!(at("oa1.b_S.1"), a1.b_s.x);
        assert_eq!(at("oa1.gamma0"), a1.gamma0);
        assert_eq!(at("oa1.J_OA.23"), a1.j_oa[(1, 2)]);
        assert_eq!(at("oa1.S_TT.11"), a1.s_tt[(0, 0)]);
        assert_eq!(at("oa1.S_RT.12"), a1.s_rt[(0, 1)]);
        assert_eq!(at("oa2.k_p"), a2.k_p);
        assert_eq!(at("oa2.D_RR.33"), a2.d_rr[(2, 2)]);
        assert_eq!(PARAM_NAMES[ASSEMBLY_BASE[0]], "oa1.b_S.1");
        assert_eq!(PARAM_NAMES[ASSEMBLY_BASE[1]], "oa2.b_S.1");
        assert_eq!(PARAM_NAMES[ASSEMBLY_BASE[1] + 63], "oa2.D_RR.11");
        assert_eq!(ASSEMBLY_BASE[1] + ASSEMBLY_LEN, NP);
    }

    #[test]
    fn taiji_is_valid_and_matches_its_sources() {
        let p = Params::taiji();
        assert_eq!(p.validate(), Ok(()));
        let [a1, a2] = &p.assemblies;
        let g = core::f64::consts::PI / 6.0;
        let ulp = f64::EPSILON * 0.1;
        assert!((a1.b_s.x - 0.1 * g.cos()).abs() <= ulp);
        assert!((a1.b_s.y - 0.1 * g.sin()).abs() <= ulp);
        assert_eq!(a2.b_s.y, -a1.b_s.y);
        assert_eq!(a1.s_tt[(2, 2)], 1.96 * 4.6759e-6);
        assert_eq!(a2.s_tr[(2, 0)], 6.912e-4 * 7.4642e-6);
        assert!((p.n() - 1.991e-7).abs() < 1e-10);
    }

    fn rejects(p: &Params, field: &str) -> ParamError {
        let e = p.validate().err();
        let Some(e) = e else {
            panic!("accepted an invalid {field}");
        };
        assert!(e.to_string().contains(&format!("`{field}`")), "{e}");
        e
    }

    #[test]
    fn validate_rejects_non_positive_masses_and_lengths() {
        for (field, value) in [("m_S", 0.0), ("m_M", -1.0), ("mu", 0.0), ("L", -3.0)] {
            let mut p = Params::taiji();
            match field {
                "m_S" => p.m_s = value,
                "m_M" => p.m_m = value,
                "mu" => p.mu = value,
                _ => p.arm_length = value,
            }
            let e = rejects(&p, field);
            assert!(matches!(e, ParamError::NotPositive { .. }));
        }
    }

    #[test]
    fn validate_rejects_non_finite_values() {
        let mut p = Params::taiji();
        p.assemblies[1].s_rt[(0, 2)] = f64::NAN;
        assert!(matches!(
            rejects(&p, "assemblies[1].S_RT"),
            ParamError::NotFinite { .. }
        ));
        let mut p = Params::taiji();
        p.psi_0 = f64::INFINITY;
        rejects(&p, "psi_0");
    }

    #[test]
    fn validate_rejects_bad_inertias() {
        let mut p = Params::taiji();
        p.j_s[(0, 1)] = 1.0;
        assert!(matches!(
            rejects(&p, "J_S"),
            ParamError::NotSymmetric { .. }
        ));
        let mut p = Params::taiji();
        p.j_m[(2, 2)] = -6.912e-4;
        assert!(matches!(
            rejects(&p, "J_M"),
            ParamError::NotPositiveDefinite { .. }
        ));
        // Symmetric, positive diagonal, but indefinite.
        let mut p = Params::taiji();
        p.assemblies[1].j_oa[(0, 1)] = 2.0;
        p.assemblies[1].j_oa[(1, 0)] = 2.0;
        assert!(matches!(
            rejects(&p, "assemblies[1].J_OA"),
            ParamError::NotPositiveDefinite { .. }
        ));
        // Asymmetry within the relative tolerance passes.
        let mut p = Params::taiji();
        p.j_s[(0, 1)] = 1e-11;
        assert_eq!(p.validate(), Ok(()));
    }

    #[test]
    fn overrides_apply_partially() -> Result<(), Box<dyn std::error::Error>> {
        let o: ParamsOverride = serde_json::from_str(
            r#"{"m_S": 500, "J_M": [[1e-3,0,0],[0,2e-3,0],[0,0,3e-3]],
                "assemblies": [{}, {"k_p": 0.5, "b_S": [1, 2, 3]}]}"#,
        )?;
        let p = o.apply(Params::taiji())?;
        let base = Params::taiji();
        assert_eq!(p.m_s, 500.0);
        assert_eq!(p.j_m[(1, 1)], 2e-3);
        assert_eq!(p.assemblies[0], base.assemblies[0]);
        assert_eq!(p.assemblies[1].k_p, 0.5);
        assert_eq!(p.assemblies[1].b_s, Vector3::new(1.0, 2.0, 3.0));
        assert_eq!(p.assemblies[1].j_oa, base.assemblies[1].j_oa);
        assert_eq!(p.mu, base.mu);
        Ok(())
    }

    #[test]
    fn overrides_reject_unknown_fields_and_wrong_counts() {
        assert!(serde_json::from_str::<ParamsOverride>(r#"{"m_s": 1}"#).is_err());
        assert!(serde_json::from_str::<ParamsOverride>(r#"{"assemblies": [{"kp": 1}]}"#).is_err());
        let one: Result<ParamsOverride, _> = serde_json::from_str(r#"{"assemblies": [{}]}"#);
        assert_eq!(
            one.ok().map(|o| o.apply(Params::taiji())),
            Some(Err(ParamError::AssemblyCount { found: 1 }))
        );
        let bad: Result<ParamsOverride, _> = serde_json::from_str(r#"{"m_M": -2}"#);
        assert!(matches!(
            bad.ok().map(|o| o.apply(Params::taiji())),
            Some(Err(ParamError::NotPositive { .. }))
        ));
    }

    #[test]
    fn serde_round_trips_with_json_names() -> Result<(), serde_json::Error> {
        let p = Params::taiji();
        let text = serde_json::to_string(&p)?;
        assert!(text.contains("\"J_OA\":[[0.5,0.0,0.0],"));
        assert!(text.contains("\"L\":3000000000.0"));
        let back: Params = serde_json::from_str(&text)?;
        assert_eq!(back, p);
        Ok(())
    }
}
