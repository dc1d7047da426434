//! A dispersion's numbers as the campaign file writes them: a number for
//! every entry, one number per entry, or a matrix's rows; a value of
//! another form is refused with the forms accepted.

use serde::{Deserialize, de};

/// A scalar or one value per entry.
#[derive(Clone, Debug)]
pub(crate) enum PerEntry {
    One(f64),
    Each(Vec<f64>),
    /// A matrix's three rows.
    Rows(Vec<[f64; 3]>),
}

/// The forms a [`PerEntry`] is written in, for messages.
const PER_ENTRY_FORMS: &str =
    "a number, one number per entry ([a, b, c]) or a matrix's rows ([[a, b, c], ...])";

/// One item of a [`PerEntry`]'s list: a number or a row of three.
enum Item {
    Number(f64),
    Row([f64; 3]),
}

/// Reads a [`PerEntry`] (`ITEM` false) or an [`Item`] (true) by its form,
/// so that a wrong one is refused with the forms accepted (an untagged
/// enum's message names none).
struct Forms<const ITEM: bool>;

impl<'de, const ITEM: bool> de::Visitor<'de> for Forms<ITEM> {
    type Value = PerEntry;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if ITEM {
            "a number or a row of three numbers"
        } else {
            PER_ENTRY_FORMS
        })
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<PerEntry, E> {
        Ok(PerEntry::One(v))
    }

    #[allow(clippy::cast_precision_loss)]
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<PerEntry, E> {
        self.visit_f64(v as f64)
    }

    #[allow(clippy::cast_precision_loss)]
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<PerEntry, E> {
        self.visit_f64(v as f64)
    }

    fn visit_seq<A: de::SeqAccess<'de>>(self, mut seq: A) -> Result<PerEntry, A::Error> {
        if ITEM {
            let row = <[f64; 3]>::deserialize(de::value::SeqAccessDeserializer::new(seq))?;
            return Ok(PerEntry::Rows(vec![row]));
        }
        let (mut numbers, mut rows) = (Vec::new(), Vec::new());
        while let Some(item) = seq.next_element::<Item>()? {
            match item {
                Item::Number(x) => numbers.push(x),
                Item::Row(row) => rows.push(row),
            }
        }
        match (numbers.is_empty(), rows.is_empty()) {
            (_, true) => Ok(PerEntry::Each(numbers)),
            (true, false) => Ok(PerEntry::Rows(rows)),
            (false, false) => Err(de::Error::custom(format!(
                "mixes numbers and rows: give {PER_ENTRY_FORMS}"
            ))),
        }
    }
}

impl<'de> Deserialize<'de> for Item {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        match d.deserialize_any(Forms::<true>)? {
            PerEntry::One(x) => Ok(Item::Number(x)),
            PerEntry::Rows(rows) => rows
                .first()
                .map(|row| Item::Row(*row))
                .ok_or_else(|| de::Error::custom("an empty row")),
            PerEntry::Each(_) => Err(de::Error::custom("a number or a row of three numbers")),
        }
    }
}

impl<'de> Deserialize<'de> for PerEntry {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(Forms::<false>)
    }
}

/// `v`'s values, one per entry of a target of `len`, all finite; `what`
/// names the key.
pub(crate) fn per_entry(v: &PerEntry, len: usize, what: &str) -> Result<Vec<f64>, String> {
    let out = match v {
        PerEntry::One(x) => vec![*x; len],
        PerEntry::Each(xs) if xs.len() == len => xs.clone(),
        PerEntry::Rows(rows) if rows.len() * 3 == len => rows.concat(),
        PerEntry::Each(xs) => {
            return Err(format!(
                "`{what}` has {} values for a target of {len}",
                xs.len()
            ));
        }
        PerEntry::Rows(rows) => {
            return Err(format!(
                "`{what}` has {} rows of 3 for a target of {len}",
                rows.len()
            ));
        }
    };
    if out.iter().any(|x| !x.is_finite()) {
        return Err(format!("`{what}` must be finite"));
    }
    Ok(out)
}
