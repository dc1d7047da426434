//! Controller files (`dfacs_files::read_controller`) as other programs write
//! them: one controller written by numpy (`.npz`), Python's json, scipy
//! (`.mat`: names as a cell array of char, and as a char matrix, compressed)
//! and GNU Octave (`save -v6` and `-v7` of a cellstr) reads the same in every
//! form, saturation and computation delay included; a scenario flies the
//! file's own unless it gives its own; every refusal names the variable and
//! what is wrong with it; no byte string makes the reader panic; and the
//! names of our own `linear.mat` read as scipy reads them.

use crate::common;

use std::path::Path;
use std::process::Command;

use dfacs_files::{parse_controller, read_controller};
use dfacs_run::{Format, Resolution, Source};
use dfacs_scenario::{ControllerFile, ControllerSource, FileError, Law};

use common::{closed_loop_with, python};

/// Writes, into the folder given on stdin, one controller (3 states, the
/// measurements r_M1_1 and dth_s_2, the commands F_T_1, M_T_3, tau_1, one
/// of them unlimited, two samples of delay) in every form, and the files
/// each refusal is checked on.
const FIXTURES: &str = r#"
import json, sys
import numpy as np, scipy.io as sio

d = sys.stdin.read().strip()
rng = np.random.default_rng(7)
c = dict(Ac=0.3 * rng.standard_normal((3, 3)), Bc=rng.standard_normal((3, 2)),
         Cc=rng.standard_normal((3, 3)), Dc=rng.standard_normal((3, 2)), Ts=0.1,
         cc=rng.standard_normal(3))
inputs, outputs = ["r_M1_1", "dth_s_2"], ["F_T_1", "M_T_3", "tau_1"]
saturation = np.array([1e-4, np.inf, 1e-3])
cells = lambda names: np.array(names, dtype=object)

np.savez(d + "/c.npz", **c, input_names=np.array(inputs), output_names=np.array(outputs),
         saturation=saturation, computation_delay=np.float64(2))
# What a user writes: an integer delay.
np.savez(d + "/int.npz", **c, input_names=np.array(inputs), output_names=np.array(outputs),
         saturation=saturation, computation_delay=2)
j = {k: np.asarray(v).tolist() for k, v in c.items()}
j.update(input_names=inputs, output_names=outputs, computation_delay=2,
         saturation=[None if np.isinf(s) else s for s in saturation])
with open(d + "/c.json", "w") as f:
    json.dump(j, f)
flight = dict(c, saturation=saturation, computation_delay=2.0)
sio.savemat(d + "/cell.mat", dict(flight, input_names=cells(inputs), output_names=cells(outputs)),
            do_compression=False)
# A list of str is a char matrix, one name per row padded with spaces.
sio.savemat(d + "/char.mat", dict(flight, input_names=inputs, output_names=outputs,
                                  computation_delay=np.int32(2)), do_compression=True)
# Before saturation and delay, and without names.
sio.savemat(d + "/numbers.mat", c)
np.savez(d + "/old.npz", **c, input_names=np.array(inputs), output_names=np.array(outputs))

named = dict(flight, input_names=cells(inputs), output_names=cells(outputs))
bad = {
    "struct_in_cell": dict(named, input_names=cells([{"a": 1.0}, "dth_s_2"])),
    "struct": dict(named, Ac={"a": 1.0}),
    "complex": dict(named, Dc=c["Dc"] * 1j),
    "grid_of_names": dict(named, output_names=cells([["F_T_1", "M_T_3"], ["tau_1", "x"]])),
    "names_as_numbers": dict(named, output_names=np.ones(3)),
    "short_saturation": dict(named, saturation=saturation[:2]),
    "negative_saturation": dict(named, saturation=np.array([1e-4, -1.0, 1e-3])),
    "zero_saturation": dict(named, saturation=np.array([1e-4, np.inf, 0.0])),
    "nan_saturation": dict(named, saturation=np.array([np.nan, np.inf, 1e-3])),
    "fractional_delay": dict(named, computation_delay=1.5),
    "negative_delay": dict(named, computation_delay=-1.0),
    "long_delay": dict(named, computation_delay=101.0),
    "two_delays": dict(named, computation_delay=np.array([1.0, 2.0])),
}
for name, variables in bad.items():
    sio.savemat(d + "/" + name + ".mat", variables, do_compression=False)
np.savez(d + "/complex.npz", **dict(c, Ac=c["Ac"] * 1j), input_names=np.array(inputs),
         output_names=np.array(outputs))
"#;

/// The fixtures, written into a new temporary folder.
fn fixtures() -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("a temporary folder");
    python(FIXTURES, common::path(dir.path()));
    dir
}

fn read(path: &Path) -> ControllerFile {
    read_controller(path).unwrap_or_else(|e| panic!("{} reads: {e}", path.display()))
}

/// Asserts `b` is `a`, every number to the bit.
fn assert_same(a: &ControllerFile, b: &ControllerFile, what: &str) {
    let (x, y) = (&a.controller, &b.controller);
    for (name, p, q) in [
        ("Ac", &x.a, &y.a),
        ("Bc", &x.b, &y.b),
        ("Cc", &x.c, &y.c),
        ("Dc", &x.d, &y.d),
    ] {
        assert_eq!(p.shape(), q.shape(), "{what}: {name}");
        let bits = |m: &nalgebra::DMatrix<f64>| m.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(p), bits(q), "{what}: {name}");
    }
    assert_eq!(x.affine, y.affine, "{what}: cc");
    assert_eq!(x.ts.to_bits(), y.ts.to_bits(), "{what}: Ts");
    assert_eq!(x.inputs, y.inputs, "{what}: input_names");
    assert_eq!(x.outputs, y.outputs, "{what}: output_names");
    assert_eq!(a.has_names, b.has_names, "{what}: names");
    assert_eq!(a.saturation, b.saturation, "{what}: saturation");
    assert_eq!(a.computation_delay, b.computation_delay, "{what}: delay");
}

/// GNU Octave, or why not (`CI=true` requires it).
fn octave() -> Option<()> {
    let probe = Command::new("octave")
        .args(["--no-gui", "--quiet", "--no-window-system", "--eval", "1;"])
        .output();
    match probe {
        Ok(out) if out.status.success() => Some(()),
        other => {
            let why = match other {
                Ok(out) => String::from_utf8_lossy(&out.stderr).into_owned(),
                Err(e) => e.to_string(),
            };
            let ci = std::env::var("CI").is_ok_and(|v| v == "true");
            assert!(
                !ci,
                "CI=true: GNU Octave is required (apt-get install --no-install-recommends octave): {why}"
            );
            eprintln!("skipped the Octave files: no GNU Octave ({why})");
            None
        }
    }
}

#[test]
fn every_form_reads_the_same_controller_and_flight() {
    let dir = fixtures();
    let d = dir.path();
    let reference = read(&d.join("c.npz"));
    assert!(reference.has_names);
    assert_eq!(
        reference.controller.outputs,
        ["F_T_1", "M_T_3", "tau_1"],
        "the names as written"
    );
    assert_eq!(reference.saturation, Some(vec![1e-4, f64::INFINITY, 1e-3]));
    assert_eq!(reference.computation_delay, Some(2));
    let mut forms = vec!["int.npz", "c.json", "cell.mat", "char.mat"];
    if octave().is_some() {
        // Octave loads scipy's cells as a cellstr and writes it back itself:
        // -v6 plain, -v7 compressed.
        let eval = format!(
            "cd('{}'); load('cell.mat'); save('-v6', 'octave6.mat'); save('-v7', 'octave7.mat')",
            common::path(d)
        );
        let run = Command::new("octave")
            .args(["--no-gui", "--quiet", "--no-window-system", "--eval", &eval])
            .output()
            .expect("octave runs");
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        forms.extend(["octave6.mat", "octave7.mat"]);
    }
    for form in forms {
        assert_same(&reference, &read(&d.join(form)), form);
    }
    // Files from before saturation and delay: none read, as before.
    for old in ["old.npz", "numbers.mat"] {
        let file = read(&d.join(old));
        assert_eq!(
            (file.saturation, file.computation_delay),
            (None, None),
            "{old}"
        );
        assert_eq!(
            file.controller.a, reference.controller.a,
            "{old}: the same numbers"
        );
    }
    assert!(!read(&d.join("numbers.mat")).has_names);
}

#[test]
fn a_refused_file_names_its_variable_and_why() {
    let dir = fixtures();
    let d = dir.path();
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "struct_in_cell.mat",
            "input_names",
            &[
                "a cell array holding a struct (class 2) is not read",
                "cell array of char",
            ],
        ),
        (
            "struct.mat",
            "Ac",
            &["a struct (class 2) is not read", "double"],
        ),
        ("complex.mat", "Dc", &["a complex array is not read"]),
        ("grid_of_names.mat", "output_names", &["not a vector"]),
        ("names_as_numbers.mat", "output_names", &["got numbers"]),
        (
            "short_saturation.mat",
            "saturation",
            &["2 values for the 3 outputs"],
        ),
        ("negative_saturation.mat", "saturation[1]", &["positive"]),
        ("zero_saturation.mat", "saturation[2]", &["positive"]),
        ("nan_saturation.mat", "saturation[0]", &["positive"]),
        ("fractional_delay.mat", "computation_delay", &["got 1.5"]),
        ("negative_delay.mat", "computation_delay", &["got -1"]),
        ("long_delay.mat", "computation_delay", &["from 0 to 100"]),
        ("two_delays.mat", "computation_delay", &["2 values"]),
        ("complex.npz", "Ac", &["numpy <c16 array is not read"]),
    ];
    for &(file, variable, words) in cases {
        let path = d.join(file);
        let e: FileError = match read_controller(&path) {
            Ok(_) => panic!("{file} is refused"),
            Err(e) => e,
        };
        assert_eq!(e.variable, variable, "{file}: {e}");
        for w in words {
            assert!(e.message.contains(w), "{file}: {e}");
        }
        assert!(e.message.contains(file), "{file} is named: {e}");
    }

    // A compressed variable that does not inflate: its zlib header broken.
    let mut bytes = std::fs::read(d.join("char.mat")).expect("reads");
    assert_eq!(bytes[128], 15, "the first variable is miCOMPRESSED");
    bytes[136] ^= 0xff;
    let e = parse_controller(&bytes, "mat").err().expect("refused");
    for w in ["miCOMPRESSED", "-v6", "do_compression=False"] {
        assert!(e.message.contains(w), "{e}");
    }
    // MATLAB 7.3 (HDF5) and big-endian files are named as such.
    let mut header = vec![b' '; 128];
    header[..19].copy_from_slice(b"MATLAB 7.3 MAT-file");
    header[124..].copy_from_slice(&[0, 2, b'I', b'M']);
    let e = parse_controller(&header, "mat").err().expect("refused");
    assert!(e.message.contains("7.3 (HDF5)"), "{e}");
    header[..19].copy_from_slice(b"MATLAB 5.0 MAT-file");
    header[126..].copy_from_slice(b"MI");
    let e = parse_controller(&header, "mat").err().expect("refused");
    assert!(e.message.contains("big-endian"), "{e}");

    // Through a scenario: the field, the variable and the file.
    let text = closed_loop_with(
        "[controller]\ntype = \"state-space\"\nfile = \"struct_in_cell.mat\"",
        60.0,
    );
    let e = Resolution::of(&Source::Text {
        text: &text,
        format: Format::Toml,
        origin: "s.toml",
        folder: d,
    })
    .err()
    .expect("refused")
    .to_string();
    for w in [
        "controller.file: input_names",
        "struct (class 2)",
        "struct_in_cell.mat",
    ] {
        assert!(e.contains(w), "{e}");
    }
}

/// The flight a scenario resolves to: each output's authority, the delay,
/// and the notes.
fn flight(folder: &Path, table: &str) -> (Vec<f64>, usize, Vec<String>) {
    let text = closed_loop_with(
        &format!("[controller]\ntype = \"state-space\"\n{table}"),
        60.0,
    );
    let Resolution {
        resolved, inputs, ..
    } = Resolution::of(&Source::Text {
        text: &text,
        format: Format::Toml,
        origin: "s.toml",
        folder,
    })
    .unwrap_or_else(|e| panic!("{table}: {e}"));
    let Law::Loop(spec) = inputs.law else {
        panic!("{table}: a loop")
    };
    let ControllerSource::File { limits, .. } = &spec.source else {
        panic!("{table}: a file's controller")
    };
    (limits.clone(), spec.computation_delay, resolved.notes)
}

#[test]
fn a_scenario_flies_the_file_unless_it_says_otherwise() {
    let dir = fixtures();
    let d = dir.path();
    let inf = f64::INFINITY;
    // The file's own.
    let (limits, delay, notes) = flight(d, "file = \"cell.mat\"");
    assert_eq!((limits, delay), (vec![1e-4, inf, 1e-3], 2));
    assert!(notes.is_empty(), "{notes:?}");
    // Older files: unlimited, the scenario's delay (0 without one).
    let (limits, delay, _) = flight(d, "file = \"old.npz\"");
    assert_eq!((limits, delay), (vec![inf; 3], 0));
    let (_, delay, _) = flight(d, "file = \"old.npz\"\ncomputation_delay = 3");
    assert_eq!(delay, 3);
    // The scenario's over the file's, block by block, noted where they
    // differ; the blocks it does not name keep the file's.
    let (limits, delay, notes) = flight(
        d,
        "file = \"cell.mat\"\ncomputation_delay = 1\nsaturation = { F_T = [2e-4, 1.0, 1.0] }",
    );
    assert_eq!((limits, delay), (vec![2e-4, inf, 1e-3], 1));
    assert_eq!(notes.len(), 2, "{notes:?}");
    assert!(
        notes[0].contains("F_T_1 (0.0001 there, 0.0002 here)"),
        "{notes:?}"
    );
    assert!(
        notes[1].contains("computation_delay = 1 overrides the 2"),
        "{notes:?}"
    );
    // The same values given again: nothing to note.
    let (_, _, notes) = flight(
        d,
        "file = \"cell.mat\"\ncomputation_delay = 2\nsaturation = { tau_1 = 1e-3 }",
    );
    assert!(notes.is_empty(), "{notes:?}");
}

#[test]
fn no_byte_string_makes_the_mat_reader_panic() {
    let dir = fixtures();
    let d = dir.path();
    for file in ["cell.mat", "char.mat", "struct_in_cell.mat"] {
        let bytes = std::fs::read(d.join(file)).expect("reads");
        // Every truncation, and every byte set to 0, 0xff and its neighbours.
        for end in 0..bytes.len() {
            let _ = parse_controller(&bytes[..end], "mat");
        }
        let mut mutated = bytes.clone();
        for at in 0..bytes.len() {
            for value in [
                0,
                0xff,
                bytes[at].wrapping_add(1),
                bytes[at].wrapping_sub(1),
            ] {
                mutated[at] = value;
                let _ = parse_controller(&mutated, "mat");
            }
            mutated[at] = bytes[at];
        }
        assert!(
            parse_controller(&bytes, "mat").is_ok() || file.starts_with("struct"),
            "{file} itself reads"
        );
    }
}

/// Appends a controller's matrices (written by scipy) to the `linear.mat`
/// in the folder on stdin, as `controller.mat`, and prints the names scipy
/// reads in `linear.mat`.
const APPEND_MATRICES: &str = r#"
import io, json, sys
import numpy as np, scipy.io as sio

d = sys.stdin.read().strip()
lin = sio.loadmat(d + "/linear.mat")
names = {k: [str(s[0]) for s in lin[k].ravel()] for k in ["input_names", "output_names"]}
m, p = len(names["input_names"]), len(names["output_names"])
buf = io.BytesIO()
sio.savemat(buf, dict(Ac=np.zeros((1, 1)), Bc=np.zeros((1, m)), Cc=np.zeros((p, 1)),
                      Dc=np.zeros((p, m))), do_compression=False)
with open(d + "/linear.mat", "rb") as f:
    own = f.read()
with open(d + "/controller.mat", "wb") as f:
    f.write(own + buf.getvalue()[128:])
print(json.dumps(names))
"#;

#[test]
fn the_names_of_our_own_linear_mat_read() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let out = common::dfacs(&["linearize", "-q", "-o", common::path(dir.path())]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let printed = python(APPEND_MATRICES, common::path(dir.path()));
    let scipy: serde_json::Value = serde_json::from_slice(&printed).expect("JSON");
    // linear.mat's cells (crates/files/src/mat_text.rs), structs and
    // text rows beside the matrices are walked; its names are scipy's.
    let file = read(&dir.path().join("controller.mat"));
    let names = |key: &str| -> Vec<String> {
        serde_json::from_value(scipy[key].clone()).expect("a list of names")
    };
    assert!(file.has_names);
    assert_eq!(file.controller.inputs, names("input_names"));
    assert_eq!(file.controller.outputs, names("output_names"));
    assert_eq!(
        file.controller.inputs.first().map(String::as_str),
        Some("F_T_1")
    );
    assert_eq!(file.computation_delay, Some(0), "linear.mat's own, 0");
}
