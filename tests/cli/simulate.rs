//! `dfacs simulate` end to end, and the driver and force models it rests
//! on: the zero-order hold samples only at its instants, solar radiation
//! pressure has its closed form and direction, a free test mass follows f,
//! a test mass leaving its gap is reported, and a failed run is marked.

use crate::common;

use common::{dfacs, path};

use std::cell::RefCell;
use std::fs;
use std::path::Path;
use std::process::Command;
use std::rc::Rc;

use dfacs_core::absolute::to_absolute;
use dfacs_core::inputs::{
    ASTRONOMICAL_UNIT, ControlLaw, DisturbanceModel, Disturbances, SOLAR_PRESSURE_1AU,
    SolarRadiationPressure, ZeroOrderHold, srp_load, sun_to_spacecraft,
};
use dfacs_core::integrate::{Adaptive, Method};
use dfacs_core::model::Model;
use dfacs_core::params::Params;
use dfacs_core::simulate::{ControlInput, Integrator, Simulation, output_times, simulate};
use dfacs_core::state::{Control, Disturbance, NU, NW, NX, State, nominal};
use nalgebra::{Matrix3, Quaternion, Vector3};
use serde_json::Value;

/// The CSV's header and rows.
fn read_csv(file: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut reader = csv::Reader::from_path(file).expect("CSV opens");
    let header = reader
        .headers()
        .expect("header")
        .iter()
        .map(str::to_owned)
        .collect();
    let rows = reader
        .records()
        .map(|r| {
            r.expect("row")
                .iter()
                .map(|v| v.parse::<f64>().expect("a number"))
                .collect()
        })
        .collect();
    (header, rows)
}

/// One array of an `.npz`: its shape and values.
fn read_npz(file: &Path, name: &str) -> (Vec<u64>, Vec<f64>) {
    let mut zip = zip::ZipArchive::new(fs::File::open(file).expect("npz opens")).expect("a zip");
    let entry = zip.by_name(&format!("{name}.npy")).expect("array present");
    let npy = npyz::NpyFile::new(entry).expect("an npy");
    let shape = npy.shape().to_vec();
    (shape, npy.into_vec::<f64>().expect("f64 data"))
}

#[test]
fn the_default_runs_end_to_end_into_a_run_folder() {
    let dir = tempfile::tempdir().expect("temp dir");
    let run = dir.path().join("run");
    let out = dfacs(&["simulate", "--output", path(&run)]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stdout}\n{stderr}");
    assert!(stdout.contains("dfacs simulate: taiji-default"), "{stdout}");
    assert!(stdout.contains("no warnings"), "{stdout}");
    // Not a terminal: no progress bar.
    assert!(stderr.is_empty(), "{stderr}");

    // CSV: t, the 43 states, u as applied and w, named with units, one row
    // per output time.
    let (header, rows) = read_csv(&run.join("history.csv"));
    assert_eq!(header.len(), 1 + NX + NU + NW);
    assert_eq!(header[1 + NX], "F_T_1 [N]");
    assert_eq!(header[0], "t [s]");
    use dfacs_core::layout::index::x as at;
    assert_eq!(header[1 + at::R_M1_1], "r_M1_1 [m]");
    assert_eq!(header[1 + at::DZETA1], "dzeta1 [rad/s]");
    for h in &header {
        let (name, unit) = h.split_once(" [").expect("name [unit]");
        assert!(
            !name.is_empty() && unit.ends_with(']') && unit.len() > 1,
            "{h}"
        );
    }
    let times = output_times(7200.0, 2.0);
    assert_eq!(rows.len(), times.len());
    assert!(rows.iter().zip(&times).all(|(r, t)| r[0] == *t));
    let nominal = nominal(&Params::taiji()).to_flat();
    assert_eq!(rows[0][1..=NX], nominal[..], "starts at the nominal state");
    // The drag-free law holds TM1 within micrometres under SRP.
    let last = rows.last().expect("rows");
    let r_m1 =
        Vector3::from(State::from_flat(&last[1..=NX].try_into().expect("a state")).tm[0].r_m)
            .norm();
    assert!(r_m1 > 1e-7 && r_m1 < 1e-4, "|r_M1| = {r_m1:e} m");

    // npz: the same numbers, bit for bit.
    let (t_shape, t) = read_npz(&run.join("history.npz"), "t");
    let (x_shape, x) = read_npz(&run.join("history.npz"), "x");
    let (u_shape, u) = read_npz(&run.join("history.npz"), "u");
    assert_eq!(t_shape, [rows.len() as u64]);
    assert_eq!(x_shape, [rows.len() as u64, NX as u64]);
    assert_eq!(u_shape, [rows.len() as u64, NU as u64]);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(t[i], row[0]);
        assert_eq!(x[i * NX..(i + 1) * NX], row[1..=NX]);
        assert_eq!(u[i * NU..(i + 1) * NU], row[1 + NX..1 + NX + NU]);
    }

    // run.json: the resolved scenario, the version and the model's hash.
    let record: Value =
        serde_json::from_str(&fs::read_to_string(run.join("run.json")).expect("run.json"))
            .expect("JSON");
    assert_eq!(record["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(record["status"], "complete");
    let hash = record["model"]["derive_sha256"].as_str().expect("hash");
    assert!(
        hash.len() == 64 && hash.chars().all(|c| c.is_ascii_hexdigit()),
        "{hash}"
    );
    assert_eq!(record["scenario"]["params"]["m_S"], 422.7);
    assert_eq!(record["scenario"]["x0"].as_array().map(Vec::len), Some(NX));
    assert_eq!(record["scenario"]["integrator"]["atol"]["r_M1"], 1e-12);
    assert_eq!(record["work"]["rows"], rows.len());
    assert_eq!(record["work"]["control_samples"], 72_000);
    assert_eq!(
        record["columns"].as_array().map(Vec::len),
        Some(1 + NX + NU + NW)
    );

    // The figures, and nothing partial or incomplete left behind.
    for stem in ["orbit", "spacecraft", "tm1", "tm2", "oa", "inputs"] {
        let png = fs::read(run.join(format!("{stem}.png"))).expect("PNG written");
        assert_eq!(png[..8], *b"\x89PNG\r\n\x1a\n", "{stem}.png");
        let svg = fs::read_to_string(run.join(format!("{stem}.svg"))).expect("SVG written");
        assert!(
            svg.contains("<svg") && svg.contains("t [min]"),
            "{stem}.svg"
        );
    }
    for entry in fs::read_dir(&run).expect("folder") {
        let name = entry
            .expect("entry")
            .file_name()
            .to_string_lossy()
            .into_owned();
        assert!(!name.contains("partial") && name != "INCOMPLETE", "{name}");
    }

    // numpy reads the archive too, where it is installed.
    let numpy = Command::new("python3")
        .args([
            "-c",
            "import sys, numpy; d = numpy.load(sys.argv[1]); print(d['x'].shape, d['t'][-1])",
            path(&run.join("history.npz")),
        ])
        .output();
    match numpy {
        Ok(o) if o.status.success() => {
            assert_eq!(
                String::from_utf8_lossy(&o.stdout).trim(),
                "(3601, 43) 7200.0"
            );
        }
        _ => eprintln!("numpy not available: the npz was checked with npyz only"),
    }
}

/// The calls a law received: (t, x).
type Calls = Rc<RefCell<Vec<(f64, [f64; NX])>>>;

/// A law that records when and with what state it is called.
struct Recorder(Calls);

impl ControlLaw for Recorder {
    fn control(&mut self, t: f64, x: &[f64; NX]) -> [f64; NU] {
        let mut calls = self.0.borrow_mut();
        calls.push((t, *x));
        // A thrust that changes at every sample, so that holding matters.
        let mut u = Control::from_flat(&[0.0; NU]);
        u.f_t[0] = 1e-5 * calls.len() as f64;
        u.to_flat()
    }
}

fn sampled_run(
    integrator: Integrator,
    disturbances: &Disturbances,
    record_inputs: bool,
) -> (Vec<(f64, [f64; NX])>, dfacs_core::simulate::Outcome) {
    let params = Params::taiji();
    let calls = Rc::new(RefCell::new(Vec::new()));
    let sim = Simulation {
        params: &params,
        x0: nominal(&params).to_flat(),
        span: 1.0,
        // Outputs off the sample grid, and on it at 0.5 and 1.0.
        output_interval: 0.25,
        integrator,
        control: ControlInput::Sampled(ZeroOrderHold::new(Box::new(Recorder(calls.clone())), 0.1)),
        disturbances,
        noise: None,
        on_sample: None,
        record_inputs,
    };
    let outcome = simulate(sim, &mut |_| {});
    assert!(outcome.error.is_none(), "{:?}", outcome.error);
    let calls = calls.borrow().clone();
    (calls, outcome)
}

fn dopri5() -> Integrator {
    Integrator::Adaptive {
        method: Method::DormandPrince5,
        settings: Box::new(Adaptive::new(1e-10, [1e-15; NX])),
    }
}

#[test]
fn a_zero_order_hold_samples_only_at_its_instants() {
    for integrator in [Integrator::Rk4 { step: 0.03 }, dopri5()] {
        let (calls, outcome) = sampled_run(integrator, &Disturbances::default(), false);
        // Exactly the instants k T, k = 0..9, never an integrator stage.
        let times: Vec<f64> = calls.iter().map(|(t, _)| *t).collect();
        let expected: Vec<f64> = (0..10).map(|k| f64::from(k) * 0.1).collect();
        assert_eq!(times, expected);
        assert_eq!(outcome.samples, 10);
        assert!(outcome.stats.rhs_evaluations > 40, "{:?}", outcome.stats);
        // The law sees the accepted state: at t = 0.5 the output row's.
        let history = &outcome.history;
        assert_eq!(history.t, [0.0, 0.25, 0.5, 0.75, 1.0]);
        assert_eq!(calls[5].1, history.x[2]);
        assert_eq!(calls[0].1, history.x[0]);
    }
}

#[test]
fn recorded_inputs_are_the_held_command_and_the_disturbance_at_each_row() {
    let params = Params::taiji();
    let srp = || {
        Disturbances(vec![Box::new(SolarRadiationPressure {
            area: 5.0,
            reflectivity: 0.3,
            centre_of_pressure: [0.01, -0.02, 0.5],
        })])
    };
    for integrator in [Integrator::Rk4 { step: 0.03 }, dopri5()] {
        let (_, plain) = sampled_run(integrator.clone(), &srp(), false);
        let (calls, outcome) = sampled_run(integrator, &srp(), true);
        let h = &outcome.history;
        // Recording changes nothing else.
        assert_eq!((&h.t, &h.x), (&plain.history.t, &plain.history.x));
        assert!(plain.history.u.is_empty() && plain.history.w.is_empty());
        assert_eq!((h.u.len(), h.w.len()), (h.t.len(), h.t.len()));
        // The k-th sample commands 1e-5 (k + 1) N; a row holds the latest
        // sample at or before it (0.5 is sample 5, 1.0 ends the span).
        let held: Vec<f64> = h.u.iter().map(|u| Control::from_flat(u).f_t[0]).collect();
        let sample = [0, 2, 5, 7, 9];
        for (k, (&u, &s)) in held.iter().zip(&sample).enumerate() {
            assert_eq!(u, 1e-5 * f64::from(s + 1), "row {k}");
        }
        // The sample at a row's instant read that row's state.
        assert_eq!(calls[5].1, h.x[2]);
        for k in 0..h.t.len() {
            assert_eq!(
                h.w[k],
                srp().disturbance(h.t[k], &h.x[k], &params),
                "row {k}"
            );
            assert_ne!(h.w[k], [0.0; NW]);
        }
    }
}

#[test]
fn a_continuous_law_is_evaluated_in_every_stage() {
    let params = Params::taiji();
    let calls = Rc::new(RefCell::new(Vec::new()));
    let sim = Simulation {
        params: &params,
        x0: nominal(&params).to_flat(),
        span: 1.0,
        output_interval: 0.5,
        integrator: Integrator::Rk4 { step: 0.1 },
        control: ControlInput::Continuous(Box::new(Recorder(calls.clone()))),
        disturbances: &Disturbances::default(),
        noise: None,
        on_sample: None,
        record_inputs: false,
    };
    let outcome = simulate(sim, &mut |_| {});
    assert_eq!(calls.borrow().len() as u64, outcome.stats.rhs_evaluations);
    assert_eq!(outcome.stats.accepted, 10);
}

#[test]
fn solar_radiation_pressure_has_its_closed_form_and_pushes_away_from_the_sun() {
    let srp = SolarRadiationPressure {
        area: 5.0,
        reflectivity: 0.3,
        centre_of_pressure: [0.01, -0.02, 0.5],
    };
    let closed_form = SOLAR_PRESSURE_1AU * 5.0 * 1.3;
    let direction = Vector3::new(0.3, -0.5, 0.8).normalize();
    for (distance, scale) in [(1.0, 1.0), (2.0, 0.25), (0.5, 4.0)] {
        let (force, torque) = srp_load(&(direction * distance * ASTRONOMICAL_UNIT), &srp);
        assert!((force.norm() / (closed_form * scale) - 1.0).abs() < 1e-14);
        assert!(
            (force.normalize() - direction).norm() < 1e-15,
            "along Sun to spacecraft"
        );
        assert!((torque - Vector3::from(srp.centre_of_pressure).cross(&force)).norm() < 1e-20);
    }
    assert!(
        closed_form > 2e-5 && closed_form < 4e-5,
        "tens of uN: {closed_form:e} N"
    );

    // The geometry against the inertial path: r_S^I and T_S^I from the
    // absolute state, at an arbitrary time and attitude offset.
    let params = Params::taiji();
    let mut x = nominal(&params);
    x.r_s = (Vector3::from(x.r_s) + Vector3::new(1e4, -2e3, 5e2)).into();
    let [q0, q1, q2, q3] = x.q_s;
    let q = (Quaternion::new(q0, q1, q2, q3) * Quaternion::new(0.9, 0.1, -0.3, 0.2)).normalize();
    x.q_s = [q.w, q.i, q.j, q.k];
    let t = 1.2e6;
    let abs = State::from_flat(&to_absolute(t, &x.to_flat(), &params));
    let r_si = Vector3::from(abs.r_s);
    let q_si = Quaternion::new(abs.q_s[0], abs.q_s[1], abs.q_s[2], abs.q_s[3]);
    let t_is: Matrix3<f64> = nalgebra::UnitQuaternion::from_quaternion(q_si)
        .to_rotation_matrix()
        .into_inner()
        .transpose();
    let expected = t_is * r_si;
    let got = sun_to_spacecraft(t, &x, &params);
    assert!(
        (got - expected).norm() / expected.norm() < 1e-12,
        "{got} vs {expected}"
    );

    // As a disturbance: F_DS and M_DS only, the force away from the Sun.
    let w = Disturbance::from_flat(&srp.disturbance(t, &x.to_flat(), &params));
    let force = Vector3::from(w.f_ds);
    assert!(force.normalize().dot(&expected.normalize()) > 1.0 - 1e-14);
    let mut others = w;
    (others.f_ds, others.m_ds) = ([0.0; 3], [0.0; 3]);
    assert!(
        others.to_flat().iter().all(|&v| v == 0.0),
        "on the spacecraft only"
    );
}

/// With no couplings and no inputs, a centred test mass drifts with the
/// relative acceleration `a` that f gives at the nominal state and its rate
/// of change `j = df/dx f + df/dt` (Coriolis on the TM's own velocity makes
/// `a` change by about `2 |w_OI| t`, 1.6e-5 over 20 s). The run must match
/// `v = a t + j t^2/2`, `r = a t^2/2 + j t^3/6` to the next order, about
/// `(|w| t)^2`. The optical assemblies are held still (no flexure, a
/// million times their inertia): free, they swing at 0.055 rad/s and carry
/// the housings with them.
#[test]
fn a_free_test_mass_follows_the_acceleration_of_f() {
    let mut params = Params::taiji();
    for a in &mut params.assemblies {
        a.s_tt = [[0.0; 3]; 3];
        a.s_rt = [[0.0; 3]; 3];
        a.s_tr = [[0.0; 3]; 3];
        a.s_rr = [[0.0; 3]; 3];
        a.k_p = 0.0;
        a.j_oa = a.j_oa.map(|row| row.map(|v| v * 1e6));
    }
    let x0 = nominal(&params).to_flat();
    let f = |t: f64| Model::Generated.rhs(t, &x0, &[0.0; NU], &[0.0; NW], &params);
    let xdot = f(0.0);
    let jac = Model::Generated.jacobians(0.0, &x0, &[0.0; NU], &[0.0; NW], &params);
    // df/dt from the frames' slow rotation (time scale 1/n): a central
    // difference over 1 s is exact to (n s)^2.
    let (ahead, behind) = (f(1.0), f(-1.0));
    let jerk: Vec<f64> = (0..NX)
        .map(|i| {
            let dfdx_f: f64 = (0..NX).map(|k| jac.x[(i, k)] * xdot[k]).sum();
            dfdx_f + (ahead[i] - behind[i]) / 2.0
        })
        .collect();
    let span = 20.0;
    for integrator in [
        Integrator::Rk4 { step: 1.0 },
        Integrator::Adaptive {
            method: Method::Dop853,
            settings: Box::new(Adaptive::new(1e-13, [1e-24; NX])),
        },
    ] {
        let sim = Simulation {
            params: &params,
            x0,
            span,
            output_interval: span,
            integrator,
            control: ControlInput::None,
            disturbances: &Disturbances::default(),
            noise: None,
            on_sample: None,
            record_inputs: false,
        };
        let outcome = simulate(sim, &mut |_| {});
        assert!(outcome.error.is_none());
        let x = outcome.history.x.last().expect("end state");
        let blocks = &dfacs_core::blocks::X;
        let starts = |key: &str| {
            blocks
                .iter()
                .filter(move |b| b.member.is_some_and(|m| m.key == key))
                .map(|b| b.start)
                .collect::<Vec<_>>()
        };
        for (r_at, v_at) in starts("r_M").into_iter().zip(starts("v_M")) {
            for k in 0..3 {
                let (a, j) = (xdot[v_at + k], jerk[v_at + k]);
                assert!(a.abs() > 1e-16, "a non-trivial acceleration: {a:e}");
                let v = a * span + j * span * span / 2.0;
                let r = a * span * span / 2.0 + j * span.powi(3) / 6.0;
                let (v_run, r_run) = (x[v_at + k], x[r_at + k]);
                assert!((v_run / v - 1.0).abs() < 1e-9, "v {v_run:e} vs {v:e}");
                assert!((r_run / r - 1.0).abs() < 1e-9, "r {r_run:e} vs {r:e}");
                // The first-order prediction alone is off by the Coriolis term.
                assert!((v_run / (a * span) - 1.0).abs() > 1e-7);
            }
        }
    }
}

/// A scenario whose test masses are free under solar radiation pressure.
const UNCONTROLLED: &str = r#"
name = "uncontrolled"
span = 900.0
output_interval = 5.0
[[disturbance]]
type = "srp"
area = 5.0
reflectivity = 0.3
"#;

#[test]
fn a_test_mass_leaving_its_gap_is_reported_with_its_time() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("free.toml");
    fs::write(&file, UNCONTROLLED).expect("written");
    let run = dir.path().join("run");
    let out = dfacs(&["simulate", path(&file), "--output", path(&run), "--quiet"]);
    assert_eq!(out.status.code(), Some(0));
    assert!(out.stdout.is_empty(), "quiet");
    let stderr = String::from_utf8_lossy(&out.stderr);
    for tm in ["TM1", "TM2"] {
        let line = stderr
            .lines()
            .find(|l| l.contains(&format!("{tm} left its housing gap")))
            .unwrap_or_else(|| panic!("{tm} warned: {stderr}"));
        assert!(line.contains("the model has no contact"), "{line}");
        let t: f64 = line
            .split("by t = ")
            .nth(1)
            .and_then(|s| s.split(' ').next())
            .and_then(|s| s.parse().ok())
            .expect("a time");
        // 2.9 mm at about 7e-8 m/s^2 (plus the stiffness): a few minutes.
        assert!((100.0..600.0).contains(&t), "{line}");
    }
    let record: Value =
        serde_json::from_str(&fs::read_to_string(run.join("run.json")).expect("run.json"))
            .expect("JSON");
    assert_eq!(record["warnings"].as_array().map(Vec::len), Some(2));
}

/// `[plots]` picks the figures and their size, and the note in `run.json`
/// names what was drawn.
#[test]
fn plots_draws_the_figures_asked_for_at_their_size() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("plots.toml");
    let scenario = format!(
        "{UNCONTROLLED}\n[plots]\nfigures = [\"orbit\", \"tm1\"]\nwindow = [10.0, 60.0]\n\
         width = 800\nheight = 600\nsettle = 20.0\n"
    );
    fs::write(&file, scenario).expect("written");
    let run = dir.path().join("run");
    let out = dfacs(&["simulate", path(&file), "--output", path(&run), "--quiet"]);
    assert_eq!(out.status.code(), Some(0));
    let mut figures: Vec<String> = fs::read_dir(&run)
        .expect("folder")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".png") || n.ends_with(".svg"))
        .collect();
    figures.sort();
    assert_eq!(figures, ["orbit.png", "orbit.svg", "tm1.png", "tm1.svg"]);
    // The PNG's IHDR: width and height, big-endian, at bytes 16 and 20.
    let png = fs::read(run.join("tm1.png")).expect("PNG");
    let word = |at: usize| u32::from_be_bytes([png[at], png[at + 1], png[at + 2], png[at + 3]]);
    assert_eq!((word(16), word(20)), (800, 600));
    let svg = fs::read_to_string(run.join("orbit.svg")).expect("SVG");
    assert!(svg.contains("t [s]") && svg.contains("does not control the orbit"));
    let record: Value =
        serde_json::from_str(&fs::read_to_string(run.join("run.json")).expect("run.json"))
            .expect("JSON");
    let notes = record["files"].as_array().expect("files");
    assert!(
        notes
            .iter()
            .any(|n| n["file"] == "*.png, *.svg" && n["holds"] == "orbit, tm1"),
        "{notes:?}"
    );
    assert_eq!(record["scenario"]["plots"]["window"][1], 60.0);
}

#[test]
fn a_failed_run_keeps_its_history_and_stays_marked_incomplete() {
    // RK4 far beyond its stability limit on the destabilising stiffness.
    let text = r#"
name = "unstable"
span = 1e7
output_interval = 1e5
[initial]
r_M1 = [1e-6, 0.0, 0.0]
[integrator]
method = "rk4"
step = 1e5
"#;
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("unstable.toml");
    fs::write(&file, text).expect("written");
    let run = dir.path().join("run");
    let out = dfacs(&["simulate", path(&file), "--output", path(&run), "--quiet"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("became non-finite"), "{stderr}");
    let marker = fs::read_to_string(run.join("INCOMPLETE")).expect("marker kept");
    assert!(marker.contains("the run failed"), "{marker}");
    let record: Value =
        serde_json::from_str(&fs::read_to_string(run.join("run.json")).expect("run.json"))
            .expect("JSON");
    assert!(
        record["status"]["failed"].as_str().is_some(),
        "{}",
        record["status"]
    );
    // The history is named as what it is, never as a whole run's.
    assert!(!run.join("history.csv").exists());
    let (_, rows) = read_csv(&run.join("history.incomplete.csv"));
    assert!(rows.len() > 1 && rows.len() < 101, "{} rows", rows.len());
    assert!(rows.iter().flatten().all(|v| v.is_finite()));
}
