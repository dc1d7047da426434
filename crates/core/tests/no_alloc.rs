//! The generated functions allocate nothing: a counting global allocator sees
//! no allocation on this thread while rhs, each Jacobian and the fused
//! function run, nor while each integrator takes one step of the generated
//! model.
#![allow(
    clippy::expect_used,
    reason = "a test fails by panicking, with what broke"
)]

#[global_allocator]
static GLOBAL: dfacs_test_support::allocations::Counting =
    dfacs_test_support::allocations::Counting;

use dfacs_core::blocks;
use dfacs_core::inputs::ConstantInputs;
use dfacs_core::integrate::{Adaptive, Method, integrate_adaptive, integrate_rk4};
use dfacs_core::params::Params;
use dfacs_core::plant::Plant;
use dfacs_core::state::{NU, NW, NX, nominal};
use dfacs_generated as generated;
use dfacs_scenario::default_atol;
use dfacs_test_support::allocations::allocations_during;

#[test]
fn generated_functions_do_not_allocate() {
    let params = Params::taiji();
    let p = params.to_flat();
    let x = nominal(&params).to_flat();
    let (u, w) = ([1e-6; NU], [1e-7; NW]);
    let mut xdot = [0.0; NX];
    let mut jx = [0.0; generated::jac_x::JAC_X_NNZ];
    let mut ju = [0.0; generated::jac_u::JAC_U_NNZ];
    let mut jw = [0.0; generated::jac_w::JAC_W_NNZ];

    // The counter itself works: a Vec allocates.
    assert!(allocations_during(|| drop(std::hint::black_box(vec![1.0; 8]))) > 0);

    let counts = [
        (
            "rhs",
            allocations_during(|| generated::rhs(1e5, &x, &u, &w, &p, &mut xdot)),
        ),
        (
            "jac_x",
            allocations_during(|| generated::jac_x(1e5, &x, &u, &w, &p, &mut jx)),
        ),
        (
            "jac_u",
            allocations_during(|| generated::jac_u(1e5, &x, &u, &w, &p, &mut ju)),
        ),
        (
            "jac_w",
            allocations_during(|| generated::jac_w(1e5, &x, &u, &w, &p, &mut jw)),
        ),
        (
            "rhs_and_jacobians",
            allocations_during(|| {
                generated::rhs_and_jacobians(
                    1e5, &x, &u, &w, &p, &mut xdot, &mut jx, &mut ju, &mut jw,
                )
            }),
        ),
    ];
    assert!(xdot.iter().chain(&jx).all(|v| v.is_finite()));
    for (name, n) in counts {
        assert_eq!(n, 0, "{name} allocated {n} times");
    }
}

#[test]
fn one_integrator_step_of_the_generated_model_does_not_allocate() {
    let params = Params::taiji();
    let x0 = nominal(&params).to_flat();
    let inputs = ConstantInputs {
        u: [1e-6; NU],
        w: [1e-7; NW],
    };
    let mut system = Plant::new(&params, inputs);
    let mut atol = [0.0; NX];
    for block in &blocks::X {
        atol[blocks::range(block)].fill(default_atol(block).unwrap_or(f64::NAN));
    }
    let mut settings = Adaptive::new(1e-10, atol);
    let h = 0.1;
    settings.initial_step = Some(h);
    let outputs = [h];

    let mut rk4 = None;
    let n_rk4 = allocations_during(|| {
        rk4 = Some(integrate_rk4(&mut system, 0.0, x0, h, h, |_, _| {}));
    });
    let mut adaptive = Vec::with_capacity(2);
    let mut n_adaptive = Vec::with_capacity(2);
    for method in [Method::DormandPrince5, Method::Dop853] {
        let mut run = None;
        n_adaptive.push(allocations_during(|| {
            run = Some(integrate_adaptive(
                &mut system,
                method,
                &settings,
                0.0,
                x0,
                h,
                &outputs,
                |_, _| {},
            ));
        }));
        adaptive.push((method, run));
    }

    let (x, stats) = rk4.expect("ran").expect("RK4 step succeeds");
    assert_eq!(stats.accepted, 1);
    assert!(x.iter().all(|v| v.is_finite()));
    assert_eq!(n_rk4, 0, "an RK4 step allocated {n_rk4} times");
    for ((method, run), n) in adaptive.into_iter().zip(n_adaptive) {
        let (x, stats) = run.expect("ran").expect("adaptive step succeeds");
        assert_eq!((stats.accepted, stats.rejected), (1, 0), "{method:?}");
        assert!(x.iter().all(|v| v.is_finite()));
        assert_eq!(n, 0, "a {method:?} step allocated {n} times");
    }
}
