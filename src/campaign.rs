//! `dfacs campaign run | merge`: a Monte Carlo campaign over dispersions,
//! on every core of this machine, as one shard of many, or merged from
//! shards; with the progress bar, the interrupt handler and the summary.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::Ordering;
use std::time::Instant;

use dfacs_campaign::{Campaign, CampaignFolder, Identity, Shard, merge};
use dfacs_campaign::{Progress as Done, fly_pending, threads};
use dfacs_core::Kind;

use crate::failure::Failure;
use crate::progress::Progress;

#[derive(clap::Subcommand, Debug, Clone)]
pub enum CampaignCommand {
    /// Fly a campaign's runs (all, a shard's or some by index) into a
    /// campaign folder: runs/NNNNNN.json per run as it ends, then
    /// summary.csv, campaign.json and the figures.
    Run(RunArgs),
    /// Combine shard folders of one campaign into one folder, checking
    /// that they come from the same campaign and scenario files and that
    /// no run is missing or held twice; then summarise it.
    Merge(MergeArgs),
}

#[derive(clap::Args, Debug, Clone)]
pub struct RunArgs {
    /// The campaign file (TOML).
    pub campaign: PathBuf,
    /// The campaign folder [default: runs/NAME, NAME from the file].
    #[arg(long, short)]
    pub output: Option<PathBuf>,
    /// Finish a campaign folder this campaign started: its finished runs
    /// are kept, the others flown.
    #[arg(long)]
    pub resume: bool,
    /// Fly only the K-th of N disjoint slices (K 0-based, as Slurm's
    /// SLURM_ARRAY_TASK_ID with --array=0-(N-1)): runs i with i % N == K.
    #[arg(long, value_name = "K/N", value_parser = Shard::parse)]
    pub shard: Option<Shard>,
    /// Fly only these runs (repeatable): a run redone alone from its index
    /// reproduces its metrics exactly.
    #[arg(long, value_name = "I")]
    pub index: Vec<u64>,
    /// Runs flown at once [default: one per core].
    #[arg(long, short, default_value_t = 0)]
    pub jobs: usize,
    /// No progress bar and no summary (warnings and errors still go to stderr).
    #[arg(long, short)]
    pub quiet: bool,
}

#[derive(clap::Args, Debug, Clone)]
pub struct MergeArgs {
    /// The shard folders.
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
    /// The merged campaign folder (new or empty).
    #[arg(long, short)]
    pub output: PathBuf,
    #[arg(long, short)]
    pub quiet: bool,
}

pub fn run(command: &CampaignCommand) -> Result<(), Failure> {
    match command {
        CampaignCommand::Run(args) => fly(args),
        CampaignCommand::Merge(args) => {
            let folder = merge(&args.shards, &args.output).map_err(|e| Failure::of(&e))?;
            // A merge has no campaign file: its figures draw the band only.
            finish(&folder, args.quiet, None)
        }
    }
}

fn fly(args: &RunArgs) -> Result<(), Failure> {
    let stop = crate::signals::install()?;
    let jobs = threads(args.jobs).map_err(|e| Failure::of(&e))?;
    let campaign = Campaign::load(&args.campaign).map_err(|e| Failure::of(&e))?;
    if let Some(i) = args.index.iter().find(|i| **i >= campaign.runs) {
        return Err(Failure::input(format!(
            "--index {i}: the campaign has runs 0 to {}",
            campaign.runs - 1
        )));
    }
    let only = (!args.index.is_empty()).then(|| {
        let mut only = args.index.clone();
        only.sort_unstable();
        only.dedup();
        only
    });
    if let Some(shard) = args.shard
        && let Some(i) = args.index.iter().find(|i| !shard.holds(**i))
    {
        return Err(Failure::input(format!(
            "--index {i} is not in --shard {}/{} (its runs i have i % {} == {}): give the \
             indices of the shard, or no --shard",
            shard.index, shard.count, shard.count, shard.index
        )));
    }
    let identity = Identity::of(&campaign, args.shard, only);
    let dir = args
        .output
        .clone()
        .unwrap_or_else(|| Path::new("runs").join(crate::simulate::folder_name(&campaign.name)));
    // The memory check counts the runs that can fly at once.
    let selected = identity.indices().count();
    campaign
        .check_jobs(jobs.min(selected))
        .map_err(|e| Failure::of(&e))?;
    let folder = CampaignFolder::open(&dir, identity, args.resume).map_err(|e| Failure::of(&e))?;
    let bar = Mutex::new(Progress::new(&campaign.name, args.quiet));
    let started = Instant::now();
    let report = |p: Done| {
        if let Ok(bar) = bar.lock() {
            #[allow(clippy::cast_precision_loss)]
            let fraction = p.done as f64 / p.pending.max(1) as f64;
            bar.set(
                &format!("run {} of {} ({} failed),", p.done, p.pending, p.failed),
                fraction,
            );
        }
    };
    let done = fly_pending(&campaign, &folder, jobs, stop, &report);
    if let Ok(bar) = bar.lock() {
        bar.finish();
    }
    let done = done.map_err(|e| Failure::of(&e))?;
    let wall = started.elapsed().as_secs_f64();
    if stop.load(Ordering::Relaxed) || !folder.pending().is_empty() {
        return Err(Failure::new(
            Kind::Interrupted,
            format!(
                // Not in backquotes, which the reporter cuts as echoes of
                // the input: the whole command, to be copied.
                "the campaign was interrupted after {} of {} runs; {} holds them, and this \
                 flies the rest: dfacs campaign run {} -o {} --resume{}",
                done.done,
                done.pending,
                dir.display(),
                args.campaign.display(),
                dir.display(),
                folder.identity.selection()
            ),
        ));
    }
    let flown_at_once = jobs.min(usize::try_from(done.pending).unwrap_or(usize::MAX));
    finish(
        &folder,
        args.quiet,
        Some((done, wall, flown_at_once.max(1))),
    )
}

/// Summarises a folder whose runs are all in, and reports.
fn finish(
    folder: &CampaignFolder,
    quiet: bool,
    work: Option<(Done, f64, usize)>,
) -> Result<(), Failure> {
    let brief = folder.summarise().map_err(|e| Failure::of(&e))?;
    let runs = folder.identity.indices().count();
    if quiet {
        return Ok(());
    }
    let mut out = format!(
        "dfacs campaign: {} ({} runs in {})\n{brief}",
        folder.identity.name,
        runs,
        folder.dir().display()
    );
    if let Some((done, wall, jobs)) = work {
        #[allow(clippy::cast_precision_loss)]
        let per_hour = done.done as f64 / (wall / 3600.0) / jobs as f64;
        out += &format!(
            "  flew {} runs in {wall:.1} s on {jobs} threads: {per_hour:.0} runs per hour per thread\n",
            done.done
        );
    }
    crate::stdout::print(&out)
}
