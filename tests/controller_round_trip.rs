//! The built-in LQG, written by a run as `controller.npz`, flies again as
//! `type = "state-space"` bit for bit: the same sensors, noise, delays and
//! saturation give the same history, every signal and every bit.

use std::path::Path;

mod common;

use common::{closed_loop_with, simulate_into};

const SHIPPED: &str = include_str!("../scenarios/taiji-closed-loop.toml");

/// The arrays of an `.npz` file, as raw `.npy` bytes by name.
fn arrays(path: &Path) -> Vec<(String, Vec<u8>)> {
    let file = std::fs::File::open(path).expect("opens");
    let mut zip = zip::ZipArchive::new(file).expect("a zip");
    (0..zip.len())
        .map(|i| {
            let mut entry = zip.by_index(i).expect("an entry");
            let name = entry.name().expect("a name").into_owned();
            let mut bytes = Vec::new();
            std::io::Read::read_to_end(&mut entry, &mut bytes).expect("reads");
            (name, bytes)
        })
        .collect()
}

#[test]
fn the_lqg_written_out_flies_again_bit_for_bit() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let d = dir.path();
    let short = SHIPPED.replace("span = 86400.0", "span = 60.0");
    std::fs::write(d.join("lqg.toml"), &short).expect("writes");
    simulate_into(&d.join("lqg.toml"), &d.join("lqg"));
    std::fs::copy(d.join("lqg/controller.npz"), d.join("controller.npz")).expect("copies");
    // The LQG's limits per actuator kind, as saturation per block of u.
    let flown = closed_loop_with(
        "[controller]\ntype = \"state-space\"\nfile = \"controller.npz\"\n\
         computation_delay = 1\nsaturation = { F_T = [1e-4, 1e-4, 1e-4], \
         M_T = [1e-4, 1e-4, 1e-4], M_E1 = [1e-10, 1e-10, 1e-10], \
         F_E2 = [1e-9, 1e-9, 1e-9], M_E2 = [1e-10, 1e-10, 1e-10], tau_1 = 1e-3, \
         tau_2 = 1e-3 }",
        60.0,
    );
    std::fs::write(d.join("file.toml"), flown).expect("writes");
    simulate_into(&d.join("file.toml"), &d.join("file"));
    let (a, b) = (
        arrays(&d.join("lqg/history.npz")),
        arrays(&d.join("file/history.npz")),
    );
    assert_eq!(
        a.iter().map(|(n, _)| n).collect::<Vec<_>>(),
        b.iter().map(|(n, _)| n).collect::<Vec<_>>()
    );
    for ((name, x), (_, y)) in a.iter().zip(&b) {
        assert!(x == y, "{name} differs");
    }
    assert!(
        a.iter().any(|(n, x)| n == "y.npy" && x.len() > 1000),
        "the history holds the measurements"
    );
}
