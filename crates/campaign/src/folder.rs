//! A campaign folder: `identity.json` (the campaign and scenario files'
//! hashes, the runs, the shard), one `runs/NNNNNN.json` per finished run,
//! written atomically as each run ends, and the summary once every run of
//! the folder is in. A folder holds one campaign: resuming checks the
//! identity, so runs of two campaigns never mix; merging checks that the
//! shards are of one campaign, disjoint and complete.

use std::collections::BTreeMap;
use std::fs::{self, File};
use std::io;
use std::path::{Path, PathBuf};

use dfacs_files::write_json;
use serde::Deserialize;

use crate::error::CampaignError;
use crate::identity::Identity;
use crate::run::CampaignRun;

const IDENTITY: &str = "identity.json";
const RUNS: &str = "runs";

/// A campaign folder, locked while it lives.
pub struct CampaignFolder {
    dir: PathBuf,
    /// Which campaign, and which of its runs.
    pub identity: Identity,
    _lock: File,
}

/// A failure writing into a folder already taken (a full disk): the run
/// failed, not its input.
fn at(dir: &Path) -> impl Fn(io::Error) -> CampaignError + '_ {
    move |e| CampaignError::Io(format!("{}: {e}", dir.display()))
}

/// A folder the command names that cannot be taken (missing, a file, a
/// name too long, no permission): refused input, as `simulate`'s run
/// folder is.
fn taking(dir: &Path) -> impl Fn(io::Error) -> CampaignError + '_ {
    move |e| {
        CampaignError::Input(format!(
            "cannot take the campaign folder {}: {e}",
            dir.display()
        ))
    }
}

/// The advisory lock on `dir`, held by one campaign process at a time.
fn lock(dir: &Path) -> Result<File, CampaignError> {
    if dir.exists() && !dir.is_dir() {
        return Err(CampaignError::Input(format!(
            "{} is a file, not a campaign folder: choose another with -o",
            dir.display()
        )));
    }
    let lock = File::open(dir).map_err(taking(dir))?;
    lock.try_lock().map_err(|e| match e {
        fs::TryLockError::WouldBlock => CampaignError::Input(format!(
            "{} is in use by another campaign process",
            dir.display()
        )),
        fs::TryLockError::Error(e) => taking(dir)(e),
    })?;
    Ok(lock)
}

fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, CampaignError> {
    let text = fs::read_to_string(path)
        .map_err(|e| CampaignError::Input(format!("cannot read {}: {e}", path.display())))?;
    serde_json::from_str(&text)
        .map_err(|e| CampaignError::Input(format!("{}: {e}", path.display())))
}

/// A run file as the campaign's reader takes it; an unreadable one (torn
/// by a crash or a full disk outside `write_atomic`, or empty) with what
/// to do about it.
fn read_run(path: &Path) -> Result<CampaignRun, CampaignError> {
    read_json(path).map_err(|e| {
        CampaignError::Input(format!(
            "{e}: the run file is torn or empty; `dfacs campaign run ... --resume` on its \
             folder flies the run again (or delete the file)"
        ))
    })
}

impl CampaignFolder {
    /// Takes `dir` for `identity`: a new or empty folder, or, with
    /// `resume`, one holding the same campaign and shard. A folder refused
    /// is left as it was: nothing is created in it.
    pub fn open(dir: &Path, identity: Identity, resume: bool) -> Result<Self, CampaignError> {
        if !dir.exists() {
            fs::create_dir_all(dir).map_err(taking(dir))?;
        }
        let lock = lock(dir)?;
        let identity_path = dir.join(IDENTITY);
        if identity_path.exists() {
            let found: Identity = read_json(&identity_path)?;
            if !resume {
                return Err(CampaignError::Input(format!(
                    "{} already holds campaign `{}`: pass --resume to finish it, or choose \
                     another folder",
                    dir.display(),
                    found.name
                )));
            }
            if !found.same_campaign(&identity)
                || found.shard != identity.shard
                || found.only != identity.only
            {
                let runs = |i: &Identity| match i.selection() {
                    s if s.is_empty() => "all runs".to_owned(),
                    s => s.trim_start().to_owned(),
                };
                return Err(CampaignError::Input(format!(
                    "{} holds another campaign or shard (campaign sha256 {}, scenario sha256 \
                     {}, {}) than this one (campaign sha256 {}, scenario sha256 {}, {}): a \
                     folder holds one campaign",
                    dir.display(),
                    found.campaign_sha256,
                    found.scenario_sha256,
                    runs(&found),
                    identity.campaign_sha256,
                    identity.scenario_sha256,
                    runs(&identity)
                )));
            }
        } else {
            let stray = fs::read_dir(dir)
                .map_err(taking(dir))?
                .filter_map(Result::ok)
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .find(|n| n != RUNS);
            let runs_empty = match fs::read_dir(dir.join(RUNS)) {
                Ok(mut entries) => entries.next().is_none(),
                Err(e) if e.kind() == io::ErrorKind::NotFound => true,
                Err(e) => return Err(taking(dir)(e)),
            };
            if let Some(name) = stray.or((!runs_empty).then(|| format!("{RUNS}/..."))) {
                return Err(CampaignError::Input(format!(
                    "{} holds {name} but no campaign: a campaign folder is new or empty",
                    dir.display()
                )));
            }
            write_json(&identity_path, &identity).map_err(taking(dir))?;
        }
        fs::create_dir_all(dir.join(RUNS)).map_err(taking(dir))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            identity,
            _lock: lock,
        })
    }

    /// Takes a folder a campaign was started in, as its `identity.json`
    /// says (to record runs flown elsewhere, or summarise).
    pub fn reopen(dir: &Path) -> Result<Self, CampaignError> {
        let lock = lock(dir)?;
        Ok(Self {
            dir: dir.to_path_buf(),
            identity: read_json(&dir.join(IDENTITY))?,
            _lock: lock,
        })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn run_path(dir: &Path, index: u64) -> PathBuf {
        dir.join(RUNS).join(format!("{index:06}.json"))
    }

    /// Writes a finished run's file.
    pub fn record(&self, run: &CampaignRun) -> Result<(), CampaignError> {
        write_json(&Self::run_path(&self.dir, run.index), run).map_err(at(&self.dir))
    }

    /// The runs of this folder not yet finished: without a file, or with
    /// one the campaign's reader cannot take (torn, empty), which flying
    /// the run replaces.
    pub fn pending(&self) -> Vec<u64> {
        self.identity
            .indices()
            .filter(|i| {
                let path = Self::run_path(&self.dir, *i);
                !path.exists() || read_run(&path).is_err()
            })
            .collect()
    }

    /// Writes the summary of the runs finished; returns its lines.
    pub fn summarise(&self) -> Result<String, CampaignError> {
        crate::summary::write(&self.dir, &self.identity, &self.finished()?)
    }

    /// Every finished run, by index; a file that is not one of this
    /// folder's runs is refused.
    pub fn finished(&self) -> Result<BTreeMap<u64, CampaignRun>, CampaignError> {
        read_runs(&self.dir, &self.identity)
    }
}

fn read_runs(dir: &Path, identity: &Identity) -> Result<BTreeMap<u64, CampaignRun>, CampaignError> {
    let mut runs = BTreeMap::new();
    for entry in fs::read_dir(dir.join(RUNS)).map_err(at(dir))? {
        let path = entry.map_err(at(dir))?.path();
        // A file being written by another process (write_atomic's).
        if path.extension().is_some_and(|e| e == "partial") {
            continue;
        }
        let run = read_run(&path)?;
        let expected = CampaignFolder::run_path(dir, run.index);
        if expected != path
            || run.index >= identity.runs
            || !identity.shard.is_none_or(|s| s.holds(run.index))
        {
            return Err(CampaignError::Input(format!(
                "{} is no run of this folder's campaign",
                path.display()
            )));
        }
        runs.insert(run.index, run);
    }
    Ok(runs)
}

/// Reads shard folders of one campaign into `out` as one whole campaign:
/// refused where they come from different campaign or scenario files, or
/// where a run is missing or held twice.
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<CampaignFolder, CampaignError> {
    let mut identity: Option<Identity> = None;
    let mut runs: BTreeMap<u64, (CampaignRun, PathBuf)> = BTreeMap::new();
    for dir in inputs {
        let found: Identity = read_json(&dir.join(IDENTITY))?;
        if let Some(first) = &identity
            && !first.same_campaign(&found)
        {
            return Err(CampaignError::Input(format!(
                "{} holds another campaign (campaign sha256 {}, scenario sha256 {}) than {} \
                     (campaign sha256 {}, scenario sha256 {})",
                dir.display(),
                found.campaign_sha256,
                found.scenario_sha256,
                inputs
                    .first()
                    .map_or(String::new(), |d| d.display().to_string()),
                first.campaign_sha256,
                first.scenario_sha256
            )));
        }
        for (index, run) in read_runs(dir, &found)? {
            if let Some((_, other)) = runs.get(&index) {
                return Err(CampaignError::Input(format!(
                    "run {index} is in both {} and {}: shards must be disjoint",
                    other.display(),
                    dir.display()
                )));
            }
            runs.insert(index, (run, dir.clone()));
        }
        identity.get_or_insert(found);
    }
    let Some(mut identity) = identity else {
        return Err(CampaignError::Input("merge: no folders given".to_owned()));
    };
    identity.shard = None;
    identity.only = None;
    let missing: Vec<u64> = identity
        .indices()
        .filter(|i| !runs.contains_key(i))
        .collect();
    if let Some(first) = missing.first() {
        let shown: Vec<String> = missing.iter().take(10).map(u64::to_string).collect();
        return Err(CampaignError::Input(format!(
            "{} of {} runs are missing (from run {first}: {}{}): merge every shard, each finished",
            missing.len(),
            identity.runs,
            shown.join(", "),
            if missing.len() > 10 { ", ..." } else { "" }
        )));
    }
    let folder = CampaignFolder::open(out, identity, false)?;
    for (run, _) in runs.values() {
        folder.record(run)?;
    }
    Ok(folder)
}
