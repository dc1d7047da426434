//! Faults end a run cleanly, with an error that names what and where: a
//! non-finite input (u from the control law, w from the disturbances), a
//! non-finite state, a step-size collapse, a run folder that cannot be
//! created (refused before the run), and an interrupt (SIGINT), after which
//! the folder is marked incomplete and no file looks whole.

use crate::common;

use common::{default_atols, dfacs, path};

use std::fs;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use dfacs_core::blocks;
use dfacs_core::inputs::{ControlLaw, DisturbanceModel, Disturbances};
use dfacs_core::integrate::{Adaptive, IntegrationError, Method};
use dfacs_core::params::Params;
use dfacs_core::simulate::{ControlInput, Integrator, RunError, Simulation, simulate};
use dfacs_core::state::{Control, Disturbance, NU, NW, NX};

use serde_json::Value;

/// A thrust whose second component turns NaN from t = 2 s on.
struct NanAfter2s;

impl ControlLaw for NanAfter2s {
    fn control(&mut self, t: f64, _x: &[f64; NX]) -> [f64; NU] {
        let mut u = Control::from_flat(&[0.0; NU]);
        u.f_t[1] = if t >= 2.0 { f64::NAN } else { 1e-6 };
        u.to_flat()
    }
}

/// A disturbance torque on OA 1 that becomes infinite from t = 3 s on.
struct InfiniteAfter3s;

impl DisturbanceModel for InfiniteAfter3s {
    fn disturbance(&self, t: f64, _x: &[f64; NX], _p: &Params<f64>) -> [f64; NW] {
        let mut w = Disturbance::from_flat(&[0.0; NW]);
        w.oa[0].tau_d = if t >= 3.0 { f64::INFINITY } else { 0.0 };
        w.to_flat()
    }
}

fn adaptive(min_step: f64, rtol: f64) -> Integrator {
    let mut settings = Adaptive::new(rtol, default_atols());
    settings.min_step = min_step;
    Integrator::Adaptive {
        method: Method::DormandPrince5,
        settings: Box::new(settings),
    }
}

fn run(
    integrator: Integrator,
    x0: [f64; NX],
    control: ControlInput,
    disturbances: &dyn DisturbanceModel,
) -> dfacs_core::simulate::Outcome {
    let params = Params::taiji();
    simulate(
        Simulation {
            params: &params,
            x0,
            span: 10.0,
            output_interval: 1.0,
            integrator,
            control,
            disturbances,
            noise: None,
            on_sample: None,
            record_inputs: false,
        },
        &mut |_| {},
    )
}

fn nominal() -> [f64; NX] {
    dfacs_core::state::nominal(&Params::taiji()).to_flat()
}

#[test]
fn a_non_finite_control_input_is_named_with_its_time() {
    for integrator in [Integrator::Rk4 { step: 0.5 }, adaptive(1e-9, 1e-10)] {
        let outcome = run(
            integrator,
            nominal(),
            ControlInput::Continuous(Box::new(NanAfter2s)),
            &Disturbances::default(),
        );
        let Some(RunError::NonFiniteInput {
            t,
            entry,
            source,
            then,
            ..
        }) = &outcome.error
        else {
            panic!("not an input fault: {:?}", outcome.error);
        };
        assert_eq!((entry.as_str(), *source), ("u.F_T_2", "control law"));
        // The first evaluation at or after 2 s, within one step of it.
        assert!((2.0..2.5).contains(t), "t = {t}");
        // And the integrator stopped on the spoilt state, within a step (0.5 s
        // at most) of that time.
        let stopped_at = match then {
            IntegrationError::NonFinite { t, .. }
            | IntegrationError::StepTooSmall { t, .. }
            | IntegrationError::TooManyRejections { t, .. } => *t,
            other => panic!("unexpected {other}"),
        };
        assert!((1.5..=2.5).contains(&stopped_at), "stopped at {stopped_at}");
        let message = outcome.error.as_ref().map(ToString::to_string);
        let message = message.unwrap_or_default();
        assert!(
            message.contains("u.F_T_2") && message.contains("NaN"),
            "{message}"
        );
        // The history stops before the fault and holds only finite rows.
        let last = *outcome.history.t.last().expect("rows");
        assert!(last <= *t && last >= 1.0, "last row at {last}");
        assert!(outcome.history.x.iter().flatten().all(|v| v.is_finite()));
    }
}

#[test]
fn a_non_finite_disturbance_is_named_with_its_time() {
    let outcome = run(
        Integrator::Rk4 { step: 0.25 },
        nominal(),
        ControlInput::None,
        &InfiniteAfter3s,
    );
    match &outcome.error {
        Some(RunError::NonFiniteInput {
            t,
            entry,
            value,
            source,
            ..
        }) => {
            assert_eq!(entry, "w.tau_D1");
            assert_eq!(*source, "disturbance models");
            assert_eq!(*value, f64::INFINITY);
            assert!((3.0..3.25).contains(t), "t = {t}");
        }
        other => panic!("not an input fault: {other:?}"),
    }
}

#[test]
fn a_non_finite_state_is_named_with_its_time() {
    // A spin rate whose centripetal terms overflow f64.
    let mut x0 = nominal();
    let w_s = blocks::find(&blocks::X, "w_s").expect("w_s");
    x0[w_s.start] = 1e160;
    let outcome = run(
        Integrator::Rk4 { step: 0.5 },
        x0,
        ControlInput::None,
        &Disturbances::default(),
    );
    match &outcome.error {
        Some(RunError::Integration(IntegrationError::NonFinite { t, entry })) => {
            assert!(
                (t - 0.5).abs() < 1e-12,
                "the first step spoils the state: {t}"
            );
            assert!(
                blocks::X.iter().any(|b| entry.starts_with(b.name)),
                "{entry}"
            );
        }
        other => panic!("not a state fault: {other:?}"),
    }
}

#[test]
fn a_step_size_collapse_names_its_time_step_and_limiting_entry() {
    // A floor of 1 s under a tolerance that needs far smaller steps: the
    // spacecraft spinning at 0.5 rad/s.
    let mut x0 = nominal();
    x0[dfacs_core::layout::index::x::W_S_3] += 0.5;
    let outcome = run(
        adaptive(1.0, 1e-14),
        x0,
        ControlInput::None,
        &Disturbances::default(),
    );
    match &outcome.error {
        Some(RunError::Integration(IntegrationError::StepTooSmall {
            t,
            step,
            floor,
            entry,
        })) => {
            assert_eq!(*floor, 1.0);
            assert!(*step < 1.0 && *t < 10.0, "step {step} at {t}");
            assert!(
                blocks::X.iter().any(|b| entry.starts_with(b.name)),
                "{entry}"
            );
            let message = outcome.error.as_ref().map(ToString::to_string);
            assert!(
                message.is_some_and(|m| m.contains("fell below its floor") && m.contains(entry)),
            );
        }
        other => panic!("not a step-size collapse: {other:?}"),
    }
}

#[test]
fn a_run_folder_that_cannot_be_created_is_refused_before_the_run() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("a-file");
    fs::write(&file, "not a folder").expect("written");
    let run = file.join("run");
    let started = Instant::now();
    // The default scenario takes minutes; a refusal before it takes none.
    let out = dfacs(&["simulate", "--output", path(&run), "--quiet"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("cannot take the run folder") && stderr.contains(path(&run)),
        "{stderr}"
    );
    assert!(started.elapsed() < Duration::from_secs(60));
    assert!(!run.exists());
}

#[test]
fn an_interrupt_stops_the_run_and_leaves_it_marked_incomplete() {
    // Small RK4 steps over a long span: hours of work, unless interrupted
    // (past the default step limit, raised for it).
    let text = "name = \"long\"\nspan = 1e6\noutput_interval = 10.0\n\
                [integrator]\nmethod = \"rk4\"\nstep = 1e-3\n[limits]\nsteps = 1e10\n";
    let dir = tempfile::tempdir().expect("temp dir");
    let scenario = dir.path().join("long.toml");
    fs::write(&scenario, text).expect("written");
    let run = dir.path().join("run");
    let child = common::with_default_signals(&mut Command::new(env!("CARGO_BIN_EXE_dfacs")))
        .args([
            "simulate",
            path(&scenario),
            "--output",
            path(&run),
            "--quiet",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("dfacs starts");
    crate::hostile::wait_for_folder(&run);
    std::thread::sleep(Duration::from_millis(1500));
    let signal = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(signal.success());
    let out = child.wait_with_output().expect("dfacs ends");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(
        stderr.contains("interrupted after the step to t = ") && stderr.contains(path(&run)),
        "{stderr}"
    );

    let marker = fs::read_to_string(run.join("INCOMPLETE")).expect("marker kept");
    assert!(marker.contains("interrupted"), "{marker}");
    let record: Value =
        serde_json::from_str(&fs::read_to_string(run.join("run.json")).expect("run.json"))
            .expect("JSON");
    let why = record["status"]["interrupted"].as_str().unwrap_or_default();
    assert!(
        why.contains("interrupted after the step"),
        "{}",
        record["status"]
    );
    // The history is there, under a name that says it is not whole.
    assert!(!run.join("history.csv").exists() && !run.join("history.npz").exists());
    let csv = fs::read_to_string(run.join("history.incomplete.csv")).expect("history");
    let rows = csv.lines().count() - 1;
    assert!((1..10_001).contains(&rows), "{rows} rows");
    assert!(run.join("history.incomplete.npz").exists());
    assert_eq!(
        record["files"][0]["file"].as_str(),
        Some("history.incomplete.csv")
    );
    for entry in fs::read_dir(&run).expect("listed") {
        let name = entry.expect("entry").file_name();
        assert!(!name.to_string_lossy().ends_with(".partial"), "{name:?}");
    }
}
