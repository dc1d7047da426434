//! Reads and validates the model's layout, `layout.json` (codegen/IR.md):
//! every input's elements and blocks with their kinds, units, fields,
//! groups and parameter defaults. Everything the layout emitter relies on
//! is checked here, so emission cannot fail on a layout that passed.

use std::collections::BTreeSet;

use serde::Deserialize;

use crate::envelope::{FORMAT_VERSION, check_format, check_provenance, constant, json_error};
use crate::error::{Error, bail};
use crate::ident;

/// The `format` a layout file declares.
pub const FORMAT: &str = "dfacs-layout";

/// Most assemblies a layout may declare (each group's typed view is an
/// array of that many).
pub const MAX_ASSEMBLIES: usize = 64;

/// The kind of a block, which fixes its length and its entries' suffixes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// One entry.
    Scalar,
    /// Three entries (`.1` to `.3`).
    Vector,
    /// A Hamilton quaternion, scalar first (`.0` to `.3`).
    Quaternion,
    /// A 3x3 matrix, row-major (`.11` to `.33`).
    Matrix3,
}

impl Kind {
    /// The suffixes of the entries' names: `""`, `.1`, `.0`, `.11`, ...
    pub fn suffixes(self) -> &'static [&'static str] {
        match self {
            Kind::Scalar => &[""],
            Kind::Vector => &[".1", ".2", ".3"],
            Kind::Quaternion => &[".0", ".1", ".2", ".3"],
            Kind::Matrix3 => &[
                ".11", ".12", ".13", ".21", ".22", ".23", ".31", ".32", ".33",
            ],
        }
    }

    /// Number of entries a block of this kind holds.
    pub fn entries(self) -> usize {
        self.suffixes().len()
    }

    /// The variant's name in the emitted `Kind`.
    pub fn variant(self) -> &'static str {
        match self {
            Kind::Scalar => "Scalar",
            Kind::Vector => "Vector",
            Kind::Quaternion => "Quaternion",
            Kind::Matrix3 => "Matrix3",
        }
    }
}

/// Which values a parameter block admits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Rule {
    /// Every entry finite.
    Finite,
    /// Every entry finite and above zero.
    Positive,
    /// Every entry finite and not below zero.
    NonNegative,
    /// A symmetric positive-definite 3x3 matrix.
    Inertia,
}

impl Rule {
    /// The variant's name in the emitted `Rule`.
    pub fn variant(self) -> &'static str {
        match self {
            Rule::Finite => "Finite",
            Rule::Positive => "Positive",
            Rule::NonNegative => "NonNegative",
            Rule::Inertia => "Inertia",
        }
    }
}

/// A block's place in a group: instance `instance` (1-based) of member `key`.
#[derive(Clone, Debug, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Member {
    /// The group's field in the typed view.
    pub group: String,
    /// The assembly, 1-based.
    pub instance: usize,
    /// The member's key within the group.
    pub key: String,
}

/// A parameter block's default and its source.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    /// Which values the block admits.
    pub rule: Rule,
    /// Where the default comes from (the provenance docs/parameters.md lists).
    pub source: String,
    /// The default entries, exact (read from their bit patterns).
    pub default: Vec<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawParam {
    rule: Rule,
    source: String,
    default_bits: Vec<String>,
    default: Vec<String>,
}

#[derive(Clone, Debug, PartialEq)]
/// A named run of entries of a vector, tiling it in order.
pub struct Block {
    /// The block's name (`r_M1`); its entries are named after it.
    pub name: String,
    /// Index of its first entry in the vector.
    pub start: usize,
    /// Number of entries, fixed by `kind`.
    pub len: usize,
    /// What it holds: scalar, vector, quaternion or 3x3 matrix.
    pub kind: Kind,
    /// Its unit (`m`, `rad/s`).
    pub unit: String,
    /// What it holds, one line.
    pub doc: String,
    /// Its field in the typed view, a lower-case Rust identifier.
    pub field: String,
    /// For a quaternion only: the name of its three small-angle errors in the reduced state (`dth_s`).
    pub angles: Option<String>,
    /// Its place in a group, for a block repeated per assembly.
    pub member: Option<Member>,
    /// Its rule and default, on every block of the parameters.
    pub param: Option<Param>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBlock {
    name: String,
    start: usize,
    len: usize,
    kind: Kind,
    unit: String,
    doc: String,
    field: String,
    #[serde(default)]
    angles: Option<String>,
    #[serde(default)]
    member: Option<Member>,
    #[serde(default)]
    param: Option<RawParam>,
}

/// Member blocks repeated per assembly: a field of the typed view holding
/// an array of `struct_name`.
#[derive(Clone, Debug, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Group {
    /// The group's field in the typed view.
    pub field: String,
    #[serde(rename = "struct")]
    /// The name of the struct each instance is.
    pub struct_name: String,
    /// What an instance holds, one line.
    pub doc: String,
    /// The member keys, in order.
    pub members: Vec<String>,
}

/// One input of the model functions.
#[derive(Clone, Debug, PartialEq)]
pub struct Vector {
    /// The input's name (`x`), a lower-case Rust identifier.
    pub name: String,
    /// The typed view's name; `None` for an input without one (`t`).
    pub struct_name: Option<String>,
    /// What it holds, one line.
    pub doc: String,
    /// Number of entries.
    pub size: usize,
    /// One unique name per entry (`r_M1.1`).
    pub elements: Vec<String>,
    /// Its groups of blocks repeated once per assembly.
    pub groups: Vec<Group>,
    /// Its blocks, tiling it in order.
    pub blocks: Vec<Block>,
}

impl Vector {
    /// Whether its blocks carry defaults (the parameters).
    pub fn has_defaults(&self) -> bool {
        self.blocks.iter().any(|b| b.param.is_some())
    }

    /// The group a member block belongs to.
    pub fn group(&self, member: &Member) -> Option<&Group> {
        self.groups.iter().find(|g| g.field == member.group)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVector {
    name: String,
    #[serde(rename = "struct")]
    struct_name: Option<String>,
    doc: String,
    size: usize,
    elements: Vec<String>,
    groups: Vec<Group>,
    blocks: Vec<RawBlock>,
}

/// A validated layout.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// CasADi that produced the model (`3.8.2`).
    pub casadi_version: String,
    /// SHA-256 (hex) over the derive sources.
    pub derive_sha256: String,
    /// Number of assemblies (OA, housing, TM), 1 to [`MAX_ASSEMBLIES`].
    pub assemblies: usize,
    /// The default parameter set's name (`taiji`).
    pub defaults_name: String,
    /// One entry per input of the functions, in call order.
    pub vectors: Vec<Vector>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLayout {
    format: String,
    format_version: u64,
    casadi_version: String,
    derive_sha256: String,
    assemblies: usize,
    defaults_name: String,
    vectors: Vec<RawVector>,
}

/// Parses and validates a layout file's bytes.
pub fn parse(bytes: &[u8]) -> Result<Layout, Error> {
    check_format(bytes, FORMAT)?;
    let raw: RawLayout = serde_json::from_slice(bytes).map_err(json_error)?;
    debug_assert!(raw.format == FORMAT && raw.format_version == FORMAT_VERSION);
    check_provenance(&raw.derive_sha256, &raw.casadi_version)?;
    if raw.assemblies == 0 || raw.assemblies > MAX_ASSEMBLIES {
        bail!(
            "assemblies is {}, expected 1..={MAX_ASSEMBLIES}",
            raw.assemblies
        );
    }
    ident::check_snake("defaults_name", &raw.defaults_name)?;
    let mut vectors = Vec::with_capacity(raw.vectors.len());
    for vector in raw.vectors {
        let name = vector.name.clone();
        vectors.push(
            check_vector(vector, raw.assemblies)
                .map_err(|e| e.context(format!("vector {name:?}")))?,
        );
    }
    check_across(&vectors)?;
    Ok(Layout {
        casadi_version: raw.casadi_version,
        derive_sha256: raw.derive_sha256,
        assemblies: raw.assemblies,
        defaults_name: raw.defaults_name,
        vectors,
    })
}

fn check_name(what: &str, name: &str) -> Result<(), Error> {
    let ok = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '.';
    if name.is_empty() || !name.chars().all(ok) {
        bail!("{what} name {name:?} is not made of ASCII letters, digits, '_' and '.'");
    }
    Ok(())
}

/// Text that goes into doc comments and string literals: one line, printable.
fn check_text(what: &str, text: &str) -> Result<(), Error> {
    if text.chars().any(char::is_control) {
        bail!("{what} has control characters");
    }
    Ok(())
}

fn check_vector(raw: RawVector, assemblies: usize) -> Result<Vector, Error> {
    ident::check_snake("vector name", &raw.name)?;
    check_text("doc", &raw.doc)?;
    if let Some(name) = &raw.struct_name {
        ident::check_camel("struct", name)?;
    }
    if raw.size == 0 {
        bail!("size is 0");
    }
    if raw.elements.len() != raw.size {
        bail!("{} element names for size {}", raw.elements.len(), raw.size);
    }
    let mut seen = BTreeSet::new();
    for element in &raw.elements {
        check_name("element", element)?;
        if !seen.insert(element.as_str()) {
            bail!("two entries are named {element:?}");
        }
    }
    let mut groups = BTreeSet::new();
    for group in &raw.groups {
        ident::check_snake("group field", &group.field)?;
        ident::check_camel("group struct", &group.struct_name)?;
        check_text("group doc", &group.doc)?;
        if group.members.is_empty() || !groups.insert(group.field.as_str()) {
            bail!("group {:?} is empty or given twice", group.field);
        }
        let distinct: BTreeSet<&String> = group.members.iter().collect();
        if distinct.len() != group.members.len() {
            bail!("group {:?} lists a member twice", group.field);
        }
    }
    let mut blocks = Vec::with_capacity(raw.blocks.len());
    let mut next = 0;
    for raw_block in raw.blocks {
        let name = raw_block.name.clone();
        let block = check_block(raw_block, &raw.elements, next, &raw.groups, assemblies)
            .map_err(|e| e.context(format!("block {name:?}")))?;
        next += block.len;
        blocks.push(block);
    }
    if next != raw.size {
        bail!("blocks cover 0..{next}, not the size {}", raw.size);
    }
    let vector = Vector {
        name: raw.name,
        struct_name: raw.struct_name,
        doc: raw.doc,
        size: raw.size,
        elements: raw.elements,
        groups: raw.groups,
        blocks,
    };
    check_blocks(&vector, assemblies)?;
    Ok(vector)
}

fn check_block(
    raw: RawBlock,
    elements: &[String],
    start: usize,
    groups: &[Group],
    assemblies: usize,
) -> Result<Block, Error> {
    check_name("block", &raw.name)?;
    check_text("unit", &raw.unit)?;
    check_text("doc", &raw.doc)?;
    ident::check_snake("field", &raw.field)?;
    let len = raw.kind.entries();
    if raw.start != start
        || raw.len != len
        || start
            .checked_add(len)
            .is_none_or(|end| end > elements.len())
    {
        bail!(
            "start {} and len {} must be {start} and {len} (a {:?} after the blocks before it, \
             within the size)",
            raw.start,
            raw.len,
            raw.kind
        );
    }
    for (element, suffix) in elements[start..start + len].iter().zip(raw.kind.suffixes()) {
        if *element != format!("{}{suffix}", raw.name) {
            bail!(
                "entry {element:?} should be named {:?}",
                format!("{}{suffix}", raw.name)
            );
        }
    }
    match (&raw.angles, raw.kind) {
        (Some(angles), Kind::Quaternion) => check_name("angles", angles)?,
        (None, Kind::Quaternion) => bail!("a quaternion names its small angles (`angles`)"),
        (Some(_), _) => bail!("only a quaternion names small angles"),
        (None, _) => {}
    }
    if let Some(member) = &raw.member {
        let Some(group) = groups.iter().find(|g| g.field == member.group) else {
            bail!("member of {:?}, which is not a group", member.group);
        };
        if !group.members.contains(&member.key) {
            bail!("key {:?} is not a member of {:?}", member.key, group.field);
        }
        if member.instance == 0 || member.instance > assemblies {
            bail!("instance {} out of 1..={assemblies}", member.instance);
        }
    }
    let param = raw.param.map(|p| check_param(p, raw.kind)).transpose()?;
    Ok(Block {
        name: raw.name,
        start,
        len,
        kind: raw.kind,
        unit: raw.unit,
        doc: raw.doc,
        field: raw.field,
        angles: raw.angles,
        member: raw.member,
        param,
    })
}

fn check_param(raw: RawParam, kind: Kind) -> Result<Param, Error> {
    check_text("source", &raw.source)?;
    if raw.source.trim().is_empty() {
        bail!("a parameter names the source of its default");
    }
    if raw.rule == Rule::Inertia && kind != Kind::Matrix3 {
        bail!("the inertia rule applies to 3x3 matrices only");
    }
    if raw.default_bits.len() != kind.entries() || raw.default.len() != kind.entries() {
        bail!(
            "default has {} bits and {} values for {} entries",
            raw.default_bits.len(),
            raw.default.len(),
            kind.entries()
        );
    }
    let default = raw
        .default_bits
        .iter()
        .zip(&raw.default)
        .map(|(bits, value)| constant(bits, value))
        .collect::<Result<Vec<f64>, _>>()?;
    if let Some(v) = default.iter().find(|v| !v.is_finite()) {
        bail!("default {v} is not finite");
    }
    Ok(Param {
        rule: raw.rule,
        source: raw.source,
        default,
    })
}

/// Across the blocks of one vector: names, fields and angle names are
/// unique where they share a scope, every group has every member once per
/// instance, and defaults are given for all blocks or none.
fn check_blocks(vector: &Vector, assemblies: usize) -> Result<(), Error> {
    let mut names = BTreeSet::new();
    let mut angles = BTreeSet::new();
    for block in &vector.blocks {
        if !names.insert(block.name.as_str()) {
            bail!("two blocks are named {:?}", block.name);
        }
        if let Some(a) = &block.angles
            && !angles.insert(a.as_str())
        {
            bail!("two quaternions name their angles {a:?}");
        }
    }
    // Top-level fields: plain blocks and groups share the struct's scope.
    let mut fields = BTreeSet::new();
    for block in vector.blocks.iter().filter(|b| b.member.is_none()) {
        if !fields.insert(block.field.as_str()) {
            bail!("two fields are named {:?}", block.field);
        }
    }
    for group in &vector.groups {
        if !fields.insert(group.field.as_str()) {
            bail!("two fields are named {:?}", group.field);
        }
        let mut member_fields = BTreeSet::new();
        for key in &group.members {
            let mut instances = BTreeSet::new();
            let mut field = None;
            for block in &vector.blocks {
                let Some(m) = &block.member else { continue };
                if m.group != group.field || m.key != *key {
                    continue;
                }
                if !instances.insert(m.instance) {
                    bail!(
                        "group {:?}: member {key:?} instance {} given twice",
                        group.field,
                        m.instance
                    );
                }
                match field {
                    None => field = Some((block.field.as_str(), block.kind, &block.unit)),
                    Some(f) if f == (block.field.as_str(), block.kind, &block.unit) => {}
                    Some(_) => bail!(
                        "group {:?}: the instances of member {key:?} differ in field, kind or unit",
                        group.field
                    ),
                }
            }
            if instances.len() != assemblies {
                bail!(
                    "group {:?}: member {key:?} has {} instances, not {assemblies}",
                    group.field,
                    instances.len()
                );
            }
            if let Some((f, _, _)) = field
                && !member_fields.insert(f)
            {
                bail!("group {:?}: two members have the field {f:?}", group.field);
            }
        }
    }
    let with_defaults = vector.blocks.iter().filter(|b| b.param.is_some()).count();
    if with_defaults != 0 && with_defaults != vector.blocks.len() {
        bail!(
            "defaults are given for {with_defaults} of {} blocks",
            vector.blocks.len()
        );
    }
    if vector.struct_name.is_none() && (!vector.groups.is_empty() || with_defaults != 0) {
        bail!("a vector without a typed view has no groups and no defaults");
    }
    Ok(())
}

/// Across vectors: unique names and struct names, at most one with defaults.
fn check_across(vectors: &[Vector]) -> Result<(), Error> {
    if vectors.is_empty() {
        bail!("no vectors");
    }
    let mut names = BTreeSet::new();
    let mut structs = BTreeSet::new();
    for v in vectors {
        if !names.insert(v.name.as_str()) {
            bail!("two vectors are named {:?}", v.name);
        }
        let group_structs = v.groups.iter().map(|g| g.struct_name.as_str());
        for s in v.struct_name.as_deref().into_iter().chain(group_structs) {
            if !structs.insert(s) {
                bail!("two typed views are named {s:?}");
            }
        }
    }
    if vectors.iter().filter(|v| v.has_defaults()).count() > 1 {
        bail!("defaults are given in more than one vector");
    }
    Ok(())
}
