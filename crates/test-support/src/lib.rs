//! dfacs-test-support: what the tests of the dfacs crates share (a
//! dev-dependency only): the independent 50-digit test vectors of f
//! (tests/data/rhs-vectors.json), block-scaled comparisons of f and of
//! Jacobians, dual numbers, finite differences, seeded random points, the
//! counting allocator, the campaign folders compared, Python run on a
//! script. The binary's tests keep their own helpers that run the `dfacs`
//! program (tests/common/).
#![allow(
    clippy::expect_used,
    clippy::panic,
    clippy::unwrap_used,
    reason = "a helper that cannot do its part fails the test that called it"
)]

pub mod allocations;
pub mod campaign;
pub mod dual;
pub mod finite_difference;
pub mod fused;
pub mod random;

use dfacs_core::Real;
use dfacs_core::blocks;
use dfacs_core::layout::names;
use dfacs_core::params::{NP, Params};
use dfacs_core::state::{NU, NW, NX};
use dfacs_scenario::ParamsOverride;
use nalgebra::DMatrix;
use serde::Deserialize;

/// Number of blocks of the state.
pub const NB: usize = blocks::X.len();

/// The repository root, as this crate's manifest folder sees it.
pub const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

/// The repository root, resolved (no `..` in the paths built on it).
pub fn root() -> std::path::PathBuf {
    std::path::Path::new(ROOT)
        .canonicalize()
        .expect("the repository root")
}

/// Where the test vectors live.
pub const VECTORS_PATH: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../tests/data/rhs-vectors.json"
);

/// One test vector: `xdot = f(t, x, u, w, params)`, in this build's layout.
#[derive(Clone, Debug)]
pub struct RhsVector {
    pub label: String,
    pub t: f64,
    pub x: [f64; NX],
    pub u: [f64; NU],
    pub w: [f64; NW],
    pub params: Params<f64>,
    pub xdot: [f64; NX],
}

#[derive(Deserialize)]
struct VectorFile {
    x_names: Vec<String>,
    u_names: Vec<String>,
    w_names: Vec<String>,
    vectors: Vec<RawVector>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVector {
    label: String,
    t: f64,
    x: Vec<f64>,
    u: Vec<f64>,
    w: Vec<f64>,
    params: ParamsOverride,
    xdot: Vec<f64>,
}

/// The file's entries (named `file_names`) in this build's layout
/// (`layout_names`), matched by name, so that a reordered layout reads the
/// same vectors.
fn by_name<const N: usize>(
    values: &[f64],
    file_names: &[String],
    layout_names: &[&str; N],
    what: &str,
    label: &str,
) -> [f64; N] {
    assert_eq!(values.len(), file_names.len(), "{label}: {what} length");
    assert_eq!(
        file_names.len(),
        N,
        "{label}: {what} has {} names, the layout {N}",
        file_names.len()
    );
    core::array::from_fn(|i| {
        let k = file_names
            .iter()
            .position(|n| n == layout_names[i])
            .unwrap_or_else(|| panic!("{label}: {what} has no entry {}", layout_names[i]));
        values[k]
    })
}

/// All vectors of the file. Their params go through the `dfacs rhs`
/// override mechanism on top of `Params::taiji()`; each vector lists every
/// field, which is checked by applying it to an all-NaN base as well.
pub fn load_vectors() -> Vec<RhsVector> {
    let text = std::fs::read_to_string(VECTORS_PATH)
        .unwrap_or_else(|e| panic!("reading {VECTORS_PATH}: {e}"));
    let file: VectorFile =
        serde_json::from_str(&text).unwrap_or_else(|e| panic!("parsing {VECTORS_PATH}: {e}"));
    let (xn, un, wn) = (&file.x_names, &file.u_names, &file.w_names);
    file.vectors
        .into_iter()
        .map(|raw| {
            let label = raw.label;
            let params = raw
                .params
                .apply(&Params::taiji())
                .unwrap_or_else(|e| panic!("{label}: {e}"));
            let complete = raw.params.apply(&Params::from_flat(&[f64::NAN; NP]));
            assert_eq!(
                complete.as_ref().ok(),
                Some(&params),
                "{label}: params do not give every field"
            );
            RhsVector {
                t: raw.t,
                x: by_name(&raw.x, xn, &names::X, "x", &label),
                u: by_name(&raw.u, un, &names::U, "u", &label),
                w: by_name(&raw.w, wn, &names::W, "w", &label),
                xdot: by_name(&raw.xdot, xn, &names::X, "xdot", &label),
                params,
                label,
            }
        })
        .collect()
}

/// Scale used for a block whose wanted entries are all zero. Such blocks
/// are exact copies of zero inputs (dr = v, dq = 1/2 q (x) (0, w) with
/// w = 0), which every implementation reproduces exactly, so the
/// comparison there is absolute against this tiny floor: effectively exact.
pub const ZERO_BLOCK_FLOOR: f64 = 1e-300;

pub use dfacs_physics::blocks::range;

/// The scenario's default absolute tolerance of every state entry.
pub fn default_atols() -> [f64; NX] {
    core::array::from_fn(|i| {
        let block = blocks::containing(&blocks::X, i).expect("the blocks tile x");
        dfacs_scenario::default_atol(block).expect("a default for every block")
    })
}

/// Per state block (in [`blocks::X`] order): the largest `|got - want|`
/// in the block divided by the largest `|want|` in the block, with the index
/// in x where it occurs. NaN counts as infinitely wrong.
pub fn block_scaled_errors(got: &[f64; NX], want: &[f64; NX]) -> [(f64, usize); NB] {
    blocks::X.map(|block| {
        let scale = want[range(&block)]
            .iter()
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        let scale = if scale > 0.0 { scale } else { ZERO_BLOCK_FLOOR };
        let mut worst = (0.0, block.start);
        for i in range(&block) {
            let e = (got[i] - want[i]).abs() / scale;
            let e = if e.is_nan() { f64::INFINITY } else { e };
            if e > worst.0 {
                worst = (e, i);
            }
        }
        worst
    })
}

/// Largest block-scaled error over x (see [`block_scaled_errors`]).
/// Returns (error, block name, index in x).
pub fn max_block_scaled_error(got: &[f64; NX], want: &[f64; NX]) -> (f64, &'static str, usize) {
    let mut worst = (0.0, "", 0);
    for (block, (e, i)) in blocks::X.iter().zip(block_scaled_errors(got, want)) {
        if e > worst.0 {
            worst = (e, block.name, i);
        }
    }
    worst
}

/// Per row block of the state and column: the largest |error| over the
/// block's rows divided by (the largest |reference| there + `floor` times
/// the largest |reference| in the whole row block).
pub fn jacobian_error(got: &DMatrix<f64>, want: &DMatrix<f64>, floor: f64) -> (f64, usize, usize) {
    let mut worst = (0.0, 0, 0);
    for block in &blocks::X {
        let rows = range(block);
        let block_max = want.rows_range(rows.clone()).amax();
        for col in 0..want.ncols() {
            let col_max = (rows.clone()).fold(0.0_f64, |m, r| m.max(want[(r, col)].abs()));
            let scale = col_max + floor * block_max;
            for r in rows.clone() {
                let diff = (got[(r, col)] - want[(r, col)]).abs();
                let e = if scale > 0.0 { diff / scale } else { diff };
                let e = if e.is_nan() { f64::INFINITY } else { e };
                if e > worst.0 {
                    worst = (e, r, col);
                }
            }
        }
    }
    worst
}

/// Double-double's relative precision, 2^-104, times sixteen: what a
/// round trip through the other state may cost each quantity it passes
/// through.
pub const DD_ROUND_TRIP: f64 = 7.888_609_052_210_118e-31;

/// The largest magnitude over the blocks in `unit` of either state.
fn largest<T: Real>(states: [&[T; NX]; 2], unit: &str) -> f64 {
    blocks::X
        .iter()
        .filter(|b| b.unit == unit)
        .flat_map(|b| states.into_iter().flat_map(move |s| s[range(b)].iter()))
        .map(|v| v.to_f64().abs())
        .fold(0.0, f64::max)
}

/// Per block, the largest |a - b| over its bound; at most 1 passes. The
/// bound is `DD_ROUND_TRIP` of the largest quantity the block passes
/// through: positions [m] are differences of heliocentric positions R
/// (a TM offset of 1e-7 m comes from positions of 1.5e11 m), velocities
/// [m/s] of heliocentric velocities V plus the frame rates W [rad/s] times
/// those positions, the rest its own magnitude in either state.
pub fn round_trip_error<T: Real>(
    a: &[T; NX],
    b: &[T; NX],
    abs: &[T; NX],
    rel: &[T; NX],
) -> (f64, &'static str) {
    let (r, v, w) = (
        largest([abs, rel], "m"),
        largest([abs, rel], "m/s"),
        largest([abs, rel], "rad/s"),
    );
    let mut worst = (0.0, "");
    for block in &blocks::X {
        let range = range(block);
        let own = range
            .clone()
            .flat_map(|i| [abs[i], rel[i]])
            .map(|v| v.to_f64().abs())
            .fold(0.0, f64::max);
        let scale = match block.unit {
            "m" => r,
            "m/s" => v + w * r,
            _ => own,
        };
        let bound = DD_ROUND_TRIP * scale;
        let diff = range
            .map(|i| (a[i] - b[i]).to_f64().abs())
            .fold(0.0, f64::max);
        let e = if bound > 0.0 {
            diff / bound
        } else if diff == 0.0 {
            0.0
        } else {
            f64::INFINITY
        };
        // NaN counts as the worst.
        if e.is_nan() || e > worst.0 {
            worst = (e, block.name);
        }
    }
    worst
}

/// Runs the Python `script` with `input` on its stdin and returns its
/// stdout; the script's failure (or a missing numpy/scipy) fails the test
/// with its stderr.
pub fn python(script: &str, input: &str) -> Vec<u8> {
    use std::io::Write;
    use std::process::{Command, Stdio};
    let mut child = Command::new("python3")
        .args(["-c", script])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("python3 runs (python3 -m pip install -r tests/requirements.txt)");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(input.as_bytes())
        .expect("input written");
    let out = child.wait_with_output().expect("python3 finishes");
    assert!(
        out.status.success(),
        "python: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// A path as the UTF-8 argument the program takes.
pub fn path(p: &std::path::Path) -> &str {
    p.to_str().expect("UTF-8 path")
}
