//! What both IR readers share, [`crate::ir`] (the functions) and
//! [`crate::layout`] (the layout): the format header read before the strict
//! body, the provenance, the exact constants and the JSON error.

use serde::Deserialize;

use crate::error::{Error, bail};

/// The IR format version this dfacs-codegen reads (codegen/IR.md).
pub const FORMAT_VERSION: u64 = 2;

/// Read first, without `deny_unknown_fields`, so that a file of another
/// version is reported as such rather than as having unknown keys.
#[derive(Deserialize)]
struct Header {
    format: String,
    format_version: u64,
}

/// Checks that `bytes` is a file of `format` at [`FORMAT_VERSION`], before
/// the strict read of its body.
pub(crate) fn check_format(bytes: &[u8], format: &str) -> Result<(), Error> {
    let header: Header = serde_json::from_slice(bytes).map_err(json_error)?;
    if header.format != format {
        bail!("format is {:?}, expected {format:?}", header.format);
    }
    if header.format_version != FORMAT_VERSION {
        bail!(
            "format_version is {}, this dfacs-codegen reads only {FORMAT_VERSION}",
            header.format_version
        );
    }
    Ok(())
}

/// serde_json's message already names the line and column.
pub(crate) fn json_error(e: serde_json::Error) -> Error {
    Error::new(format!("invalid IR JSON: {e}"))
}

/// The provenance every IR file carries, which goes into comments and
/// string literals: a SHA-256 in hex and a printable CasADi version.
pub(crate) fn check_provenance(derive_sha256: &str, casadi_version: &str) -> Result<(), Error> {
    let is_hex = |s: &str| {
        s.bytes()
            .all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b))
    };
    if derive_sha256.len() != 64 || !is_hex(derive_sha256) {
        bail!("derive_sha256 {derive_sha256:?} is not 64 lower-case hex digits");
    }
    let printable = |s: &str| s.chars().all(|c| !c.is_control() && c != '"' && c != '\\');
    if casadi_version.is_empty() || !printable(casadi_version) {
        bail!("casadi_version {casadi_version:?} is empty or not printable");
    }
    Ok(())
}

/// The constant of `bits` (exact), cross-checked against its `value`.
pub(crate) fn constant(bits: &str, value: &str) -> Result<f64, Error> {
    let is_hex = bits.len() == 16
        && bits
            .bytes()
            .all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b));
    let Some(parsed) = is_hex.then(|| u64::from_str_radix(bits, 16).ok()).flatten() else {
        bail!("bits {bits:?} is not 16 lower-case hex digits");
    };
    let exact = f64::from_bits(parsed);
    // `value` is Python's repr, which Rust parses ("inf", "nan", "1e-07").
    let agrees = value
        .parse::<f64>()
        .is_ok_and(|v| v.to_bits() == parsed || (v.is_nan() && exact.is_nan()));
    if !agrees {
        bail!("value {value:?} disagrees with bits {bits} ({exact:?})");
    }
    Ok(exact)
}
