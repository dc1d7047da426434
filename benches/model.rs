//! Time per call of each model function, side by side in one run: the
//! generated Rust, CasADi's own C of the same CasADi Functions
//! (`bench/casadi-c`, gcc -O3 -march=native), the hand-written reference in
//! f64, the reference's Jacobians by dual numbers and central differences of
//! the generated rhs; at the Taiji operating point with small loads.
//!
//! Times are the benchmark thread's CPU time (`common::ThreadCpuTime`).
//! `cargo bench --bench model` ends with a table: the median ns per call,
//! the ratio to CasADi's C, and for the generated code its operation count
//! (`generated/ir/*.json`) and ns per operation.

mod common;

use std::cell::RefCell;
use std::collections::BTreeSet;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

use common::ThreadCpuTime;
use criterion::Criterion;
use dfacs_casadi_c::CasadiC;
use dfacs_core::jacobian::{dfdu, dfdw, dfdx, reference_jacobians};
use dfacs_core::model::Model;
use dfacs_core::params::{NP, Params};
use dfacs_core::state::{NU, NW, NX, nominal};
use dfacs_generated as generated;
use generated::jac_u::JAC_U_NNZ;
use generated::jac_w::JAC_W_NNZ;
use generated::jac_x::JAC_X_NNZ;

/// The functions, each a criterion group of this name and its IR file.
const FUNCTIONS: [&str; 5] = ["rhs", "jac_x", "jac_u", "jac_w", "rhs_and_jacobians"];
/// The implementations, the benchmark ids within each group.
const GENERATED: &str = "generated Rust";
const CASADI_C: &str = "CasADi C";
const REFERENCE: &str = "reference f64";
const DUAL: &str = "reference dual numbers";
const CENTRAL: &str = "central differences";
const IMPLEMENTATIONS: [&str; 5] = [GENERATED, CASADI_C, REFERENCE, DUAL, CENTRAL];
/// The generated Rust through the C ABI (`crates/ffi`), as a C program
/// calls it; reported beside the table, for rhs and the fused function.
const C_ABI: &str = "C ABI";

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

/// One evaluation point.
struct Point {
    t: f64,
    x: [f64; NX],
    u: [f64; NU],
    w: [f64; NW],
    params: Params<f64>,
    p: [f64; NP],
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

fn benches(c: &mut Criterion<ThreadCpuTime>, ran: &RefCell<BTreeSet<(String, String)>>) {
    let casadi = CasadiC::new().unwrap_or_else(|e| panic!("{e}"));
    let params = Params::taiji();
    let pt = Point {
        t: 1e5,
        x: nominal(&params).to_flat(),
        u: [1e-6; NU],
        w: [1e-7; NW],
        p: params.to_flat(),
        params,
    };
    let (t, x, u, w, p) = (pt.t, &pt.x, &pt.u, &pt.w, &pt.p);
    let mark = |group: &str, id: &str| {
        ran.borrow_mut().insert((group.to_string(), id.to_string()));
    };

    let mut xdot = [0.0; NX];
    let mut jx = [0.0; JAC_X_NNZ];
    let mut ju = [0.0; JAC_U_NNZ];
    let mut jw = [0.0; JAC_W_NNZ];
    let mut fd_x = [[0.0; NX]; NX];
    let mut fd_u = [[0.0; NX]; NU];
    let mut fd_w = [[0.0; NX]; NW];

    let mut g = c.benchmark_group("rhs");
    g.bench_function(GENERATED, |b| {
        mark("rhs", GENERATED);
        b.iter(|| generated::rhs(black_box(t), black_box(x), u, w, p, &mut xdot))
    });
    g.bench_function(CASADI_C, |b| {
        mark("rhs", CASADI_C);
        b.iter(|| casadi.rhs(black_box(t), black_box(x), u, w, p, &mut xdot))
    });
    g.bench_function(C_ABI, |b| {
        mark("rhs", C_ABI);
        b.iter(|| c_abi::rhs(black_box(t), black_box(x), u, w, p, &mut xdot))
    });
    g.bench_function(REFERENCE, |b| {
        mark("rhs", REFERENCE);
        b.iter(|| Model::Reference.rhs(black_box(t), black_box(x), u, w, &pt.params))
    });
    g.finish();

    let mut g = c.benchmark_group("jac_x");
    g.bench_function(GENERATED, |b| {
        mark("jac_x", GENERATED);
        b.iter(|| generated::jac_x(black_box(t), black_box(x), u, w, p, &mut jx))
    });
    g.bench_function(CASADI_C, |b| {
        mark("jac_x", CASADI_C);
        b.iter(|| casadi.jac_x(black_box(t), black_box(x), u, w, p, &mut jx))
    });
    g.bench_function(DUAL, |b| {
        mark("jac_x", DUAL);
        b.iter(|| dfdx(black_box(t), black_box(x), u, w, &pt.params))
    });
    g.bench_function(CENTRAL, |b| {
        mark("jac_x", CENTRAL);
        b.iter(|| central_differences(black_box(x), |x| generated_rhs(t, x, u, w, p), &mut fd_x))
    });
    g.finish();

    let mut g = c.benchmark_group("jac_u");
    g.bench_function(GENERATED, |b| {
        mark("jac_u", GENERATED);
        b.iter(|| generated::jac_u(black_box(t), black_box(x), u, w, p, &mut ju))
    });
    g.bench_function(CASADI_C, |b| {
        mark("jac_u", CASADI_C);
        b.iter(|| casadi.jac_u(black_box(t), black_box(x), u, w, p, &mut ju))
    });
    g.bench_function(DUAL, |b| {
        mark("jac_u", DUAL);
        b.iter(|| dfdu(black_box(t), black_box(x), u, w, &pt.params))
    });
    g.bench_function(CENTRAL, |b| {
        mark("jac_u", CENTRAL);
        b.iter(|| central_differences(black_box(u), |u| generated_rhs(t, x, u, w, p), &mut fd_u))
    });
    g.finish();

    let mut g = c.benchmark_group("jac_w");
    g.bench_function(GENERATED, |b| {
        mark("jac_w", GENERATED);
        b.iter(|| generated::jac_w(black_box(t), black_box(x), u, w, p, &mut jw))
    });
    g.bench_function(CASADI_C, |b| {
        mark("jac_w", CASADI_C);
        b.iter(|| casadi.jac_w(black_box(t), black_box(x), u, w, p, &mut jw))
    });
    g.bench_function(DUAL, |b| {
        mark("jac_w", DUAL);
        b.iter(|| dfdw(black_box(t), black_box(x), u, w, &pt.params))
    });
    g.bench_function(CENTRAL, |b| {
        mark("jac_w", CENTRAL);
        b.iter(|| central_differences(black_box(w), |w| generated_rhs(t, x, u, w, p), &mut fd_w))
    });
    g.finish();

    let mut g = c.benchmark_group("rhs_and_jacobians");
    g.bench_function(GENERATED, |b| {
        mark("rhs_and_jacobians", GENERATED);
        b.iter(|| {
            generated::rhs_and_jacobians(
                black_box(t),
                black_box(x),
                u,
                w,
                p,
                &mut xdot,
                &mut jx,
                &mut ju,
                &mut jw,
            )
        })
    });
    g.bench_function(CASADI_C, |b| {
        mark("rhs_and_jacobians", CASADI_C);
        b.iter(|| {
            casadi.rhs_and_jacobians(
                black_box(t),
                black_box(x),
                u,
                w,
                p,
                &mut xdot,
                &mut jx,
                &mut ju,
                &mut jw,
            )
        })
    });
    g.bench_function(C_ABI, |b| {
        mark("rhs_and_jacobians", C_ABI);
        b.iter(|| {
            c_abi::rhs_and_jacobians(
                black_box(t),
                (black_box(x), u, w, p),
                &mut xdot,
                &mut jx,
                &mut ju,
                &mut jw,
            )
        })
    });
    g.bench_function(DUAL, |b| {
        mark("rhs_and_jacobians", DUAL);
        b.iter(|| {
            (
                Model::Reference.rhs(black_box(t), black_box(x), u, w, &pt.params),
                reference_jacobians(black_box(t), black_box(x), u, w, &pt.params),
            )
        })
    });
    g.bench_function(CENTRAL, |b| {
        mark("rhs_and_jacobians", CENTRAL);
        b.iter(|| {
            let xdot = generated_rhs(black_box(t), black_box(x), u, w, p);
            central_differences(black_box(x), |x| generated_rhs(t, x, u, w, p), &mut fd_x);
            central_differences(black_box(u), |u| generated_rhs(t, x, u, w, p), &mut fd_u);
            central_differences(black_box(w), |w| generated_rhs(t, x, u, w, p), &mut fd_w);
            xdot
        })
    });
    g.finish();
}

/// Criterion's median estimate [ns] of one benchmark of this run.
fn median_ns(dir: &Path, group: &str, id: &str) -> Option<f64> {
    let path = dir.join(group).join(id).join("new").join("estimates.json");
    let text = std::fs::read_to_string(path).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    v["median"]["point_estimate"].as_f64()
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

fn summary(dir: &Path, ran: &BTreeSet<(String, String)>) {
    println!("\nmedian ns per call (ratio to CasADi C); generated: operations, ns per operation");
    println!(
        "{:<18} {:>20} {:>20} {:>20} {:>24} {:>22} {:>8} {:>8}",
        "function", GENERATED, CASADI_C, REFERENCE, DUAL, CENTRAL, "ops", "ns/op"
    );
    for f in FUNCTIONS {
        let ns = IMPLEMENTATIONS.map(|id| {
            ran.contains(&(f.to_string(), id.to_string()))
                .then(|| median_ns(dir, f, id))
                .flatten()
        });
        if ns.iter().all(Option::is_none) {
            continue;
        }
        let c = ns[1];
        let cell = |v: Option<f64>| match (v, c) {
            (Some(v), Some(c)) => format!("{v:.0} ({:.2})", v / c),
            (Some(v), None) => format!("{v:.0}"),
            (None, _) => "-".to_string(),
        };
        let ops = operations(f);
        let per_op = match (ns[0], ops) {
            (Some(v), Some(n)) => format!("{:.3}", v / n as f64),
            _ => "-".to_string(),
        };
        println!(
            "{:<18} {:>20} {:>20} {:>20} {:>24} {:>22} {:>8} {:>8}",
            f,
            cell(ns[0]),
            cell(ns[1]),
            cell(ns[2]),
            cell(ns[3]),
            cell(ns[4]),
            ops.map_or("-".to_string(), |n| n.to_string()),
            per_op
        );
        if let (Some(g), Some(c), Some(fd)) = (ns[0], ns[1], ns[4]) {
            println!(
                "{:<18} central differences take {:.1}x the generated Rust's time, {:.1}x CasADi C's",
                "",
                fd / g,
                fd / c
            );
        }
    }
    for f in ["rhs", "rhs_and_jacobians"] {
        let ns = |id: &str| {
            ran.contains(&(f.to_string(), id.to_string()))
                .then(|| median_ns(dir, f, id))
                .flatten()
        };
        if let (Some(abi), Some(g)) = (ns(C_ABI), ns(GENERATED)) {
            println!(
                "{f:<18} through the C ABI: {abi:.0} ns, {:+.0} ns ({:.2}x) against the generated Rust",
                abi - g,
                abi / g
            );
        }
    }
}

fn main() {
    let dir: PathBuf = Path::new(env!("CARGO_TARGET_TMPDIR")).join("criterion");
    let mut c = Criterion::default()
        .with_measurement(ThreadCpuTime)
        .output_directory(&dir)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .configure_from_args();
    let ran = RefCell::new(BTreeSet::new());
    benches(&mut c, &ran);
    c.final_summary();
    summary(&dir, &ran.borrow());
}
