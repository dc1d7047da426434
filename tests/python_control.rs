//! A controller designed in python-control (`docs/python_control_lqg.py`,
//! from `dfacs linearize`'s model with the scenario's sensors and delays)
//! is flown by `dfacs simulate` as `type = "state-space"`, and the
//! closed-loop poles of the run's linearisation (`controller.json`,
//! `flown`) are python-control's own, as are its loop shapes and margins
//! (`loops.npz`, `docs/python_control_loops.py`).
//!
//! Compared to 1e-8 of the largest modulus: every simple pole, and the mean
//! of each near-multiple pole (see the test).

use std::path::Path;
use std::process::Command;

mod common;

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

#[test]
fn a_python_control_design_flies_with_its_own_poles() {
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
        .output()
        .expect("runs");
    assert!(
        design.status.success(),
        "{}",
        String::from_utf8_lossy(&design.stderr)
    );
    // The shipped scenario with the file's controller, for 20 s.
    let flown = closed_loop_with(
        "[controller]\ntype = \"state-space\"\nfile = \"controller.npz\"\ncomputation_delay = 1",
        20.0,
    );
    std::fs::write(out.join("fly.toml"), flown).expect("writes");
    simulate_into(&out.join("fly.toml"), &out.join("run"));
    fly_the_same_from_a_mat_file(out);
    the_loop_shapes_are_python_controls(root, out);
    let record: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("run/controller.json")).expect("controller.json"),
    )
    .expect("JSON");
    let ours = poles(&record["flown"]["closed_loop_poles"]);
    let theirs = poles(
        &serde_json::from_str(
            &std::fs::read_to_string(out.join("python_poles.json")).expect("the poles"),
        )
        .expect("JSON"),
    );
    assert_eq!(ours.len(), theirs.len(), "pole count");
    let largest = theirs.iter().map(|z| z.0.hypot(z.1)).fold(0.0, f64::max);
    // Poles closer than 1e-6 of the largest are one near-multiple pole:
    // its members split by the square root of any rounding (a real pair
    // at z = 0.9998 comes out 4e-9 or 2e-8 apart in imaginary part), while
    // their mean is as well conditioned as a simple pole. Each cluster's
    // mean, against the mean of as many of the run's poles nearest it.
    let groups = clusters(&theirs, 1e-6 * largest);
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
        "{} poles in {} clusters; largest difference {:.2e} of the largest modulus",
        theirs.len(),
        groups.len(),
        worst / largest
    );
    assert!(
        worst <= 1e-8 * largest,
        "the run's closed-loop poles differ from python-control's by {:.2e} of the largest",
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
/// given in the scenario) flies the same history, bit for bit.
fn fly_the_same_from_a_mat_file(out: &Path) {
    let script = "import sys, json, numpy as np, scipy.io\n\
                  d = np.load(sys.argv[1] + '/controller.npz')\n\
                  scipy.io.savemat(sys.argv[1] + '/controller.mat', {k: d[k] for k in ['Ac', 'Bc', 'Cc', 'Dc', 'Ts']})\n\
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
    let scenario = closed_loop_with(
        &format!(
            "[controller]\ntype = \"state-space\"\nfile = \"controller.mat\"\n\
             computation_delay = 1\ninput_names = {}\noutput_names = {}",
            serde_json::to_string(&names.0).expect("JSON"),
            serde_json::to_string(&names.1).expect("JSON")
        ),
        20.0,
    );
    std::fs::write(out.join("fly-mat.toml"), scenario).expect("writes");
    simulate_into(&out.join("fly-mat.toml"), &out.join("run-mat"));
    let history = |run: &str| std::fs::read(out.join(run).join("history.csv")).expect("history");
    assert!(
        history("run") == history("run-mat"),
        "the .mat controller flies alike"
    );
}
