//! Scenario files: the embedded default round-trips through
//! `dfacs scenario --print-default`, and every class of bad input is
//! refused by `dfacs simulate` with exit status 2 and a message that names
//! the line or the field and the rule, never a panic.

use crate::common;

use common::dfacs;

use std::path::Path;

use dfacs_core::inputs::ControlLaw;
use dfacs_core::params::Params;
use dfacs_core::state::{Control, State, nominal};
use dfacs_run::{Format, Resolution, Source};
use dfacs_scenario::{DisturbanceSpec, Law, MethodName, TAIJI_DEFAULT_TOML};

#[test]
fn print_default_parses_back_to_the_embedded_default() {
    let out = dfacs(&["scenario", "--print-default"]);
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8(out.stdout).expect("UTF-8");
    assert_eq!(text, TAIJI_DEFAULT_TOML);
    assert!(
        text.lines().filter(|l| l.starts_with('#')).count() > 20,
        "commented"
    );
    let printed = resolution(&text, "printed");
    let Resolution {
        scenario: embedded,
        resolved,
        inputs,
        ..
    } = Resolution::of(&Source::Default).expect("the default resolves");
    assert_eq!(printed.scenario, embedded);

    // What it resolves to: the Taiji parameters, the nominal state, the
    // drag-free law at 10 Hz and solar radiation pressure.
    assert_eq!(resolved.params, Params::taiji());
    assert_eq!(inputs.x0, nominal(&Params::taiji()).to_flat());
    assert_eq!(resolved.integrator.method, MethodName::Dopri5);
    let control = resolved.control.as_ref().expect("controlled");
    assert_eq!(control.sample_period, Some(0.1));
    assert_eq!(control.feedback.len(), 10);
    assert!(matches!(
        resolved.disturbances.as_slice(),
        [DisturbanceSpec::Srp { area, reflectivity, .. }] if *area == 5.0 && *reflectivity == 0.3
    ));
    assert!(resolved.notes.is_empty(), "{:?}", resolved.notes);
}

/// The TOML scenario `text`, resolved as every door resolves it.
fn resolution(text: &str, origin: &str) -> Resolution {
    Resolution::of(&Source::Text {
        text,
        format: Format::Toml,
        origin,
        folder: Path::new(""),
    })
    .expect("resolves")
}

/// A minimal valid scenario, to which each case adds one fault.
const BASE: &str = "name = \"t\"\nspan = 10.0\noutput_interval = 1.0\n";

/// Runs `dfacs simulate` on `text`; asserts exit status 2, one stderr line
/// containing every needle, and that nothing was written.
fn refused(text: &str, needles: &[&str]) {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("bad.toml");
    std::fs::write(&file, text).expect("scenario written");
    let run_dir = dir.path().join("run");
    let out = dfacs(&[
        "simulate",
        file.to_str().expect("UTF-8 path"),
        "--output",
        run_dir.to_str().expect("UTF-8 path"),
        "--quiet",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "for\n{text}\nstderr: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "one line: {stderr}");
    for needle in needles {
        assert!(
            stderr.contains(needle),
            "{stderr:?} should contain {needle:?}"
        );
    }
    assert!(
        !Path::new(&run_dir).exists(),
        "no run folder for refused input"
    );
}

#[test]
fn malformed_toml_names_the_line() {
    refused(
        &format!("{BASE}[initial\nr_s = [1, 2, 3]\n"),
        &["bad.toml:4:9:", "unclosed table"],
    );
    refused(
        &format!("{BASE}span = 5.0\n"),
        &["bad.toml:4:", "duplicate key"],
    );
}

#[test]
fn unknown_fields_name_the_line_and_the_field() {
    refused(
        &format!("{BASE}spna = 1.0\n"),
        &["bad.toml:4:1:", "unknown field `spna`"],
    );
    refused(
        &format!("{BASE}[initial]\nr_S = [1.0, 0.0, 0.0]\n"),
        &["bad.toml:5:1:", "unknown field `r_S`", "expected one of"],
    );
    refused(
        &format!("{BASE}[params]\nassemblies = [{{}}, {{ kp = 1.0 }}]\n"),
        &["bad.toml:5:", "unknown field `kp`"],
    );
    refused(
        &format!("{BASE}[integrator]\nmethod = \"dopri5\"\n[integrator.atol]\nr_M3 = 1e-9\n"),
        &["bad.toml:7:8:", "unknown field `r_M3`", "r_M1"],
    );
    refused(
        &format!("{BASE}[[disturbance]]\ntype = \"wind\"\n"),
        &[
            "bad.toml:5:8:",
            "disturbance[0].type",
            "unknown variant `wind`",
            "srp",
        ],
    );
}

#[test]
fn wrong_types_and_sizes_name_the_line() {
    refused(
        "name = \"t\"\nspan = \"long\"\noutput_interval = 1.0\n",
        &["bad.toml:2:8:", "span"],
    );
    refused(
        &format!("{BASE}[initial]\nr_M1 = [1e-6, 0.0]\n"),
        &["bad.toml:5:", "initial.r_M1"],
    );
    refused(
        &format!("{BASE}[control]\nu0 = {{ F_T = [1.0, 2.0] }}\n"),
        &["bad.toml:5:", "`F_T` has 3 entries, got 2"],
    );
    refused(
        "span = 1.0\noutput_interval = 1.0\n",
        &["missing field `name`"],
    );
}

#[test]
fn unphysical_parameters_name_the_field_and_the_rule() {
    refused(
        &format!("{BASE}[params]\nm_S = -422.7\n"),
        &["params", "`m_S` must be positive", "-422.7"],
    );
    refused(
        &format!("{BASE}[params]\nJ_S = [[200.0, 0, 0], [0, -1.0, 0], [0, 0, 190.0]]\n"),
        &["params", "`J_S` is not positive definite"],
    );
    refused(
        &format!(
            "{BASE}[params]\nassemblies = [{{}}, {{ J_OA = [[0.5, 2, 0], [2, 3.3, 0], [0, 0, 3.3]] }}]\n"
        ),
        &["`assemblies[1].J_OA` is not positive definite"],
    );
    refused(
        &format!("{BASE}[params]\nmu = nan\n"),
        &["`mu` is not finite"],
    );
}

#[test]
fn quaternion_offsets_must_be_unit() {
    refused(
        &format!("{BASE}[initial]\ndq_s = [1.0, 0.1, 0.0, 0.0]\n"),
        &["initial.dq_s", "must be a unit quaternion", "|q| = 1.00498"],
    );
    refused(
        &format!("{BASE}[initial]\ndq_M2 = [0.0, 0.0, 0.0, 0.0]\n"),
        &["initial.dq_M2", "must be a unit quaternion", "|q| = 0"],
    );
    refused(
        &format!("{BASE}[initial]\ndtheta_M1 = [1e-6, 0, 0]\ndq_M1 = [1, 0, 0, 0]\n"),
        &["initial.dq_M1", "at most one of dtheta_M1 and dq_M1"],
    );
}

#[test]
fn non_finite_numbers_name_the_field() {
    refused(
        &format!("{BASE}[initial]\nr_M1 = [1e-6, nan, 0.0]\n"),
        &["initial.r_M1[1]", "not a finite number"],
    );
    refused(
        &format!("{BASE}[initial]\nzeta2 = inf\n"),
        &["initial.zeta2", "not a finite number"],
    );
    refused(
        "name = \"t\"\nspan = inf\noutput_interval = 1.0\n",
        &["span", "must be positive and finite, got inf"],
    );
    refused(
        &format!(
            "{BASE}[control]\n[[control.feedback]]\ninput = \"F_T\"\nstate = \"r_M1\"\ndiagonal = [1.0, -inf, 0.0]\n"
        ),
        &["control.feedback[0].diagonal[4]", "not a finite number"],
    );
}

#[test]
fn spans_steps_and_periods_must_be_positive() {
    refused(
        "name = \"t\"\nspan = 0.0\noutput_interval = 1.0\n",
        &["span", "must be positive and finite, got 0"],
    );
    refused(
        "name = \"t\"\nspan = -5.0\noutput_interval = 1.0\n",
        &["span", "must be positive", "-5"],
    );
    refused(
        "name = \"t\"\nspan = 10.0\noutput_interval = 0.0\n",
        &["output_interval", "must be positive"],
    );
    refused(
        "name = \"t\"\nspan = 10.0\noutput_interval = 20.0\n",
        &["output_interval", "at most the span"],
    );
    refused(
        &format!("{BASE}[integrator]\nmethod = \"rk4\"\nstep = 0.0\n"),
        &["integrator.step", "must be positive"],
    );
    refused(
        &format!("{BASE}[integrator]\nmethod = \"rk4\"\n"),
        &["integrator.step", "required with method = \"rk4\""],
    );
    refused(
        &format!("{BASE}[integrator]\nrtol = -1e-9\n"),
        &["integrator.rtol", "must be positive"],
    );
    refused(
        &format!("{BASE}[integrator.atol]\nv_M1 = 0.0\n"),
        &["integrator.atol.v_M1", "must be positive"],
    );
    refused(
        &format!("{BASE}[control]\nsample_period = 0.0\n"),
        &["control.sample_period", "must be positive"],
    );
}

#[test]
fn force_models_are_checked() {
    refused(
        &format!("{BASE}[[disturbance]]\ntype = \"srp\"\narea = 5.0\nreflectivity = 1.5\n"),
        &["disturbance[0].reflectivity", "within [0, 1]", "1.5"],
    );
    refused(
        &format!("{BASE}[[disturbance]]\ntype = \"srp\"\narea = -5.0\nreflectivity = 0.3\n"),
        &["disturbance[0].area", "non-negative"],
    );
    refused(
        &format!(
            "{BASE}[control]\n[[control.feedback]]\ninput = \"F_X\"\nstate = \"r_M1\"\ndiagonal = [1, 1, 1]\n"
        ),
        &[
            "control.feedback[0].input",
            "unknown input block `F_X`",
            "F_T",
        ],
    );
    refused(
        &format!(
            "{BASE}[control]\n[[control.feedback]]\ninput = \"F_T\"\nstate = \"q_M1\"\ndiagonal = [1, 1, 1]\n"
        ),
        &[
            "control.feedback[0].state",
            "unknown state `q_M1`",
            "dtheta_M1",
        ],
    );
    refused(
        &format!(
            "{BASE}[control]\n[[control.feedback]]\ninput = \"tau_1\"\nstate = \"r_M1\"\ngain = [[1, 2]]\n"
        ),
        &["control.feedback[0].gain", "must be 1 x 3"],
    );
}

#[test]
fn a_missing_file_is_bad_input() {
    let out = dfacs(&["simulate", "/nonexistent/scenario.toml", "--quiet"]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("cannot read /nonexistent/scenario.toml"),
        "{stderr}"
    );
}

#[test]
fn the_annotated_scenario_example_is_valid() {
    // docs/scenario.md shows this file (tests/documentation.rs checks it is
    // its text and flies it).
    let example = include_str!("../../examples/scenario.toml");
    let Resolution {
        resolved, inputs, ..
    } = resolution(example, "examples/scenario.toml");
    assert_eq!(resolved.disturbances.len(), 2);
    assert_eq!(State::from_flat(&inputs.x0).tm[0].r_m[0], 1e-6);
}

/// The closed-loop settings: one control law at a time, noise only with a
/// sampled law, and the design's own settings checked.
#[test]
fn closed_loop_settings_are_checked() {
    let closed_loop = include_str!("../../scenarios/taiji-closed-loop.toml");
    let with_control = format!("{closed_loop}\n[control]\nsample_period = 0.1\n");
    refused(&with_control, &["controller", "not both"]);
    let noise_only = format!("{BASE}[noise]\nseed = 1\nu = {{ F_T = [1e-7, 0.0, 0.0] }}\n");
    refused(&noise_only, &["noise", "sampled control law"]);
    let negative = closed_loop.replace("u = { F_T = [1.7e-7,", "u = { F_T = [-1.7e-7,");
    refused(&negative, &["noise.u", "entry 0", "non-negative"]);
    let slow = closed_loop.replace("drag_free = 2.0", "drag_free = 0.0");
    refused(&slow, &["controller", "bandwidth.drag_free", "positive"]);
    let fast = closed_loop.replace("sample_period = 0.1 ", "sample_period = 1e-4 ");
    refused(
        &fast,
        &["controller.sample_period", "8.64e8 control samples"],
    );
}

/// A feedback term measures from the nominal state, not from the initial
/// state: a TM_1 offset at t = 0 is commanded against at once.
#[test]
fn feedback_measures_from_the_nominal_state() {
    let text = format!(
        "{BASE}[initial]\nr_M1 = [1e-6, 0.0, 0.0]\n[control]\n\
         [[control.feedback]]\ninput = \"F_E1\"\nstate = \"r_M1\"\ndiagonal = [-2.0, -3.0, -4.0]\n"
    );
    let inputs = resolution(&text, "feedback").inputs;
    let Law::Feedback { mut law, period } = inputs.law else {
        panic!("a feedback law")
    };
    assert_eq!(period, None);
    let u = Control::from_flat(&law.control(0.0, &inputs.x0));
    assert_eq!(u.tm[0].f_e, [-2e-6, 0.0, 0.0]);
}

/// `[plots]`: known figures only, a window within the span, a size in
/// bounds and a settling time within the span; unknown keys refused.
#[test]
fn plot_settings_are_checked() {
    refused(
        &format!("{BASE}[plots]\nfigures = [\"tm1\", \"inertial\"]\n"),
        &[
            "plots.figures[1]",
            "unknown figure \"inertial\"",
            "orbit, spacecraft, tm1",
        ],
    );
    refused(
        &format!("{BASE}[plots]\nwindow = [5.0, 20.0]\n"),
        &["plots.window", "t1 <= the span (10 s)"],
    );
    refused(
        &format!("{BASE}[plots]\nwindow = [5.0, 5.0]\n"),
        &["plots.window", "t0 < t1"],
    );
    refused(
        &format!("{BASE}[plots]\nwidth = 100\n"),
        &["plots.width", "320 to 8000 pixels, got 100"],
    );
    refused(
        &format!("{BASE}[plots]\nheight = -3\n"),
        &["bad.toml:5:", "plots.height"],
    );
    refused(
        &format!("{BASE}[plots]\nsettle = 10.0\n"),
        &["plots.settle", "below the span"],
    );
    refused(
        &format!("{BASE}[plots]\nsize = 3\n"),
        &["bad.toml:5:1:", "unknown field `size`", "figures"],
    );
}
