//! The generated blocks of each input (`dfacs-layout`), with what the
//! runtime asks of them: a block's entries in a flat vector, the block that
//! holds an entry, a block by name with the names it could have been, and
//! a block's path in the parameter files.

use core::ops::Range;

pub use dfacs_layout::blocks::{Block, Kind, Member, P, U, W, X, X_QUATERNIONS, find};

/// The indices of `block`'s entries in its flat vector.
pub fn range(block: &Block) -> Range<usize> {
    block.start..block.start + block.len
}

/// The entries of `block` in the flat vector `flat` (empty if `flat` is
/// shorter, which the layout's own vectors never are).
pub fn entries<'a, T>(flat: &'a [T], block: &Block) -> &'a [T] {
    flat.get(range(block)).unwrap_or(&[])
}

/// The entries of `block` in `flat`, to write.
pub fn entries_mut<'a, T>(flat: &'a mut [T], block: &Block) -> &'a mut [T] {
    flat.get_mut(range(block)).unwrap_or(&mut [])
}

/// The block of `blocks` that holds entry `i`.
pub fn containing(blocks: &'static [Block], i: usize) -> Option<&'static Block> {
    blocks.iter().find(|b| range(b).contains(&i))
}

/// The block of `blocks` named `name`, or an error naming the names there are.
pub fn named(blocks: &'static [Block], name: &str) -> Result<&'static Block, UnknownBlock> {
    find(blocks, name).ok_or_else(|| UnknownBlock {
        name: name.to_owned(),
        expected: blocks.iter().map(|b| b.name).collect(),
    })
}

/// A block name that the layout does not have.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownBlock {
    /// The name asked for, as given.
    pub name: String,
    /// The names it could have been, in layout order.
    pub expected: Vec<&'static str>,
}

impl core::fmt::Display for UnknownBlock {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "unknown block `{}`, expected one of {}",
            self.name,
            self.expected.join(", ")
        )
    }
}

impl std::error::Error for UnknownBlock {}

/// A block's name for settings shared by its group's instances: its member
/// key in a group (`r_M` for both test masses), its own name otherwise.
pub fn key(block: &Block) -> &'static str {
    block.member.map_or(block.name, |m| m.key)
}

/// A block's path in the `dfacs rhs` JSON and the scenario `[params]`: its
/// name (`J_S`), or for a member of a group `group[index].key` with the
/// 0-based index of the list (`assemblies[1].J_OA`).
pub fn path(block: &Block) -> String {
    match &block.member {
        Some(m) => format!("{}[{}].{}", m.group, m.instance - 1, m.key),
        None => block.name.to_owned(),
    }
}

/// The signal name of an element name, for tools that take identifiers
/// (python-control refuses `.`, MATLAB's variables and Simulink ports want
/// identifiers): every character other than an ASCII letter, digit or `_`
/// becomes `_`, so `F_T.1` is `F_T_1` and `r_M1.3` is `r_M1_3`. Element
/// names begin with a letter, and the mapping keeps them distinct (checked
/// over every layout name by a test).
pub fn signal_name(name: &str) -> String {
    name.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

/// The signal name of entry `i` of a flat vector whose element names are
/// `names` (`dfacs_layout::names::U`, ...), `?` past its end: the one
/// spelling of a signal in every file, binding and message.
pub fn entry_name(names: &[&str], i: usize) -> String {
    names
        .get(i)
        .map_or_else(|| "?".to_owned(), |n| signal_name(n))
}

/// The signal names of every entry of a flat vector, in flat order.
pub fn signal_names(names: &[&str]) -> Vec<String> {
    names.iter().map(|n| signal_name(n)).collect()
}

#[cfg(test)]
mod tests {
    use super::signal_name;
    use dfacs_layout::names;

    #[test]
    fn signal_names_are_distinct_identifiers() {
        let all: Vec<&str> = [&names::X[..], &names::U[..], &names::W[..], &names::P[..]].concat();
        let mapped: std::collections::BTreeSet<String> =
            all.iter().map(|n| signal_name(n)).collect();
        assert_eq!(mapped.len(), all.len(), "the mapping merged two names");
        for s in &mapped {
            let first = s.chars().next();
            assert!(first.is_some_and(|c| c.is_ascii_alphabetic()), "{s}");
            assert!(
                s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'),
                "{s}"
            );
        }
        assert_eq!(signal_name("F_T.1"), "F_T_1");
    }
}
