//! What a campaign folder holds, `identity.json`: which campaign (its
//! files' hashes, its runs, its dispersions and requirement, the program
//! and model), and which of its runs (all, a shard's, or some by index).

use dfacs_files::model_hash;
use dfacs_scenario::RequirementSpec;
use serde::{Deserialize, Serialize};

use crate::spec::Campaign;

/// The K-th of N disjoint slices of the runs (K 0-based): runs `i` with
/// `i % N == K`, so that every slice is spread over the whole campaign.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// K, 0-based.
    pub index: u64,
    /// N.
    pub count: u64,
}

impl Shard {
    /// Reads `K/N`, K 0-based.
    pub fn parse(text: &str) -> Result<Self, String> {
        let bad = || format!("--shard takes K/N with 0 <= K < N (K 0-based), got `{text}`");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }

    /// Whether run `run` is in this slice.
    pub fn holds(&self, run: u64) -> bool {
        run % self.count == self.index
    }
}

/// A dispersion as the summary names it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DispersionColumns {
    /// What it disperses (`params.m_S`).
    pub target: String,
    /// Its unit.
    pub unit: String,
    /// The summary column of each entry.
    pub entries: Vec<String>,
}

/// What a folder holds: which campaign, and which of its runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Identity {
    /// The campaign's name.
    pub name: String,
    /// SHA-256 of the campaign file's bytes, hex.
    pub campaign_sha256: String,
    /// SHA-256 of the base scenario (with the controller file it names), hex.
    pub scenario_sha256: String,
    /// Runs of the whole campaign.
    pub runs: u64,
    /// The runs this folder holds: all (null) or a shard's.
    pub shard: Option<Shard>,
    /// Only these runs (`--index`), where given.
    pub only: Option<Vec<u64>>,
    /// Each dispersion's target, unit and entries (the summary's columns).
    pub dispersions: Vec<DispersionColumns>,
    /// The requirement as the base scenario gives it (the figures' curve).
    pub requirement: RequirementSpec,
    /// The program and the generated model the runs came from.
    pub program_version: String,
    /// The generated model's derivation hash.
    pub model_derive_sha256: String,
}

impl Identity {
    /// The identity of `campaign`'s folder holding `shard`'s runs (or all), only `only` where given.
    pub fn of(campaign: &Campaign, shard: Option<Shard>, only: Option<Vec<u64>>) -> Self {
        Self {
            name: campaign.name.clone(),
            campaign_sha256: campaign.campaign_sha256.clone(),
            scenario_sha256: campaign.scenario_sha256.clone(),
            runs: campaign.runs,
            shard,
            only,
            dispersions: campaign
                .dispersions
                .iter()
                .map(|d| DispersionColumns {
                    target: d.target.clone(),
                    unit: d.unit.clone(),
                    entries: d.entries.clone(),
                })
                .collect(),
            requirement: campaign.requirement.clone(),
            program_version: env!("CARGO_PKG_VERSION").to_owned(),
            model_derive_sha256: model_hash().derive_sha256.to_owned(),
        }
    }

    /// The run indices this folder is to hold.
    pub fn indices(&self) -> impl Iterator<Item = u64> + '_ {
        (0..self.runs).filter(|i| {
            self.shard.is_none_or(|s| s.holds(*i))
                && self.only.as_ref().is_none_or(|only| only.contains(i))
        })
    }

    /// Which runs this folder holds as the options that select them
    /// (` --shard K/N --index I ...`; empty for all), for the command that
    /// resumes it and the messages that compare folders.
    pub fn selection(&self) -> String {
        let mut out = self.shard.map_or(String::new(), |s| {
            format!(" --shard {}/{}", s.index, s.count)
        });
        for i in self.only.iter().flatten() {
            out += &format!(" --index {i}");
        }
        out
    }

    /// That `other` is of the same campaign, program and model.
    pub(crate) fn same_campaign(&self, other: &Identity) -> bool {
        let key = |i: &Identity| {
            (
                i.campaign_sha256.clone(),
                i.scenario_sha256.clone(),
                i.runs,
                i.program_version.clone(),
                i.model_derive_sha256.clone(),
            )
        };
        key(self) == key(other)
    }
}
