//! Controller files the readers refuse, from the command line: sizes in an
//! `.npz` header that overflow or that no bytes back (rule 2: no panic
//! from any input, a refusal naming the array and why, before anything is
//! allocated), and `.mat` formats that are not read, named with how to
//! write one that is (rule 4: the message says what is wrong).

use crate::common;

use std::io::Write;
use std::path::Path;

use common::{assert_refusal, closed_loop_with, outcome};
use zip::write::SimpleFileOptions;

/// An `.npy` of numpy type `descr` and `shape` (its text, `(2, 3)`), with
/// `data` after the header.
fn npy(descr: &str, shape: &str, data: &[u8]) -> Vec<u8> {
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    let total = (10 + header.len() + 1).next_multiple_of(64);
    header.push_str(&" ".repeat(total - 10 - header.len() - 1));
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&u16::try_from(header.len()).expect("short").to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(data);
    out
}

/// An `.npy` of doubles of `shape` (rows, columns), row-major.
fn doubles(rows: usize, cols: usize, value: f64) -> Vec<u8> {
    let data: Vec<u8> = std::iter::repeat_n(value.to_le_bytes(), rows * cols)
        .flatten()
        .collect();
    npy("<f8", &format!("({rows}, {cols})"), &data)
}

/// Writes, at `path`, an `.npz` of a 3-state controller of the shipped
/// scenario's signals, with `replace`'s entries in place of (or beside)
/// its own.
fn write_npz(path: &Path, replace: &[(&str, Vec<u8>)]) {
    let names = |list: &[&str]| {
        let width = list.iter().map(|n| n.len()).max().unwrap_or(1);
        let data: Vec<u8> = list
            .iter()
            .flat_map(|n| {
                let mut chars: Vec<u32> = n.chars().map(u32::from).collect();
                chars.resize(width, 0);
                chars.into_iter().flat_map(u32::to_le_bytes)
            })
            .collect();
        npy(&format!("<U{width}"), &format!("({},)", list.len()), &data)
    };
    let mut entries = vec![
        ("Ac", doubles(3, 3, 0.1)),
        ("Bc", doubles(3, 2, 0.0)),
        ("Cc", doubles(3, 3, 0.0)),
        ("Dc", doubles(3, 2, 0.0)),
        ("Ts", npy("<f8", "()", &0.1_f64.to_le_bytes())),
        ("input_names", names(&["r_M1_1", "dth_s_2"])),
        ("output_names", names(&["F_T_1", "M_T_3", "tau_1"])),
    ];
    for (name, bytes) in replace {
        entries.retain(|(n, _)| n != name);
        entries.push((name, bytes.clone()));
    }
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).expect("creates"));
    for (name, bytes) in entries {
        let options =
            SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
        zip.start_file(format!("{name}.npy"), options)
            .expect("an entry");
        zip.write_all(&bytes).expect("written");
    }
    zip.finish().expect("finished");
}

/// Writes `scenario.toml` into `dir`: the shipped closed loop flying the
/// controller file `file`.
fn scenario_flying(dir: &Path, file: &str) -> std::path::PathBuf {
    let text = closed_loop_with(
        &format!("[controller]\ntype = \"state-space\"\nfile = \"{file}\""),
        60.0,
    );
    let path = dir.join("scenario.toml");
    std::fs::write(&path, text).expect("written");
    path
}

/// Rule 2: a size in an `.npz` header that overflows (a shape of
/// (2^32, 2^32), a text width of 2^62 characters) or that no bytes back
/// (an empty array of 2^62 rows, whose one zero per row the reader would
/// allocate) is refused by `scenario --check`, `simulate` and a campaign's
/// load with exit 2 and a message naming the array and why, where the
/// empty one panicked (exit 101, capacity overflow).
#[test]
fn npz_sizes_that_overflow_or_no_bytes_back_are_refused_naming_the_array() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let d = dir.path();
    let empty_rows = npy("<f8", "(4611686018427387904, 0)", &[]);
    let cases: [(&str, Vec<u8>, &str); 4] = [
        (
            "Ac",
            npy("<f8", "(4294967296, 4294967296)", &[]),
            "Ac: its shape [4294967296, 4294967296] has more entries than any file holds",
        ),
        (
            "input_names",
            npy("<U4611686018427387904", "(2,)", &[]),
            "input_names: its text width 4611686018427387904 is more characters than any file",
        ),
        (
            "Ac",
            empty_rows.clone(),
            "Ac: is 4611686018427387904 x 0: a controller has at most 2000 states",
        ),
        (
            "Bc",
            npy("<f8", "(0, 1099511627776)", &[]),
            "Bc: is 0 x 1099511627776: a controller has at most 2000",
        ),
    ];
    for (array, bytes, needle) in cases {
        write_npz(&d.join("c.npz"), &[(array, bytes)]);
        let scenario = scenario_flying(d, "c.npz");
        let scenario = common::path(&scenario);
        let check = outcome(common::dfacs(&["scenario", "--check", scenario]));
        assert_refusal(check, 2, needle, &format!("scenario --check, {array}"));
        let run = d.join("run");
        let simulate = outcome(common::dfacs(&[
            "simulate",
            scenario,
            "-q",
            "-o",
            common::path(&run),
        ]));
        assert_refusal(simulate, 2, needle, &format!("simulate, {array}"));
    }
    // A campaign reads its scenario's controller file when it loads.
    write_npz(&d.join("c.npz"), &[("Ac", empty_rows)]);
    scenario_flying(d, "c.npz");
    let campaign = d.join("campaign.toml");
    std::fs::write(
        &campaign,
        "name = \"c\"\nscenario = \"scenario.toml\"\nruns = 2\nseed = 1\n\n\
         [[dispersion]]\ntarget = \"noise.seed\"\ndistribution = \"seed\"\n",
    )
    .expect("written");
    let (code, _, stderr) = outcome(common::dfacs(&[
        "campaign",
        "run",
        common::path(&campaign),
        "-q",
        "-o",
        common::path(&d.join("campaign")),
    ]));
    assert_ne!(code, 101, "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(
        stderr.contains("Ac: is 4611686018427387904 x 0"),
        "{stderr}"
    );
}

/// A MATLAB v4 file of one variable, `Ts` = 0.1 (what `save -v4` and
/// scipy's `savemat(..., format='4')` write): a 20-byte header (type 0:
/// little-endian double), the name with its NUL, the value.
fn mat_v4() -> Vec<u8> {
    let mut out = Vec::new();
    for word in [0_i32, 1, 1, 0, 3] {
        out.extend_from_slice(&word.to_le_bytes());
    }
    out.extend_from_slice(b"Ts\0");
    out.extend_from_slice(&0.1_f64.to_le_bytes());
    out
}

/// HDF5's signature, then zeros to 1 kB.
fn hdf5_at(offset: usize, mut prefix: Vec<u8>) -> Vec<u8> {
    prefix.resize(offset, 0);
    prefix.extend_from_slice(b"\x89HDF\r\n\x1a\n");
    prefix.resize(1024, 0);
    prefix
}

/// A level-5 header of `text`, with version `version` and endian
/// indicator `endian`.
fn level5_header(text: &[u8], version: [u8; 2], endian: &[u8; 2]) -> Vec<u8> {
    let mut header = vec![b' '; 128];
    header[..text.len()].copy_from_slice(text);
    header[116..124].fill(0);
    header[124..126].copy_from_slice(&version);
    header[126..].copy_from_slice(endian);
    header
}

/// Rule 4: a MATLAB v4, MATLAB 7.3 (HDF5, with MATLAB's 512-byte user
/// block or Octave's plain HDF5) or big-endian level-5 `.mat` is named as
/// what it is, said to be not read, with how to write one that is (`save
/// -v7`, scipy's `savemat`), where v4 and HDF5 were "no endian indicator"
/// (or "big-endian") and none said how to write a level-5 file.
#[test]
fn mat_formats_not_read_are_named_with_how_to_write_one() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let d = dir.path();
    let matlab_73 = level5_header(b"MATLAB 7.3 MAT-file, Platform: GLNXA64", [0, 2], b"IM");
    let cases = [
        ("v4", mat_v4(), "a MATLAB v4 .mat"),
        (
            "matlab 7.3",
            hdf5_at(512, matlab_73),
            "a MATLAB 7.3 (HDF5) .mat",
        ),
        (
            "octave hdf5",
            hdf5_at(0, Vec::new()),
            "a MATLAB 7.3 (HDF5) .mat",
        ),
        (
            "big-endian",
            level5_header(b"MATLAB 5.0 MAT-file", [1, 0], b"MI"),
            "a big-endian MATLAB level-5 .mat",
        ),
    ];
    for (what, bytes, needle) in cases {
        std::fs::write(d.join("c.mat"), bytes).expect("written");
        let scenario = scenario_flying(d, "c.mat");
        let (code, stdout, stderr) = outcome(common::dfacs(&[
            "scenario",
            "--check",
            common::path(&scenario),
        ]));
        assert_refusal((code, stdout, stderr.clone()), 2, "controller.file: ", what);
        for words in [needle, "is not read", "save -v7", "scipy: savemat", "c.mat"] {
            assert!(stderr.contains(words), "{what}: {words:?} in {stderr}");
        }
    }
}

/// Writes into the folder on stdin one controller with `Ac` single
/// precision (`single.mat`), sparse (`sparse.mat`) and double
/// (`double.mat`), as scipy writes them.
const PRECISIONS: &str = r#"
import sys
import numpy as np, scipy.io as sio, scipy.sparse as sp

d = sys.stdin.read().strip()
c = dict(Ac=np.diag([0.5, 0.25, 0.125]), Bc=np.ones((3, 2)), Cc=np.ones((3, 3)),
         Dc=np.zeros((3, 2)), Ts=0.1,
         input_names=np.array(["r_M1_1", "dth_s_2"], dtype=object),
         output_names=np.array(["F_T_1", "M_T_3", "tau_1"], dtype=object))
sio.savemat(d + "/double.mat", c)
sio.savemat(d + "/single.mat", dict(c, Ac=np.float32(c["Ac"])))
sio.savemat(d + "/sparse.mat", dict(c, Ac=sp.csc_matrix(c["Ac"])))
"#;

/// Rule 4: a single-precision `Ac` is read (exactly, as scipy widens it),
/// and a sparse one is refused with its class and what is needed, never
/// reported as missing.
#[test]
fn a_single_or_sparse_ac_is_read_or_named_by_its_class() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let d = dir.path();
    common::python(PRECISIONS, common::path(d));
    let read = |file: &str| dfacs_files::read_controller(&d.join(file));
    let double = read("double.mat").expect("double reads");
    let single = read("single.mat").expect("single reads");
    assert_eq!(single.controller.a, double.controller.a);
    let scenario = scenario_flying(d, "sparse.mat");
    assert_refusal(
        outcome(common::dfacs(&[
            "scenario",
            "--check",
            common::path(&scenario),
        ])),
        2,
        "controller.file: Ac: a sparse matrix (class 5) is not read: save it as a double",
        "sparse",
    );
}
