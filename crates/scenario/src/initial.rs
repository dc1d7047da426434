//! `[initial]`: the offsets of the initial state from the nominal
//! operating point, and the names of x's blocks a scenario uses.

use core::fmt;
use std::sync::OnceLock;

use dfacs_core::blocks::{self, Block, Kind};
use dfacs_core::error::Num;
use dfacs_core::params::Params;
use dfacs_core::rotation::{from_rotation_vector, mul};
use dfacs_core::state::{NX, nominal, quaternion};
use nalgebra::{Vector3, Vector4};
use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::ser::{SerializeMap, Serializer};
use serde::{Deserialize, Serialize};

use crate::error::{FieldError, finite};

/// How far an initial quaternion offset (`dq_*`) may be from unit length.
pub const OFFSET_QUATERNION_TOLERANCE: f64 = 1e-9;

/// Offsets of the initial state from the nominal operating point
/// (docs/model.md section 8), in the state's frames and units, by block of
/// x: `r_M1 = [1e-6, 0, 0]`, `zeta1 = 1e-4`. An attitude takes a rotation
/// vector [rad] named after its small angles (`dtheta_s`, also spelt
/// `dth_s` as in the linear model), or a unit quaternion `dq_s`, applied in
/// the body frame after the nominal attitude (`q = q_nominal (x) dq`).
/// Angles (rotation vectors, the OA angles) are at most pi rad.
/// Names and sizes are checked while reading, so errors carry the line.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Initial {
    /// (name as given, what it sets, values) in file order.
    pub entries: Vec<(String, Offset, Vec<f64>)>,
}

/// What an entry of `[initial]` sets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Offset {
    /// Added to a block of x.
    Add(&'static Block),
    /// A rotation vector turning a quaternion block.
    Rotation(&'static Block),
    /// A unit quaternion turning a quaternion block.
    Quaternion(&'static Block),
}

/// The spelling of a quaternion block's rotation-vector offset: its small
/// angles' name with `dth_` written out as `dtheta_` (`dtheta_s`).
pub(crate) fn rotation_name(angles: &str) -> String {
    match angles.strip_prefix("dth_") {
        Some(rest) => format!("dtheta_{rest}"),
        None => angles.to_owned(),
    }
}

/// The block of x a state or feature name picks: `Add` for a block that is
/// not a quaternion, `Rotation` for a quaternion's small angles (`dth_s`,
/// `dtheta_s`), `Quaternion` for `d` and its name (`dq_s`, where `quaternion`
/// allows it).
pub(crate) fn state_entry(name: &str, quaternion: bool) -> Option<Offset> {
    blocks::X.iter().find_map(|b| match (b.kind, b.angles) {
        (Kind::Quaternion, Some(angles)) => {
            if name == angles || name == rotation_name(angles) {
                Some(Offset::Rotation(b))
            } else if quaternion && name.strip_prefix('d') == Some(b.name) {
                Some(Offset::Quaternion(b))
            } else {
                None
            }
        }
        _ => (name == b.name).then_some(Offset::Add(b)),
    })
}

/// The names `[initial]` takes, for messages.
fn initial_names() -> &'static [&'static str] {
    static NAMES: OnceLock<Vec<&'static str>> = OnceLock::new();
    NAMES.get_or_init(|| {
        let mut names = Vec::new();
        for b in &blocks::X {
            match (b.kind, b.angles) {
                (Kind::Quaternion, Some(angles)) => {
                    names.push(&*Box::leak(rotation_name(angles).into_boxed_str()));
                    names.push(&*Box::leak(format!("d{}", b.name).into_boxed_str()));
                }
                _ => names.push(b.name),
            }
        }
        names
    })
}

/// One `[initial]` value, checked against what it sets.
struct InitialValue(Offset);

impl<'de> de::DeserializeSeed<'de> for InitialValue {
    type Value = Vec<f64>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Vec<f64>, D::Error> {
        match self.0 {
            Offset::Add(b) if b.len == 1 => f64::deserialize(d).map(|v| vec![v]),
            Offset::Add(b) => {
                let values = Vec::<f64>::deserialize(d)?;
                if values.len() == b.len {
                    Ok(values)
                } else {
                    Err(de::Error::invalid_length(
                        values.len(),
                        &&*format!("{} entries", b.len),
                    ))
                }
            }
            Offset::Rotation(_) => <[f64; 3]>::deserialize(d).map(|v| v.to_vec()),
            Offset::Quaternion(_) => <[f64; 4]>::deserialize(d).map(|v| v.to_vec()),
        }
    }
}

/// A key of `[initial]`, refused while it is read so that the error
/// carries the key's position.
struct InitialKey;

impl<'de> de::DeserializeSeed<'de> for InitialKey {
    type Value = (String, Offset);
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        let key = String::deserialize(d)?;
        match state_entry(&key, true) {
            Some(offset) => Ok((key, offset)),
            None => Err(de::Error::unknown_field(&key, initial_names())),
        }
    }
}

impl<'de> Deserialize<'de> for Initial {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Initial;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a table of offsets by block of x")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Initial, A::Error> {
                let mut entries: Vec<(String, Offset, Vec<f64>)> = Vec::new();
                while let Some((key, offset)) = map.next_key_seed(InitialKey)? {
                    if entries.iter().any(|(k, _, _)| *k == key) {
                        return Err(de::Error::custom(format!("duplicate field `{key}`")));
                    }
                    let values = map.next_value_seed(InitialValue(offset))?;
                    entries.push((key, offset, values));
                }
                Ok(Initial { entries })
            }
        }
        d.deserialize_map(V)
    }
}

impl Serialize for Initial {
    fn serialize<Z: Serializer>(&self, s: Z) -> Result<Z::Ok, Z::Error> {
        let mut map = s.serialize_map(Some(self.entries.len()))?;
        for (key, _, values) in &self.entries {
            match values.as_slice() {
                [one] => map.serialize_entry(key, one)?,
                _ => map.serialize_entry(key, values)?,
            }
        }
        map.end()
    }
}

impl Initial {
    /// The nominal state of `params` with the offsets applied.
    pub(crate) fn state(&self, params: &Params<f64>) -> Result<[f64; NX], FieldError> {
        let mut x = nominal(params).to_flat();
        for (k, (key, offset, values)) in self.entries.iter().enumerate() {
            let field = format!("initial.{key}");
            finite(&field, values)?;
            match offset {
                Offset::Add(block) => {
                    for (slot, v) in blocks::entries_mut(&mut x, block).iter_mut().zip(values) {
                        *slot += v;
                    }
                }
                Offset::Rotation(block) | Offset::Quaternion(block) => {
                    let turns_it = |o: &Offset| match o {
                        Offset::Rotation(b) | Offset::Quaternion(b) => b.name == block.name,
                        Offset::Add(_) => false,
                    };
                    if self.entries.iter().take(k).any(|(_, o, _)| turns_it(o)) {
                        // Named at the quaternion spelling, whatever the
                        // order the file's table is read in.
                        let rotation = block.angles.map_or(String::new(), rotation_name);
                        let quaternion = format!("d{}", block.name);
                        return Err((
                            format!("initial.{quaternion}"),
                            format!("give at most one of {rotation} and {quaternion}"),
                        ));
                    }
                    let dq = match offset {
                        Offset::Rotation(_) => {
                            from_rotation_vector(&Vector3::from_column_slice(values))
                        }
                        _ => {
                            let q = Vector4::from_column_slice(values);
                            let norm = q.norm();
                            if (norm - 1.0).abs() > OFFSET_QUATERNION_TOLERANCE {
                                return Err((
                                    field,
                                    format!(
                                        "must be a unit quaternion (| |q| - 1 | <= \
                                         {OFFSET_QUATERNION_TOLERANCE:e}), got |q| = {}",
                                        Num(norm)
                                    ),
                                ));
                            }
                            q
                        }
                    };
                    let slot = blocks::entries_mut(&mut x, block);
                    let q0 = quaternion(<[f64; 4]>::try_from(&*slot).unwrap_or([f64::NAN; 4]));
                    for (s, v) in slot.iter_mut().zip(mul(&q0, &dq).iter()) {
                        *s = *v;
                    }
                }
            }
            let (Offset::Add(block) | Offset::Rotation(block) | Offset::Quaternion(block)) = offset;
            let turn = match offset {
                Offset::Rotation(_) => Vector3::from_column_slice(values).norm(),
                Offset::Add(b) if b.unit == "rad" => blocks::entries(&x, b)
                    .iter()
                    .fold(0.0, |m: f64, v| m.max(v.abs())),
                _ => 0.0,
            };
            if turn > core::f64::consts::PI {
                return Err((
                    field,
                    format!(
                        "an angle of at most pi rad is admitted (a larger turn is a smaller \
                         one, or beyond what a flexure joint turns), got {} rad",
                        Num(turn)
                    ),
                ));
            }
            if blocks::entries(&x, block).iter().any(|v| !v.is_finite()) {
                return Err((
                    field,
                    format!("gives a non-finite {}: the offset is too large", block.name),
                ));
            }
        }
        Ok(x)
    }
}
