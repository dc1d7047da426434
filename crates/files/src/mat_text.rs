//! Text in MATLAB level-5 `.mat` files: character rows (`mxCHAR_CLASS`) and
//! cell arrays of them, which the `mat5` crate (numeric classes only)
//! cannot write. Each function returns one uncompressed `miMATRIX` element,
//! little-endian as `mat5` writes its header, to append after its output:
//! MATLAB, Octave and scipy read a file that mixes both.

/// The data types of the MAT-file format ("Data Types"), shared with the
/// reader of controller files.
pub(crate) const MI_INT8: u32 = 1;
pub(crate) const MI_UINT8: u32 = 2;
pub(crate) const MI_INT16: u32 = 3;
pub(crate) const MI_UINT16: u32 = 4;
pub(crate) const MI_INT32: u32 = 5;
pub(crate) const MI_UINT32: u32 = 6;
pub(crate) const MI_SINGLE: u32 = 7;
pub(crate) const MI_DOUBLE: u32 = 9;
pub(crate) const MI_INT64: u32 = 12;
pub(crate) const MI_UINT64: u32 = 13;
pub(crate) const MI_MATRIX: u32 = 14;
pub(crate) const MI_COMPRESSED: u32 = 15;
pub(crate) const MI_UTF8: u32 = 16;
pub(crate) const MI_UTF16: u32 = 17;
pub(crate) const MI_UTF32: u32 = 18;
/// `mxCELL_CLASS`, `mxCHAR_CLASS` (the array classes, "Array Flags").
pub(crate) const MX_CELL: u32 = 1;
pub(crate) const MX_CHAR: u32 = 4;

/// A data element: tag (type, bytes) and data padded to 8 bytes.
fn element(out: &mut Vec<u8>, kind: u32, data: &[u8]) {
    out.extend_from_slice(&kind.to_le_bytes());
    // Lengths here are names and short strings, far below 4 GiB.
    out.extend_from_slice(&u32::try_from(data.len()).unwrap_or(u32::MAX).to_le_bytes());
    out.extend_from_slice(data);
    out.resize(out.len().next_multiple_of(8), 0);
}

/// An `miMATRIX` of `class` and `dims` named `name`, with `body` (the data
/// subelements) after its header.
fn matrix(name: &str, class: u32, dims: [u32; 2], body: &[u8]) -> Vec<u8> {
    let mut payload = Vec::new();
    let flags: Vec<u8> = [class, 0].iter().flat_map(|v| v.to_le_bytes()).collect();
    element(&mut payload, MI_UINT32, &flags);
    let dims: Vec<u8> = dims.iter().flat_map(|v| v.to_le_bytes()).collect();
    element(&mut payload, MI_INT32, &dims);
    element(&mut payload, MI_INT8, name.as_bytes());
    payload.extend_from_slice(body);
    let mut out = Vec::with_capacity(payload.len() + 8);
    element(&mut out, MI_MATRIX, &payload);
    out
}

fn len(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

/// A 1 x N character row named `name` (`S.name` is a `char` in MATLAB).
pub fn char_row(name: &str, text: &str) -> Vec<u8> {
    let units: Vec<u16> = text.encode_utf16().collect();
    let data: Vec<u8> = units.iter().flat_map(|c| c.to_le_bytes()).collect();
    let mut body = Vec::new();
    element(&mut body, MI_UINT16, &data);
    matrix(name, MX_CHAR, [1, len(units.len())], &body)
}

/// An N x 1 cell array of character rows named `name` (a `cellstr`, what
/// `ss` takes as `StateName`).
pub fn cell_of_text(name: &str, texts: &[String]) -> Vec<u8> {
    let body: Vec<u8> = texts.iter().flat_map(|t| char_row("", t)).collect();
    matrix(name, MX_CELL, [len(texts.len()), 1], &body)
}
