//! The numbers of a run file as JSON, which has no infinity or NaN: a
//! finite value is a number, a non-finite one the string `"inf"`, `"-inf"`
//! or `"nan"`, so that every run file the campaign writes is read back
//! (`serde_json` would write `null`, which no `f64` reads). A `null` in a
//! file an earlier version wrote reads as NaN: a non-finite value of
//! unknown sign.
//!
//! Used as `#[serde(with = "crate::real")]` on a field holding `f64`s in
//! any of the shapes [`Reals`] covers.

use serde::de::{self, Deserializer, Visitor};
use serde::ser::Serializer;
use serde::{Deserialize, Serialize};

/// An `f64` as a run file holds it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Real(pub f64);

impl Serialize for Real {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.0 {
            x if x.is_finite() => s.serialize_f64(x),
            x if x.is_nan() => s.serialize_str("nan"),
            x if x > 0.0 => s.serialize_str("inf"),
            _ => s.serialize_str("-inf"),
        }
    }
}

struct RealVisitor;

impl Visitor<'_> for RealVisitor {
    type Value = Real;

    fn expecting(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("a number, or \"inf\", \"-inf\" or \"nan\"")
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Real, E> {
        Ok(Real(v))
    }

    #[allow(clippy::cast_precision_loss)]
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Real, E> {
        Ok(Real(v as f64))
    }

    #[allow(clippy::cast_precision_loss)]
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Real, E> {
        Ok(Real(v as f64))
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Real, E> {
        match v {
            "inf" => Ok(Real(f64::INFINITY)),
            "-inf" => Ok(Real(f64::NEG_INFINITY)),
            "nan" => Ok(Real(f64::NAN)),
            other => Err(E::invalid_value(de::Unexpected::Str(other), &self)),
        }
    }

    fn visit_unit<E: de::Error>(self) -> Result<Real, E> {
        Ok(Real(f64::NAN))
    }
}

impl<'de> Deserialize<'de> for Real {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(RealVisitor)
    }
}

/// A shape of `f64`s a run file holds, and its form with [`Real`]s.
pub trait Reals: Sized {
    /// The same shape with [`Real`]s.
    type Wire: Serialize + for<'de> Deserialize<'de>;
    /// To the file's form.
    fn wire(&self) -> Self::Wire;
    /// From the file's form.
    fn unwire(wire: Self::Wire) -> Self;
}

impl Reals for f64 {
    type Wire = Real;
    fn wire(&self) -> Real {
        Real(*self)
    }
    fn unwire(wire: Real) -> Self {
        wire.0
    }
}

impl<T: Reals> Reals for Vec<T> {
    type Wire = Vec<T::Wire>;
    fn wire(&self) -> Self::Wire {
        self.iter().map(Reals::wire).collect()
    }
    fn unwire(wire: Self::Wire) -> Self {
        wire.into_iter().map(T::unwire).collect()
    }
}

impl Reals for [f64; 3] {
    type Wire = [Real; 3];
    fn wire(&self) -> Self::Wire {
        self.map(Real)
    }
    fn unwire(wire: Self::Wire) -> Self {
        wire.map(|r| r.0)
    }
}

/// `None` stays `null`; a non-finite `Some` is a string.
impl Reals for Option<f64> {
    type Wire = Option<Real>;
    fn wire(&self) -> Self::Wire {
        self.map(Real)
    }
    fn unwire(wire: Self::Wire) -> Self {
        wire.map(|r| r.0)
    }
}

impl Reals for (String, f64) {
    type Wire = (String, Real);
    fn wire(&self) -> Self::Wire {
        (self.0.clone(), Real(self.1))
    }
    fn unwire(wire: Self::Wire) -> Self {
        (wire.0, wire.1.0)
    }
}

/// `#[serde(with)]`'s writer.
pub fn serialize<T: Reals, S: Serializer>(value: &T, s: S) -> Result<S::Ok, S::Error> {
    value.wire().serialize(s)
}

/// `#[serde(with)]`'s reader.
pub fn deserialize<'de, T: Reals, D: Deserializer<'de>>(d: D) -> Result<T, D::Error> {
    <T::Wire as Deserialize>::deserialize(d).map(T::unwire)
}
