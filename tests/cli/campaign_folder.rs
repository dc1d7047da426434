//! `dfacs campaign` against a hostile user and a flaky disk: a pool
//! bounded before work (rule 1), a folder that is never left unreadable or
//! touched by a refused command, runs that fly the controller the folder
//! names (rule 3), refusals with the right status and a resume command
//! that resumes (rule 4). The non-finite draws' round trip is
//! crates/campaign/tests/run_files.rs's.

use crate::common;
use crate::hostile::{finish, spawn};

use std::fs;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::campaign::{assert_same_folders, campaign_in};
use common::{assert_refusal, dfacs_ok as run_ok, outcome, path, send_signal};

const DFACS: &str = env!("CARGO_BIN_EXE_dfacs");

/// Longest a refused or small campaign may take before the test calls it
/// unbounded (a liveness guard, not a performance figure).
const GUARD: Duration = Duration::from_secs(60);

/// The shipped campaign with `runs` runs of ten minutes each.
fn short_campaign(dir: &Path, runs: u64) -> std::path::PathBuf {
    campaign_in(dir, runs, |t| t.replace("span = 3600.0", "span = 600.0"))
}

/// `dfacs ARGS` run under [`GUARD`]: (exit status, stdout, stderr).
fn bounded(args: &[&str]) -> (i32, String, String) {
    outcome(finish(spawn(args), GUARD, &format!("dfacs {args:?}")))
}

/// Waits until `dir/runs` holds `count` run files.
fn wait_for_runs(dir: &Path, count: usize) {
    let started = Instant::now();
    loop {
        let written = fs::read_dir(dir.join("runs")).map_or(0, |e| {
            e.filter_map(Result::ok)
                .filter(|e| e.path().extension().is_some_and(|x| x == "json"))
                .count()
        });
        if written >= count {
            return;
        }
        assert!(started.elapsed() < GUARD, "{count} runs not written");
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// The shipped campaign with `runs` runs of one minute each.
fn minute_campaign(dir: &Path, runs: u64) -> std::path::PathBuf {
    campaign_in(dir, runs, |t| t.replace("span = 3600.0", "span = 60.0"))
}

/// Rule 1: a pool of threads far past the cores is refused before any
/// thread starts (exit 2, naming `--jobs` and the limit), and the pool is
/// never larger than the runs pending.
#[test]
fn rule1_the_run_pool_is_bounded_by_the_limit_and_the_runs() {
    let tmp = tempfile::tempdir().expect("tmp");
    let file = minute_campaign(tmp.path(), 2);
    let out = tmp.path().join("out");
    let refusal = bounded(&[
        "campaign",
        "run",
        path(&file),
        "--jobs",
        "10000",
        "-o",
        path(&out),
    ]);
    assert_refusal(
        refusal,
        2,
        "--jobs 10000: at most 1024 runs fly at once",
        "--jobs 10000",
    );
    assert!(!out.exists(), "a refused command makes no folder");
    let (code, report, stderr) = bounded(&[
        "campaign",
        "run",
        path(&file),
        "--jobs",
        "1024",
        "-o",
        path(&out),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(report.contains("on 2 threads"), "{report}");
}

/// Rule 3: every run of a campaign flies the controller file as it was
/// read when the campaign was loaded (the one `identity.json`'s hash
/// covers): replacing the file mid-campaign changes no run.
#[test]
fn rule3_a_controller_file_replaced_mid_campaign_changes_no_run() {
    let tmp = tempfile::tempdir().expect("tmp");
    let d = tmp.path();
    // Two LQGs written out by short runs, then flown from the file.
    let lqg = |drag_free: &str, out: &str| {
        let shipped = include_str!("../../scenarios/taiji-closed-loop.toml")
            .replace("span = 86400.0", "span = 60.0")
            .replace("drag_free = 2.0", drag_free);
        fs::write(d.join(format!("{out}.toml")), shipped).expect("written");
        common::simulate_into(&d.join(format!("{out}.toml")), &d.join(out));
        d.join(out).join("controller.npz")
    };
    let (first, second) = (
        lqg("drag_free = 2.0", "first"),
        lqg("drag_free = 1.0", "second"),
    );
    fs::copy(&first, d.join("controller.npz")).expect("copied");
    let flown = common::closed_loop_with(
        "[controller]\ntype = \"state-space\"\nfile = \"controller.npz\"\ncomputation_delay = 1",
        600.0,
    );
    fs::write(d.join("file.toml"), flown).expect("written");
    let campaign = d.join("campaign.toml");
    fs::write(
        &campaign,
        "name = \"file\"\nscenario = \"file.toml\"\nruns = 6\nseed = 1\n\n[[dispersion]]\n\
         target = \"noise.seed\"\ndistribution = \"seed\"\n",
    )
    .expect("written");
    let whole = d.join("whole");
    run_ok(&[
        "campaign",
        "run",
        path(&campaign),
        "-q",
        "--jobs",
        "1",
        "-o",
        path(&whole),
    ]);
    let swapped = d.join("swapped");
    let child = Command::new(DFACS)
        .args(["campaign", "run", path(&campaign), "-q", "--jobs", "1"])
        .args(["-o", path(&swapped)])
        .stderr(Stdio::piped())
        .spawn()
        .expect("dfacs starts");
    wait_for_runs(&swapped, 1);
    fs::copy(&second, d.join("controller.npz")).expect("replaced");
    let out = finish(child, GUARD, "the campaign with its file replaced");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_same_folders(
        &whole,
        &swapped,
        6,
        "a campaign and one whose controller file was replaced mid-way",
    );
}

/// Rule 3: a refused `campaign run` touches nothing: pointed at another
/// campaign's `runs/` or at a folder holding other files, it creates no
/// `runs/` there, and the campaign it was pointed at still summarises.
#[test]
fn rule3_a_refused_campaign_touches_no_folder() {
    let tmp = tempfile::tempdir().expect("tmp");
    let file = short_campaign(tmp.path(), 2);
    let a = tmp.path().join("a");
    run_ok(&["campaign", "run", path(&file), "-q", "-o", path(&a)]);
    let inner = a.join("runs");
    let refusal = bounded(&["campaign", "run", path(&file), "-o", path(&inner)]);
    assert_refusal(refusal, 2, "but no campaign", "another campaign's runs/");
    assert!(!inner.join("runs").exists(), "runs/runs was created");
    run_ok(&[
        "campaign",
        "run",
        path(&file),
        "-q",
        "--resume",
        "-o",
        path(&a),
    ]);

    let stray = tmp.path().join("stray");
    fs::create_dir(&stray).expect("stray");
    fs::write(stray.join("notes.txt"), "mine").expect("notes");
    let refusal = bounded(&["campaign", "run", path(&file), "-o", path(&stray)]);
    assert_refusal(refusal, 2, "notes.txt but no campaign", "a folder of notes");
    let held: Vec<_> = fs::read_dir(&stray)
        .expect("stray")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(held, ["notes.txt"], "the refused folder is as it was");
}

/// Rule 3: a run file torn by a crash or a full disk outside the atomic
/// writer (half written, empty) is flown again by `--resume`, which ends
/// with the whole campaign's folder; a merge names the file and what to do.
#[test]
fn rule3_a_torn_run_file_is_flown_again_on_resume() {
    let tmp = tempfile::tempdir().expect("tmp");
    let file = short_campaign(tmp.path(), 3);
    let whole = tmp.path().join("whole");
    run_ok(&["campaign", "run", path(&file), "-q", "-o", path(&whole)]);
    let torn = tmp.path().join("torn");
    run_ok(&["campaign", "run", path(&file), "-q", "-o", path(&torn)]);
    let half = fs::read(torn.join("runs/000001.json")).expect("run 1");
    fs::write(torn.join("runs/000001.json"), &half[..half.len() / 2]).expect("torn");
    fs::write(torn.join("runs/000002.json"), "").expect("emptied");
    let merged = tmp.path().join("merged");
    let refusal = bounded(&["campaign", "merge", "-o", path(&merged), path(&torn)]);
    assert!(
        refusal.2.contains("torn or empty") && refusal.2.contains("--resume"),
        "{}",
        refusal.2
    );
    assert_refusal(
        refusal,
        2,
        "json: EOF while parsing",
        "a merge of a torn run",
    );
    let (code, _, stderr) = bounded(&[
        "campaign",
        "run",
        path(&file),
        "-q",
        "--resume",
        "-o",
        path(&torn),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert_same_folders(&whole, &torn, 3, "a whole campaign and a torn one resumed");
}

/// Rule 3: `--index` outside `--shard` would fly nothing: refused, naming both.
#[test]
fn rule3_an_index_outside_its_shard_is_refused() {
    let tmp = tempfile::tempdir().expect("tmp");
    let file = short_campaign(tmp.path(), 3);
    let out = tmp.path().join("out");
    let refusal = bounded(&[
        "campaign",
        "run",
        path(&file),
        "--shard",
        "1/3",
        "--index",
        "0",
        "-o",
        path(&out),
    ]);
    assert_refusal(
        refusal,
        2,
        "--index 0 is not in --shard 1/3",
        "an index outside its shard",
    );
    assert!(!out.exists(), "no folder is made");
}

/// Rule 4: the command printed after an interrupted `--index` campaign
/// resumes it; a resume with other indices is refused with what differs.
#[test]
fn rule4_the_printed_resume_command_resumes_an_indexed_campaign() {
    let tmp = tempfile::tempdir().expect("tmp");
    let file = campaign_in(tmp.path(), 20, |t| t);
    let out = tmp.path().join("out");
    let mut args = vec!["campaign", "run", path(&file), "-q", "--jobs", "1"];
    args.extend(["-o", path(&out)]);
    for i in ["1", "3", "5", "7", "9", "11"] {
        args.extend(["--index", i]);
    }
    let child = common::with_default_signals(&mut Command::new(DFACS))
        .args(&args)
        .stderr(Stdio::piped())
        .spawn()
        .expect("dfacs starts");
    wait_for_runs(&out, 1);
    send_signal(child.id(), "INT");
    let ended = finish(child, GUARD, "the interrupted campaign");
    let stderr = String::from_utf8_lossy(&ended.stderr);
    assert_eq!(ended.status.code(), Some(130), "{stderr}");
    let printed = stderr
        .split("flies the rest: ")
        .nth(1)
        .unwrap_or_else(|| panic!("a command in {stderr}"));
    let words: Vec<&str> = printed.split_whitespace().collect();
    assert_eq!(words[..3], ["dfacs", "campaign", "run"], "{printed}");
    let mismatch = bounded(&[
        "campaign",
        "run",
        path(&file),
        "--resume",
        "--index",
        "1",
        "-o",
        path(&out),
    ]);
    assert_refusal(
        mismatch,
        2,
        "--index 1 --index 3 --index 5 --index 7 --index 9 --index 11) than this one \
         (campaign sha256",
        "a resume with other indices",
    );
    let (code, _, stderr) = bounded(&words[1..]);
    assert_eq!(code, 0, "{printed}: {stderr}");
    assert!(out.join("summary.csv").is_file());
}

/// Rule 4: bad input to `campaign` exits 2 as it does for `simulate`: `-o`
/// naming a file, a folder name too long, merging a missing folder.
#[test]
fn rule4_bad_input_to_a_campaign_exits_2() {
    let tmp = tempfile::tempdir().expect("tmp");
    let file = short_campaign(tmp.path(), 2);
    let plain = tmp.path().join("plain");
    fs::write(&plain, "not a folder").expect("written");
    let long = tmp.path().join("n".repeat(300));
    let missing = tmp.path().join("missing");
    for (args, needle) in [
        (
            vec!["campaign", "run", path(&file), "-o", path(&plain)],
            "is a file, not a campaign folder",
        ),
        (
            vec!["campaign", "run", path(&file), "-o", path(&long)],
            "cannot take the campaign folder",
        ),
        (
            vec![
                "campaign",
                "merge",
                "-o",
                path(&tmp.path().join("m")),
                path(&missing),
            ],
            "identity.json: No such file",
        ),
    ] {
        assert_refusal(bounded(&args), 2, needle, needle);
    }
}
