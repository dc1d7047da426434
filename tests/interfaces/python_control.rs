//! A controller designed in python-control (`docs/python_control_lqg.py`,
//! from `dfacs linearize`'s model with the scenario's sensors and delays,
//! weighed as the built-in LQG from the scenario's bandwidths) flies the
//! shipped day through `dfacs simulate` as `type = "state-space"`, with the
//! `[controller]` table the script writes (its computation delay and the
//! scenario's limits as saturation), and meets the requirement
//! (`compliance.json`). The closed-loop poles of the run's linearisation
//! (`controller.json`, `flown`) are python-control's own and the built-in
//! LQG's, and its loop shapes and margins (`loops.npz`, `controller.json`)
//! are python-control's frequency responses of the same loop
//! (`docs/python_control_loops.py`).
//!
//! Poles are compared to 1e-8 of the largest modulus: every simple pole,
//! and the mean of each near-multiple pole (see [`assert_same_poles`]).

use std::path::Path;
use std::process::{Child, Command, Stdio};

use crate::common;

use common::{closed_loop_with, simulate_into};

const DFACS: &str = env!("CARGO_BIN_EXE_dfacs");

fn poles(value: &serde_json::Value) -> Vec<(f64, f64)> {
    value
        .as_array()
        .expect("a list of poles")
        .iter()
        .map(|p| match p {
            serde_json::Value::Array(z) => (z[0].as_f64().expect("re"), z[1].as_f64().expect("im")),
            _ => (p["re"].as_f64().expect("re"), p["im"].as_f64().expect("im")),
        })
        .collect()
}

/// A flight beside the test, stopped if the test fails before waiting for it.
struct Flying(Option<Child>);

impl Drop for Flying {
    fn drop(&mut self) {
        if let Some(child) = &mut self.0 {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("reads")).expect("JSON")
}

#[test]
fn a_python_control_design_flies_the_day_with_its_own_poles() {
    if Command::new("python3")
        .args(["-c", "import control"])
        .status()
        .map_or(true, |s| !s.success())
    {
        assert!(
            std::env::var("CI").is_err(),
            "python-control is needed in CI (tests/requirements.txt)"
        );
        eprintln!("skipped: python-control is not installed");
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().expect("a temporary folder");
    let out = dir.path();
    let scenario = root.join("scenarios/taiji-closed-loop.toml");
    let status = Command::new(DFACS)
        .args(["linearize", "-q", "-o"])
        .arg(out)
        .arg(&scenario)
        .status()
        .expect("runs");
    assert!(status.success(), "dfacs linearize");
    let design = Command::new("python3")
        .arg(root.join("docs/python_control_lqg.py"))
        .arg(out)
        .arg(&scenario)
        .output()
        .expect("runs");
    assert!(
        design.status.success(),
        "{}",
        String::from_utf8_lossy(&design.stderr)
    );
    // The shipped day with the script's [controller] table.
    let table = std::fs::read_to_string(out.join("controller.toml")).expect("controller.toml");
    std::fs::write(out.join("fly.toml"), closed_loop_with(&table, 86400.0)).expect("writes");
    // The day flies (about 15 s) while the short checks run beside it.
    let mut day = Flying(Some(
        Command::new(DFACS)
            .args(["simulate", "-q", "-o"])
            .arg(out.join("run"))
            .arg(out.join("fly.toml"))
            .stderr(Stdio::piped())
            .spawn()
            .expect("dfacs runs"),
    ));
    let theirs = poles(&json(&out.join("python_poles.json")));
    // The built-in LQG of the same scenario, designed by dfacs (20 s flown
    // for its controller.json).
    std::fs::write(
        out.join("lqg.toml"),
        std::fs::read_to_string(&scenario)
            .expect("reads")
            .replace("span = 86400.0", "span = 20.0"),
    )
    .expect("writes");
    simulate_into(&out.join("lqg.toml"), &out.join("lqg"));
    let built_in = poles(&json(&out.join("lqg/controller.json"))["flown"]["closed_loop_poles"]);
    assert_same_poles(&built_in, &theirs, "the built-in LQG's");
    fly_the_same_from_a_mat_file(out, &table);
    let flight = day
        .0
        .take()
        .expect("still flying")
        .wait_with_output()
        .expect("dfacs runs");
    assert!(
        flight.status.success(),
        "{}",
        String::from_utf8_lossy(&flight.stderr)
    );
    let compliance = json(&out.join("run/compliance.json"));
    let figure = |v: &serde_json::Value| v.as_f64().expect("a number");
    let axis = &compliance["axes"][0];
    println!(
        "the day: pass {}, worst {:.3} times the requirement at {:.3e} Hz, pass probability {:.3}",
        compliance["pass"],
        figure(&axis["worst_ratio"]),
        figure(&axis["worst_at_hz"]),
        figure(&compliance["pass_probability"])
    );
    assert_eq!(
        compliance["pass"],
        serde_json::Value::Bool(true),
        "the python-control controller meets the shipped requirement over the day"
    );
    the_loop_shapes_are_python_controls(root, out);
    let flown = poles(&json(&out.join("run/controller.json"))["flown"]["closed_loop_poles"]);
    assert_same_poles(&flown, &theirs, "the run's (its linearisation)");
}

/// `ours` against python-control's `theirs`, to 1e-8 of the largest
/// modulus. Poles closer than 1e-6 of the largest are one near-multiple
/// pole: its members split by the square root of any rounding (a real pair
/// at z = 0.9998 comes out 4e-9 or 2e-8 apart in imaginary part), while
/// their mean is as well conditioned as a simple pole. Each cluster's
/// mean, against the mean of as many of `ours` nearest it.
fn assert_same_poles(ours: &[(f64, f64)], theirs: &[(f64, f64)], whose: &str) {
    assert_eq!(ours.len(), theirs.len(), "{whose} pole count");
    let largest = theirs.iter().map(|z| z.0.hypot(z.1)).fold(0.0, f64::max);
    let groups = clusters(theirs, 1e-6 * largest);
    let mut taken = vec![false; ours.len()];
    let mut worst = 0.0f64;
    for g in &groups {
        let m = mean(g);
        let mut near: Vec<(f64, usize)> = (0..ours.len())
            .filter(|&i| !taken[i])
            .map(|i| ((ours[i].0 - m.0).hypot(ours[i].1 - m.1), i))
            .collect();
        near.sort_by(|a, b| a.0.total_cmp(&b.0));
        let picked: Vec<usize> = near.iter().take(g.len()).map(|&(_, i)| i).collect();
        let mine: Vec<(f64, f64)> = picked.iter().map(|&i| ours[i]).collect();
        for i in picked {
            taken[i] = true;
        }
        let o = mean(&mine);
        worst = worst.max((o.0 - m.0).hypot(o.1 - m.1));
    }
    println!(
        "{whose} poles: {} in {} clusters; largest difference from python-control's {:.2e} of the largest modulus",
        theirs.len(),
        groups.len(),
        worst / largest
    );
    assert!(
        worst <= 1e-8 * largest,
        "{whose} closed-loop poles differ from python-control's by {:.2e} of the largest",
        worst / largest
    );
    assert!(largest < 1.0, "python-control's loop is stable");
}

/// The run's `loops.npz` (L, S, T per loop) and margins against
/// python-control's frequency responses of the same loop, rebuilt from
/// `linear.npz` and `controller.npz` (`docs/python_control_loops.py`).
fn the_loop_shapes_are_python_controls(root: &Path, out: &Path) {
    let check = Command::new("python3")
        .arg(root.join("docs/python_control_loops.py"))
        .arg(out)
        .arg(out.join("run"))
        .output()
        .expect("runs");
    println!("{}", String::from_utf8_lossy(&check.stdout));
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
}

/// Poles grouped into clusters: a pole within `radius` of a member joins it.
fn clusters(poles: &[(f64, f64)], radius: f64) -> Vec<Vec<(f64, f64)>> {
    let mut groups: Vec<Vec<(f64, f64)>> = Vec::new();
    for &z in poles {
        let near = |g: &Vec<(f64, f64)>| g.iter().any(|w| (z.0 - w.0).hypot(z.1 - w.1) < radius);
        match groups.iter_mut().find(|g| near(g)) {
            Some(g) => g.push(z),
            None => groups.push(vec![z]),
        }
    }
    groups
}

fn mean(g: &[(f64, f64)]) -> (f64, f64) {
    #[allow(clippy::cast_precision_loss)]
    let n = g.len() as f64;
    (
        g.iter().map(|z| z.0).sum::<f64>() / n,
        g.iter().map(|z| z.1).sum::<f64>() / n,
    )
}

/// The same controller saved by scipy.io.savemat (numbers only; the names
/// given in the scenario) flies the same history as the `.npz`, bit for
/// bit (20 s of each).
fn fly_the_same_from_a_mat_file(out: &Path, table: &str) {
    let script = "import sys, json, numpy as np, scipy.io\n\
                  d = np.load(sys.argv[1] + '/controller.npz')\n\
                  scipy.io.savemat(sys.argv[1] + '/controller.mat', {k: d[k] for k in ['Ac', 'Bc', 'Cc', 'Dc', 'cc', 'Ts']})\n\
                  print(json.dumps([list(map(str, d['input_names'])), list(map(str, d['output_names']))]))";
    let saved = Command::new("python3")
        .args(["-c", script])
        .arg(out)
        .output()
        .expect("runs");
    assert!(
        saved.status.success(),
        "{}",
        String::from_utf8_lossy(&saved.stderr)
    );
    let names: (Vec<String>, Vec<String>) =
        serde_json::from_slice(&saved.stdout).expect("the names");
    let mat = format!(
        "{}input_names = {}\noutput_names = {}\n",
        table.replace("controller.npz", "controller.mat"),
        serde_json::to_string(&names.0).expect("JSON"),
        serde_json::to_string(&names.1).expect("JSON")
    );
    for (name, table) in [("short-npz", table), ("short-mat", mat.as_str())] {
        let toml = out.join(format!("{name}.toml"));
        std::fs::write(&toml, closed_loop_with(table, 20.0)).expect("writes");
        simulate_into(&toml, &out.join(name));
    }
    let history = |run: &str| std::fs::read(out.join(run).join("history.csv")).expect("history");
    assert!(
        history("short-npz") == history("short-mat"),
        "the .mat controller flies alike"
    );
}
