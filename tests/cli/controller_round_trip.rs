//! The built-in LQG, written by a run as `controller.npz`, flies again as
//! `type = "state-space"` with nothing but the file: its saturation and
//! computation delay come with it, and the same sensors and noise give the
//! same history, every signal and every bit. So does its `.mat` form,
//! written by scipy with the names as a cell array of char (inputs and
//! states) and a char matrix (outputs).

use crate::common;

use common::{closed_loop_with, npz_arrays as arrays, python, simulate_into};

const SHIPPED: &str = include_str!("../../scenarios/taiji-closed-loop.toml");

/// `controller.npz` in the folder on stdin as `controller.mat`.
const TO_MAT: &str = r#"
import sys
import numpy as np, scipy.io as sio

d = sys.stdin.read().strip()
z = np.load(d + "/controller.npz")
v = {k: z[k] for k in ["Ac", "Bc", "Cc", "Dc", "cc", "Ts", "saturation", "computation_delay"]}
v["input_names"] = np.array([str(s) for s in z["input_names"]], dtype=object)
v["output_names"] = [str(s) for s in z["output_names"]]
v["state_names"] = np.array([str(s) for s in z["state_names"]], dtype=object)
sio.savemat(d + "/controller.mat", v, do_compression=False)
"#;

#[test]
fn the_lqg_written_out_flies_again_bit_for_bit() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let d = dir.path();
    let short = SHIPPED.replace("span = 86400.0", "span = 60.0");
    std::fs::write(d.join("lqg.toml"), &short).expect("writes");
    simulate_into(&d.join("lqg.toml"), &d.join("lqg"));
    std::fs::copy(d.join("lqg/controller.npz"), d.join("controller.npz")).expect("copies");
    python(TO_MAT, common::path(d));
    let a = arrays(&d.join("lqg/history.npz"));
    for file in ["controller.npz", "controller.mat"] {
        let flown = closed_loop_with(
            &format!("[controller]\ntype = \"state-space\"\nfile = \"{file}\""),
            60.0,
        );
        std::fs::write(d.join("file.toml"), flown).expect("writes");
        let out = d.join(file.replace('.', "-"));
        simulate_into(&d.join("file.toml"), &out);
        let b = arrays(&out.join("history.npz"));
        assert_eq!(
            a.iter().map(|(n, _)| n).collect::<Vec<_>>(),
            b.iter().map(|(n, _)| n).collect::<Vec<_>>(),
            "{file}"
        );
        for ((name, x), (_, y)) in a.iter().zip(&b) {
            assert!(x == y, "{file}: {name} differs");
        }
    }
    assert!(
        a.iter().any(|(n, x)| n == "y.npy" && x.len() > 1000),
        "the history holds the measurements"
    );
    // The file's saturation matters: commands reach it within the minute.
    let (_, saturated) = a
        .iter()
        .find(|(n, _)| n == "saturated.npy")
        .expect("the saturation counts");
    let counts: Vec<f64> = npyz::NpyFile::new(&saturated[..])
        .expect("an npy")
        .into_vec()
        .expect("f64");
    assert!(counts.iter().sum::<f64>() > 0.0, "some command saturates");
}
