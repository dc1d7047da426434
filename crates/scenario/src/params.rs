//! The parameters as the `dfacs rhs` JSON and the scenario `[params]` table
//! write them, from the generated layout: each plain block by its name
//! (`m_S`), each group as a list with one table per instance
//! (`assemblies = [{}, { k_p = 0.02 }]`, the members by key); scalars as
//! numbers, vectors as lists of three, matrices as three rows of three.
//! [`ParamsOverride`] reads a partial set (unknown names refused with the
//! names there are, every value's shape checked, so that errors carry the
//! field and, in TOML, the line); [`ParamsJson`] writes a complete one.

use core::fmt;
use std::sync::OnceLock;

use dfacs_core::blocks::{self, Block, Kind};
use dfacs_core::params::{Overrides, ParamError, Params};
use dfacs_core::state::ASSEMBLIES;
use serde::de::{self, DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::ser::{SerializeMap, Serializer};
use serde::{Deserialize, Serialize};

/// The names a top level may hold: plain blocks and groups, layout order.
fn top_level_names() -> &'static [&'static str] {
    static NAMES: OnceLock<Vec<&'static str>> = OnceLock::new();
    NAMES.get_or_init(|| {
        let mut names: Vec<&'static str> = Vec::new();
        for b in &blocks::P {
            let name = b.member.map_or(b.name, |m| m.group);
            if !names.contains(&name) {
                names.push(name);
            }
        }
        names
    })
}

/// The member keys of group `group`, in layout order.
fn member_keys(group: &str) -> &'static [&'static str] {
    static KEYS: OnceLock<Vec<(&'static str, Vec<&'static str>)>> = OnceLock::new();
    let all = KEYS.get_or_init(|| {
        let mut out: Vec<(&'static str, Vec<&'static str>)> = Vec::new();
        for m in blocks::P.iter().filter_map(|b| b.member) {
            match out.iter_mut().find(|(g, _)| *g == m.group) {
                Some((_, keys)) if !keys.contains(&m.key) => keys.push(m.key),
                Some(_) => {}
                None => out.push((m.group, vec![m.key])),
            }
        }
        out
    });
    all.iter()
        .find(|(g, _)| *g == group)
        .map_or(&[], |(_, keys)| keys.as_slice())
}

/// A partial parameter set as read: the blocks given, in file order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParamsOverride(pub Overrides);

impl ParamsOverride {
    /// `base` with the given blocks replaced, validated.
    pub fn apply(&self, base: &Params<f64>) -> Result<Params<f64>, ParamError> {
        self.0.apply(base)
    }
}

/// One block's value, checked against its kind while reading.
struct BlockValue(&'static Block);

impl<'de> DeserializeSeed<'de> for BlockValue {
    type Value = Vec<f64>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Vec<f64>, D::Error> {
        match self.0.kind {
            Kind::Scalar => f64::deserialize(d).map(|v| vec![v]),
            Kind::Vector => <[f64; 3]>::deserialize(d).map(|v| v.to_vec()),
            Kind::Quaternion => <[f64; 4]>::deserialize(d).map(|v| v.to_vec()),
            Kind::Matrix3 => <[[f64; 3]; 3]>::deserialize(d).map(|m| m.concat()),
        }
    }
}

/// The blocks of one group instance: a table of member keys.
#[derive(Clone, Copy)]
struct Instance {
    group: &'static str,
    instance: usize,
}

impl<'de> DeserializeSeed<'de> for Instance {
    type Value = Vec<(&'static Block, Vec<f64>)>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_map(self)
    }
}

/// A member key of a group instance, refused while it is read so that the
/// error carries the key's position.
struct MemberKey<'a>(&'a Instance);

impl<'de> DeserializeSeed<'de> for MemberKey<'_> {
    type Value = (String, &'static Block);
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        let key = String::deserialize(d)?;
        let Instance { group, instance } = *self.0;
        let block = blocks::P.iter().find(|b| {
            b.member
                .is_some_and(|m| m.group == group && m.instance == instance && m.key == key)
        });
        match block {
            Some(block) => Ok((key, block)),
            None => Err(de::Error::unknown_field(&key, member_keys(group))),
        }
    }
}

impl<'de> Visitor<'de> for Instance {
    type Value = Vec<(&'static Block, Vec<f64>)>;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "a table of the members of `{}`", self.group)
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut out: Vec<(&'static Block, Vec<f64>)> = Vec::new();
        while let Some((key, block)) = map.next_key_seed(MemberKey(&self))? {
            if out.iter().any(|(b, _)| b.name == block.name) {
                return Err(de::Error::custom(format!("duplicate field `{key}`")));
            }
            out.push((block, map.next_value_seed(BlockValue(block))?));
        }
        Ok(out)
    }
}

/// A group's list: exactly one table per assembly.
struct GroupList(&'static str);

impl<'de> DeserializeSeed<'de> for GroupList {
    type Value = Vec<(&'static Block, Vec<f64>)>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for GroupList {
    type Value = Vec<(&'static Block, Vec<f64>)>;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "a list of {ASSEMBLIES} tables")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut out = Vec::new();
        let mut found = 0;
        while let Some(blocks) = seq.next_element_seed(Instance {
            group: self.0,
            instance: found + 1,
        })? {
            found += 1;
            if found > ASSEMBLIES {
                // Count the rest without reading them as instances.
                while seq.next_element::<de::IgnoredAny>()?.is_some() {
                    found += 1;
                }
                break;
            }
            out.extend(blocks);
        }
        if found != ASSEMBLIES {
            return Err(de::Error::custom(format!(
                "parameter `{}` must list exactly {ASSEMBLIES} assemblies, got {found}",
                self.0
            )));
        }
        Ok(out)
    }
}

/// What a top-level key names: a plain block or a group.
enum TopKey {
    Block(&'static Block),
    Group(&'static str),
}

/// A top-level key, refused while it is read so that the error carries
/// the key's position.
struct TopKeySeed;

impl<'de> DeserializeSeed<'de> for TopKeySeed {
    type Value = (String, TopKey);
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        let key = String::deserialize(d)?;
        let plain = blocks::P
            .iter()
            .find(|b| b.member.is_none() && b.name == key);
        let group = blocks::P
            .iter()
            .find_map(|b| b.member.filter(|m| m.group == key).map(|m| m.group));
        match (plain, group) {
            (Some(block), _) => Ok((key, TopKey::Block(block))),
            (None, Some(group)) => Ok((key, TopKey::Group(group))),
            (None, None) => Err(de::Error::unknown_field(&key, top_level_names())),
        }
    }
}

impl<'de> Deserialize<'de> for ParamsOverride {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Top;
        impl<'de> Visitor<'de> for Top {
            type Value = ParamsOverride;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a table of parameters by name")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut out: Vec<(&'static Block, Vec<f64>)> = Vec::new();
                let mut seen: Vec<String> = Vec::new();
                while let Some((key, named)) = map.next_key_seed(TopKeySeed)? {
                    if seen.contains(&key) {
                        return Err(de::Error::custom(format!("duplicate field `{key}`")));
                    }
                    match named {
                        TopKey::Block(block) => {
                            out.push((block, map.next_value_seed(BlockValue(block))?));
                        }
                        TopKey::Group(group) => out.extend(map.next_value_seed(GroupList(group))?),
                    }
                    seen.push(key);
                }
                Ok(ParamsOverride(Overrides(out)))
            }
        }
        d.deserialize_map(Top)
    }
}

/// A block's value as the files hold it.
struct Value<'a>(&'a Block, &'a [f64]);

impl Serialize for Value<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.0.kind {
            Kind::Scalar => self.1.first().copied().unwrap_or(f64::NAN).serialize(s),
            Kind::Matrix3 => {
                let rows: Vec<&[f64]> = self.1.chunks(3).collect();
                rows.serialize(s)
            }
            Kind::Vector | Kind::Quaternion => self.1.serialize(s),
        }
    }
}

/// The members of one group instance, as a table.
struct InstanceTable<'a> {
    flat: &'a [f64],
    group: &'static str,
    instance: usize,
}

impl Serialize for InstanceTable<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let members: Vec<&Block> = blocks::P
            .iter()
            .filter(|b| {
                b.member
                    .is_some_and(|m| m.group == self.group && m.instance == self.instance)
            })
            .collect();
        let mut map = s.serialize_map(Some(members.len()))?;
        for b in members {
            map.serialize_entry(blocks::key(b), &Value(b, blocks::entries(self.flat, b)))?;
        }
        map.end()
    }
}

/// A complete parameter set in the files' form.
pub struct ParamsJson<'a>(pub &'a Params<f64>);

impl Serialize for ParamsJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let flat = self.0.to_flat();
        let names = top_level_names();
        let mut map = s.serialize_map(Some(names.len()))?;
        for &name in names {
            match blocks::P
                .iter()
                .find(|b| b.member.is_none() && b.name == name)
            {
                Some(b) => map.serialize_entry(name, &Value(b, blocks::entries(&flat, b)))?,
                None => {
                    let list: Vec<InstanceTable<'_>> = (1..=ASSEMBLIES)
                        .map(|instance| InstanceTable {
                            flat: &flat,
                            group: name,
                            instance,
                        })
                        .collect();
                    map.serialize_entry(name, &list)?;
                }
            }
        }
        map.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_apply_partially() {
        let o: ParamsOverride = serde_json::from_str(
            r#"{"m_S": 500, "J_M": [[1e-3,0,0],[0,2e-3,0],[0,0,3e-3]],
                "assemblies": [{}, {"k_p": 0.5, "b_S": [1, 2, 3]}]}"#,
        )
        .expect("valid");
        let base = Params::taiji();
        let p = o.apply(&base).expect("valid");
        assert_eq!(p.m_s, 500.0);
        assert_eq!(p.j_m[1][1], 2e-3);
        assert_eq!(p.assemblies[0], base.assemblies[0]);
        assert_eq!(p.assemblies[1].k_p, 0.5);
        assert_eq!(p.assemblies[1].b_s, [1.0, 2.0, 3.0]);
        assert_eq!(p.assemblies[1].j_oa, base.assemblies[1].j_oa);
        assert_eq!(p.mu, base.mu);
    }

    #[test]
    fn overrides_reject_unknown_fields_shapes_and_counts() {
        let err = |text: &str| {
            serde_json::from_str::<ParamsOverride>(text)
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default()
        };
        assert!(err(r#"{"m_s": 1}"#).contains("unknown field `m_s`, expected one of `mu`"));
        assert!(err(r#"{"assemblies": [{"kp": 1}, {}]}"#).contains("unknown field `kp`"));
        assert!(err(r#"{"assemblies": [{}]}"#).contains("must list exactly 2 assemblies, got 1"));
        assert!(err(r#"{"assemblies": [{}, {}, {}]}"#).contains("got 3"));
        assert!(err(r#"{"J_S": [[1, 0, 0], [0, 1, 0]]}"#).contains("invalid length 2"));
        assert!(err(r#"{"m_S": 1, "m_S": 2}"#).contains("duplicate field `m_S`"));
    }

    #[test]
    fn written_parameters_read_back_as_the_same_set() {
        let p = Params::taiji();
        let text = serde_json::to_string(&ParamsJson(&p)).expect("serialises");
        assert!(text.contains("\"J_OA\":[[0.5,0.0,0.0],"), "{text}");
        assert!(text.contains("\"L\":3000000000.0"));
        let back: ParamsOverride = serde_json::from_str(&text).expect("reads back");
        let all_nan = Params::from_flat(&[f64::NAN; dfacs_core::params::NP]);
        let mut flat = all_nan.to_flat();
        for (b, v) in &back.0.0 {
            blocks::entries_mut(&mut flat, b).copy_from_slice(v);
        }
        assert_eq!(Params::from_flat(&flat), p);
    }
}
