//! The campaign file (TOML): a base scenario, the number of runs, the
//! campaign seed and the dispersions, each checked before any run against
//! what it disperses (its unit, its size and the parameter's
//! admissibility rule).

use std::path::{Path, PathBuf};

use dfacs_core::blocks::{self, Block, Kind};
use dfacs_core::error::Num;
use dfacs_core::params::{DECLARED, Overrides, Params, Rule};
use dfacs_run::{Format, Prepared, Resolution, Source};
use dfacs_scenario::{MAX_SCENARIO_BYTES, ParamsJson, RequirementSpec, read_text, read_toml};
use serde::Deserialize;
use serde_json::Value;
use sha2::{Digest, Sha256};

use crate::controller::ControllerSnapshot;
use crate::distribution::{Distribution, NORMAL_REACH};
use crate::error::CampaignError;
use crate::per_entry::{PerEntry, per_entry};
use crate::target::{Path as TargetPath, Segment};

/// Most runs a campaign may ask for.
pub const MAX_RUNS: u64 = 1_000_000;

/// Most dispersions a campaign may hold.
pub const MAX_DISPERSIONS: usize = 256;

/// Most entries a `list` dispersion may hold.
pub const MAX_LIST: usize = 100_000;

/// The campaign file as read.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CampaignFile {
    name: String,
    /// The base scenario, found from the campaign file's folder.
    scenario: PathBuf,
    runs: u64,
    seed: u64,
    /// Replaces the scenario's span [s] (a shorter flight per run).
    span: Option<f64>,
    /// What the LQG is designed on: `nominal` (the base scenario's
    /// parameters, the default) or `dispersed` (each run's truth).
    #[serde(default)]
    design: DesignModel,
    #[serde(default, rename = "dispersion")]
    dispersions: Vec<DispersionFile>,
    /// The most the runs flown at once may hold [bytes] (default 8e9).
    memory_bytes: Option<f64>,
}

/// What a run's LQG is designed on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DesignModel {
    /// The base scenario's parameters: the controller a mission flies,
    /// designed once on the nominal model, against each dispersed truth.
    #[default]
    Nominal,
    /// Each run's dispersed parameters (perfect knowledge).
    Dispersed,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct DispersionFile {
    target: String,
    distribution: String,
    unit: Option<String>,
    mean: Option<PerEntry>,
    sigma: Option<PerEntry>,
    median: Option<PerEntry>,
    sigma_log: Option<f64>,
    low: Option<PerEntry>,
    high: Option<PerEntry>,
    truncate: Option<[f64; 2]>,
    values: Option<Vec<PerEntry>>,
}

/// One dispersion, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Dispersion {
    /// As written: `params.m_M`, `params.assemblies[1].k_p`,
    /// `initial.r_M1`, `noise.seed`, `sensor[2].seed`.
    pub target: String,
    pub path: TargetPath,
    /// The unit of its entries (empty for a seed).
    pub unit: String,
    /// Its entries' names, for the summary's columns (`params.b_S[0]`,
    /// `params.J_S[0][1]`).
    pub entries: Vec<String>,
    pub distribution: Distribution,
    /// What its values must satisfy: an inertia's draws are symmetric and
    /// redrawn until positive definite.
    pub rule: Rule,
}

/// A campaign ready to run: its base scenario as a JSON document, which
/// each run's dispersed values are written into.
#[derive(Clone, Debug)]
pub struct Campaign {
    /// The campaign's name.
    pub name: String,
    /// The campaign file.
    pub origin: String,
    /// Runs of the whole campaign.
    pub runs: u64,
    /// The seed every run's draws follow from, with its index.
    pub seed: u64,
    /// The model the LQG is designed on.
    pub design: DesignModel,
    /// What each run disperses.
    pub dispersions: Vec<Dispersion>,
    /// SHA-256 of the campaign file's bytes and of the scenario's (with
    /// the controller file it names), hex: what identifies its folders.
    pub campaign_sha256: String,
    /// SHA-256 of the base scenario's bytes (with its controller file), hex.
    pub scenario_sha256: String,
    /// The base scenario's path.
    pub scenario_origin: String,
    /// The folder the base scenario's own paths are found from.
    pub scenario_folder: PathBuf,
    /// The base scenario as a JSON document: its span replaced, and with
    /// `design = "nominal"` the base values of the dispersed parameters in
    /// `[design] params`.
    pub base: Value,
    /// The base's parameters, complete, as `[params]` writes them.
    pub base_params: Value,
    /// The most the runs flown at once may hold [bytes].
    pub memory_bytes: f64,
    /// The base's requirement, as its scenario gives it.
    pub requirement: RequirementSpec,
    /// The controller file the scenario names, read once: what every run flies.
    pub(crate) controller: Option<ControllerSnapshot>,
}

/// The default bound on the memory of the runs flown at once [bytes].
pub const DEFAULT_MEMORY_BYTES: f64 = 8e9;

fn hex(digest: &[u8]) -> String {
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 of the scenario's bytes and of the controller file it names
/// (as read once, [`ControllerSnapshot`]), so that a folder's identity
/// changes with either.
fn scenario_sha256(text: &str, controller: Option<&ControllerSnapshot>) -> String {
    let mut digest = Sha256::new();
    digest.update(text.as_bytes());
    if let Some(controller) = controller {
        digest.update(b"\0controller file\0");
        digest.update(&controller.bytes);
    }
    hex(&digest.finalize())
}

impl Campaign {
    /// Run 0 resolved: its scenario, or why it is refused.
    fn run_zero(&self) -> Result<Resolution, CampaignError> {
        let bad = |m: String| CampaignError::Input(format!("{}: dispersion: {m}", self.origin));
        let (_, doc) = self.scenario(0).map_err(bad)?;
        let text = doc.to_string();
        self.resolution(&text, &self.scenario_origin)
            .map_err(|e| bad(format!("run 0's scenario is refused: {e}")))
    }

    /// What one run holds in memory while it flies, from run 0 with its
    /// loop built (its LQG designed) [bytes].
    fn run_bytes(&self) -> Result<f64, CampaignError> {
        let ready = Prepared::from_resolution(self.run_zero()?)
            .map_err(|e| CampaignError::Input(format!("{}: scenario: {e}", self.origin)))?;
        Ok(ready.memory_bytes())
    }

    /// That `jobs` runs flown at once stay within `memory_bytes`; run 0's
    /// loop is built for it, so a design that fails is refused here too.
    pub fn check_jobs(&self, jobs: usize) -> Result<(), CampaignError> {
        let run_bytes = self.run_bytes()?;
        #[allow(clippy::cast_precision_loss)]
        let need = run_bytes * jobs as f64;
        if need > self.memory_bytes {
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
            let fit = (self.memory_bytes / run_bytes).floor() as usize;
            let advice = match fit {
                0 => "raise memory_bytes".to_owned(),
                fit => format!("fly at most {fit} at once (--jobs) or raise memory_bytes"),
            };
            return Err(CampaignError::Input(format!(
                "{}: {jobs} runs at once hold about {need:.2e} bytes ({:.2e} each), more than \
                 memory_bytes = {:e}; {advice}",
                self.origin, run_bytes, self.memory_bytes
            )));
        }
        Ok(())
    }

    /// Reads and checks the campaign file at `path` and its scenario.
    pub fn load(path: &Path) -> Result<Self, CampaignError> {
        let origin = path.display().to_string();
        let text = read_file(path)?;
        let file: CampaignFile =
            read_toml(&text, &origin).map_err(|e| CampaignError::Input(e.to_string()))?;
        let bad = |field: &str, m: String| CampaignError::Input(format!("{origin}: {field}: {m}"));
        if file.runs == 0 || file.runs > MAX_RUNS {
            return Err(bad(
                "runs",
                format!("must be 1 to {MAX_RUNS}, got {}", file.runs),
            ));
        }
        if file
            .memory_bytes
            .is_some_and(|m| !(m.is_finite() && m > 0.0))
        {
            return Err(bad(
                "memory_bytes",
                "must be a positive number of bytes".to_owned(),
            ));
        }
        // A span JSON cannot hold would reach the scenario as `null`.
        if let Some(span) = file.span
            && !(span > 0.0 && span.is_finite())
        {
            return Err(bad(
                "span",
                format!("must be positive and finite, got {}", Num(span)),
            ));
        }
        if file.dispersions.len() > MAX_DISPERSIONS {
            return Err(bad(
                "dispersion",
                format!(
                    "{} tables, more than the {MAX_DISPERSIONS} a campaign may hold",
                    file.dispersions.len()
                ),
            ));
        }
        let folder = path.parent().unwrap_or(Path::new(""));
        let scenario_path = folder.join(&file.scenario);
        let scenario_origin = scenario_path.display().to_string();
        let scenario_text = read_file(&scenario_path)?;
        let scenario_folder = scenario_path
            .parent()
            .unwrap_or(Path::new(""))
            .to_path_buf();
        // The scenario as written, checked with its lines and fields named.
        let written = Resolution::of(&Source::Text {
            text: &scenario_text,
            format: Format::Toml,
            origin: &scenario_origin,
            folder: &scenario_folder,
        })
        .map_err(|e| CampaignError::Input(e.to_string()))?;
        let mut base: Value = toml::from_str::<toml::Table>(&scenario_text)
            .map_err(|e| CampaignError::Input(format!("{scenario_origin}: {e}")))
            .and_then(|t| {
                serde_json::to_value(t).map_err(|e| CampaignError::Input(e.to_string()))
            })?;
        if let (Some(span), Some(doc)) = (file.span, base.as_object_mut()) {
            doc.insert("span".to_owned(), Value::from(span));
        }
        // The base as a run sees it: checked whole before any run. The
        // scenario as written passed, so what fails here is the campaign's
        // span.
        let base_text = base.to_string();
        let resolved = Resolution::of(&Source::Text {
            text: &base_text,
            format: Format::Json,
            origin: &scenario_origin,
            folder: &scenario_folder,
        })
        .map_err(|e| match file.span {
            Some(span) => bad(
                "span",
                format!(
                    "{} replaces the scenario's span, which refuses it: {e}",
                    Num(span)
                ),
            ),
            None => CampaignError::Input(e.to_string()),
        })?
        .resolved;
        let (Some(_), Some(requirement)) =
            (&written.scenario.controller, resolved.requirement.clone())
        else {
            return Err(bad(
                "scenario",
                format!(
                    "{scenario_origin} has no [controller] and [requirement]: a campaign judges \
                     closed-loop runs"
                ),
            ));
        };
        let base_params = serde_json::to_value(ParamsJson(&resolved.params))
            .map_err(|e| CampaignError::Input(e.to_string()))?;
        let mut dispersions: Vec<Dispersion> = Vec::with_capacity(file.dispersions.len());
        for (k, d) in file.dispersions.iter().enumerate() {
            let field = format!("dispersion[{k}] ({})", d.target);
            let checked = Dispersion::check(d, &base, &base_params, &resolved.params)
                .map_err(|m| bad(&field, m))?;
            // Two spellings of one value (`initial.dth_s`, `initial.dtheta_s`)
            // would be two columns of the summary and one value flown.
            let sets = checked.sets();
            if let Some((j, other)) = dispersions
                .iter()
                .enumerate()
                .find(|(_, o)| o.sets() == sets)
            {
                return Err(bad(
                    &field,
                    format!(
                        "disperses what dispersion[{j}] ({}) does: one dispersion per target",
                        other.target
                    ),
                ));
            }
            dispersions.push(checked);
        }
        if file.design == DesignModel::Nominal {
            design_on_nominal(&mut base, &base_params, &dispersions)?;
        }
        let controller = ControllerSnapshot::read(&written.scenario, &scenario_folder)?;
        let campaign = Self {
            name: file.name,
            origin: origin.clone(),
            runs: file.runs,
            seed: file.seed,
            design: file.design,
            dispersions,
            campaign_sha256: hex(&Sha256::digest(text.as_bytes())),
            scenario_sha256: scenario_sha256(&scenario_text, controller.as_ref()),
            scenario_origin,
            scenario_folder,
            base,
            base_params,
            memory_bytes: file.memory_bytes.unwrap_or(DEFAULT_MEMORY_BYTES),
            requirement,
            controller,
        };
        // A target the scenario cannot take (a seed of a table it lacks)
        // is refused before any run.
        campaign.run_zero()?;
        Ok(campaign)
    }
}

/// Writes into `base`'s `[design] params` the base value of each
/// dispersed parameter the scenario's `[design]` does not give itself, so
/// that every run's LQG is designed on the nominal model.
fn design_on_nominal(
    base: &mut Value,
    base_params: &Value,
    dispersions: &[Dispersion],
) -> Result<(), CampaignError> {
    for d in dispersions
        .iter()
        .filter(|d| d.path.root() == Some("params"))
    {
        let mut design = d.path.clone();
        design.0.insert(0, Segment::Key("design".to_owned()));
        if design.get_from(base, 0).is_none() {
            let nominal = d
                .path
                .get_from(base_params, 1)
                .cloned()
                .unwrap_or(Value::Null);
            design
                .set(base, nominal, true)
                .map_err(|m| CampaignError::Input(format!("{}: {m}", d.target)))?;
        }
    }
    Ok(())
}

fn read_file(path: &Path) -> Result<String, CampaignError> {
    let origin = path.display().to_string();
    let file = std::fs::File::open(path)
        .map_err(|e| CampaignError::Input(format!("cannot read {origin}: {e}")))?;
    read_text(file, MAX_SCENARIO_BYTES, &origin).map_err(|e| CampaignError::Input(e.to_string()))
}

/// What a target disperses.
enum Target {
    Param(&'static Block, Rule),
    Initial { len: usize, unit: &'static str },
    Seed,
}

/// The parameter block a `params.` path names.
fn param_block(path: &TargetPath) -> Option<&'static Block> {
    match path.0.as_slice() {
        [_, Segment::Key(name)] => blocks::P
            .iter()
            .find(|b| b.member.is_none() && b.name == name),
        [_, Segment::Index(group, instance), Segment::Key(key)] => blocks::P.iter().find(|b| {
            b.member
                .is_some_and(|m| m.group == group && m.key == key && m.instance == instance + 1)
        }),
        _ => None,
    }
}

/// What `[initial]` entry a name sets: a block of x added to, or a
/// quaternion's rotation vector (`dth_s`, `dtheta_s`) [rad]; with the
/// block's name, one for both spellings.
fn initial_entry(name: &str) -> Option<(usize, &'static str, &'static str)> {
    blocks::X.iter().find_map(|b| match (b.kind, b.angles) {
        (Kind::Quaternion, Some(angles)) => {
            let long = angles.replacen("dth_", "dtheta_", 1);
            (name == angles || name == long).then_some((3, "rad", b.name))
        }
        _ => (name == b.name).then_some((b.len, b.unit, b.name)),
    })
}

fn classify(path: &TargetPath) -> Result<Target, String> {
    match path.root() {
        Some("params") => {
            let block = param_block(path).ok_or_else(|| {
                "names no parameter block (a plain block `params.m_S`, or a group member \
                 `params.assemblies[0].k_p`, 0-based)"
                    .to_owned()
            })?;
            if block.kind == Kind::Quaternion {
                return Err(format!(
                    "`{}` is a quaternion: scalar, vector and matrix parameters are dispersed",
                    block.name
                ));
            }
            let rule = blocks::P
                .iter()
                .position(|b| std::ptr::eq(b, block))
                .and_then(|i| DECLARED.iter().find(|d| d.block == i))
                .map_or(Rule::Finite, |d| d.rule);
            Ok(Target::Param(block, rule))
        }
        Some("initial") => match path.0.as_slice() {
            [_, Segment::Key(name)] => {
                let (len, unit, _) = initial_entry(name).ok_or_else(|| {
                    format!("`{name}` is no [initial] entry (a block of x or a rotation vector)")
                })?;
                Ok(Target::Initial { len, unit })
            }
            _ => Err("an [initial] target is `initial.NAME`".to_owned()),
        },
        _ if path.0.last() == Some(&Segment::Key("seed".to_owned())) => Ok(Target::Seed),
        _ => Err(
            "a dispersion targets `params.*`, `initial.*` or a `seed` (`noise.seed`, \
             `sensor[2].seed`)"
                .to_owned(),
        ),
    }
}

/// The base value at `path` (a parameter's resolved value, an initial
/// offset's or zero), per entry.
fn base_value(path: &TargetPath, base: &Value, base_params: &Value, len: usize) -> Vec<f64> {
    let found = match path.root() {
        Some("params") => path.get_from(base_params, 1),
        _ => path.get_from(base, 0),
    };
    match found {
        Some(Value::Number(n)) => vec![n.as_f64().unwrap_or(f64::NAN)],
        // A vector's entries, or a matrix's rows in turn.
        Some(Value::Array(a)) => a
            .iter()
            .flat_map(|v| match v {
                Value::Array(row) => row.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect(),
                x => vec![x.as_f64().unwrap_or(f64::NAN)],
            })
            .collect(),
        _ => vec![0.0; len],
    }
}

impl Dispersion {
    fn check(
        d: &DispersionFile,
        base: &Value,
        base_params: &Value,
        params: &Params<f64>,
    ) -> Result<Self, String> {
        let path = TargetPath::parse(&d.target)?;
        let target = classify(&path)?;
        stray_key(d)?;
        let (len, unit, rule) = match &target {
            Target::Param(b, rule) => (b.len, b.unit, *rule),
            Target::Initial { len, unit } => (*len, *unit, Rule::Finite),
            Target::Seed => (1, "", Rule::Finite),
        };
        match (&target, &d.unit) {
            (Target::Seed, Some(_)) => return Err("a seed has no unit".to_owned()),
            (Target::Seed, None) => {}
            (_, None) => return Err(format!("give its `unit` (\"{unit}\")")),
            (_, Some(u)) if u != unit => {
                return Err(format!("the unit is \"{unit}\", not \"{u}\""));
            }
            _ => {}
        }
        if rule == Rule::Inertia && !matches!(d.distribution.as_str(), "normal" | "list") {
            return Err(INERTIA_DRAWS.to_owned());
        }
        let centre = base_value(&path, base, base_params, len);
        if centre.len() != len {
            return Err(format!(
                "the base value has {} entries, not {len}",
                centre.len()
            ));
        }
        let given = |v: &Option<PerEntry>, what: &str| {
            v.as_ref().map(|v| per_entry(v, len, what)).transpose()
        };
        let need = |v: Option<Vec<f64>>, what: &str| {
            v.ok_or_else(|| format!("a {} dispersion needs `{what}`", d.distribution))
        };
        let distribution = match (d.distribution.as_str(), &target) {
            ("seed", Target::Seed) => Distribution::Seed,
            ("seed", _) => return Err("`seed` disperses a `seed` target only".to_owned()),
            (_, Target::Seed) => {
                return Err("a seed target takes distribution = \"seed\"".to_owned());
            }
            ("normal", _) => {
                let sigma = need(given(&d.sigma, "sigma")?, "sigma")?;
                if sigma.iter().any(|s| *s < 0.0) {
                    return Err("`sigma` must be at least zero".to_owned());
                }
                let mean = given(&d.mean, "mean")?.unwrap_or(centre);
                if let Some([low, high]) = d.truncate
                    && (low.partial_cmp(&high) != Some(std::cmp::Ordering::Less)
                        || !mean.iter().all(|m| (low..=high).contains(m)))
                {
                    return Err(format!(
                        "`truncate` = [{}, {}] must be increasing and hold the mean",
                        Num(low),
                        Num(high)
                    ));
                }
                Distribution::Normal {
                    mean,
                    sigma,
                    truncate: d.truncate,
                }
            }
            ("lognormal", _) => {
                let median = given(&d.median, "median")?.unwrap_or(centre);
                let sigma_log = d
                    .sigma_log
                    .filter(|s| s.is_finite() && *s >= 0.0)
                    .ok_or("a lognormal dispersion needs `sigma_log` >= 0 (of ln)")?;
                if median.contains(&0.0) {
                    return Err("a lognormal's median must not be zero".to_owned());
                }
                Distribution::LogNormal { median, sigma_log }
            }
            ("uniform", _) => {
                let low = need(given(&d.low, "low")?, "low")?;
                let high = need(given(&d.high, "high")?, "high")?;
                if low.iter().zip(&high).any(|(l, h)| l >= h) {
                    return Err("`low` must be below `high`".to_owned());
                }
                Distribution::Uniform { low, high }
            }
            ("list", _) => {
                let values = d
                    .values
                    .as_ref()
                    .ok_or("a list dispersion needs `values`")?;
                if values.is_empty() || values.len() > MAX_LIST {
                    return Err(format!("`values` must hold 1 to {MAX_LIST} values"));
                }
                let values = values
                    .iter()
                    .map(|v| per_entry(v, len, "values"))
                    .collect::<Result<Vec<_>, _>>()?;
                if let Target::Param(block, _) = &target {
                    // Each entry as a run takes it, by the model's own rules
                    // (an inertia symmetric and positive definite).
                    for (k, v) in values.iter().enumerate() {
                        Overrides(vec![(*block, v.clone())])
                            .apply(params)
                            .map_err(|e| format!("values[{k}]: {e}"))?;
                    }
                }
                Distribution::List { values }
            }
            (other, _) => {
                let names: Vec<&str> = KEYS.iter().map(|(name, _)| *name).collect();
                return Err(format!(
                    "unknown distribution \"{other}\" ({})",
                    names.join(", ")
                ));
            }
        };
        admissible(&distribution, rule)?;
        let entries: Vec<String> = match len {
            1 => vec![d.target.clone()],
            9 => (0..9)
                .map(|i| format!("{}[{}][{}]", d.target, i / 3, i % 3))
                .collect(),
            _ => (0..len).map(|i| format!("{}[{i}]", d.target)).collect(),
        };
        within_reach(&distribution, &entries)?;
        Ok(Self {
            target: d.target.clone(),
            path,
            unit: unit.to_owned(),
            entries,
            distribution,
            rule,
        })
    }

    /// What the dispersion sets, one name for every spelling of it
    /// (`initial.dth_s` and `initial.dtheta_s` set one block).
    fn sets(&self) -> String {
        match self.path.0.as_slice() {
            [Segment::Key(root), Segment::Key(name)] if root == "initial" => initial_entry(name)
                .map_or_else(|| self.target.clone(), |(_, _, b)| format!("initial.{b}")),
            _ => self.target.clone(),
        }
    }
}

/// The keys each distribution takes beside `target`, `unit` and
/// `distribution`.
const KEYS: [(&str, &[&str]); 5] = [
    ("normal", &["sigma", "mean", "truncate"]),
    ("lognormal", &["sigma_log", "median"]),
    ("uniform", &["low", "high"]),
    ("list", &["values"]),
    ("seed", &[]),
];

/// That `d` gives no key of another distribution (`sigma` on a
/// lognormal), which would be silently ignored.
fn stray_key(d: &DispersionFile) -> Result<(), String> {
    let Some((_, takes)) = KEYS.iter().find(|(name, _)| *name == d.distribution) else {
        return Ok(());
    };
    let given = [
        ("mean", d.mean.is_some()),
        ("sigma", d.sigma.is_some()),
        ("median", d.median.is_some()),
        ("sigma_log", d.sigma_log.is_some()),
        ("low", d.low.is_some()),
        ("high", d.high.is_some()),
        ("truncate", d.truncate.is_some()),
        ("values", d.values.is_some()),
    ];
    match given.iter().find(|(key, set)| *set && !takes.contains(key)) {
        Some((key, _)) => {
            let takes: Vec<String> = takes.iter().map(|k| format!("`{k}`")).collect();
            Err(format!(
                "`{key}` is no key of a {} dispersion (it takes {})",
                d.distribution,
                if takes.is_empty() {
                    "none".to_owned()
                } else {
                    takes.join(", ")
                }
            ))
        }
        None => Ok(()),
    }
}

/// That every value the distribution can draw is a finite number (and a
/// lognormal's not zero): a draw that overflows could be neither flown
/// nor written into its run's file.
fn within_reach(distribution: &Distribution, entries: &[String]) -> Result<(), String> {
    let lognormal = matches!(distribution, Distribution::LogNormal { .. });
    let sampled = match distribution {
        Distribution::Normal { .. } | Distribution::LogNormal { .. } => {
            format!(" (within {NORMAL_REACH} sigma, the most the sampler draws)")
        }
        _ => String::new(),
    };
    let reach = distribution.reach();
    for (entry, [low, high]) in entries.iter().zip(&reach) {
        let beyond = if !(low.is_finite() && high.is_finite()) {
            "beyond what a double holds"
        } else if lognormal && (*low == 0.0 || *high == 0.0) {
            "down to zero, which a lognormal must not reach"
        } else {
            continue;
        };
        return Err(format!(
            "{entry}'s draws reach [{}, {}]{sampled}, {beyond}: narrow the distribution",
            Num(*low),
            Num(*high)
        ));
    }
    Ok(())
}

/// How an inertia may be dispersed.
const INERTIA_DRAWS: &str = "an inertia takes a normal (symmetric draws, redrawn until positive \
                             definite; no truncate) or a list";

/// That every value `distribution` can draw keeps the parameter's rule
/// (`positive`, `nonnegative`): a normal must be truncated inside it, a
/// lognormal's median and a uniform's interval must lie in it.
fn admissible(distribution: &Distribution, rule: Rule) -> Result<(), String> {
    let (inside, what): (fn(f64) -> bool, &str) = match (rule, distribution) {
        (Rule::Positive, _) => (|v| v > 0.0, "positive"),
        (Rule::NonNegative, _) => (|v| v >= 0.0, "at least zero"),
        (
            Rule::Inertia,
            Distribution::Normal { truncate: None, .. } | Distribution::List { .. },
        ) => {
            return Ok(());
        }
        (Rule::Inertia, _) => return Err(INERTIA_DRAWS.to_owned()),
        (Rule::Finite, _) => return Ok(()),
    };
    let ok = match distribution {
        Distribution::Normal {
            sigma, truncate, ..
        } => match truncate {
            Some([low, _]) => inside(*low) || (rule == Rule::Positive && *low == 0.0),
            None => sigma.iter().all(|s| *s == 0.0),
        },
        Distribution::LogNormal { median, .. } => median.iter().all(|m| inside(*m)),
        Distribution::Uniform { low, .. } => low.iter().all(|l| inside(*l)),
        Distribution::List { values } => values.iter().flatten().all(|v| inside(*v)),
        Distribution::Seed => true,
    };
    if ok {
        Ok(())
    } else {
        Err(format!(
            "the parameter must be {what} (docs/parameters.md): truncate a normal inside that \
             (`truncate = [low, high]`), or use a lognormal"
        ))
    }
}
