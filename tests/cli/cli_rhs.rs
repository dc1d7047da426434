//! `dfacs rhs` end to end: the JSON schema, agreement of both models with the
//! 50-digit vectors through the program, and one test per class of bad input.

use crate::common;

use common::{assert_refusal, load_vectors, max_block_scaled_error};
use dfacs_core::layout::index::x as at;
use dfacs_core::params::Params;
use dfacs_core::state::{Control, Disturbance, NU, NW, NX, nominal};
use dfacs_scenario::ParamsJson;
use serde_json::{Value, json};

/// Runs `dfacs rhs` on `input`; returns (exit code, stdout, stderr).
fn run(input: &str) -> (i32, String, String) {
    common::outcome(common::dfacs_with_stdin(&["rhs"], input))
}

fn nominal_x() -> Vec<f64> {
    nominal(&Params::taiji()).to_flat().to_vec()
}

fn array(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|e| e.as_f64().expect("a number"))
        .collect()
}

/// Asserts a refusal: exit status 2, no output, one stderr line containing `needle`.
fn assert_refused(input: &str, needle: &str) {
    assert_refusal(run(input), 2, needle, input);
}

#[test]
fn both_models_reproduce_the_vectors_through_the_program() {
    for v in load_vectors().iter().step_by(3) {
        for model in ["generated", "reference"] {
            let request = json!({
                "t": v.t, "x": v.x.to_vec(), "u": v.u.to_vec(), "w": v.w.to_vec(),
                "params": serde_json::to_value(ParamsJson(&v.params)).expect("params serialise"),
                "model": model,
            });
            let (code, stdout, stderr) = run(&request.to_string());
            assert_eq!(code, 0, "{stderr}");
            let response: Value = serde_json::from_str(&stdout).expect("JSON out");
            let xdot: [f64; NX] = array(&response["xdot"]).try_into().expect("NX entries");
            let (e, block, _) = max_block_scaled_error(&xdot, &v.xdot);
            assert!(e <= 1e-12, "{} ({model}): {block} off by {e:e}", v.label);
            assert!(response.get("jac_x").is_none());
        }
    }
}

#[test]
fn defaults_and_jacobian_shapes() {
    let request = json!({"t": 0.0, "x": nominal_x(), "jacobians": true});
    let (code, stdout, stderr) = run(&request.to_string());
    assert_eq!(code, 0, "{stderr}");
    let response: Value = serde_json::from_str(&stdout).expect("JSON out");
    for (name, cols) in [("jac_x", NX), ("jac_u", NU), ("jac_w", NW)] {
        let rows = response[name].as_array().expect("rows");
        assert_eq!(rows.len(), NX);
        assert!(
            rows.iter()
                .all(|r| r.as_array().map(Vec::len) == Some(cols))
        );
    }
    // dr_s/dt = v_s: the r_s.1 row of df/dx is the unit vector of v_s.1.
    let row0 = array(&response["jac_x"][at::R_S_1]);
    assert_eq!(row0[at::V_S_1], 1.0);
    assert_eq!(row0.iter().filter(|v| **v != 0.0).count(), 1);
    // A partial override changes only what it names: a heavier spacecraft
    // halves the thrust acceleration d(dv_s)/dF_T.
    let base = json!({"t": 0.0, "x": nominal_x(), "jacobians": true});
    let heavy = json!({"t": 0.0, "x": nominal_x(), "jacobians": true,
        "params": {"m_S": 2.0 * Params::taiji().m_s, "assemblies": [{}, {"k_p": 0.5}]}});
    let b: Value = serde_json::from_str(&run(&base.to_string()).1).expect("JSON out");
    let h: Value = serde_json::from_str(&run(&heavy.to_string()).1).expect("JSON out");
    let (db, dh) = (array(&b["jac_u"][at::V_S_1]), array(&h["jac_u"][at::V_S_1]));
    let f_t = dfacs_core::layout::index::u::F_T_1;
    assert!(db[f_t] != 0.0 && (dh[f_t] - db[f_t] / 2.0).abs() <= 1e-15 * db[f_t].abs());
}

#[test]
fn malformed_json_is_refused() {
    assert_refused("{\"t\": 0, \"x\": [", "invalid request");
    assert_refused("", "invalid request");
    assert_refused("{\"t\": 0, \"x\": [1]} trailing", "invalid request");
}

#[test]
fn missing_and_unknown_fields_are_refused() {
    assert_refused(&json!({"x": nominal_x()}).to_string(), "`t`");
    assert_refused(&json!({"t": 0}).to_string(), "`x`");
    assert_refused(
        &json!({"t": 0, "x": nominal_x(), "jacobian": true}).to_string(),
        "jacobian",
    );
    assert_refused(
        &json!({"t": 0, "x": nominal_x(), "params": {"assemblies": [{"J_OB": 1}, {}]}}).to_string(),
        "params.assemblies[0]",
    );
    assert_refused(
        &json!({"t": 0, "x": nominal_x(), "model": "casadi"}).to_string(),
        "model",
    );
}

/// Inputs by block name are the flat vectors with those blocks filled in
/// and zeros elsewhere, to the bit.
#[test]
fn inputs_by_block_name_are_the_flat_inputs() {
    let (mut u, mut w) = (
        Control::from_flat(&[0.0; NU]),
        Disturbance::from_flat(&[0.0; NW]),
    );
    u.f_t = [1e-5, -2e-5, 3e-6];
    u.oa[1].tau = 4e-7;
    w.tm[0].f_dm = [1e-14, 0.0, -3e-14];
    w.oa[0].tau_d = 2e-9;
    let flat = json!({"t": 1e4, "x": nominal_x(), "u": u.to_flat().to_vec(),
        "w": w.to_flat().to_vec(), "jacobians": true});
    let named = json!({"t": 1e4, "x": nominal_x(),
        "u": {"F_T": u.f_t, "tau_2": u.oa[1].tau},
        "w": {"F_DM1": w.tm[0].f_dm, "tau_D1": w.oa[0].tau_d}, "jacobians": true});
    let (code, by_flat, _) = run(&flat.to_string());
    assert_eq!(code, 0);
    let (code, by_name, err) = run(&named.to_string());
    assert_eq!(code, 0, "{err}");
    assert_eq!(by_flat, by_name);
    for (input, needle) in [
        (
            json!({"F_DX": [0, 0, 0]}),
            "w.F_DX: unknown field `F_DX`, expected one of `F_DS`",
        ),
        (json!({"F_DM1": [1e-14, 0]}), "`F_DM1` has 3 entries, got 2"),
        (json!({"tau_D1": [1, 2]}), "`tau_D1` has 1 entries, got 2"),
    ] {
        assert_refused(
            &json!({"t": 0, "x": nominal_x(), "w": input}).to_string(),
            needle,
        );
    }
    assert_refused(
        &format!(
            r#"{{"t": 0, "x": {:?}, "u": {{"F_T": [0, 0, 0], "F_T": [1, 0, 0]}}}}"#,
            nominal_x()
        ),
        "`F_T` given twice",
    );
}

#[test]
fn wrong_lengths_are_refused() {
    let mut x = nominal_x();
    x.pop();
    assert_refused(
        &json!({"t": 0, "x": x}).to_string(),
        &format!("x: expected {NX} entries, got {}", NX - 1),
    );
    assert_refused(
        &json!({"t": 0, "x": nominal_x(), "u": vec![0.0; NU - 1]}).to_string(),
        &format!("u: expected {NU}"),
    );
    assert_refused(
        &json!({"t": 0, "x": nominal_x(), "w": vec![0.0; NW + 1]}).to_string(),
        &format!("w: expected {NW}"),
    );
    assert_refused(
        &json!({"t": 0, "x": nominal_x(), "params": {"assemblies": [{}]}}).to_string(),
        "assemblies",
    );
    assert_refused(
        &json!({"t": 0, "x": nominal_x(), "params": {"J_S": [[1, 0, 0], [0, 1, 0]]}}).to_string(),
        "params.J_S",
    );
}

#[test]
fn non_finite_numbers_are_refused() {
    // JSON has no NaN; a number beyond binary64 is the way in.
    let x: Vec<String> = nominal_x().iter().map(|v| format!("{v:e}")).collect();
    let mut bad = x.clone();
    bad[at::Q_S_1] = "1e999".into();
    assert_refused(&format!("{{\"t\": 0, \"x\": [{}]}}", bad.join(",")), "x");
    assert_refused(
        &format!("{{\"t\": 1e400, \"x\": [{}]}}", x.join(",")),
        "invalid request",
    );
}

#[test]
fn unphysical_parameters_are_refused() {
    let x = nominal_x();
    assert_refused(
        &json!({"t": 0, "x": x, "params": {"m_S": -1.0}}).to_string(),
        "m_S",
    );
    assert_refused(
        &json!({"t": 0, "x": x, "params": {"m_M": 0.0}}).to_string(),
        "m_M",
    );
    assert_refused(
        &json!({"t": 0, "x": x, "params": {"J_S": [[200, 1, 0], [0, 200, 0], [0, 0, 200]]}})
            .to_string(),
        "J_S",
    );
    assert_refused(
        &json!({"t": 0, "x": x, "params": {"assemblies": [{}, {"J_OA": [[1, 0, 0], [0, -1, 0], [0, 0, 1]]}]}})
            .to_string(),
        "assemblies[1].J_OA",
    );
}

#[test]
fn zero_quaternions_and_non_finite_results_are_refused() {
    let mut x = nominal_x();
    x[at::Q_M1..at::Q_M1 + 4].fill(0.0);
    // |q| = 0, not the NaN of 0/0.
    assert_refused(
        &json!({"t": 0, "x": x}).to_string(),
        "x.q_M1: |q| = 0 is outside [1e-100, 1e100]",
    );
    // A spacecraft 1e300 m from the centre overflows the gravity terms.
    let mut x = nominal_x();
    x[at::R_S_1] = 1e300;
    assert_refused(&json!({"t": 0, "x": x}).to_string(), "non-finite");
}
