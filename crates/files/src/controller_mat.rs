//! The `.mat` reader of controller files: MATLAB level 5 (`save -v6`,
//! `-v7`, compressed or not; Octave's `-v6`/`-v7`; scipy's `savemat`),
//! little-endian. Numbers are real numeric arrays of up to two dimensions
//! (any class, read as f64); names are a cell array of char rows (what
//! MATLAB's `cellstr`, Octave's cellstr and scipy's object arrays of str
//! write) or a char matrix, one name per row padded with spaces (what
//! scipy writes for a list of str). Anything else is kept as what it is
//! ([`Value::Unread`]), refused only where the controller needs it. The
//! `mat5` crate reads numeric classes only and stops the whole file at the
//! first other one, so the file is walked here: every length is checked
//! against the bytes there before anything is taken, nothing is allocated
//! beyond what the bytes hold, and cells are read one level deep.

use std::io::Read;

use nalgebra::DMatrix;

use dfacs_scenario::FileError;

use crate::controller_value::{MAX_CONTROLLER_BYTES, Value, err};
use crate::mat_text::{
    MI_COMPRESSED, MI_DOUBLE, MI_INT8, MI_INT16, MI_INT32, MI_INT64, MI_MATRIX, MI_SINGLE,
    MI_UINT8, MI_UINT16, MI_UINT32, MI_UINT64, MI_UTF8, MI_UTF16, MI_UTF32, MX_CELL, MX_CHAR,
};

/// The 128-byte header: text, subsystem offset, version, endian indicator.
const HEADER: usize = 128;
/// Array flags: complex (the word's bit 11).
const COMPLEX: u8 = 0x08;

/// What to do about a compressed variable that cannot be inflated.
const UNCOMPRESSED: &str = "save with -v6 (or -v7 uncompressed; scipy: \
                            savemat(..., do_compression=False))";

/// How to write a file this reader takes.
const LEVEL_5: &str = "MATLAB or Octave: save -v7 (or -v6); scipy: savemat, its default format='5'";

/// HDF5's signature, at the start of a file or of its user block (MATLAB
/// 7.3 puts its 128-byte header in a 512-byte one).
const HDF5: &[u8] = b"\x89HDF\r\n\x1a\n";

/// Whether `bytes` start as a MATLAB v4 file: a 20-byte matrix header
/// whose first word, in either byte order, is a type code MOPT (machine
/// 0-4, O 0, precision 0-5, type 0-2). Level 5 starts with text, where
/// MATLAB tells the two apart by a zero among the first four bytes.
fn is_v4(bytes: &[u8]) -> bool {
    let Some(&[a, b, c, d]) = bytes.get(..4) else {
        return false;
    };
    let code = |word: u32| {
        let digits = [word / 1000, word / 100 % 10, word / 10 % 10, word % 10];
        word < 5000 && digits[1] == 0 && digits[2] <= 5 && digits[3] <= 2
    };
    bytes.len() >= 20
        && [a, b, c, d].contains(&0)
        && (code(u32::from_le_bytes([a, b, c, d])) || code(u32::from_be_bytes([a, b, c, d])))
}

/// The format of a `.mat` that is not level 5 little-endian, in words:
/// MATLAB 7.3 (HDF5), MATLAB v4 or level 5 big-endian; `None` for any
/// other file.
fn unsupported_format(bytes: &[u8]) -> Option<&'static str> {
    let at = |offset: usize| bytes.get(offset..).is_some_and(|b| b.starts_with(HDF5));
    if bytes.starts_with(b"MATLAB 7.3") || at(0) || at(512) {
        return Some("a MATLAB 7.3 (HDF5) .mat (save -v7.3; Octave: save -hdf5)");
    }
    if is_v4(bytes) {
        return Some("a MATLAB v4 .mat (save -v4; scipy: savemat(..., format='4'))");
    }
    if bytes.get(126..HEADER) == Some(b"MI") {
        return Some(
            "a big-endian MATLAB level-5 .mat (written on a big-endian machine; \
             scipy: savemat(path, loadmat(path)) rewrites it in this machine's order)",
        );
    }
    None
}

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// Tagged data elements one after the other (the format's "Data Element
/// Format"): 8-byte tags, or 4-byte tags with up to 4 bytes of data.
struct Elements<'a> {
    rest: &'a [u8],
}

impl<'a> Elements<'a> {
    /// The next element's type and data; `None` at the end.
    fn next(&mut self) -> Result<Option<(u32, &'a [u8])>, String> {
        if self.rest.is_empty() {
            return Ok(None);
        }
        let first = u32_at(self.rest, 0).ok_or("a truncated element tag")?;
        let small = (first >> 16) as usize;
        if small != 0 {
            if small > 4 {
                return Err(format!("a small element claims {small} bytes, at most 4"));
            }
            let data = self
                .rest
                .get(4..4 + small)
                .ok_or("a truncated small element")?;
            self.rest = self.rest.get(8..).unwrap_or_default();
            return Ok(Some((first & 0xffff, data)));
        }
        let n = u32_at(self.rest, 4).ok_or("a truncated element tag")? as usize;
        let data = 8usize
            .checked_add(n)
            .and_then(|end| self.rest.get(8..end))
            .ok_or_else(|| {
                format!(
                    "an element of {n} bytes where {} remain",
                    self.rest.len() - 8
                )
            })?;
        // Every element is padded to 8 bytes but a compressed one; the last
        // one's padding may be missing.
        let skip = if first == MI_COMPRESSED {
            n
        } else {
            n.next_multiple_of(8)
        };
        self.rest = self.rest.get(8 + skip..).unwrap_or_default();
        Ok(Some((first, data)))
    }

    /// The next element, which must be there.
    fn required(&mut self, what: &str) -> Result<(u32, &'a [u8]), String> {
        self.next()?.ok_or_else(|| format!("the {what} is missing"))
    }
}

/// What an array of `class` is, in words.
fn describe(class: u8) -> String {
    let what = match class {
        1 => "a cell array",
        2 => "a struct",
        3 => "an object",
        4 => "a char array",
        5 => "a sparse matrix",
        6..=15 => "a numeric array",
        16 => "a function handle",
        17 => "an opaque object (a MATLAB string array is one)",
        _ => "an array of unknown class",
    };
    format!("{what} (class {class})")
}

/// Numbers stored as `kind`, widened to f64 (MATLAB stores a double array
/// in the narrowest type that holds its values exactly).
fn numbers(kind: u32, data: &[u8]) -> Option<Vec<f64>> {
    fn each<const N: usize>(data: &[u8], f: impl Fn([u8; N]) -> f64) -> Option<Vec<f64>> {
        if !data.len().is_multiple_of(N) {
            return None;
        }
        Some(
            data.chunks_exact(N)
                .map(|c| {
                    let mut a = [0; N];
                    a.copy_from_slice(c);
                    f(a)
                })
                .collect(),
        )
    }
    // The casts are MATLAB's own widening of its integer classes to double.
    #[allow(clippy::cast_precision_loss)]
    match kind {
        MI_INT8 => each::<1>(data, |a| f64::from(i8::from_le_bytes(a))),
        MI_UINT8 => each::<1>(data, |a| f64::from(a[0])),
        MI_INT16 => each::<2>(data, |a| f64::from(i16::from_le_bytes(a))),
        MI_UINT16 => each::<2>(data, |a| f64::from(u16::from_le_bytes(a))),
        MI_INT32 => each::<4>(data, |a| f64::from(i32::from_le_bytes(a))),
        MI_UINT32 => each::<4>(data, |a| f64::from(u32::from_le_bytes(a))),
        MI_SINGLE => each::<4>(data, |a| f64::from(f32::from_le_bytes(a))),
        MI_DOUBLE => each::<8>(data, f64::from_le_bytes),
        MI_INT64 => each::<8>(data, |a| i64::from_le_bytes(a) as f64),
        MI_UINT64 => each::<8>(data, |a| u64::from_le_bytes(a) as f64),
        _ => None,
    }
}

/// The characters stored as `kind`: one per entry of the char array
/// (UTF-8 is decoded; a UTF-16 unit or UTF-32 value that is no character
/// becomes U+FFFD).
fn characters(kind: u32, data: &[u8]) -> Option<Vec<char>> {
    let unit = |v: u32| char::from_u32(v).unwrap_or('\u{fffd}');
    match kind {
        MI_UTF8 | MI_UINT8 | MI_INT8 => Some(String::from_utf8_lossy(data).chars().collect()),
        MI_UTF16 | MI_UINT16 | MI_INT16 if data.len().is_multiple_of(2) => Some(
            data.chunks_exact(2)
                .map(|c| unit(u32::from(u16::from_le_bytes([c[0], c[1]]))))
                .collect(),
        ),
        MI_UTF32 | MI_UINT32 | MI_INT32 if data.len().is_multiple_of(4) => Some(
            data.chunks_exact(4)
                .map(|c| unit(u32::from_le_bytes([c[0], c[1], c[2], c[3]])))
                .collect(),
        ),
        _ => None,
    }
}

/// An array's header: class, complex, dimensions, name; and the elements
/// after it.
struct Array<'a> {
    class: u8,
    complex: bool,
    dims: Vec<usize>,
    name: String,
    body: Elements<'a>,
}

impl<'a> Array<'a> {
    /// The header of the array in an `miMATRIX` element's `data`.
    fn open(data: &'a [u8]) -> Result<Self, String> {
        let mut body = Elements { rest: data };
        let (_, flags) = body.required("array flags")?;
        let [class, bits, ..] = *flags else {
            return Err("truncated array flags".to_owned());
        };
        let (_, dims) = body.required("dimensions")?;
        if !dims.len().is_multiple_of(4) || dims.len() < 8 {
            return Err(format!("dimensions of {} bytes", dims.len()));
        }
        let dims = dims
            .chunks_exact(4)
            .map(|c| usize::try_from(i32::from_le_bytes([c[0], c[1], c[2], c[3]])))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| "a negative dimension".to_owned())?;
        let (_, name) = body.required("name")?;
        Ok(Self {
            class,
            complex: bits & COMPLEX != 0,
            dims,
            name: String::from_utf8_lossy(name).into_owned(),
            body,
        })
    }

    /// Rows and columns, where the array has two dimensions.
    fn matrix_dims(&self) -> Option<(usize, usize)> {
        match self.dims[..] {
            [rows, cols] => Some((rows, cols)),
            _ => None,
        }
    }

    /// Its number of entries (`None` beyond `usize`).
    fn count(&self) -> Option<usize> {
        self.dims.iter().try_fold(1usize, |n, &d| n.checked_mul(d))
    }

    /// The rows of a char array, trailing spaces dropped (a char matrix pads
    /// its shorter rows with them).
    fn char_rows(&mut self) -> Result<Vec<String>, String> {
        let (rows, cols) = self
            .matrix_dims()
            .ok_or_else(|| format!("a char array of {} dimensions", self.dims.len()))?;
        let Some((kind, data)) = self.body.next()? else {
            return Ok(Vec::new());
        };
        let chars = characters(kind, data)
            .ok_or_else(|| format!("char data stored as type {kind}, not text"))?;
        if Some(chars.len()) != rows.checked_mul(cols) {
            return Err(format!(
                "a {rows} x {cols} char array holding {} characters",
                chars.len()
            ));
        }
        if chars.is_empty() {
            return Ok(Vec::new());
        }
        // Column-major: row i is entries i, i + rows, i + 2 rows, ...
        Ok((0..rows)
            .map(|i| {
                let row: String = chars.iter().skip(i).step_by(rows).collect();
                row.trim_end_matches(' ').to_owned()
            })
            .collect())
    }

    /// A cell array of char rows, one name per cell (an empty cell is an
    /// empty name); `Err(Ok(what))` where a cell holds something else.
    fn cell_names(&mut self) -> Result<Result<Vec<String>, String>, String> {
        let count = self
            .count()
            .ok_or_else(|| "a cell array too large".to_owned())?;
        if self.dims.iter().filter(|&&d| d > 1).count() > 1 {
            let dims: Vec<String> = self.dims.iter().map(usize::to_string).collect();
            return Ok(Err(format!(
                "a {} cell array (not a vector)",
                dims.join(" x ")
            )));
        }
        let mut names = Vec::new();
        // Each cell takes at least its 8-byte tag, so the bytes bound the loop.
        for k in 0..count {
            let (kind, data) = self.body.required(&format!("cell {}", k + 1))?;
            if kind != MI_MATRIX {
                return Err(format!("cell {} is of type {kind}, not an array", k + 1));
            }
            if data.is_empty() {
                return Ok(Err("a cell array holding an empty []".to_owned()));
            }
            let mut cell = Array::open(data)?;
            if u32::from(cell.class) != MX_CHAR || cell.complex {
                return Ok(Err(format!(
                    "a cell array holding {}",
                    describe(cell.class)
                )));
            }
            let mut rows = cell.char_rows()?;
            match rows.len() {
                0 => names.push(String::new()),
                1 => names.append(&mut rows),
                n => {
                    return Ok(Err(format!(
                        "a cell array holding a char matrix of {n} rows"
                    )));
                }
            }
        }
        Ok(Ok(names))
    }

    /// The value of the array.
    fn value(mut self) -> Result<Value, String> {
        let class = self.class;
        if u32::from(class) == MX_CELL {
            return Ok(self.cell_names()?.map_or_else(Value::Unread, Value::Texts));
        }
        if u32::from(class) == MX_CHAR {
            return Ok(Value::Texts(self.char_rows()?));
        }
        if !(6..=15).contains(&class) {
            return Ok(Value::Unread(describe(class)));
        }
        if self.complex {
            return Ok(Value::Unread("a complex array".to_owned()));
        }
        let Some((rows, cols)) = self.matrix_dims() else {
            return Ok(Value::Unread(format!(
                "an array of {} dimensions",
                self.dims.len()
            )));
        };
        // An empty array may come without its (empty) real part.
        let (kind, data) = self.body.next()?.unwrap_or((MI_DOUBLE, &[]));
        let values = numbers(kind, data)
            .ok_or_else(|| format!("numbers stored as type {kind} in {} bytes", data.len()))?;
        if Some(values.len()) != rows.checked_mul(cols) {
            return Err(format!(
                "a {rows} x {cols} array holding {} numbers",
                values.len()
            ));
        }
        Ok(Value::Numbers(DMatrix::from_column_slice(
            rows, cols, &values,
        )))
    }
}

/// A variable from an `miMATRIX` element's data.
fn variable(data: &[u8]) -> Result<(String, Value), FileError> {
    let array =
        Array::open(data).map_err(|why| err("", format!("not a MATLAB level-5 .mat: {why}")))?;
    let name = array.name.clone();
    let value = array.value().map_err(|why| err(&name, why))?;
    Ok((name, value))
}

/// The variables of a `.mat` file.
pub(super) fn read(bytes: &[u8]) -> Result<Vec<(String, Value)>, FileError> {
    let bad = |why: String| err("", format!("not a MATLAB level-5 .mat: {why}"));
    if let Some(format) = unsupported_format(bytes) {
        return Err(err(
            "",
            format!("{format} is not read: save a level-5 .mat instead ({LEVEL_5})"),
        ));
    }
    if bytes.len() < HEADER {
        return Err(bad(format!(
            "{} bytes, shorter than the {HEADER}-byte header",
            bytes.len()
        )));
    }
    if &bytes[126..HEADER] != b"IM" {
        return Err(bad("no endian indicator (IM) at byte 126".to_owned()));
    }
    let mut elements = Elements {
        rest: &bytes[HEADER..],
    };
    let mut variables = Vec::new();
    // Fewer than 8 bytes left hold no element (trailing padding).
    while elements.rest.len() >= 8 {
        let Some((kind, data)) = elements.next().map_err(bad)? else {
            break;
        };
        match kind {
            MI_MATRIX => variables.push(variable(data)?),
            MI_COMPRESSED => {
                let mut inflated = Vec::new();
                flate2::read::ZlibDecoder::new(data)
                    .take(MAX_CONTROLLER_BYTES + 1)
                    .read_to_end(&mut inflated)
                    .map_err(|e| {
                        err(
                            "",
                            format!(
                                "a compressed variable (miCOMPRESSED, MATLAB's -v7 default) \
                                 does not inflate ({e}): {UNCOMPRESSED}"
                            ),
                        )
                    })?;
                if inflated.len() as u64 > MAX_CONTROLLER_BYTES {
                    return Err(err(
                        "",
                        format!(
                            "a compressed variable inflates beyond {MAX_CONTROLLER_BYTES} bytes: \
                             {UNCOMPRESSED}"
                        ),
                    ));
                }
                match (Elements { rest: &inflated }).next().map_err(bad)? {
                    Some((MI_MATRIX, data)) => variables.push(variable(data)?),
                    _ => {
                        return Err(bad("a compressed element that holds no array".to_owned()));
                    }
                }
            }
            other => return Err(bad(format!("a top-level element of type {other}"))),
        }
    }
    Ok(variables)
}
