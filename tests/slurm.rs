//! The Slurm path of a campaign: a throwaway single-node Slurm
//! (`tests/slurm/cluster.sh`: slurmctld, slurmd and munged started by the
//! test, without systemd) runs `docs/slurm-campaign.sbatch`, an array job
//! whose task K flies `--shard K/N`; `dfacs campaign merge` of
//! the shards is the campaign flown whole, byte for byte. Without Slurm
//! (`tests/slurm/install.sh`) the test says it skipped, and fails under
//! `CI=true`.

mod common;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::path;

const DFACS: &str = env!("CARGO_BIN_EXE_dfacs");
const CLUSTER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/slurm/cluster.sh");

/// Stops the cluster however the test ends.
struct Cluster(PathBuf);

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new(CLUSTER).arg("stop").arg(&self.0).output();
    }
}

fn slurm_installed() -> bool {
    ["sbatch", "slurmctld", "slurmd", "munged"].iter().all(|b| {
        Command::new("sh")
            .args(["-c", &format!("command -v {b}")])
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

fn summaries(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut names: Vec<String> = fs::read_dir(dir.join("runs"))
        .expect("runs/")
        .map(|e| format!("runs/{}", e.expect("entry").file_name().to_string_lossy()))
        .collect();
    names.sort();
    names.extend(["summary.csv".to_owned(), "campaign.json".to_owned()]);
    names
        .into_iter()
        .map(|n| {
            let bytes = fs::read(dir.join(&n)).expect("a file");
            (n, bytes)
        })
        .collect()
}

#[test]
fn a_slurm_array_of_shards_merges_into_the_whole_campaign() {
    if !slurm_installed() {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "Slurm is missing under CI=true: run tests/slurm/install.sh"
        );
        eprintln!("skipped: no Slurm (tests/slurm/install.sh installs Debian's)");
        return;
    }
    let tmp = tempfile::tempdir().expect("tmp");
    let work = tmp.path().join("work");
    fs::create_dir_all(work.join("logs")).expect("work/logs");
    let shipped = include_str!("../campaigns/taiji-closed-loop-hour.toml");
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/taiji-closed-loop.toml");
    let campaign = work.join("campaign.toml");
    fs::write(
        &campaign,
        shipped.replace("runs = 200", "runs = 20").replace(
            "scenario = \"../scenarios/taiji-closed-loop.toml\"",
            &format!("scenario = {:?}", path(&scenario)),
        ),
    )
    .expect("campaign written");

    let cluster_dir = tmp.path().join("cluster");
    let started = Command::new(CLUSTER)
        .arg("start")
        .arg(&cluster_dir)
        .output()
        .expect("cluster.sh runs");
    let _cluster = Cluster(cluster_dir.clone());
    assert!(
        started.status.success(),
        "the cluster did not start: {}",
        String::from_utf8_lossy(&started.stderr)
    );
    // The documented array job itself, four tasks here (the command line
    // overrides its #SBATCH --array), with this build's dfacs on the PATH;
    // bounded, since a task that cannot launch is held forever.
    let bin = Path::new(DFACS).parent().expect("the binary's folder");
    let search = format!(
        "{}:{}",
        path(bin),
        std::env::var("PATH").unwrap_or_default()
    );
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/slurm-campaign.sbatch");
    let submitted = Command::new("timeout")
        .args(["600", "sbatch", "--wait", "--quiet", "--array=0-3"])
        .arg(format!("--chdir={}", path(&work)))
        .arg(&script)
        .env("SLURM_CONF", cluster_dir.join("slurm.conf"))
        .env("PATH", search)
        .output()
        .expect("sbatch runs");
    let logs: String = fs::read_dir(work.join("logs"))
        .map(|d| {
            d.filter_map(Result::ok)
                .map(|e| fs::read_to_string(e.path()).unwrap_or_default())
                .collect()
        })
        .unwrap_or_default();
    assert!(
        submitted.status.success(),
        "the array job failed ({:?}): {} {logs}",
        submitted.status,
        String::from_utf8_lossy(&submitted.stderr)
    );

    let merged = work.join("merged");
    let mut merge = Command::new(DFACS);
    merge.args(["campaign", "merge", "-q", "-o", path(&merged)]);
    for k in 0..4 {
        merge.arg(work.join(format!("shards/{k}")));
    }
    let merge = merge.output().expect("dfacs runs");
    assert!(
        merge.status.success(),
        "{}",
        String::from_utf8_lossy(&merge.stderr)
    );
    let whole = work.join("whole");
    let run = Command::new(DFACS)
        .args(["campaign", "run", path(&campaign), "-q", "-o", path(&whole)])
        .output()
        .expect("dfacs runs");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let (a, b) = (summaries(&whole), summaries(&merged));
    assert_eq!(a.len(), 22);
    for ((name, x), (other, y)) in a.iter().zip(&b) {
        assert_eq!(name, other);
        assert!(
            x == y,
            "{name} differs between Slurm's shards merged and the whole campaign"
        );
    }
}
