//! The generated functions against CasADi's own evaluation of the same
//! CasADi Functions (`casadi.Function` called from Python,
//! tests/casadi_evaluation.py): at the 22 vectors of tests/data and 1,000
//! seeded random points, every nonzero of every function. The generated
//! code performs CasADi's operations in CasADi's order after codegen's
//! exact rewrites (value numbering, `x * 1` and the like), so where it also
//! calls the platform's math library as CasADi does (the `std` feature,
//! `dfacs_generated::PLATFORM_MATH`) and rounds each operation (no
//! `FUSED_MULTIPLY_ADD`), every bit agrees:
//! `cargo test --release -p dfacs-core --features dfacs-generated/std --test casadi_evaluation`.
//! The default build's `libm` sine and cosine are a different
//! implementation, an ulp away from glibc's at some arguments, and FMA
//! rounds multiply-adds once: there the results agree to rounding (the
//! bounds below).
#![allow(
    clippy::expect_used,
    clippy::panic,
    reason = "a test fails by panicking, with what broke"
)]

use dfacs_test_support as common;

use common::fused::{Bounds, Fused, agreement};
use common::random::points;
use common::{load_vectors, python};
use dfacs_core::params::NP;
use dfacs_core::state::{NU, NW, NX};
use dfacs_generated::{self as generated, FUSED_MULTIPLY_ADD, PLATFORM_MATH};
use serde_json::{Value, json};

const RANDOM_POINTS: usize = 1000;
/// Bounds of a build that rounds otherwise than CasADi's evaluation (libm's
/// sine and cosine, one rounding per multiply-add): f to 1e-13 of each
/// block; the Jacobians, whose entries cancel more, to the bounds that
/// peers/casadi-c/tests/casadi_c.rs sets gcc's contracted C (1e-10 of each column with a
/// floor of 1e-12 of the row block; the default build's worst here is
/// 8.5e-13).
const BOUNDS: Bounds = Bounds {
    rhs: 1e-13,
    jacobian: 1e-10,
    jacobian_floor: 1e-12,
};

struct Point {
    t: f64,
    x: [f64; NX],
    u: [f64; NU],
    w: [f64; NW],
    p: [f64; NP],
}

/// The generated functions at `pt`: the separate ones (rhs, jac_x, jac_u,
/// jac_w, each into its output) and the fused one.
fn generated_outputs(pt: &Point) -> [Fused; 2] {
    let (t, x, u, w, p) = (pt.t, &pt.x, &pt.u, &pt.w, &pt.p);
    let mut separate = Fused::zeros();
    generated::rhs(t, x, u, w, p, &mut separate.xdot);
    generated::jac_x(t, x, u, w, p, &mut separate.jx);
    generated::jac_u(t, x, u, w, p, &mut separate.ju);
    generated::jac_w(t, x, u, w, p, &mut separate.jw);
    let mut fused = Fused::zeros();
    generated::rhs_and_jacobians(
        t,
        x,
        u,
        w,
        p,
        &mut fused.xdot,
        &mut fused.jx,
        &mut fused.ju,
        &mut fused.jw,
    );
    [separate, fused]
}

/// The points: the vectors' and the random ones.
fn all_points() -> Vec<Point> {
    let vectors = load_vectors().into_iter().map(|v| Point {
        t: v.t,
        x: v.x,
        u: v.u,
        w: v.w,
        p: v.params.to_flat(),
    });
    let random = points(2027, RANDOM_POINTS).into_iter().map(|pt| Point {
        t: pt.t,
        x: pt.x,
        u: pt.u,
        w: pt.w,
        p: pt.params.to_flat(),
    });
    vectors.chain(random).collect()
}

/// CasADi's evaluation at the points, by function: per point, each
/// nonzero's bits.
fn casadi_evaluation(points: &[Point]) -> serde_json::Map<String, Value> {
    let request = json!({
        "derive": concat!(env!("CARGO_MANIFEST_DIR"), "/../../derive"),
        "points": points.iter().map(|pt| json!({
            "t": pt.t, "x": pt.x.to_vec(), "u": pt.u.to_vec(), "w": pt.w.to_vec(),
            "p": pt.p.to_vec(),
        })).collect::<Vec<_>>(),
    });
    let out = python(include_str!("casadi_evaluation.py"), &request.to_string());
    match serde_json::from_slice(&out) {
        Ok(Value::Object(map)) => map,
        other => panic!("CasADi's evaluation: not a JSON object: {other:?}"),
    }
}

/// Function `name`'s nonzeros at point `k`, written in turn into `outputs`,
/// which they must fill exactly.
fn fill(
    by_function: &serde_json::Map<String, Value>,
    name: &str,
    k: usize,
    outputs: &mut [&mut [f64]],
) {
    let bits = by_function[name][k]
        .as_array()
        .unwrap_or_else(|| panic!("{name}: point {k} missing"));
    let n: usize = outputs.iter().map(|o| o.len()).sum();
    assert_eq!(bits.len(), n, "{name} point {k}: nonzeros");
    let values = bits
        .iter()
        .map(|b| f64::from_bits(b.as_u64().expect("bits as an unsigned integer")));
    for (slot, v) in outputs.iter_mut().flat_map(|o| o.iter_mut()).zip(values) {
        *slot = v;
    }
}

/// CasADi's evaluation at point `k`, as [`generated_outputs`] gives it.
fn casadi_outputs(by_function: &serde_json::Map<String, Value>, k: usize) -> [Fused; 2] {
    let mut separate = Fused::zeros();
    let [xdot, jx, ju, jw] = separate.outputs_mut();
    for (name, output) in [("rhs", xdot), ("jac_x", jx), ("jac_u", ju), ("jac_w", jw)] {
        fill(by_function, name, k, &mut [output]);
    }
    let mut fused = Fused::zeros();
    fill(
        by_function,
        "rhs_and_jacobians",
        k,
        &mut fused.outputs_mut(),
    );
    [separate, fused]
}

#[test]
fn generated_functions_are_casadis_evaluation() {
    let points = all_points();
    let casadi = casadi_evaluation(&points);
    let bit_for_bit = PLATFORM_MATH && !FUSED_MULTIPLY_ADD;
    let (mut compared, mut worst_rhs, mut worst_jac) = (0, 0.0_f64, 0.0_f64);
    for (k, pt) in points.iter().enumerate() {
        let functions = generated_outputs(pt)
            .into_iter()
            .zip(casadi_outputs(&casadi, k));
        for ((got, want), which) in functions.zip(["separate", "fused"]) {
            if bit_for_bit {
                for ((name, g), (_, w)) in got.outputs().into_iter().zip(want.outputs()) {
                    for (i, (g, w)) in g.iter().zip(w).enumerate() {
                        assert_eq!(
                            g.to_bits(),
                            w.to_bits(),
                            "point {k}, {which} {name}[{i}] is {g:e}, CasADi's {w:e}"
                        );
                    }
                }
            } else {
                let (e_rhs, e_jac) =
                    agreement(&got, &want, &BOUNDS, &format!("point {k}, {which}"));
                worst_rhs = worst_rhs.max(e_rhs);
                worst_jac = worst_jac.max(e_jac);
            }
            compared += got.outputs().iter().map(|(_, o)| o.len()).sum::<usize>();
        }
    }
    if !bit_for_bit {
        println!(
            "largest differences from CasADi's evaluation: f {worst_rhs:.2e}, Jacobians {worst_jac:.2e} (scaled)"
        );
    }
    let per_point: usize = Fused::zeros().outputs().iter().map(|(_, o)| o.len()).sum();
    assert_eq!(compared, points.len() * 2 * per_point);
    assert_eq!(points.len(), 22 + RANDOM_POINTS);
}
