//! A dispersion's target: a path into the scenario's tables, `key`,
//! `key.key` or `key[i]` segments (`params.assemblies[1].k_p`, `sensor[2].seed`),
//! indices 0-based as in the scenario's error messages.

use dfacs_core::blocks;
use serde_json::{Map, Value};

/// One step of a path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Segment {
    Key(String),
    /// `key[i]`: entry `i` of the array of tables `key`.
    Index(String, usize),
}

/// A parsed target.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Path(pub Vec<Segment>);

/// Most entries an index may name.
const MAX_INDEX: usize = 64;

impl Path {
    pub fn parse(text: &str) -> Result<Self, String> {
        let bad = || format!("`{text}` is no target path (`params.m_M`, `sensor[2].seed`)");
        let mut segments = Vec::new();
        for part in text.split('.') {
            let (key, index) = match part.split_once('[') {
                Some((key, rest)) => {
                    let digits = rest.strip_suffix(']').ok_or_else(bad)?;
                    let i: usize = digits.parse().map_err(|_| bad())?;
                    // One spelling per entry: `[01]` and `[+1]` would be
                    // `[1]` under another name (another stream, another
                    // summary column, one value flown).
                    if digits != i.to_string() {
                        return Err(format!(
                            "`{text}`: write the index `{digits}` as `{i}` (no sign, no \
                             leading zeros)"
                        ));
                    }
                    if i >= MAX_INDEX {
                        return Err(format!("`{text}`: index {i} is beyond {MAX_INDEX}"));
                    }
                    (key, Some(i))
                }
                None => (part, None),
            };
            if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(bad());
            }
            segments.push(match index {
                Some(i) => Segment::Index(key.to_owned(), i),
                None => Segment::Key(key.to_owned()),
            });
        }
        Ok(Self(segments))
    }

    /// The table the path starts in (`params`, `initial`, `noise`, ...).
    pub fn root(&self) -> Option<&str> {
        match self.0.first() {
            Some(Segment::Key(k) | Segment::Index(k, _)) => Some(k),
            None => None,
        }
    }

    /// The value at this path in `doc`, its first `skip` segments left out.
    pub fn get_from<'a>(&self, doc: &'a Value, skip: usize) -> Option<&'a Value> {
        self.0.iter().skip(skip).try_fold(doc, |at, s| match s {
            Segment::Key(k) => at.get(k),
            Segment::Index(k, i) => at.get(k).and_then(|a| a.get(*i)),
        })
    }

    /// Writes `value` at this path in `doc`, making the tables on the way
    /// (and an array of tables' entries up to the index, and a parameter
    /// group's whole list, which `[params]` requires: `assemblies =
    /// [{k_p = ...}, {}]`) where `grow`; otherwise an array must already
    /// hold the entry (the scenario's `[[sensor]]`s).
    pub fn set(&self, doc: &mut Value, value: Value, grow: bool) -> Result<(), String> {
        let mut at = doc;
        let last = self.0.len().saturating_sub(1);
        for (n, segment) in self.0.iter().enumerate() {
            let table = as_table(at)?;
            at = match segment {
                Segment::Key(k) if n == last => {
                    table.insert(k.clone(), value);
                    return Ok(());
                }
                Segment::Key(k) => table
                    .entry(k.clone())
                    .or_insert_with(|| Value::Object(Map::new())),
                Segment::Index(k, i) => {
                    let array = table
                        .entry(k.clone())
                        .or_insert_with(|| Value::Array(Vec::new()));
                    let Value::Array(entries) = array else {
                        return Err(format!("`{k}` is not an array of tables"));
                    };
                    if grow {
                        while entries.len() <= (*i).max(group_len(k).saturating_sub(1)) {
                            entries.push(Value::Object(Map::new()));
                        }
                    }
                    let len = entries.len();
                    let entry = entries.get_mut(*i).ok_or_else(|| {
                        format!("the scenario has {len} `{k}` tables, no entry {i} (0-based)")
                    })?;
                    if n == last {
                        *entry = value;
                        return Ok(());
                    }
                    entry
                }
            };
        }
        Ok(())
    }
}

/// How many instances the parameter group `key` has (`assemblies`: 2),
/// zero for a key that is no group.
fn group_len(key: &str) -> usize {
    blocks::P
        .iter()
        .filter_map(|b| b.member)
        .filter(|m| m.group == key)
        .map(|m| m.instance)
        .max()
        .unwrap_or(0)
}

fn as_table(v: &mut Value) -> Result<&mut Map<String, Value>, String> {
    match v {
        Value::Object(m) => Ok(m),
        other => Err(format!("a value on the path is not a table: {other}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_parse_and_write_where_they_name() {
        let p = Path::parse("params.assemblies[1].k_p").expect("parses");
        let mut doc = serde_json::json!({"params": {"m_S": 1.0}});
        p.set(&mut doc, Value::from(0.5), true).expect("writes");
        assert_eq!(
            doc,
            serde_json::json!({"params": {"m_S": 1.0, "assemblies": [{}, {"k_p": 0.5}]}})
        );
        assert_eq!(p.get_from(&doc, 0), Some(&Value::from(0.5)));
        // A group's whole list is made, as `[params]` requires.
        let first = Path::parse("params.assemblies[0].k_p").expect("parses");
        let mut doc = serde_json::json!({});
        first.set(&mut doc, Value::from(0.5), true).expect("writes");
        assert_eq!(
            doc,
            serde_json::json!({"params": {"assemblies": [{"k_p": 0.5}, {}]}})
        );
        let sensor = Path::parse("sensor[2].seed").expect("parses");
        let mut one = serde_json::json!({"sensor": [{"name": "a"}]});
        assert!(sensor.set(&mut one, Value::from(3), false).is_err());
        for bad in ["", "a..b", "a[x]", "a[1", "a b", "a[99]", "a[01]", "a[+1]"] {
            assert!(Path::parse(bad).is_err(), "{bad}");
        }
    }
}
