//! The code users embed, as cases the evidence tests run one at a time:
//! the five generated functions, one RK4 step of the plant (as
//! checks/no-panic takes it) and every C ABI entry point, each selector
//! value of those that take one a case of its own. Shared by `stack.rs`,
//! `no_alloc.rs` and `instructions.rs`.

use std::ffi::c_char;
use std::ptr::null;
use std::sync::atomic::AtomicBool;

use dfacs_core::inputs::ConstantInputs;
use dfacs_core::integrate::rk4_step;
use dfacs_core::params::Params;
use dfacs_core::plant::Plant;
use dfacs_ffi::{
    DFACS_VECTOR_P, DFACS_VECTOR_U, DFACS_VECTOR_W, DFACS_VECTOR_X, DfacsStatus, DfacsVector,
};
use dfacs_generated::{
    self as generated, NP, NU, NW, NX, jac_u::JAC_U_NNZ, jac_w::JAC_W_NNZ, jac_x::JAC_X_NNZ,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// One admissible input: a random point of `dfacs_test_support::random`
/// (realistic and exaggerated in turn), flattened, and a random index for
/// the entry points that take one.
pub struct Input {
    pub t: f64,
    pub x: [f64; NX],
    pub u: [f64; NU],
    pub w: [f64; NW],
    pub p: [f64; NP],
    pub index: usize,
}

/// `count` inputs from `seed`.
pub fn inputs(seed: u64, count: usize) -> Vec<Input> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    dfacs_test_support::random::points(seed, count)
        .into_iter()
        .map(|point| Input {
            t: point.t,
            x: point.x,
            u: point.u,
            w: point.w,
            p: point.params.to_flat(),
            index: rng.random_range(0..usize::MAX),
        })
        .collect()
}

/// Where every case writes, on the heap: a thread's stack holds only what
/// the case itself uses.
pub struct Output {
    xdot: [f64; NX],
    dense_x: [f64; NX * NX],
    dense_u: [f64; NX * NU],
    dense_w: [f64; NX * NW],
    jx: [f64; JAC_X_NNZ],
    ju: [f64; JAC_U_NNZ],
    jw: [f64; JAC_W_NNZ],
    colind: [usize; NX + 1],
    row: [usize; JAC_X_NNZ],
    count: usize,
    /// The address of the name last written (an address: the output
    /// moves to the thread that runs a case).
    name: usize,
}

impl Output {
    pub fn new() -> Box<Self> {
        Box::new(Output {
            xdot: [0.0; NX],
            dense_x: [0.0; NX * NX],
            dense_u: [0.0; NX * NU],
            dense_w: [0.0; NX * NW],
            jx: [0.0; JAC_X_NNZ],
            ju: [0.0; JAC_U_NNZ],
            jw: [0.0; JAC_W_NNZ],
            colind: [0; NX + 1],
            row: [0; JAC_X_NNZ],
            count: 0,
            name: 0,
        })
    }
}

/// One function of the embedded code: `run` calls it on one input (and
/// nothing else, for the instruction count), `false` for a status other
/// than OK; `finite` says whether what it wrote is finite.
pub struct Case {
    pub name: &'static str,
    pub run: fn(&Input, &mut Output) -> bool,
    pub finite: fn(&Output) -> bool,
}

impl Case {
    /// Whether the case did its work on `input`.
    pub fn works(&self, input: &Input, out: &mut Output) -> bool {
        (self.run)(input, out) && (self.finite)(out)
    }
}

/// The C ABI's selector of vector `v` (0 x, 1 u, 2 w, 3 p): the one place
/// the tests pass it.
fn selector(v: usize) -> DfacsVector {
    [
        DFACS_VECTOR_X,
        DFACS_VECTOR_U,
        DFACS_VECTOR_W,
        DFACS_VECTOR_P,
    ][v]
}

fn finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

fn name(vector: usize, entries: usize, input: &Input, out: &mut Output) -> bool {
    let mut name: *const c_char = null();
    // SAFETY: `name` is a writable `const char *`.
    #[allow(unsafe_code, reason = "the C ABI's functions are unsafe to call")]
    let status =
        unsafe { dfacs_ffi::dfacs_name(selector(vector), input.index % entries, &mut name) };
    out.name = name as usize;
    status == DfacsStatus::Ok
}

fn nnz(vector: usize, out: &mut Output) -> bool {
    // SAFETY: `out.count` is a writable size_t.
    #[allow(unsafe_code, reason = "the C ABI's functions are unsafe to call")]
    let status = unsafe { dfacs_ffi::dfacs_jacobian_nnz(selector(vector), &mut out.count) };
    status == DfacsStatus::Ok
}

fn pattern(vector: usize, out: &mut Output) -> bool {
    // SAFETY: colind has room for NX + 1 column starts, row for the
    // largest pattern's nonzeros (df/dx's).
    #[allow(unsafe_code, reason = "the C ABI's functions are unsafe to call")]
    let status = unsafe {
        dfacs_ffi::dfacs_jacobian_pattern(
            selector(vector),
            out.colind.as_mut_ptr(),
            out.row.as_mut_ptr(),
        )
    };
    status == DfacsStatus::Ok
}

/// Every case, in the order the documentation's table lists them.
pub const CASES: &[Case] = &[
    Case {
        name: "rhs",
        run: |i, o| {
            generated::rhs(i.t, &i.x, &i.u, &i.w, &i.p, &mut o.xdot);
            true
        },
        finite: |o| finite(&o.xdot),
    },
    Case {
        name: "jac_x",
        run: |i, o| {
            generated::jac_x(i.t, &i.x, &i.u, &i.w, &i.p, &mut o.jx);
            true
        },
        finite: |o| finite(&o.jx),
    },
    Case {
        name: "jac_u",
        run: |i, o| {
            generated::jac_u(i.t, &i.x, &i.u, &i.w, &i.p, &mut o.ju);
            true
        },
        finite: |o| finite(&o.ju),
    },
    Case {
        name: "jac_w",
        run: |i, o| {
            generated::jac_w(i.t, &i.x, &i.u, &i.w, &i.p, &mut o.jw);
            true
        },
        finite: |o| finite(&o.jw),
    },
    Case {
        name: "rhs_and_jacobians",
        run: |i, o| {
            generated::rhs_and_jacobians(
                i.t,
                &i.x,
                &i.u,
                &i.w,
                &i.p,
                &mut o.xdot,
                &mut o.jx,
                &mut o.ju,
                &mut o.jw,
            );
            true
        },
        finite: |o| finite(&o.xdot) && finite(&o.jx) && finite(&o.ju) && finite(&o.jw),
    },
    Case {
        name: "rk4_step",
        run: |i, o| {
            // The plant `simulate` drives, with its stop flag, as
            // checks/no-panic builds it; a step of 0.1 s.
            let stop = AtomicBool::new(false);
            let inputs = ConstantInputs { u: i.u, w: i.w };
            let mut plant = Plant::new(&Params::from_flat(&i.p), inputs).with_stop(&stop);
            let mut lost = [0.0; NX];
            o.xdot = i.x;
            rk4_step(&mut plant, i.t, &mut o.xdot, &mut lost, 0.1);
            true
        },
        finite: |o| finite(&o.xdot),
    },
    Case {
        name: "dfacs_nx",
        run: |_, o| {
            o.count = dfacs_ffi::dfacs_nx()
                + dfacs_ffi::dfacs_nu()
                + dfacs_ffi::dfacs_nw()
                + dfacs_ffi::dfacs_np();
            o.count == NX + NU + NW + NP
        },
        finite: |_| true,
    },
    Case {
        name: "dfacs_name(X)",
        run: |i, o| name(0, NX, i, o),
        finite: |o| o.name != 0,
    },
    Case {
        name: "dfacs_name(U)",
        run: |i, o| name(1, NU, i, o),
        finite: |o| o.name != 0,
    },
    Case {
        name: "dfacs_name(W)",
        run: |i, o| name(2, NW, i, o),
        finite: |o| o.name != 0,
    },
    Case {
        name: "dfacs_name(P)",
        run: |i, o| name(3, NP, i, o),
        finite: |o| o.name != 0,
    },
    Case {
        name: "dfacs_taiji_params",
        run: |_, o| {
            // SAFETY: `jx` holds more than NP doubles.
            #[allow(unsafe_code, reason = "the C ABI's functions are unsafe to call")]
            let status = unsafe { dfacs_ffi::dfacs_taiji_params(o.jx.as_mut_ptr()) };
            status == DfacsStatus::Ok
        },
        finite: |o| finite(&o.jx[..NP]),
    },
    Case {
        name: "dfacs_nominal_state",
        run: |i, o| {
            // SAFETY: `p` holds NP doubles, `xdot` NX.
            #[allow(unsafe_code, reason = "the C ABI's functions are unsafe to call")]
            let status =
                unsafe { dfacs_ffi::dfacs_nominal_state(i.p.as_ptr(), o.xdot.as_mut_ptr()) };
            status == DfacsStatus::Ok
        },
        finite: |o| finite(&o.xdot),
    },
    Case {
        name: "dfacs_rhs",
        run: |i, o| {
            // SAFETY: each pointer holds its vector's entries.
            #[allow(unsafe_code, reason = "the C ABI's functions are unsafe to call")]
            let status = unsafe {
                dfacs_ffi::dfacs_rhs(
                    i.t,
                    i.x.as_ptr(),
                    i.u.as_ptr(),
                    i.w.as_ptr(),
                    i.p.as_ptr(),
                    o.xdot.as_mut_ptr(),
                )
            };
            status == DfacsStatus::Ok
        },
        finite: |o| finite(&o.xdot),
    },
    Case {
        name: "dfacs_jacobians",
        run: |i, o| {
            // SAFETY: each input holds its vector's entries, each output
            // its dense Jacobian's.
            #[allow(unsafe_code, reason = "the C ABI's functions are unsafe to call")]
            let status = unsafe {
                dfacs_ffi::dfacs_jacobians(
                    i.t,
                    i.x.as_ptr(),
                    i.u.as_ptr(),
                    i.w.as_ptr(),
                    i.p.as_ptr(),
                    o.dense_x.as_mut_ptr(),
                    o.dense_u.as_mut_ptr(),
                    o.dense_w.as_mut_ptr(),
                )
            };
            status == DfacsStatus::Ok
        },
        finite: |o| finite(&o.dense_x) && finite(&o.dense_u) && finite(&o.dense_w),
    },
    Case {
        name: "dfacs_rhs_and_jacobians",
        run: |i, o| {
            // SAFETY: each input holds its vector's entries, each output
            // its function's.
            #[allow(unsafe_code, reason = "the C ABI's functions are unsafe to call")]
            let status = unsafe {
                dfacs_ffi::dfacs_rhs_and_jacobians(
                    i.t,
                    i.x.as_ptr(),
                    i.u.as_ptr(),
                    i.w.as_ptr(),
                    i.p.as_ptr(),
                    o.xdot.as_mut_ptr(),
                    o.jx.as_mut_ptr(),
                    o.ju.as_mut_ptr(),
                    o.jw.as_mut_ptr(),
                )
            };
            status == DfacsStatus::Ok
        },
        finite: |o| finite(&o.xdot) && finite(&o.jx) && finite(&o.ju) && finite(&o.jw),
    },
    Case {
        name: "dfacs_jacobian_nnz(X)",
        run: |_, o| nnz(0, o),
        finite: |_| true,
    },
    Case {
        name: "dfacs_jacobian_nnz(U)",
        run: |_, o| nnz(1, o),
        finite: |_| true,
    },
    Case {
        name: "dfacs_jacobian_nnz(W)",
        run: |_, o| nnz(2, o),
        finite: |_| true,
    },
    Case {
        name: "dfacs_jacobian_pattern(X)",
        run: |_, o| pattern(0, o),
        finite: |_| true,
    },
    Case {
        name: "dfacs_jacobian_pattern(U)",
        run: |_, o| pattern(1, o),
        finite: |_| true,
    },
    Case {
        name: "dfacs_jacobian_pattern(W)",
        run: |_, o| pattern(2, o),
        finite: |_| true,
    },
];
