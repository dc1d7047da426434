//! Propagating one case on both paths and measuring their difference.

use core::fmt;
use std::time::Instant;

use nalgebra::Vector4;

use dfacs_physics::absolute::{AbsolutePath, to_absolute, to_relative};
use dfacs_physics::blocks::{self, Block, Kind, entries, key};
use dfacs_physics::coverage::{self, Unimplemented};
use dfacs_physics::error::{Classified, Kind as ErrorKind};
use dfacs_physics::integrate::{
    Adaptive, IntegrationError, Method, Stats, Stopped, integrate_adaptive, integrate_rk4,
};
use dfacs_physics::rotation::{conjugate, mul};
use dfacs_physics::scalar::Real;
use dfacs_physics::state::{NX, State};

use super::scenario::{self, Case, CaseMethod, OUTPUT_INTERVAL};
use crate::plant::Plant;

/// Relative tolerance of the Dormand-Prince cases (docs/model.md section 9).
pub const RTOL: f64 = 1e-12;
/// The arbiter's relative tolerance: DOP853 in the working precision of
/// the absolute path, far below what the relative path can resolve.
pub const ARBITER_RTOL: f64 = 1e-24;

/// Number of blocks of the state, one difference each.
pub const NB: usize = blocks::X.len();

/// Typical magnitude of each relative state block in the paper scenario
/// (offsets and what a year of free drift makes of them); the Dormand-Prince
/// cases' absolute tolerance is `RTOL` times this.
fn typical_relative(block: &Block) -> Option<f64> {
    if block.kind == Kind::Quaternion {
        return Some(1.0);
    }
    Some(match key(block) {
        "r_s" => 1.732e9,      // formation radius L / sqrt(3) [m]
        "v_s" => 1.0,          // a year of 5e-8 m/s^2 drift [m/s]
        "w_s" | "w_M" => 2e-7, // the orbital rate n [rad/s]
        "r_M" => 1e-6,         // initial TM offsets [m]
        "v_M" => 1e-9,         // initial TM velocities [m/s]
        "zeta" => 1e-4,        // [rad]
        "dzeta" => 1e-9,       // [rad/s]
        _ => return None,
    })
}

/// The arbiter's absolute tolerance per absolute block: heliocentric
/// positions and velocities need far more than the relative ones.
fn typical_absolute(block: &Block) -> Option<f64> {
    if block.kind == Kind::Quaternion {
        return Some(1e-24);
    }
    Some(match key(block) {
        "r_s" | "r_M" => 1e-12, // [m], of positions ~1.5e11 m
        "v_s" | "v_M" => 1e-19, // [m/s]
        "w_s" | "w_M" => 1e-30, // [rad/s]
        "zeta" => 1e-28,        // [rad]
        "dzeta" => 1e-33,       // [rad/s]
        _ => return None,
    })
}

/// `scale` times `per_block` of each block, or the error naming the block
/// the validation has no size for (a block added to the layout must be
/// given one here).
fn atol(per_block: fn(&Block) -> Option<f64>, scale: f64) -> Result<[f64; NX], IntegrationError> {
    let mut atol = [0.0; NX];
    for b in &blocks::X {
        let size = per_block(b).ok_or_else(|| {
            IntegrationError::InvalidSettings(format!(
                "the validation has no typical size for state block {} (core validation/run.rs)",
                b.name
            ))
        })?;
        atol[blocks::range(b)].fill(scale * size);
    }
    Ok(atol)
}

/// The Dormand-Prince cases' absolute tolerance of the relative path at
/// relative tolerance `rtol`: `rtol` times each block's typical size.
pub fn relative_atol(rtol: f64) -> Result<[f64; NX], IntegrationError> {
    atol(typical_relative, rtol)
}

/// The difference of the two paths in one state block at one time.
fn block_difference(block: &Block, a: &[f64], b: &[f64]) -> f64 {
    if block.kind == Kind::Quaternion {
        // The rotation angle between the two attitudes, 2 |vec(a* (x) b)|,
        // as 2 |vec(a* (x) (b - a))| (vec(a* (x) a) = 0 for any a): the
        // nearly equal products of a* (x) b would cancel at eps of |a| |b|.
        let a = Vector4::from_column_slice(a);
        let d = mul(&conjugate(&a), &(Vector4::from_column_slice(b) - a));
        2.0 * (d[1] * d[1] + d[2] * d[2] + d[3] * d[3]).sqrt()
    } else {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).powi(2))
            .sum::<f64>()
            .sqrt()
    }
}

/// Wall time and work of one path.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PathCost {
    /// Wall-clock time of the path's integration \[s\].
    pub wall_s: f64,
    /// The integrator's work: evaluations of f, accepted and rejected steps.
    pub stats: Stats,
}

/// What one case measured.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseResult {
    /// The case as run.
    pub case: Case,
    /// Comparison times \[s\].
    pub times: Vec<f64>,
    /// Per comparison time, the difference per state block, in
    /// [`blocks::X`] order (Euclidean norm in the block's unit; the
    /// rotation angle for attitudes).
    pub differences: Vec<[f64; NB]>,
    /// Largest |r_M| of any test mass over the span (relative path) \[m\].
    pub largest_tm_offset: f64,
    /// Largest |v_M| of any test mass over the span (relative path) [m/s].
    pub largest_tm_velocity: f64,
    /// What the relative path (the generated model) cost.
    pub relative: PathCost,
    /// What the absolute path (the inertial arbiter) cost.
    pub absolute: PathCost,
}

impl CaseResult {
    /// The largest difference over the span of the blocks `select` picks.
    pub fn max_where(&self, select: impl Fn(&Block) -> bool) -> f64 {
        let picked: Vec<usize> = (0..NB).filter(|&b| select(&blocks::X[b])).collect();
        self.differences
            .iter()
            .flat_map(|d| picked.iter().map(|&i| d[i]))
            .fold(0.0, f64::max)
    }

    /// The largest difference over the span of the block named `name`
    /// (`r_M1`), or of every instance of a group member (`r_M`).
    pub fn max_of(&self, name: &str) -> f64 {
        self.max_where(|b| b.name == name || b.member.is_some_and(|m| m.key == name))
    }

    /// The paper's figure: largest TM position difference \[m\].
    pub fn tm_position(&self) -> f64 {
        self.max_of("r_M")
    }

    /// Largest TM velocity difference [m/s].
    pub fn tm_velocity(&self) -> f64 {
        self.max_of("v_M")
    }
}

/// Why a validation case did not run to its end.
#[derive(Clone, Debug, PartialEq)]
pub enum CaseError {
    /// The layout has terms the arbiter does not implement.
    Unimplemented(Unimplemented),
    /// A path's integration failed.
    Integration(IntegrationError),
}

impl fmt::Display for CaseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CaseError::Unimplemented(e) => e.fmt(f),
            CaseError::Integration(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for CaseError {}

impl Classified for CaseError {
    fn kind(&self) -> ErrorKind {
        match self {
            CaseError::Unimplemented(e) => e.kind(),
            CaseError::Integration(e) => e.kind(),
        }
    }
}

impl From<IntegrationError> for CaseError {
    fn from(e: IntegrationError) -> Self {
        CaseError::Integration(e)
    }
}

impl From<Stopped> for CaseError {
    fn from(s: Stopped) -> Self {
        CaseError::Integration(s.error)
    }
}

/// The arbiter must hold every term of the generated model it is compared
/// with.
fn arbiter_covers_the_layout() -> Result<(), CaseError> {
    coverage::check("the absolute path (the validation's arbiter)")
        .map_err(CaseError::Unimplemented)
}

/// DOP853 at `ARBITER_RTOL` with the absolute blocks' tolerances.
fn arbiter_settings() -> Result<Adaptive<NX>, IntegrationError> {
    let mut settings = Adaptive::new(ARBITER_RTOL, atol(typical_absolute, 1.0)?);
    settings.min_step = 1e-6;
    Ok(settings)
}

/// The scenario's relative state at `span` by the arbiter alone: the
/// absolute path in precision `T` from the scenario's initial state,
/// transformed back at the end. A reference for f64 runs of the relative
/// model far more accurate than they can be.
pub fn arbiter_state<T: Real>(span: f64) -> Result<[f64; NX], CaseError> {
    arbiter_covers_the_layout()?;
    let params = scenario::params();
    let x0 = scenario::initial_state(&params);
    let mut arbiter = AbsolutePath {
        params: &params,
        inputs: scenario::inputs(),
    };
    let abs0 = to_absolute(T::zero(), &x0.map(T::from_f64), &params);
    let end = T::from_f64(span);
    let (abs, _) = integrate_adaptive(
        &mut arbiter,
        Method::Dop853,
        &arbiter_settings()?,
        T::zero(),
        abs0,
        end,
        &[],
        |_, _| {},
    )?;
    Ok(to_relative(end, &abs, &params).map(T::to_f64))
}

/// Runs `case` with the absolute path in precision `T`; `progress` sees
/// the fraction done (0 to 1, once per path and step).
pub fn run_case<T: Real>(
    case: &Case,
    mut progress: impl FnMut(&str, f64),
) -> Result<CaseResult, CaseError> {
    arbiter_covers_the_layout()?;
    let params = scenario::params();
    let x0 = scenario::initial_state(&params);
    let span = case.span;

    // Path 1: the relative model in f64.
    let mut times = Vec::new();
    let mut states: Vec<[f64; NX]> = Vec::new();
    let start = Instant::now();
    let mut record = |t: f64, x: &[f64; NX]| {
        times.push(t);
        states.push(*x);
        progress("relative", t / span);
    };
    let grid: Vec<f64> = {
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // span >= 0, small
        let n = (span / OUTPUT_INTERVAL).floor() as usize;
        #[allow(clippy::cast_precision_loss)] // exact below 2^53 outputs
        let mut g: Vec<f64> = (0..=n).map(|k| k as f64 * OUTPUT_INTERVAL).collect();
        if g.last().is_some_and(|&t| t < span) {
            g.push(span);
        }
        g
    };
    let mut relative_path = Plant::new(&params, scenario::inputs());
    let relative_stats = match case.integrator {
        CaseMethod::Rk4 { step } => {
            integrate_rk4(&mut relative_path, 0.0, x0, span, step, &mut record)?.1
        }
        CaseMethod::DormandPrince => {
            let settings = Adaptive::new(RTOL, relative_atol(RTOL)?);
            integrate_adaptive(
                &mut relative_path,
                Method::DormandPrince5,
                &settings,
                0.0,
                x0,
                span,
                &grid,
                &mut record,
            )?
            .1
        }
    };
    let relative = PathCost {
        wall_s: start.elapsed().as_secs_f64(),
        stats: relative_stats,
    };

    // Path 2: the absolute model in T, compared at the same times.
    let mut arbiter = AbsolutePath {
        params: &params,
        inputs: scenario::inputs(),
    };
    let abs0 = to_absolute(T::zero(), &x0.map(T::from_f64), &params);
    let mut differences = Vec::with_capacity(times.len());
    let mut k = 0;
    let start = Instant::now();
    let mut compare = |t: T, abs: &[T; NX]| {
        let rel = to_relative(t, abs, &params).map(T::to_f64);
        let Some(reference) = states.get(k) else {
            return;
        };
        let d: [f64; NB] = core::array::from_fn(|b| {
            let block = &blocks::X[b];
            block_difference(block, entries(reference, block), entries(&rel, block))
        });
        differences.push(d);
        k += 1;
        progress("absolute", t.to_f64() / span);
    };
    let absolute_stats = match case.integrator {
        CaseMethod::Rk4 { step } => {
            integrate_rk4(
                &mut arbiter,
                T::zero(),
                abs0,
                T::from_f64(span),
                T::from_f64(step),
                &mut compare,
            )?
            .1
        }
        CaseMethod::DormandPrince => {
            let settings = arbiter_settings()?;
            let grid_t: Vec<T> = grid.iter().map(|&g| T::from_f64(g)).collect();
            integrate_adaptive(
                &mut arbiter,
                Method::Dop853,
                &settings,
                T::zero(),
                abs0,
                T::from_f64(span),
                &grid_t,
                &mut compare,
            )?
            .1
        }
    };
    let absolute = PathCost {
        wall_s: start.elapsed().as_secs_f64(),
        stats: absolute_stats,
    };

    let norm = |v: [f64; 3]| v.iter().map(|c| c * c).sum::<f64>().sqrt();
    let largest = |pick: fn(&dfacs_physics::state::TestMass<f64>) -> [f64; 3]| {
        states
            .iter()
            .flat_map(|x| State::from_flat(x).tm.map(|tm| norm(pick(&tm))))
            .fold(0.0, f64::max)
    };
    Ok(CaseResult {
        case: *case,
        largest_tm_offset: largest(|tm| tm.r_m),
        largest_tm_velocity: largest(|tm| tm.v_m),
        times,
        differences,
        relative,
        absolute,
    })
}
