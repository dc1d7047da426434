//! Time per call of each model function, every implementation in the same
//! process, on the same inputs and in the same rounds: the generated Rust,
//! CasADi's own C of the same CasADi Functions (`peers/casadi-c`, compiled
//! for the CPU the Rust is built for), the generated Rust through its C ABI,
//! the hand-written reference in f64, the reference's Jacobians by dual
//! numbers, central differences of the generated rhs, and the batched rhs
//! and fused function at 4 and 8 points per call (every lane the point;
//! their times per point); at the Taiji operating point with small loads.
//!
//! The implementations are interleaved: each of `--rounds` rounds (21 by
//! default) times, for every function in turn, one batch of calls of each
//! implementation, a batch sized to about [`BATCH`] of the thread's CPU
//! time (`common::thread_cpu_time`: time descheduled is not counted), in an
//! order rotated by one from round to round. A ratio is taken within each
//! round (the same round's generated Rust against CasADi's C, central
//! differences against the generated Rust) and its median over the rounds
//! reported, so that a disturbance slowing one round slows both sides.
//!
//! `cargo bench --bench model` prints the build's flags (rustflags, the Rust
//! target features, the C compiler and its arguments), a markdown table of
//! every implementation (median and best round in ns per call, the median
//! ratios) and the summary the README quotes, and writes all of it, the
//! per-round times included, to `target/tmp/model-bench.json`;
//! `benches/versus_c.py` takes the median over runs of both builds.
//!
//! A row is one `timed(name, call)` in [`functions`]: every row of a
//! function is timed in every round and reported against that function's
//! CasADi C and generated Rust rows.

mod common;

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use common::thread_cpu_time;
use dfacs_casadi_c::CasadiC;
use dfacs_core::jacobian::{dfdu, dfdw, dfdx, reference_jacobians};
use dfacs_core::model::Model;
use dfacs_core::params::{NP, Params};
use dfacs_core::state::{NU, NW, NX, nominal};
use dfacs_generated::{self as generated, batch};
use generated::jac_u::JAC_U_NNZ;
use generated::jac_w::JAC_W_NNZ;
use generated::jac_x::JAC_X_NNZ;
use serde_json::json;

/// The implementations' names, as the table and the JSON show them.
const GENERATED: &str = "generated Rust";
const CASADI_C: &str = "CasADi C";
const C_ABI: &str = "generated Rust, C ABI";
const REFERENCE: &str = "reference f64";
const DUAL: &str = "reference dual numbers";
const CENTRAL: &str = "central differences";
/// The batched functions (`dfacs_generated::batch`), every lane the point;
/// their times are per point (per call ÷ lanes).
const BATCH_4: &str = "generated Rust, batch of 4 (per point)";
const BATCH_8: &str = "generated Rust, batch of 8 (per point)";
/// Three `f64::sin_cos` (the platform's, as `std` builds call it) at angles
/// of the rhs's size: the trigonometry a batch leaves scalar, for the
/// Amdahl bound in docs/benchmarks.md.
const SIN_COS: &str = "3 x f64::sin_cos (the rhs's trigonometry)";

/// Rounds without `--rounds`.
const ROUNDS: usize = 21;
/// The thread CPU time of one batch.
const BATCH: Duration = Duration::from_millis(3);
/// A calibration batch long enough for the clock (its resolution is 1 ns,
/// the calls' time varies far more).
const CALIBRATION: Duration = Duration::from_micros(500);
/// The Rust target features the table reports as present or absent.
const TARGET_FEATURES: [(&str, bool); 6] = [
    ("sse2", cfg!(target_feature = "sse2")),
    ("sse4.2", cfg!(target_feature = "sse4.2")),
    ("avx", cfg!(target_feature = "avx")),
    ("avx2", cfg!(target_feature = "avx2")),
    ("fma", cfg!(target_feature = "fma")),
    ("avx512f", cfg!(target_feature = "avx512f")),
];

/// The C ABI's functions called as C calls them: through their symbols'
/// addresses (never inlined), with pointers to the arrays.
mod c_abi {
    #![allow(unsafe_code, reason = "calls the C ABI's extern functions")]

    use std::hint::black_box;

    use dfacs_core::params::NP;
    use dfacs_core::state::{NU, NW, NX};
    use dfacs_ffi::{DfacsStatus, dfacs_rhs, dfacs_rhs_and_jacobians};
    use dfacs_generated::jac_u::JAC_U_NNZ;
    use dfacs_generated::jac_w::JAC_W_NNZ;
    use dfacs_generated::jac_x::JAC_X_NNZ;

    pub fn rhs(
        t: f64,
        x: &[f64; NX],
        u: &[f64; NU],
        w: &[f64; NW],
        p: &[f64; NP],
        xdot: &mut [f64; NX],
    ) -> DfacsStatus {
        let f = black_box(dfacs_rhs as unsafe extern "C" fn(_, _, _, _, _, _) -> _);
        // SAFETY: each pointer is to an array of the size dfacs_rhs reads
        // or writes, and `xdot` overlaps no input.
        unsafe {
            f(
                t,
                x.as_ptr(),
                u.as_ptr(),
                w.as_ptr(),
                p.as_ptr(),
                xdot.as_mut_ptr(),
            )
        }
    }

    #[allow(clippy::too_many_arguments)]
    pub fn rhs_and_jacobians(
        t: f64,
        (x, u, w, p): (&[f64; NX], &[f64; NU], &[f64; NW], &[f64; NP]),
        xdot: &mut [f64; NX],
        jx: &mut [f64; JAC_X_NNZ],
        ju: &mut [f64; JAC_U_NNZ],
        jw: &mut [f64; JAC_W_NNZ],
    ) -> DfacsStatus {
        let f = black_box(
            dfacs_rhs_and_jacobians as unsafe extern "C" fn(_, _, _, _, _, _, _, _, _) -> _,
        );
        // SAFETY: as in `rhs`, with each Jacobian's array of its number of
        // nonzeros, overlapping nothing else.
        unsafe {
            f(
                t,
                x.as_ptr(),
                u.as_ptr(),
                w.as_ptr(),
                p.as_ptr(),
                xdot.as_mut_ptr(),
                jx.as_mut_ptr(),
                ju.as_mut_ptr(),
                jw.as_mut_ptr(),
            )
        }
    }
}

/// The evaluation point, copied into every timed closure.
#[derive(Clone, Copy)]
struct Point {
    t: f64,
    x: [f64; NX],
    u: [f64; NU],
    w: [f64; NW],
    p: [f64; NP],
}

impl Point {
    /// The inputs through `black_box`, so that no call is hoisted out of
    /// its batch or specialised to the constants.
    #[allow(clippy::type_complexity)]
    fn inputs(&self) -> (f64, &[f64; NX], &[f64; NU], &[f64; NW], &[f64; NP]) {
        (
            black_box(self.t),
            black_box(&self.x),
            black_box(&self.u),
            black_box(&self.w),
            black_box(&self.p),
        )
    }
}

/// Central differences of `rhs_at` in each entry of `v`, column j into
/// `out[j]`: 2 N evaluations, steps of eps^(1/3) max(|v_j|, 1e-3 of the
/// largest |v|), the usual balance of truncation and rounding.
fn central_differences<const N: usize>(
    v: &[f64; N],
    mut rhs_at: impl FnMut(&[f64; N]) -> [f64; NX],
    out: &mut [[f64; NX]; N],
) {
    let floor = 1e-3 * v.iter().fold(0.0_f64, |m, a| m.max(a.abs())).max(1e-300);
    for j in 0..N {
        let h = f64::EPSILON.cbrt() * v[j].abs().max(floor);
        let (mut plus, mut minus) = (*v, *v);
        plus[j] += h;
        minus[j] -= h;
        let (fp, fm) = (rhs_at(&plus), rhs_at(&minus));
        for i in 0..NX {
            out[j][i] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
}

fn generated_rhs(t: f64, x: &[f64; NX], u: &[f64; NU], w: &[f64; NW], p: &[f64; NP]) -> [f64; NX] {
    let mut xdot = [0.0; NX];
    generated::rhs(t, x, u, w, p, &mut xdot);
    xdot
}

/// One implementation of a function: `run(n)` makes n calls, each on the
/// black-boxed point, each result consumed.
struct Timed<'a> {
    name: &'static str,
    run: Box<dyn FnMut(u64) + 'a>,
    /// Calls per batch, from the calibration.
    calls: u64,
    /// Points each call evaluates: times are per point.
    points: u64,
    /// ns per call, one entry per round.
    rounds: Vec<f64>,
}

/// A timed implementation from one call; the loop is compiled with the
/// call, so a batch costs no indirect call per iteration.
fn timed<'a, R>(name: &'static str, mut call: impl FnMut() -> R + 'a) -> Timed<'a> {
    Timed {
        name,
        run: Box::new(move |n| {
            for _ in 0..n {
                black_box(call());
            }
        }),
        calls: 1,
        points: 1,
        rounds: Vec::new(),
    }
}

/// A timed batched implementation: each call evaluates `points` points.
fn timed_points<'a, R>(name: &'static str, points: u64, call: impl FnMut() -> R + 'a) -> Timed<'a> {
    Timed {
        points,
        ..timed(name, call)
    }
}

/// The point in every one of `L` lanes, as the batched functions take it.
struct PointInLanes<const L: usize> {
    x: [[f64; L]; NX],
    u: [[f64; L]; NU],
    w: [[f64; L]; NW],
}

impl<const L: usize> PointInLanes<L> {
    fn of(pt: &Point) -> Box<Self> {
        Box::new(PointInLanes {
            x: pt.x.map(|v| [v; L]),
            u: pt.u.map(|v| [v; L]),
            w: pt.w.map(|v| [v; L]),
        })
    }
}

/// The fused function's outputs at `L` lanes.
struct FusedLanes<const L: usize> {
    xdot: [[f64; L]; NX],
    jx: [[f64; L]; JAC_X_NNZ],
    ju: [[f64; L]; JAC_U_NNZ],
    jw: [[f64; L]; JAC_W_NNZ],
}

impl<const L: usize> FusedLanes<L> {
    fn zeros() -> Box<Self> {
        Box::new(FusedLanes {
            xdot: [[0.0; L]; NX],
            jx: [[0.0; L]; JAC_X_NNZ],
            ju: [[0.0; L]; JAC_U_NNZ],
            jw: [[0.0; L]; JAC_W_NNZ],
        })
    }
}

/// The batched rhs at `L` lanes, one call.
fn batch_rhs<'a, const L: usize>(name: &'static str, pt: Point) -> Timed<'a>
where
    batch::Lanes<L>: batch::Width<L>,
{
    let lanes = PointInLanes::<L>::of(&pt);
    let mut xdot = Box::new([[0.0; L]; NX]);
    timed_points(name, L as u64, move || {
        let (t, _, _, _, p) = pt.inputs();
        let l = black_box(&*lanes);
        batch::rhs::<L>(t, &l.x, &l.u, &l.w, p, &mut xdot);
        xdot[0][0]
    })
}

/// The batched fused function at `L` lanes, one call.
fn batch_fused<'a, const L: usize>(name: &'static str, pt: Point) -> Timed<'a>
where
    batch::Lanes<L>: batch::Width<L>,
{
    let lanes = PointInLanes::<L>::of(&pt);
    let mut out = FusedLanes::<L>::zeros();
    timed_points(name, L as u64, move || {
        let (t, _, _, _, p) = pt.inputs();
        let l = black_box(&*lanes);
        let o = &mut *out;
        batch::rhs_and_jacobians::<L>(
            t,
            &l.x,
            &l.u,
            &l.w,
            p,
            &mut o.xdot,
            &mut o.jx,
            &mut o.ju,
            &mut o.jw,
        );
        (o.xdot[0][0], o.jx[0][0], o.ju[0][0], o.jw[0][0])
    })
}

/// A model function and its implementations, the rows of its table.
struct Function<'a> {
    name: &'static str,
    rows: Vec<Timed<'a>>,
}

fn functions<'a>(casadi: &'a CasadiC, pt: Point, params: &'a Params<f64>) -> Vec<Function<'a>> {
    let mut xdot = [0.0; NX];
    let mut jx = [0.0; JAC_X_NNZ];
    let mut ju = [0.0; JAC_U_NNZ];
    let mut jw = [0.0; JAC_W_NNZ];
    let mut fd_x = [[0.0; NX]; NX];
    let mut fd_u = [[0.0; NX]; NU];
    let mut fd_w = [[0.0; NX]; NW];
    // Each closure owns its copy of the point and of its output arrays.
    vec![
        Function {
            name: "rhs",
            rows: vec![
                timed(GENERATED, move || {
                    let (t, x, u, w, p) = pt.inputs();
                    generated::rhs(t, x, u, w, p, &mut xdot);
                    xdot
                }),
                timed(CASADI_C, move || {
                    let (t, x, u, w, p) = pt.inputs();
                    casadi.rhs(t, x, u, w, p, &mut xdot);
                    xdot
                }),
                timed(C_ABI, move || {
                    let (t, x, u, w, p) = pt.inputs();
                    (c_abi::rhs(t, x, u, w, p, &mut xdot), xdot)
                }),
                timed(REFERENCE, move || {
                    let (t, x, u, w, _) = pt.inputs();
                    Model::Reference.rhs(t, x, u, w, black_box(params))
                }),
                batch_rhs::<4>(BATCH_4, pt),
                batch_rhs::<8>(BATCH_8, pt),
                timed(SIN_COS, move || {
                    let angles =
                        black_box([1e5 * 1.99e-7, -0.5235987755982988, 0.5235987755982988]);
                    angles.map(f64::sin_cos)
                }),
            ],
        },
        Function {
            name: "jac_x",
            rows: vec![
                timed(GENERATED, move || {
                    let (t, x, u, w, p) = pt.inputs();
                    generated::jac_x(t, x, u, w, p, &mut jx);
                    jx
                }),
                timed(CASADI_C, move || {
                    let (t, x, u, w, p) = pt.inputs();
                    casadi.jac_x(t, x, u, w, p, &mut jx);
                    jx
                }),
                timed(DUAL, move || {
                    let (t, x, u, w, _) = pt.inputs();
                    dfdx(t, x, u, w, black_box(params))
                }),
                timed(CENTRAL, move || {
                    let (t, x, u, w, p) = pt.inputs();
                    central_differences(x, |x| generated_rhs(t, x, u, w, p), &mut fd_x);
                    fd_x
                }),
            ],
        },
        Function {
            name: "jac_u",
            rows: vec![
                timed(GENERATED, move || {
                    let (t, x, u, w, p) = pt.inputs();
                    generated::jac_u(t, x, u, w, p, &mut ju);
                    ju
                }),
                timed(CASADI_C, move || {
                    let (t, x, u, w, p) = pt.inputs();
                    casadi.jac_u(t, x, u, w, p, &mut ju);
                    ju
                }),
                timed(DUAL, move || {
                    let (t, x, u, w, _) = pt.inputs();
                    dfdu(t, x, u, w, black_box(params))
                }),
                timed(CENTRAL, move || {
                    let (t, x, u, w, p) = pt.inputs();
                    central_differences(u, |u| generated_rhs(t, x, u, w, p), &mut fd_u);
                    fd_u
                }),
            ],
        },
        Function {
            name: "jac_w",
            rows: vec![
                timed(GENERATED, move || {
                    let (t, x, u, w, p) = pt.inputs();
                    generated::jac_w(t, x, u, w, p, &mut jw);
                    jw
                }),
                timed(CASADI_C, move || {
                    let (t, x, u, w, p) = pt.inputs();
                    casadi.jac_w(t, x, u, w, p, &mut jw);
                    jw
                }),
                timed(DUAL, move || {
                    let (t, x, u, w, _) = pt.inputs();
                    dfdw(t, x, u, w, black_box(params))
                }),
                timed(CENTRAL, move || {
                    let (t, x, u, w, p) = pt.inputs();
                    central_differences(w, |w| generated_rhs(t, x, u, w, p), &mut fd_w);
                    fd_w
                }),
            ],
        },
        Function {
            name: "rhs_and_jacobians",
            rows: vec![
                timed(GENERATED, move || {
                    let (t, x, u, w, p) = pt.inputs();
                    generated::rhs_and_jacobians(
                        t, x, u, w, p, &mut xdot, &mut jx, &mut ju, &mut jw,
                    );
                    (xdot, jx, ju, jw)
                }),
                timed(CASADI_C, move || {
                    let (t, x, u, w, p) = pt.inputs();
                    casadi.rhs_and_jacobians(t, x, u, w, p, &mut xdot, &mut jx, &mut ju, &mut jw);
                    (xdot, jx, ju, jw)
                }),
                timed(C_ABI, move || {
                    let (t, x, u, w, p) = pt.inputs();
                    let status = c_abi::rhs_and_jacobians(
                        t,
                        (x, u, w, p),
                        &mut xdot,
                        &mut jx,
                        &mut ju,
                        &mut jw,
                    );
                    (status, xdot, jx, ju, jw)
                }),
                timed(DUAL, move || {
                    let (t, x, u, w, _) = pt.inputs();
                    let params = black_box(params);
                    (
                        Model::Reference.rhs(t, x, u, w, params),
                        reference_jacobians(t, x, u, w, params),
                    )
                }),
                timed(CENTRAL, move || {
                    let (t, x, u, w, p) = pt.inputs();
                    let xdot = generated_rhs(t, x, u, w, p);
                    central_differences(x, |x| generated_rhs(t, x, u, w, p), &mut fd_x);
                    central_differences(u, |u| generated_rhs(t, x, u, w, p), &mut fd_u);
                    central_differences(w, |w| generated_rhs(t, x, u, w, p), &mut fd_w);
                    (xdot, fd_x, fd_u, fd_w)
                }),
                batch_fused::<4>(BATCH_4, pt),
                batch_fused::<8>(BATCH_8, pt),
            ],
        },
    ]
}

/// Thread CPU time per point [ns] of one batch of n calls.
fn batch_ns(row: &mut Timed, n: u64) -> f64 {
    let start = thread_cpu_time();
    (row.run)(n);
    let elapsed = thread_cpu_time().saturating_sub(start);
    elapsed.as_nanos() as f64 / (n * row.points) as f64
}

/// Sizes the row's batch to about [`BATCH`]: doubles the calls until a
/// batch takes [`CALIBRATION`], then scales; also the row's warm-up.
fn calibrate(row: &mut Timed) {
    let mut n = 1;
    loop {
        let ns = batch_ns(row, n);
        if ns * n as f64 >= CALIBRATION.as_nanos() as f64 {
            row.calls = ((BATCH.as_nanos() as f64 / (ns * row.points as f64)).ceil() as u64).max(1);
            return;
        }
        n *= 2;
    }
}

/// The function's implementation of this name, if it has one.
fn row<'f, 'a>(f: &'f Function<'a>, name: &str) -> Option<&'f Timed<'a>> {
    f.rows.iter().find(|r| r.name == name)
}

fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn best(values: &[f64]) -> f64 {
    values.iter().copied().fold(f64::INFINITY, f64::min)
}

/// The median over rounds of `row`'s time over `base`'s in the same round.
fn median_ratio(row: &Timed, base: &Timed) -> f64 {
    let ratios: Vec<f64> = row
        .rounds
        .iter()
        .zip(&base.rounds)
        .map(|(a, b)| a / b)
        .collect();
    median(&ratios)
}

/// Operations of a generated function: the IR's instructions other than
/// input, output and constant loads (the count in its doc comment).
fn operations(function: &str) -> Option<usize> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("generated/ir")
        .join(format!("{function}.json"));
    let text = std::fs::read_to_string(path).ok()?;
    let ir: serde_json::Value = serde_json::from_str(&text).ok()?;
    let instructions = ir["instructions"].as_array()?;
    Some(
        instructions
            .iter()
            .filter(|i| i.get("args").is_some())
            .count(),
    )
}

/// `--rounds N` from the command line; other arguments (cargo bench
/// passes `--bench`) are ignored.
fn rounds_arg() -> usize {
    let args: Vec<String> = std::env::args().collect();
    match args.iter().position(|a| a == "--rounds") {
        Some(i) => args
            .get(i + 1)
            .and_then(|n| n.parse().ok())
            .filter(|&n| n > 0)
            .unwrap_or_else(|| panic!("--rounds takes a positive number of rounds")),
        None => ROUNDS,
    }
}

fn main() {
    let rounds = rounds_arg();
    let casadi = CasadiC::new().unwrap_or_else(|e| panic!("{e}"));
    let params = Params::taiji();
    let pt = Point {
        t: 1e5,
        x: nominal(&params).to_flat(),
        u: [1e-6; NU],
        w: [1e-7; NW],
        p: params.to_flat(),
    };
    let mut functions = functions(&casadi, pt, &params);

    for row in functions.iter_mut().flat_map(|f| &mut f.rows) {
        calibrate(row);
    }
    for round in 0..rounds {
        for f in &mut functions {
            let n = f.rows.len();
            for k in 0..n {
                let row = &mut f.rows[(round + k) % n];
                let ns = batch_ns(row, row.calls);
                row.rounds.push(ns);
            }
        }
    }

    let features: Vec<String> = TARGET_FEATURES
        .iter()
        .map(|(name, on)| format!("{}{name}", if *on { '+' } else { '-' }))
        .collect();
    let rustflags = match dfacs_casadi_c::RUSTFLAGS {
        "" => "(none)",
        flags => flags,
    };
    println!(
        "Rust: rustflags {rustflags}; target features {}",
        features.join(" ")
    );
    println!(
        "CasADi C: {}, {}",
        dfacs_casadi_c::C_COMPILER,
        dfacs_casadi_c::C_FLAGS
    );
    println!(
        "{rounds} interleaved rounds, batches of about {} ms of thread CPU time\n",
        BATCH.as_millis()
    );

    println!("| function | implementation | median ns | best ns | ÷ CasADi C | ÷ generated Rust |");
    println!("|---|---|---|---|---|---|");
    let mut json_functions = Vec::new();
    for f in &functions {
        let (c, g) = (row(f, CASADI_C), row(f, GENERATED));
        let ratio = |r: &Timed, base: Option<&Timed>| {
            base.filter(|b| b.name != r.name)
                .map(|b| median_ratio(r, b))
        };
        let cell = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2}"));
        let mut json_rows = Vec::new();
        for r in &f.rows {
            let (to_c, to_g) = (ratio(r, c), ratio(r, g));
            println!(
                "| {} | {} | {:.0} | {:.0} | {} | {} |",
                f.name,
                r.name,
                median(&r.rounds),
                best(&r.rounds),
                cell(to_c),
                cell(to_g)
            );
            json_rows.push(json!({
                "name": r.name,
                "calls_per_batch": r.calls,
                "points_per_call": r.points,
                "median_ns": median(&r.rounds),
                "best_ns": best(&r.rounds),
                "ratio_to_casadi_c": to_c,
                "ratio_to_generated": to_g,
                "round_ns": r.rounds,
            }));
        }
        json_functions.push(json!({
            "name": f.name,
            "operations": operations(f.name),
            "implementations": json_rows,
        }));
    }

    println!(
        "\n| function | ops | generated Rust ns | CasADi C ns | generated ÷ C | central differences ÷ generated |"
    );
    println!("|---|---|---|---|---|---|");
    for f in &functions {
        let (Some(g), Some(c)) = (row(f, GENERATED), row(f, CASADI_C)) else {
            continue;
        };
        let central =
            row(f, CENTRAL).map_or("-".to_string(), |fd| format!("{:.1}", median_ratio(fd, g)));
        println!(
            "| {} | {} | {:.0} | {:.0} | {:.2} | {} |",
            f.name,
            operations(f.name).map_or("-".to_string(), |n| n.to_string()),
            median(&g.rounds),
            median(&c.rounds),
            median_ratio(g, c),
            central
        );
    }

    println!("\n| function | batch | points per second ÷ the scalar function's |");
    println!("|---|---|---|");
    for f in &functions {
        let Some(g) = row(f, GENERATED) else { continue };
        for r in f.rows.iter().filter(|r| r.points > 1) {
            println!(
                "| {} | {} | {:.2} |",
                f.name,
                r.points,
                1.0 / median_ratio(r, g)
            );
        }
    }

    let report = json!({
        "rustflags": dfacs_casadi_c::RUSTFLAGS,
        "rust_target_features": TARGET_FEATURES
            .iter()
            .map(|(name, on)| (name.to_string(), json!(on)))
            .collect::<serde_json::Map<_, _>>(),
        "c_compiler": dfacs_casadi_c::C_COMPILER,
        "c_flags": dfacs_casadi_c::C_FLAGS,
        "rounds": rounds,
        "batch_ms": BATCH.as_secs_f64() * 1e3,
        "functions": json_functions,
    });
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("model-bench.json");
    let text = serde_json::to_string_pretty(&report).unwrap_or_else(|e| panic!("{e}"));
    std::fs::write(&path, text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    println!("\nwritten to {}", path.display());
}
