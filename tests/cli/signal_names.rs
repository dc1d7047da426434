//! One spelling per signal: every name a closed-loop run folder and
//! `dfacs linearize` write (history.csv's header, every `*_names` of
//! history.npz, samples.npz, controller.npz and linear.npz) is an
//! identifier without `.`, and x, u and w are named by
//! `blocks::signal_name` of their layout's element names. A controller file
//! of the previous release, which spelt its names `F_T.1`, still flies, the
//! same as its underscore form, bit for bit.

use crate::common;

use std::collections::BTreeMap;
use std::path::Path;

use dfacs_core::blocks::signal_name;
use dfacs_core::layout::names;

use common::{closed_loop_with, dfacs_ok, path, python, simulate_into};

const SHIPPED: &str = include_str!("../../scenarios/taiji-closed-loop.toml");

/// Every name list of the folders given on stdin (one per line): for each
/// `.npz` there, each `*_names` array, and history.csv's header as `csv`.
const NAMES: &str = r#"
import glob, json, os, sys
import numpy as np

out = {}
for d in sys.stdin.read().split():
    for f in sorted(glob.glob(d + "/*.npz")):
        z = np.load(f)
        for k in z.files:
            if k.endswith("_names"):
                out[os.path.basename(f) + ":" + k] = [str(s) for s in z[k]]
    if os.path.exists(d + "/history.csv"):
        with open(d + "/history.csv") as h:
            out["history.csv:header"] = h.readline().strip().split(",")
print(json.dumps(out))
"#;

fn name_lists(folders: &[&Path]) -> BTreeMap<String, Vec<String>> {
    let input: Vec<&str> = folders.iter().map(|d| path(d)).collect();
    let out = python(NAMES, &input.join("\n"));
    serde_json::from_slice(&out).expect("the names as JSON")
}

fn signal_names(list: &[&str]) -> Vec<String> {
    list.iter().map(|n| signal_name(n)).collect()
}

#[test]
fn every_file_names_every_signal_one_way() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let d = dir.path();
    let scenario = d.join("run.toml");
    std::fs::write(&scenario, SHIPPED.replace("span = 86400.0", "span = 20.0")).expect("writes");
    let (run, linear) = (d.join("run"), d.join("linear"));
    simulate_into(&scenario, &run);
    dfacs_ok(&["linearize", "-o", path(&linear), path(&scenario)]);
    let lists = name_lists(&[&run, &linear]);
    let (x, u, w) = (
        signal_names(&names::X),
        signal_names(&names::U),
        signal_names(&names::W),
    );
    let get = |key: &str| {
        lists
            .get(key)
            .unwrap_or_else(|| panic!("{key} in {lists:?}"))
    };
    assert_eq!(get("history.npz:x_names"), &x);
    assert_eq!(get("history.npz:u_names"), &u);
    assert_eq!(get("history.npz:w_names"), &w);
    assert_eq!(get("linear.npz:input_names"), &u);
    assert_eq!(get("linear.npz:disturbance_names"), &w);
    assert_eq!(get("linear.npz:full_state_names"), &x);
    // history.csv: t, then x, u and w by their signal names.
    let header: Vec<&str> = get("history.csv:header")
        .iter()
        .map(|h| h.split_once(" [").map_or(h.as_str(), |(n, _)| n))
        .collect();
    let want: Vec<&str> = ["t"]
        .into_iter()
        .chain(x.iter().chain(&u).chain(&w).map(String::as_str))
        .collect();
    assert_eq!(header[..want.len()], want[..]);
    // The controller's states, named by what they estimate, the same in
    // the history and the controller file.
    let states = get("controller.npz:state_names");
    assert_eq!(get("history.npz:xc_names"), states);
    assert!(states.contains(&"xhat_r_M1_1".to_owned()), "{states:?}");
    assert!(states.iter().all(|s| s.starts_with("xhat_")), "{states:?}");
    assert_eq!(
        get("controller.npz:output_names"),
        get("history.npz:u_command_names")
    );
    // Every list of every file is free of `.`; the signals' are identifiers
    // (loops.npz's noise sources are labels, `capacitive TM1`).
    let signals = ["history", "controller.npz", "linear.npz"];
    for (key, list) in &lists {
        for name in list {
            let bare = name.split_once(" [").map_or(name.as_str(), |(n, _)| n);
            assert!(!bare.contains('.'), "{key}: `{name}`");
            if signals.iter().any(|f| key.starts_with(f)) {
                assert!(
                    bare.starts_with(|c: char| c.is_ascii_alphabetic())
                        && bare.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'),
                    "{key}: `{name}` is not a signal name"
                );
            }
        }
        let mut seen = list.clone();
        seen.sort();
        seen.dedup();
        assert_eq!(seen.len(), list.len(), "{key}: a name twice");
    }
}

/// `controller.npz` of the folder on stdin rewritten as the previous
/// release wrote it: `F_T.1`, `dth_s.2` (the last `_` before the trailing
/// digits a dot), no state names.
const DOTTED: &str = r#"
import re, sys
import numpy as np

d = sys.stdin.read().strip()
z = np.load(d + "/run/controller.npz")
dot = lambda names: np.array([re.sub(r"_(\d+)$", r".\1", str(s)) for s in names])
v = {k: z[k] for k in z.files if k != "state_names"}
v["input_names"], v["output_names"] = dot(z["input_names"]), dot(z["output_names"])
assert any("." in s for s in v["input_names"]) and any("." in s for s in v["output_names"])
np.savez(d + "/dotted.npz", **v)
"#;

#[test]
fn a_dotted_controller_file_still_flies() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let d = dir.path();
    std::fs::write(
        d.join("run.toml"),
        SHIPPED.replace("span = 86400.0", "span = 20.0"),
    )
    .expect("writes");
    simulate_into(&d.join("run.toml"), &d.join("run"));
    python(DOTTED, path(d));
    let flown = closed_loop_with(
        "[controller]\ntype = \"state-space\"\nfile = \"dotted.npz\"",
        20.0,
    );
    std::fs::write(d.join("dotted.toml"), flown).expect("writes");
    simulate_into(&d.join("dotted.toml"), &d.join("dotted"));
    let (a, b) = (
        name_lists(&[&d.join("run")]),
        name_lists(&[&d.join("dotted")]),
    );
    // The old file names no states: neither does the controller it flies.
    assert!(!b.contains_key("controller.npz:state_names"), "{b:?}");
    for (key, list) in a.iter().filter(|(k, _)| *k != "controller.npz:state_names") {
        let other = b
            .get(key)
            .unwrap_or_else(|| panic!("{key} in the dotted run"));
        if key == "history.npz:xc_names" {
            let unnamed: Vec<String> = (1..=list.len()).map(|k| format!("xc_{k}")).collect();
            assert_eq!(other, &unnamed);
        } else if key != "history.csv:header" {
            assert_eq!(other, list, "{key}: read as signal names");
        }
    }
    let values = |run: &str| {
        common::npz_arrays(&d.join(run).join("history.npz"))
            .into_iter()
            .filter(|(n, _)| !n.ends_with("_names.npy"))
            .collect::<Vec<_>>()
    };
    assert!(
        values("run") == values("dotted"),
        "the same history, bit for bit"
    );
}
