//! The Slurm path of a campaign: a throwaway single-node Slurm
//! (`tests/slurm/cluster.sh`: slurmctld, slurmd and munged started by the
//! test, without systemd) runs `docs/slurm-campaign.sbatch`, an array job
//! whose task K flies `--shard K/N`; `dfacs campaign merge` of
//! the shards is the campaign flown whole, byte for byte. Without Slurm
//! (`tests/slurm/install.sh`) the test says it skipped, and fails under
//! `CI=true`.

use crate::common;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::campaign::{assert_same_folders, campaign_in};
use common::{dfacs_ok, path};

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
    let campaign = campaign_in(&work, 20, |t| t);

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
    let shards: Vec<PathBuf> = (0..4).map(|k| work.join(format!("shards/{k}"))).collect();
    let mut merge = vec!["campaign", "merge", "-q", "-o", path(&merged)];
    merge.extend(shards.iter().map(|s| path(s)));
    dfacs_ok(&merge);
    let whole = work.join("whole");
    dfacs_ok(&["campaign", "run", path(&campaign), "-q", "-o", path(&whole)]);
    assert_same_folders(
        &whole,
        &merged,
        20,
        "Slurm's shards merged and the whole campaign",
    );
}
