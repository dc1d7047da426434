//! One run, one verdict: every door (the command line, the Python package,
//! the campaign, the tests) goes through the run library (`dfacs-run`)
//! from a scenario to a judged run, and its errors keep their kind.

use crate::common;

use std::path::Path;

use common::{dfacs, outcome};

/// The steps from a scenario to a judged run that only the run library
/// takes: reading, resolving and preparing a scenario, and judging a run.
const WIRING: [&str; 6] = [
    "ScenarioRun::new",
    ".resolve(",
    "Scenario::parse",
    "analyse(",
    "excursions(",
    "budget_report(",
];

/// The lines of the files under `dir` (Rust and Python) that take one of
/// those steps by hand, as `grep -rnE` of the issue counts them
/// (`analyse(` as a whole word).
fn wiring_sites(dir: &Path, own: &Path, sites: &mut Vec<String>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            wiring_sites(&path, own, sites);
            continue;
        }
        let source = path.extension().is_some_and(|e| e == "rs" || e == "py");
        if !source || path == own {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap_or_default();
        for (n, line) in text.lines().enumerate() {
            let by_hand = WIRING.iter().any(|needle| {
                line.match_indices(needle).any(|(at, _)| {
                    *needle != "analyse("
                        || !line[..at]
                            .chars()
                            .next_back()
                            .is_some_and(|c| c.is_alphanumeric() || c == '_')
                })
            });
            if by_hand {
                sites.push(format!("{}:{}: {}", path.display(), n + 1, line.trim()));
            }
        }
    }
}

#[test]
fn no_door_sets_up_or_judges_a_run_by_hand() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // This file names the steps it looks for.
    let own = root.join(file!());
    let mut sites = Vec::new();
    for dir in [
        "src",
        "python/src",
        "crates/campaign",
        "crates/run/tests",
        "tests",
    ] {
        wiring_sites(&root.join(dir), &own, &mut sites);
    }
    assert!(sites.is_empty(), "wired by hand:\n{}", sites.join("\n"));
    // The search finds what it looks for: the run library takes the steps.
    let mut library = Vec::new();
    wiring_sites(&root.join("crates/run/src"), &own, &mut library);
    assert!(library.len() >= 5, "{library:?}");
}

/// A design whose Riccati equation has no solution is a failure of the
/// run (exit status 1), not refused input, and says which equation.
#[test]
fn a_failed_riccati_design_exits_1_with_its_message() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let scenario = include_str!("../../scenarios/taiji-closed-loop.toml")
        .replace("span = 86400.0", "span = 10.0")
        .replace("estimator_ratio = 3.0 ", "estimator_ratio = 1e-9 ");
    let file = dir.path().join("slow-estimator.toml");
    std::fs::write(&file, scenario).expect("writes");
    let out = dir.path().join("run");
    let (code, stdout, stderr) = outcome(dfacs(&[
        "simulate",
        "-o",
        common::path(&out),
        common::path(&file),
    ]));
    assert_eq!(code, 1, "{stderr}");
    assert!(stdout.is_empty(), "{stdout}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with("dfacs: error: ")
            && stderr.contains("slow-estimator.toml: controller: estimator: Riccati equation"),
        "{stderr}"
    );
    // The design fails before the run folder is made.
    assert!(!out.exists());
    // `scenario --check` designs the loop too, and says the same.
    let (code, _, check) = outcome(dfacs(&["scenario", "--check", common::path(&file)]));
    assert_eq!((code, check.as_str()), (1, stderr.as_str()));
}

/// A controller that makes the truth loop unstable (the LQG's own, its
/// output matrices negated: positive feedback) is loud: the summary says
/// so first, stderr warns, `run.json` records it, and
/// `--fail-on-violation` exits 3 naming it.
#[test]
fn an_unstable_loop_is_loud() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let d = dir.path();
    let lqg = common::closed_loop_with(
        &include_str!("../../scenarios/taiji-closed-loop.toml")
            .split("[controller]")
            .nth(1)
            .and_then(|rest| rest.split("# What the controller measures").next())
            .map(|table| format!("[controller]{table}"))
            .expect("the shipped [controller] table"),
        20.0,
    );
    std::fs::write(d.join("lqg.toml"), lqg).expect("writes");
    common::simulate_into(&d.join("lqg.toml"), &d.join("lqg"));
    let script = "import sys, numpy as np\n\
                  d = dict(np.load(sys.stdin.readline().strip()))\n\
                  d['Cc'] = -d['Cc']; d['Dc'] = -d['Dc']\n\
                  np.savez(sys.stdin.readline().strip(), **d)\n";
    let input = format!(
        "{}\n{}\n",
        d.join("lqg/controller.npz").display(),
        d.join("flipped.npz").display()
    );
    common::python(script, &input);
    let flipped = common::closed_loop_with(
        "[controller]\ntype = \"state-space\"\nfile = \"flipped.npz\"\n",
        30.0,
    );
    std::fs::write(d.join("flipped.toml"), flipped).expect("writes");
    let run = d.join("run");
    let (code, stdout, stderr) = outcome(dfacs(&[
        "simulate",
        "--fail-on-violation",
        "-o",
        common::path(&run),
        common::path(&d.join("flipped.toml")),
    ]));
    assert_eq!(code, 3, "{stderr}");
    let second = stdout.lines().nth(1).unwrap_or_default();
    assert!(
        second.contains("the flown loop is UNSTABLE on the truth model"),
        "{stdout}"
    );
    assert!(
        stderr.contains("dfacs: warning: the flown loop is UNSTABLE")
            && stderr.contains("dfacs: error: the flown loop is unstable: see "),
        "{stderr}"
    );
    let record: serde_json::Value =
        serde_json::from_slice(&std::fs::read(run.join("run.json")).expect("run.json"))
            .expect("JSON");
    assert_eq!(record["loop"]["verdict"], "unstable", "{}", record["loop"]);
    let modulus = record["loop"]["largest_modulus"]
        .as_f64()
        .expect("a modulus");
    assert!(modulus > 1.0, "{modulus}");
    // The modulus is the largest of controller.json's poles on the truth.
    let loops: serde_json::Value =
        serde_json::from_slice(&std::fs::read(run.join("controller.json")).expect("written"))
            .expect("JSON");
    let largest = loops["flown"]["closed_loop_poles"]
        .as_array()
        .expect("poles")
        .iter()
        .filter_map(|p| p["modulus"].as_f64())
        .fold(0.0, f64::max);
    assert_eq!(largest, modulus);
    // The LQG itself is stable, and says nothing of it.
    let record: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("lqg/run.json")).expect("run.json"))
            .expect("JSON");
    assert_eq!(record["loop"]["verdict"], "stable", "{}", record["loop"]);
}
