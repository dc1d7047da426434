//! GNU Octave reads `dfacs linearize`'s `linear.mat` through the
//! `dfacs_ss.m` it writes beside it: the `ss` has the signal names of the
//! states, inputs and outputs, the input groups, the program and model
//! provenance, and the poles of the linear model (paired with
//! `linear.json`'s eigenvalues; tests/interfaces/documentation.rs runs the
//! example of docs/linear-models.md). Needs `octave` and `octave-control`
//! (Debian); under `CI=true` a missing Octave fails the test.

use crate::common;

use std::path::Path;
use std::process::Command;

use dfacs_analysis::linear::{disturbances, inputs};
use dfacs_core::blocks;
use dfacs_core::layout::provenance::DERIVE_SHA256;
use dfacs_core::state::NU;
use serde_json::Value;

/// Octave with the control package, or why not.
fn octave() -> Result<(), String> {
    let probe = Command::new("octave")
        .args([
            "--no-gui",
            "--quiet",
            "--no-window-system",
            "--eval",
            "pkg load control",
        ])
        .output();
    match probe {
        Ok(out) if out.status.success() => Ok(()),
        Ok(out) => Err(String::from_utf8_lossy(&out.stderr).into_owned()),
        Err(e) => Err(e.to_string()),
    }
}

/// The lines of `check_linear.m` that start with `key`, without it.
fn facts<'a>(lines: &'a [&'a str], key: &str) -> Vec<&'a str> {
    lines
        .iter()
        .filter_map(|l| l.strip_prefix(key).and_then(|r| r.strip_prefix(' ')))
        .collect()
}

#[test]
fn octave_builds_the_named_grouped_model_with_its_poles() {
    if let Err(why) = octave() {
        let ci = std::env::var("CI").is_ok_and(|v| v == "true");
        assert!(
            !ci,
            "CI=true: GNU Octave with octave-control is required (apt-get install \
             --no-install-recommends octave octave-control): {why}"
        );
        eprintln!("skipped: no GNU Octave with octave-control ({why})");
        return;
    }
    let dir = tempfile::tempdir().expect("temp dir");
    let out = common::dfacs(&["linearize", "-o", common::path(dir.path()), "-q"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/octave");
    let eval = format!(
        "addpath('{}'); check_linear('{}')",
        common::path(&script),
        common::path(dir.path())
    );
    let run = Command::new("octave")
        .args(["--no-gui", "--quiet", "--no-window-system", "--eval", &eval])
        .output()
        .expect("octave runs");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let lines: Vec<&str> = stdout.lines().collect();

    let version = format!("dfacs {}", env!("CARGO_PKG_VERSION"));
    assert_eq!(facts(&lines, "program"), [version.as_str()]);
    assert_eq!(facts(&lines, "model"), [DERIVE_SHA256]);
    assert_eq!(facts(&lines, "sample_time"), ["0.10000000000000001"]);

    let json: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("linear.json")).expect("linear.json"),
    )
    .expect("JSON");
    let states: Vec<String> = json["states"]
        .as_array()
        .expect("states")
        .iter()
        .map(|s| s["name"].as_str().unwrap_or_default().to_owned())
        .collect();
    assert_eq!(facts(&lines, "state"), states);
    assert_eq!(facts(&lines, "output"), states);
    let want_inputs: Vec<String> = inputs()
        .iter()
        .chain(&disturbances())
        .map(|s| s.name.clone())
        .collect();
    assert_eq!(facts(&lines, "input"), want_inputs);

    // Groups: controls, disturbances, then each block of u and w.
    let indices =
        |r: std::ops::Range<usize>| r.map(|i| (i + 1).to_string()).collect::<Vec<_>>().join(" ");
    let mut want_groups = vec![
        format!("controls {}", indices(0..NU)),
        format!("disturbances {}", indices(NU..want_inputs.len())),
    ];
    for b in &blocks::U {
        want_groups.push(format!("{} {}", b.name, indices(blocks::range(b))));
    }
    for b in &blocks::W {
        let r = blocks::range(b);
        want_groups.push(format!("{} {}", b.name, indices(r.start + NU..r.end + NU)));
    }
    assert_eq!(facts(&lines, "group"), want_groups);

    // Poles: each of Octave's paired with the nearest unused eigenvalue of
    // linear.json, within 1e-9 of the largest modulus.
    let mut eigen: Vec<(f64, f64)> = json["modes"]
        .as_array()
        .expect("modes")
        .iter()
        .map(|m| {
            let e = &m["eigenvalue"];
            (
                e[0].as_f64().unwrap_or(f64::NAN),
                e[1].as_f64().unwrap_or(f64::NAN),
            )
        })
        .collect();
    let largest = eigen
        .iter()
        .map(|(re, im)| re.hypot(*im))
        .fold(0.0, f64::max);
    let poles = facts(&lines, "pole");
    assert_eq!(poles.len(), eigen.len());
    for pole in poles {
        let (re, im) = pole.split_once(' ').expect("re im");
        let (re, im): (f64, f64) = (re.parse().expect("re"), im.parse().expect("im"));
        let (k, distance) = eigen
            .iter()
            .map(|(a, b)| (a - re).hypot(b - im))
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("an eigenvalue left");
        assert!(
            distance <= 1e-9 * largest,
            "pole {re} {im}i is {distance:e} from the nearest eigenvalue"
        );
        eigen.swap_remove(k);
    }
}
