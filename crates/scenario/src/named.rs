//! Values by block name, `{ F_T = [0, 0, 1e-5], tau_1 = 0 }`: the tables of
//! the scenario file and the named form of the `dfacs rhs` inputs. Names
//! and sizes come from the generated layout and are checked while reading,
//! so that errors carry the value's position in the file.

use core::fmt;
use core::marker::PhantomData;
use std::sync::OnceLock;

use dfacs_core::blocks::{self, Block};
use serde::de::value::{MapAccessDeserializer, SeqAccessDeserializer};
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::ser::{SerializeMap, Serializer};
use serde::{Deserialize, Serialize};

/// The blocks a [`NamedBlocks`] map may name.
pub trait BlockSet {
    /// The blocks, in layout order.
    const BLOCKS: &'static [Block];
    /// Whether each block takes one number for all its entries (tolerances).
    const SCALAR: bool;
    /// Their names, for "expected one of" messages.
    fn names() -> &'static [&'static str];
}

/// Blocks of x, one number each (tolerances).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StateBlocks;
/// Blocks of u.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct InputBlocks;
/// Blocks of w.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DisturbanceBlocks;

fn names_of(
    blocks: &'static [Block],
    cell: &'static OnceLock<Vec<&'static str>>,
) -> &'static [&'static str] {
    cell.get_or_init(|| blocks.iter().map(|b| b.name).collect())
}

impl BlockSet for StateBlocks {
    const BLOCKS: &'static [Block] = &blocks::X;
    const SCALAR: bool = true;
    fn names() -> &'static [&'static str] {
        static NAMES: OnceLock<Vec<&'static str>> = OnceLock::new();
        names_of(Self::BLOCKS, &NAMES)
    }
}

impl BlockSet for InputBlocks {
    const BLOCKS: &'static [Block] = &blocks::U;
    const SCALAR: bool = false;
    fn names() -> &'static [&'static str] {
        static NAMES: OnceLock<Vec<&'static str>> = OnceLock::new();
        names_of(Self::BLOCKS, &NAMES)
    }
}

impl BlockSet for DisturbanceBlocks {
    const BLOCKS: &'static [Block] = &blocks::W;
    const SCALAR: bool = false;
    fn names() -> &'static [&'static str] {
        static NAMES: OnceLock<Vec<&'static str>> = OnceLock::new();
        names_of(Self::BLOCKS, &NAMES)
    }
}

/// A table of values by block name, e.g. `{ F_T = [0, 0, 1e-5], tau_1 = 0 }`.
/// Names and sizes are checked while reading, so errors carry the line.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NamedBlocks<S> {
    /// (block, values) in file order; a block appears at most once.
    pub entries: Vec<(Block, Vec<f64>)>,
    set: PhantomData<S>,
}

impl<S> NamedBlocks<S> {
    /// Whether no block is named.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The value given for `name`, if any.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.entries
            .iter()
            .find(|(b, _)| b.name == name)
            .map(|(_, v)| v.as_slice())
    }

    /// The flat vector with the given blocks filled in, zero elsewhere.
    pub fn flat<const N: usize>(&self) -> [f64; N] {
        let mut out = [0.0; N];
        for (block, values) in &self.entries {
            for (slot, v) in blocks::entries_mut(&mut out, block).iter_mut().zip(values) {
                *slot = *v;
            }
        }
        out
    }
}

/// The value of one block: one number or a list of numbers, checked
/// against the block inside the visitor, so that errors carry the value's
/// position in the file.
struct BlockValues<S> {
    key: String,
    set: PhantomData<S>,
}

impl<S: BlockSet> BlockValues<S> {
    fn check<E: de::Error>(self, values: Vec<f64>) -> Result<(Block, Vec<f64>), E> {
        let Some(block) = S::BLOCKS.iter().find(|b| b.name == self.key) else {
            return Err(de::Error::unknown_field(&self.key, S::names()));
        };
        let (key, n) = (&self.key, values.len());
        match (S::SCALAR, n) {
            (true, 1) => Ok((*block, vec![values[0]; block.len])),
            (true, _) => Err(de::Error::custom(format!(
                "`{key}` takes one number, got {n}"
            ))),
            (false, _) if n == block.len => Ok((*block, values)),
            (false, _) => Err(de::Error::custom(format!(
                "`{key}` has {} entries, got {n}",
                block.len
            ))),
        }
    }
}

impl<'de, S: BlockSet> de::DeserializeSeed<'de> for BlockValues<S> {
    type Value = (Block, Vec<f64>);
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de, S: BlockSet> Visitor<'de> for BlockValues<S> {
    type Value = (Block, Vec<f64>);
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a number or a list of numbers")
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
        self.check(vec![v])
    }
    #[allow(clippy::cast_precision_loss)] // TOML integers as numbers
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
        self.check(vec![v as f64])
    }
    #[allow(clippy::cast_precision_loss)]
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
        self.check(vec![v as f64])
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut values = Vec::new();
        while let Some(v) = seq.next_element::<f64>()? {
            values.push(v);
        }
        self.check(values)
    }
}

impl<'de, S: BlockSet> Deserialize<'de> for NamedBlocks<S> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<S>(PhantomData<S>);
        impl<'de, S: BlockSet> Visitor<'de> for V<S> {
            type Value = NamedBlocks<S>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a table of values by block name")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut entries: Vec<(Block, Vec<f64>)> = Vec::new();
                while let Some(key) = map.next_key::<String>()? {
                    if entries.iter().any(|(b, _)| b.name == key) {
                        return Err(de::Error::custom(format!("`{key}` given twice")));
                    }
                    entries.push(map.next_value_seed(BlockValues::<S> {
                        key,
                        set: PhantomData,
                    })?);
                }
                Ok(NamedBlocks {
                    entries,
                    set: PhantomData,
                })
            }
        }
        d.deserialize_map(V(PhantomData))
    }
}

impl<S: BlockSet> Serialize for NamedBlocks<S> {
    fn serialize<Z: Serializer>(&self, s: Z) -> Result<Z::Ok, Z::Error> {
        let mut map = s.serialize_map(Some(self.entries.len()))?;
        for (block, values) in &self.entries {
            if S::SCALAR || values.len() == 1 {
                map.serialize_entry(block.name, &values[0])?;
            } else {
                map.serialize_entry(block.name, values)?;
            }
        }
        map.end()
    }
}

/// An input vector given either flat, `[...]` with every entry in layout
/// order, or by block name, `{ F_T = [...] }` with the others zero.
#[derive(Clone, Debug, PartialEq)]
pub enum FlatOrNamed<S> {
    /// Every entry, in layout order.
    Flat(Vec<f64>),
    /// By block name, the others zero.
    Named(NamedBlocks<S>),
}

impl<'de, S: BlockSet> Deserialize<'de> for FlatOrNamed<S> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<S>(PhantomData<S>);
        impl<'de, S: BlockSet> Visitor<'de> for V<S> {
            type Value = FlatOrNamed<S>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a list of numbers or a table of values by block name")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
                Vec::deserialize(SeqAccessDeserializer::new(seq)).map(FlatOrNamed::Flat)
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
                NamedBlocks::deserialize(MapAccessDeserializer::new(map)).map(FlatOrNamed::Named)
            }
        }
        d.deserialize_any(V(PhantomData))
    }
}
