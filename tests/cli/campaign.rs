//! `dfacs campaign`: one campaign flown whole, as shards in parallel
//! processes merged, and one run redone alone from its index give the
//! same runs bit for bit and the same summary byte for byte; a dispersion
//! that breaks the requirement shows in the pass rate; what cannot be one
//! campaign's folder is refused. (The Dask path is checked against the
//! same runs in python/tests/test_campaign.py, the Slurm array job in
//! tests/interfaces/slurm.rs.)

use crate::common;

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime};

use common::campaign::{assert_same_folders, campaign_in};
use common::{assert_refusal, dfacs_ok as run_ok, path, send_signal};

const DFACS: &str = env!("CARGO_BIN_EXE_dfacs");

fn refused(args: &[&str]) -> (i32, String, String) {
    common::outcome(common::dfacs(args))
}

/// The run files written in a campaign folder, with their modification times.
fn written(dir: &Path) -> BTreeMap<String, SystemTime> {
    fs::read_dir(dir.join("runs"))
        .map(|entries| {
            entries
                .filter_map(Result::ok)
                .filter(|e| e.path().extension().is_some_and(|x| x == "json"))
                .map(|e| {
                    let modified = e.metadata().and_then(|m| m.modified()).expect("mtime");
                    (e.file_name().to_string_lossy().into_owned(), modified)
                })
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn a_campaign_whole_in_shards_merged_and_one_run_redone_are_the_same_runs() {
    let tmp = tempfile::tempdir().expect("tmp");
    let file = campaign_in(tmp.path(), 20, |t| t);
    let file = path(&file);
    let whole = tmp.path().join("whole");
    let report = run_ok(&["campaign", "run", file, "-o", path(&whole), "--jobs", "2"]);
    assert!(report.contains("of 20 runs pass"), "{report}");

    let one_thread = |dir: &Path| {
        let dir = path(dir).to_owned();
        ["campaign", "run", file, "-q", "--jobs", "1", "-o"]
            .map(str::to_owned)
            .into_iter()
            .chain([dir])
    };
    // Four shards in parallel processes, as a batch system's array runs them.
    let shards: Vec<PathBuf> = (0..4)
        .map(|k| tmp.path().join(format!("shard{k}")))
        .collect();
    let children: Vec<_> = shards
        .iter()
        .enumerate()
        .map(|(k, dir)| {
            Command::new(DFACS)
                .args(one_thread(dir))
                .arg(format!("--shard={k}/4"))
                .spawn()
                .expect("a shard starts")
        })
        .collect();
    for mut child in children {
        assert!(child.wait().expect("a shard ends").success());
    }
    let merged = tmp.path().join("merged");
    let mut args = vec!["campaign", "merge", "-q", "-o", path(&merged)];
    args.extend(shards.iter().map(|s| path(s)));
    run_ok(&args);
    assert_same_folders(
        &whole,
        &merged,
        20,
        "the whole campaign and its shards merged",
    );

    // Interrupted after a few runs, then resumed: the runs written before
    // are kept as they were, and the folder ends as the whole campaign's.
    let resumed = tmp.path().join("resumed");
    let child = common::with_default_signals(&mut Command::new(DFACS))
        .args(one_thread(&resumed))
        .stderr(Stdio::piped())
        .spawn()
        .expect("dfacs starts");
    let started = Instant::now();
    while written(&resumed).len() < 3 {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no runs written"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    send_signal(child.id(), "INT");
    let out = child.wait_with_output().expect("dfacs ends");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(
        stderr.contains("--resume") && stderr.contains("of 20 runs"),
        "{stderr}"
    );
    let before = written(&resumed);
    assert!(
        before.len() < 20,
        "interrupted before the end: {}",
        before.len()
    );
    assert!(!resumed.join("summary.csv").exists());
    run_ok(&[
        "campaign",
        "run",
        file,
        "-q",
        "--resume",
        "-o",
        path(&resumed),
    ]);
    let after = written(&resumed);
    for (name, modified) in &before {
        assert_eq!(after.get(name), Some(modified), "{name} was flown again");
    }
    assert_same_folders(
        &whole,
        &resumed,
        20,
        "the whole campaign and the resumed one",
    );

    // The worst run, redone alone from its index.
    let summary: serde_json::Value =
        serde_json::from_slice(&fs::read(whole.join("campaign.json")).expect("campaign.json"))
            .expect("JSON");
    let worst = summary["worst_runs"][0]["index"]
        .as_u64()
        .expect("a worst run");
    let alone = tmp.path().join("alone");
    run_ok(&[
        "campaign",
        "run",
        file,
        "-q",
        "--index",
        &worst.to_string(),
        "-o",
        path(&alone),
    ]);
    let name = format!("runs/{worst:06}.json");
    assert_eq!(
        fs::read(alone.join(&name)).expect("the run redone"),
        fs::read(whole.join(&name)).expect("the run in the campaign")
    );

    // Merging refuses a missing shard, a shard given twice and another campaign.
    let missing = refused(&[
        "campaign",
        "merge",
        "-o",
        path(&tmp.path().join("m1")),
        path(&shards[0]),
    ]);
    assert_refusal(
        missing,
        2,
        "runs are missing (from run 1",
        "a missing shard",
    );
    let twice = refused(&[
        "campaign",
        "merge",
        "-o",
        path(&tmp.path().join("m2")),
        path(&shards[0]),
        path(&shards[0]),
    ]);
    assert_refusal(twice, 2, "shards must be disjoint", "a shard twice");
    let other_dir = tempfile::tempdir().expect("tmp");
    let other = campaign_in(other_dir.path(), 20, |t| {
        t.replace("seed = 20261217", "seed = 1")
    });
    let resumed = refused(&[
        "campaign",
        "run",
        path(&other),
        "--resume",
        "-o",
        path(&whole),
    ]);
    assert_refusal(
        resumed,
        2,
        "holds another campaign or shard",
        "another campaign's folder",
    );
    let again = refused(&["campaign", "run", file, "-o", path(&whole)]);
    assert_refusal(
        again,
        2,
        "pass --resume",
        "a finished folder without --resume",
    );
}

#[test]
fn light_test_masses_break_the_requirement_and_show_in_the_pass_rate() {
    // The test-mass force noise is fixed in newtons (at the requirement's
    // level for the nominal 1.96 kg): a lighter test mass accelerates more.
    let tmp = tempfile::tempdir().expect("tmp");
    let file = campaign_in(tmp.path(), 20, |t| {
        let start = t
            .find("[[dispersion]]\ntarget = \"params.m_M\"")
            .expect("m_M");
        let end = t
            .find("[[dispersion]]\ntarget = \"params.m_S\"")
            .expect("m_S");
        format!(
            "{}[[dispersion]]\ntarget = \"params.m_M\"\nunit = \"kg\"\ndistribution = \
             \"uniform\"\nlow = 0.5\nhigh = 1.96\n\n{}",
            &t[..start],
            &t[end..]
        )
    });
    let out = tmp.path().join("light");
    run_ok(&["campaign", "run", path(&file), "-q", "-o", path(&out)]);
    let summary: serde_json::Value =
        serde_json::from_slice(&fs::read(out.join("campaign.json")).expect("campaign.json"))
            .expect("JSON");
    let rate = &summary["pass_rate"];
    let passed = rate["passed"].as_u64().expect("passed");
    assert!(0 < passed && passed < 20, "{rate}");
    // Each run's verdict against its mass: the lightest fail, the heaviest pass.
    let csv = fs::read_to_string(out.join("summary.csv")).expect("summary.csv");
    let mut rows: Vec<(f64, bool)> = csv
        .lines()
        .skip(1)
        .map(|line| {
            let cells: Vec<&str> = line.split(',').collect();
            (cells[2].parse().expect("m_M"), cells[1] == "true")
        })
        .collect();
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert_eq!(rows.iter().filter(|r| r.1).count() as u64, passed);
    assert!(!rows[0].1 && rows[19].1, "{rows:?}");
    let (low, high) = (
        rate["interval"][0].as_f64().expect("low"),
        rate["interval"][1].as_f64().expect("high"),
    );
    let share = passed as f64 / 20.0;
    assert!(low < share && share < high, "{rate}");
}

#[test]
fn dispersions_that_break_their_parameter_or_unit_are_refused_before_any_run() {
    let tmp = tempfile::tempdir().expect("tmp");
    for (edit, needle) in [
        (
            (
                "unit = \"kg\"\ndistribution = \"normal\"",
                "unit = \"g\"\ndistribution = \"normal\"",
            ),
            "the unit is \"kg\", not \"g\"",
        ),
        (
            ("truncate = [1.9, 2.1]\n", "\n"),
            "the parameter must be positive",
        ),
        (
            ("target = \"sensor[0].seed\"", "target = \"sensor[9].seed\""),
            "no entry 9",
        ),
        (
            (
                "target = \"params.m_S\"\nunit = \"kg\"",
                "target = \"params.J_M\"\nunit = \"kg m^2\"",
            ),
            "an inertia takes a normal",
        ),
        (
            (
                "design = \"nominal\"",
                "design = \"nominal\"\nmemory_bytes = 1e6",
            ),
            "more than memory_bytes = 1e6; raise memory_bytes",
        ),
    ] {
        let file = campaign_in(tmp.path(), 20, |t| t.replacen(edit.0, edit.1, 1));
        let out = tmp.path().join("never");
        let refusal = refused(&["campaign", "run", path(&file), "-o", path(&out)]);
        assert_refusal(refusal, 2, needle, needle);
        assert!(!out.exists(), "{needle}: no folder is made");
    }
}

#[test]
fn a_changed_controller_file_is_another_campaign() {
    let tmp = tempfile::tempdir().expect("tmp");
    let d = tmp.path();
    // An LQG written out by a short run, then flown from its file.
    let lqg = |drag_free: &str, out: &str| {
        let shipped = include_str!("../../scenarios/taiji-closed-loop.toml")
            .replace("span = 86400.0", "span = 60.0")
            .replace("drag_free = 2.0", drag_free);
        fs::write(d.join("lqg.toml"), shipped).expect("written");
        common::simulate_into(&d.join("lqg.toml"), &d.join(out));
        fs::copy(d.join(out).join("controller.npz"), d.join("controller.npz")).expect("copied");
    };
    lqg("drag_free = 2.0", "first");
    let flown = common::closed_loop_with(
        "[controller]\ntype = \"state-space\"\nfile = \"controller.npz\"\ncomputation_delay = 1",
        600.0,
    );
    fs::write(d.join("file.toml"), flown).expect("written");
    let campaign = d.join("campaign.toml");
    fs::write(
        &campaign,
        "name = \"file\"\nscenario = \"file.toml\"\nruns = 2\nseed = 1\n\n[[dispersion]]\n\
         target = \"noise.seed\"\ndistribution = \"seed\"\n",
    )
    .expect("written");
    let out = d.join("out");
    run_ok(&["campaign", "run", path(&campaign), "-q", "-o", path(&out)]);
    run_ok(&[
        "campaign",
        "run",
        path(&campaign),
        "-q",
        "--resume",
        "-o",
        path(&out),
    ]);
    lqg("drag_free = 1.0", "second");
    let resumed = refused(&[
        "campaign",
        "run",
        path(&campaign),
        "--resume",
        "-o",
        path(&out),
    ]);
    assert_refusal(
        resumed,
        2,
        "holds another campaign or shard",
        "a new controller file",
    );
}
