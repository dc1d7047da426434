//! Controller files: a discrete state-space controller ([`StateSpace`]) as
//! `.npz` (numpy), `.json` or `.mat` (MATLAB level 5), with the variables
//! `Ac`, `Bc`, `Cc`, `Dc` (matrices), `Ts` (scalar), optionally `cc` (the
//! state update's constant term, zeros without it), `input_names` and
//! `output_names` (text: numpy strings in `.npz`, lists in JSON, a cell
//! array of char or a char matrix with one name per row in `.mat`; without
//! them the scenario names the signals; names are signal names, `F_T_1`,
//! and this release still reads the dotted `F_T.1` of earlier files),
//! optionally `state_names` (what each state is, `xhat_r_M1_1`; `xc_1`,
//! `xc_2`, ... without them), and how it flies: `saturation`
//! (each output's authority, in the output's unit; `inf`, or `null` in
//! JSON, for none) and `computation_delay` (samples between a command's
//! computation and its application). Without these two the outputs are
//! unlimited and the delay is the scenario's. `dfacs simulate` writes every
//! controller it flies as `controller.npz` in this form, saturation and
//! delay included, which flies again bit for bit.

use std::io::{self, Cursor, Read, Write};
use std::path::Path;

use dfacs_analysis::control::loop_model::MAX_COMPUTATION_DELAY;
use dfacs_analysis::control::state_space::{MAX_SIZE, StateSpace};
use dfacs_core::error::{Echo, Num};
use dfacs_scenario::{ControllerFile, FileError};
use nalgebra::{DMatrix, DVector};
use serde::Deserialize;

use crate::atomic::write_atomic;
use crate::controller_mat;
use crate::controller_value::{MAX_CONTROLLER_BYTES, Value, err};
use crate::npz;

/// The extensions of controller files, and the words that say so.
const EXTENSIONS: [&str; 3] = ["npz", "json", "mat"];
const KINDS: &str = "a controller file is .npz, .json or .mat";

/// The variables of a file, by name (the first of a name counts).
struct Variables(Vec<(String, Value)>);

impl Variables {
    fn get(&self, name: &str) -> Option<&Value> {
        self.0.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }

    fn matrix(&self, name: &str) -> Result<Option<&DMatrix<f64>>, FileError> {
        match self.get(name) {
            None => Ok(None),
            // Before anything is sized by it (`cc`'s zeros, one per row of
            // `Ac`): an empty array's dimensions cost no bytes.
            Some(Value::Numbers(m)) if m.nrows().max(m.ncols()) > MAX_SIZE => Err(err(
                name,
                format!(
                    "is {} x {}: a controller has at most {MAX_SIZE} states, inputs and outputs",
                    m.nrows(),
                    m.ncols()
                ),
            )),
            Some(Value::Numbers(m)) => Ok(Some(m)),
            Some(Value::Texts(_)) => Err(err(name, "must be numbers, got text")),
            Some(Value::Unread(what)) => Err(err(
                name,
                format!("{what} is not read: save it as a double (float64) matrix"),
            )),
        }
    }

    fn required(&self, name: &str) -> Result<&DMatrix<f64>, FileError> {
        self.matrix(name)?.ok_or_else(|| err(name, "missing"))
    }

    fn texts(&self, name: &str) -> Result<Option<Vec<String>>, FileError> {
        match self.get(name) {
            None => Ok(None),
            Some(Value::Texts(t)) => Ok(Some(t.clone())),
            Some(Value::Numbers(_)) => Err(err(name, "must be text (names), got numbers")),
            Some(Value::Unread(what)) => Err(err(
                name,
                format!(
                    "{what} is not read: save the names as a cell array of char (or a char \
                     matrix, one name per row; numpy strings in an .npz)"
                ),
            )),
        }
    }

    fn into_controller(self) -> Result<ControllerFile, FileError> {
        let ts = self.required("Ts")?;
        if ts.len() != 1 {
            return Err(err(
                "Ts",
                format!("must be a scalar, got {} values", ts.len()),
            ));
        }
        let ts = ts[0];
        let a = self.required("Ac")?.clone();
        let b = self.required("Bc")?.clone();
        let c = self.required("Cc")?.clone();
        let d = self.required("Dc")?.clone();
        let n = a.nrows();
        let affine = match self.matrix("cc")? {
            Some(v) if v.nrows() == 1 || v.ncols() == 1 => DVector::from_column_slice(v.as_slice()),
            Some(v) => {
                return Err(err(
                    "cc",
                    format!("must be a vector, got {} x {}", v.nrows(), v.ncols()),
                ));
            }
            None => DVector::zeros(n),
        };
        let saturation = self
            .matrix("saturation")?
            .map(|s| saturation(s, c.nrows()))
            .transpose()?;
        let computation_delay = self
            .matrix("computation_delay")?
            .map(computation_delay)
            .transpose()?;
        let (inputs, outputs) = (self.texts("input_names")?, self.texts("output_names")?);
        let has_names = inputs.is_some() && outputs.is_some();
        Ok(ControllerFile {
            controller: StateSpace {
                inputs: inputs.unwrap_or_default(),
                outputs: outputs.unwrap_or_default(),
                a,
                b,
                c,
                d,
                affine,
                ts,
                states: self.texts("state_names")?.unwrap_or_default(),
            },
            has_names,
            saturation,
            computation_delay,
        })
    }
}

/// `saturation`: one authority per output (rows of `Cc`), positive or inf.
fn saturation(values: &DMatrix<f64>, outputs: usize) -> Result<Vec<f64>, FileError> {
    if values.nrows() > 1 && values.ncols() > 1 {
        return Err(err(
            "saturation",
            format!(
                "must be a vector, got {} x {}",
                values.nrows(),
                values.ncols()
            ),
        ));
    }
    if values.len() != outputs {
        return Err(err(
            "saturation",
            format!(
                "gives {} values for the {outputs} outputs (rows of Cc)",
                values.len()
            ),
        ));
    }
    if let Some(k) = values.iter().position(|v| v.is_nan() || *v <= 0.0) {
        return Err(err(
            &format!("saturation[{k}]"),
            format!(
                "an authority must be positive (inf: unlimited), got {}",
                Num(values[k])
            ),
        ));
    }
    Ok(values.iter().copied().collect())
}

/// `computation_delay`: a whole number of samples within
/// [`MAX_COMPUTATION_DELAY`].
fn computation_delay(value: &DMatrix<f64>) -> Result<usize, FileError> {
    let bad = |got: String| {
        err(
            "computation_delay",
            format!(
                "must be a whole number of samples from 0 to {MAX_COMPUTATION_DELAY}, got {got}"
            ),
        )
    };
    let &[v] = value.as_slice() else {
        return Err(bad(format!("{} values", value.len())));
    };
    #[allow(clippy::cast_precision_loss)]
    if !(v >= 0.0 && v <= MAX_COMPUTATION_DELAY as f64 && v.fract() == 0.0) {
        return Err(bad(Num(v).to_string()));
    }
    // A whole number within 0..=MAX_COMPUTATION_DELAY, checked above.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    Ok(v as usize)
}

/// Reads a controller file by its extension.
pub fn read(path: &Path) -> Result<ControllerFile, FileError> {
    parse_at(path, &read_bytes(path)?)
}

/// The bytes of the controller file at `path`, its kind and size checked:
/// what [`read`] parses, for a caller that keeps them (a campaign reads
/// its controller file once and flies those bytes in every run).
pub fn read_bytes(path: &Path) -> Result<Vec<u8>, FileError> {
    extension_of(path)?;
    let file = std::fs::File::open(path)
        .map_err(|e| err("", format!("cannot read {}: {e}", path.display())))?;
    let mut bytes = Vec::new();
    file.take(MAX_CONTROLLER_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| err("", format!("cannot read {}: {e}", path.display())))?;
    if bytes.len() as u64 > MAX_CONTROLLER_BYTES {
        return Err(err(
            "",
            format!(
                "{} is larger than {MAX_CONTROLLER_BYTES} bytes",
                path.display()
            ),
        ));
    }
    Ok(bytes)
}

/// Parses `bytes` as the controller file at `path` ([`read_bytes`]'s),
/// naming the file in messages.
pub fn parse_at(path: &Path, bytes: &[u8]) -> Result<ControllerFile, FileError> {
    parse(bytes, extension_of(path)?).map_err(|e| FileError {
        message: format!("{} (in {})", e.message, path.display()),
        ..e
    })
}

/// The extension of a controller file's path, one of [`EXTENSIONS`].
fn extension_of(path: &Path) -> Result<&str, FileError> {
    let extension = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if EXTENSIONS.contains(&extension) {
        Ok(extension)
    } else {
        Err(err("", format!("{}: {KINDS}", path.display())))
    }
}

/// Reads the bytes of a controller file of `extension` (`npz`, `json`,
/// `mat`).
pub fn parse(bytes: &[u8], extension: &str) -> Result<ControllerFile, FileError> {
    let variables = match extension {
        "npz" => read_npz(bytes)?,
        "json" => read_json(bytes)?,
        "mat" => Variables(controller_mat::read(bytes)?),
        _ => return Err(err("", KINDS)),
    };
    variables.into_controller()
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
struct JsonController {
    Ac: Vec<Vec<f64>>,
    Bc: Vec<Vec<f64>>,
    Cc: Vec<Vec<f64>>,
    Dc: Vec<Vec<f64>>,
    Ts: f64,
    #[serde(default)]
    cc: Option<Vec<f64>>,
    input_names: Vec<String>,
    output_names: Vec<String>,
    #[serde(default)]
    state_names: Option<Vec<String>>,
    /// null: unlimited (JSON has no inf).
    #[serde(default)]
    saturation: Option<Vec<Option<f64>>>,
    #[serde(default)]
    computation_delay: Option<f64>,
}

/// A matrix from rows; `cols` where there are no rows to tell.
fn from_rows(name: &str, rows: &[Vec<f64>], cols: usize) -> Result<DMatrix<f64>, FileError> {
    let width = rows.first().map_or(cols, Vec::len);
    if let Some(k) = rows.iter().position(|r| r.len() != width) {
        return Err(err(
            &format!("{name}[{k}]"),
            format!("rows must have one length ({width})"),
        ));
    }
    Ok(DMatrix::from_row_iterator(
        rows.len(),
        width,
        rows.iter().flatten().copied(),
    ))
}

fn read_json(bytes: &[u8]) -> Result<Variables, FileError> {
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let j: JsonController = serde_path_to_error::deserialize(&mut de)
        .map_err(|e| err(&e.path().to_string(), e.inner().to_string()))?;
    let (n, m) = (j.Ac.len(), j.input_names.len());
    let column = |v: &[f64]| DMatrix::from_column_slice(v.len(), 1, v);
    let mut vars = vec![
        ("Ac", from_rows("Ac", &j.Ac, n)?),
        ("Bc", from_rows("Bc", &j.Bc, m)?),
        ("Cc", from_rows("Cc", &j.Cc, n)?),
        ("Dc", from_rows("Dc", &j.Dc, m)?),
        ("Ts", DMatrix::from_element(1, 1, j.Ts)),
    ];
    if let Some(cc) = j.cc {
        vars.push(("cc", column(&cc)));
    }
    if let Some(limits) = j.saturation {
        let limits: Vec<f64> = limits.iter().map(|l| l.unwrap_or(f64::INFINITY)).collect();
        vars.push(("saturation", column(&limits)));
    }
    if let Some(delay) = j.computation_delay {
        vars.push(("computation_delay", DMatrix::from_element(1, 1, delay)));
    }
    let mut vars: Vec<(String, Value)> = vars
        .into_iter()
        .map(|(name, m)| (name.to_owned(), Value::Numbers(m)))
        .collect();
    vars.push(("input_names".to_owned(), Value::Texts(j.input_names)));
    vars.push(("output_names".to_owned(), Value::Texts(j.output_names)));
    if let Some(states) = j.state_names {
        vars.push(("state_names".to_owned(), Value::Texts(states)));
    }
    Ok(Variables(vars))
}

/// The header fields of an `.npy`: descr, Fortran order, shape; and where
/// the data starts.
fn npy_header(name: &str, bytes: &[u8]) -> Result<(String, bool, Vec<usize>, usize), FileError> {
    let bad = |why: &str| err(name, format!("not a numpy array: {why}"));
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err(bad("no .npy magic"));
    }
    let (len, start) = match bytes[6] {
        1 => (usize::from(u16::from_le_bytes([bytes[8], bytes[9]])), 10),
        2 | 3 if bytes.len() >= 12 => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
        _ => return Err(bad("unknown version")),
    };
    let header = bytes
        .get(start..start + len)
        .and_then(|h| std::str::from_utf8(h).ok())
        .ok_or_else(|| bad("truncated header"))?;
    let field = |key: &str| -> Option<&str> {
        let at = header.find(&format!("'{key}':"))? + key.len() + 3;
        Some(header[at..].trim_start())
    };
    let descr = field("descr")
        .and_then(|s| s.strip_prefix('\''))
        .and_then(|s| s.split('\'').next())
        .ok_or_else(|| bad("no descr"))?
        .to_owned();
    let fortran = field("fortran_order").is_some_and(|s| s.starts_with("True"));
    let shape_text = field("shape")
        .and_then(|s| s.strip_prefix('('))
        .and_then(|s| s.split(')').next())
        .ok_or_else(|| bad("no shape"))?;
    let shape = shape_text
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<usize>().map_err(|_| bad("bad shape")))
        .collect::<Result<Vec<_>, _>>()?;
    Ok((descr, fortran, shape, start + len))
}

/// The kind (`f`, `i`, `u`) and width in bytes of a numpy number type that
/// reads as f64: little-endian floats of 4 or 8 bytes, integers of 1 to 8.
fn npy_number(descr: &str) -> Option<(u8, usize)> {
    let kind = descr
        .strip_prefix('<')
        .or_else(|| descr.strip_prefix('|'))?;
    let width = kind.get(1..)?.parse::<usize>().ok()?;
    match (*kind.as_bytes().first()?, width) {
        (b'f', 4 | 8) => Some((b'f', width)),
        (k @ (b'i' | b'u'), 1 | 2 | 4 | 8) => Some((k, width)),
        _ => None,
    }
}

/// One number of `kind` from its `bytes` (as many as its width).
fn npy_value(kind: u8, bytes: &[u8]) -> f64 {
    // Sign-extend a negative integer into the 8 bytes.
    let negative = kind == b'i' && bytes.last().is_some_and(|b| b & 0x80 != 0);
    let mut word = [if negative { 0xff } else { 0 }; 8];
    for (w, b) in word.iter_mut().zip(bytes) {
        *w = *b;
    }
    // numpy's own conversion of its integer types to float64.
    #[allow(clippy::cast_precision_loss)]
    match (kind, bytes.len()) {
        (b'f', 4) => f64::from(f32::from_le_bytes([word[0], word[1], word[2], word[3]])),
        (b'f', _) => f64::from_le_bytes(word),
        (b'i', _) => i64::from_le_bytes(word) as f64,
        _ => u64::from_le_bytes(word) as f64,
    }
}

fn read_npz(bytes: &[u8]) -> Result<Variables, FileError> {
    let mut zip = zip::ZipArchive::new(Cursor::new(bytes))
        .map_err(|e| err("", format!("not an .npz (zip) archive: {e}")))?;
    let mut vars = Vec::new();
    for i in 0..zip.len() {
        let mut entry = zip.by_index(i).map_err(|e| {
            err(
                "",
                format!("{e} (write it with numpy.savez, not savez_compressed)"),
            )
        })?;
        let name = entry
            .name()
            .map_err(|e| err("", format!("an entry's name: {e}")))?
            .trim_end_matches(".npy")
            .to_owned();
        let mut data = Vec::new();
        entry.read_to_end(&mut data).map_err(|e| {
            err(
                &name,
                format!("{e} (write it with numpy.savez, not savez_compressed)"),
            )
        })?;
        let (descr, fortran, shape, start) = npy_header(&name, &data)?;
        // Every size is checked against the bytes there before anything is
        // allocated: no product may overflow, nor exceed the data.
        let count = shape
            .iter()
            .try_fold(1usize, |n, &d| n.checked_mul(d))
            .ok_or_else(|| {
                err(
                    &name,
                    format!("its shape {shape:?} has more entries than any file holds"),
                )
            })?;
        let payload = data.get(start..).unwrap_or_default();
        if let Some(width) = descr.strip_prefix("<U") {
            let bytes = width
                .parse::<usize>()
                .ok()
                .filter(|&w| w > 0)
                .ok_or_else(|| err(&name, format!("bad text width in `{}`", Echo(&descr))))?
                .checked_mul(4)
                .ok_or_else(|| {
                    err(
                        &name,
                        format!("its text width {width} is more characters than any file holds"),
                    )
                })?;
            if count.checked_mul(bytes).is_none_or(|n| payload.len() < n) {
                return Err(err(
                    &name,
                    format!(
                        "truncated text: {count} strings of {width} characters need more than \
                         the {} bytes there",
                        payload.len()
                    ),
                ));
            }
            let texts = payload
                .chunks_exact(bytes)
                .take(count)
                .map(|chunk| {
                    chunk
                        .chunks_exact(4)
                        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                        .take_while(|&c| c != 0)
                        .map(|c| char::from_u32(c).unwrap_or('\u{fffd}'))
                        .collect()
                })
                .collect();
            vars.push((name, Value::Texts(texts)));
            continue;
        }
        let Some((kind, width)) = npy_number(&descr) else {
            let what = format!("a numpy {descr} array");
            vars.push((name, Value::Unread(what)));
            continue;
        };
        let Some(payload) = count.checked_mul(width).and_then(|n| payload.get(..n)) else {
            return Err(err(
                &name,
                format!(
                    "truncated data: {count} numbers of {width} bytes need more than the {} \
                     bytes there",
                    payload.len()
                ),
            ));
        };
        let values: Vec<f64> = payload
            .chunks_exact(width)
            .map(|c| npy_value(kind, c))
            .collect();
        let (rows, cols) = match shape.as_slice() {
            [] => (1, 1),
            [n] => (*n, 1),
            [r, c] => (*r, *c),
            _ => {
                let what = format!("an array of {} dimensions", shape.len());
                vars.push((name, Value::Unread(what)));
                continue;
            }
        };
        let matrix = if fortran {
            DMatrix::from_column_slice(rows, cols, &values)
        } else {
            DMatrix::from_row_slice(rows, cols, &values)
        };
        vars.push((name, Value::Numbers(matrix)));
    }
    Ok(Variables(vars))
}

/// Writes `controller` as `.npz` (numpy's C order; names as numpy text)
/// with its flight: each output's authority `saturation` (inf: unlimited)
/// and the `computation_delay` in samples; and `notes`, text scalars that
/// say where it came from (ignored when read).
pub fn write_npz(
    path: &Path,
    controller: &StateSpace,
    saturation: &[f64],
    computation_delay: usize,
    notes: &[(&str, String)],
) -> io::Result<()> {
    let matrix = |m: &DMatrix<f64>| {
        (
            vec![m.nrows() as u64, m.ncols() as u64],
            m.transpose().as_slice().to_vec(),
        )
    };
    // A delay is at most MAX_COMPUTATION_DELAY: exact as a double.
    #[allow(clippy::cast_precision_loss)]
    let delay = computation_delay as f64;
    let flat = [
        ("Ac", matrix(&controller.a)),
        ("Bc", matrix(&controller.b)),
        ("Cc", matrix(&controller.c)),
        ("Dc", matrix(&controller.d)),
        (
            "cc",
            (
                vec![controller.affine.len() as u64],
                controller.affine.as_slice().to_vec(),
            ),
        ),
        ("Ts", (Vec::new(), vec![controller.ts])),
        (
            "saturation",
            (vec![saturation.len() as u64], saturation.to_vec()),
        ),
        ("computation_delay", (Vec::new(), vec![delay])),
    ];
    let arrays: Vec<npz::Array<'_>> = flat
        .iter()
        .map(|(name, (shape, data))| npz::Array { name, shape, data })
        .collect();
    let shapes = [
        [controller.inputs.len() as u64],
        [controller.outputs.len() as u64],
        [controller.states.len() as u64],
    ];
    let note_values: Vec<[String; 1]> = notes.iter().map(|(_, v)| [v.clone()]).collect();
    let mut texts = vec![
        npz::Text {
            name: "input_names",
            shape: &shapes[0],
            values: &controller.inputs,
        },
        npz::Text {
            name: "output_names",
            shape: &shapes[1],
            values: &controller.outputs,
        },
    ];
    // Unnamed states stay unnamed (`xc_1`, ... when shown).
    if !controller.states.is_empty() {
        texts.push(npz::Text {
            name: "state_names",
            shape: &shapes[2],
            values: &controller.states,
        });
    }
    texts.extend(
        notes
            .iter()
            .zip(&note_values)
            .map(|((name, _), value)| npz::Text {
                name,
                shape: &[],
                values: value,
            }),
    );
    write_atomic(path, |out| {
        let mut buffer = Cursor::new(Vec::new());
        npz::write(&mut buffer, &arrays, &texts)?;
        out.write_all(buffer.get_ref())
    })
}
