//! Controller files: a discrete state-space controller ([`StateSpace`]) as
//! `.npz` (numpy), `.json` or `.mat` (MATLAB level 5), with the variables
//! `Ac`, `Bc`, `Cc`, `Dc` (matrices), `Ts` (scalar), optionally `cc` (the
//! state update's constant term, zeros without it), `input_names` and
//! `output_names` (text: numpy strings in `.npz`, lists in JSON; a `.mat`
//! carries numbers only, so its names come from the scenario). `dfacs
//! simulate` writes every controller it flies as `controller.npz` in this
//! form, which reads back bit for bit.

use std::io::{self, Cursor, Read, Write};
use std::path::Path;

use dfacs_analysis::control::state_space::StateSpace;
use nalgebra::{DMatrix, DVector};
use serde::Deserialize;

use crate::output::{npz, write_atomic};

/// Largest controller file read.
pub const MAX_CONTROLLER_BYTES: u64 = 256 << 20;

/// A controller read, its names possibly missing (`.mat`).
pub struct ControllerFile {
    pub controller: StateSpace,
    pub has_names: bool,
}

/// Why a controller file is refused: the variable (or none) and the reason.
#[derive(Debug, Clone, PartialEq)]
pub struct FileError {
    pub variable: String,
    pub message: String,
}

impl std::fmt::Display for FileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.variable.is_empty() {
            f.write_str(&self.message)
        } else {
            write!(f, "{}: {}", self.variable, self.message)
        }
    }
}

fn err(variable: &str, message: impl Into<String>) -> FileError {
    FileError {
        variable: variable.to_owned(),
        message: message.into(),
    }
}

/// The variables of a file, by name.
struct Variables {
    matrices: Vec<(String, DMatrix<f64>)>,
    texts: Vec<(String, Vec<String>)>,
}

impl Variables {
    fn matrix(&self, name: &str) -> Option<&DMatrix<f64>> {
        self.matrices
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, m)| m)
    }

    fn required(&self, name: &str) -> Result<&DMatrix<f64>, FileError> {
        self.matrix(name).ok_or_else(|| err(name, "missing"))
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
        let affine = match self.matrix("cc") {
            Some(v) if v.nrows() == 1 || v.ncols() == 1 => DVector::from_column_slice(v.as_slice()),
            Some(v) => {
                return Err(err(
                    "cc",
                    format!("must be a vector, got {} x {}", v.nrows(), v.ncols()),
                ));
            }
            None => DVector::zeros(n),
        };
        let names = |key: &str| {
            self.texts
                .iter()
                .find(|(k, _)| k == key)
                .map(|(_, v)| v.clone())
        };
        let (inputs, outputs) = (names("input_names"), names("output_names"));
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
            },
            has_names,
        })
    }
}

/// Reads a controller file by its extension.
pub fn read(path: &Path) -> Result<ControllerFile, FileError> {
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
    let extension = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    let variables = match extension {
        "npz" => read_npz(&bytes)?,
        "json" => read_json(&bytes)?,
        "mat" => read_mat(&bytes)?,
        _ => {
            return Err(err(
                "",
                format!(
                    "{}: a controller file is .npz, .json or .mat",
                    path.display()
                ),
            ));
        }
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
    let mut matrices = vec![
        ("Ac".to_owned(), from_rows("Ac", &j.Ac, n)?),
        ("Bc".to_owned(), from_rows("Bc", &j.Bc, m)?),
        ("Cc".to_owned(), from_rows("Cc", &j.Cc, n)?),
        ("Dc".to_owned(), from_rows("Dc", &j.Dc, m)?),
        ("Ts".to_owned(), DMatrix::from_element(1, 1, j.Ts)),
    ];
    if let Some(cc) = j.cc {
        matrices.push((
            "cc".to_owned(),
            DMatrix::from_column_slice(cc.len(), 1, &cc),
        ));
    }
    Ok(Variables {
        matrices,
        texts: vec![
            ("input_names".to_owned(), j.input_names),
            ("output_names".to_owned(), j.output_names),
        ],
    })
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

fn read_npz(bytes: &[u8]) -> Result<Variables, FileError> {
    let mut zip = zip::ZipArchive::new(Cursor::new(bytes))
        .map_err(|e| err("", format!("not an .npz (zip) archive: {e}")))?;
    let mut vars = Variables {
        matrices: Vec::new(),
        texts: Vec::new(),
    };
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
        let count: usize = shape.iter().product();
        let payload = data.get(start..).unwrap_or_default();
        if let Some(width) = descr.strip_prefix("<U") {
            let width: usize = width.parse().map_err(|_| err(&name, "bad text width"))?;
            if payload.len() < count * width * 4 {
                return Err(err(&name, "truncated text"));
            }
            let texts = payload
                .chunks_exact(width * 4)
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
            vars.texts.push((name, texts));
            continue;
        }
        if descr != "<f8" {
            return Err(err(
                &name,
                format!("must be float64 (numpy <f8) or text, got {descr}"),
            ));
        }
        if payload.len() < count * 8 {
            return Err(err(&name, "truncated data"));
        }
        let values: Vec<f64> = payload
            .chunks_exact(8)
            .take(count)
            .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
            .collect();
        let (rows, cols) = match shape.as_slice() {
            [] => (1, 1),
            [n] => (*n, 1),
            [r, c] => (*r, *c),
            _ => {
                return Err(err(
                    &name,
                    format!("has {} dimensions, at most 2", shape.len()),
                ));
            }
        };
        let matrix = if fortran {
            DMatrix::from_column_slice(rows, cols, &values)
        } else {
            DMatrix::from_row_slice(rows, cols, &values)
        };
        vars.matrices.push((name, matrix));
    }
    Ok(vars)
}

fn read_mat(bytes: &[u8]) -> Result<Variables, FileError> {
    let file = mat5::MatFile::read_bytes(bytes).map_err(|e| {
        err(
            "",
            format!("not a MATLAB level-5 .mat (save with -v6 or -v7 uncompressed): {e}"),
        )
    })?;
    let mut matrices = Vec::new();
    for array in file.arrays {
        if let mat5::Matrix::Dense(dense) = array.matrix
            && let mat5::Values::F64(values) = dense.values
        {
            matrices.push((
                array.name,
                DMatrix::from_column_slice(dense.rows, dense.cols, &values),
            ));
        }
    }
    Ok(Variables {
        matrices,
        texts: Vec::new(),
    })
}

/// Writes `controller` as `.npz` (numpy's C order; names as numpy text),
/// with `notes`, text scalars that say where it came from (ignored when
/// read).
pub fn write_npz(path: &Path, controller: &StateSpace, notes: &[(&str, String)]) -> io::Result<()> {
    let matrix = |m: &DMatrix<f64>| {
        (
            vec![m.nrows() as u64, m.ncols() as u64],
            m.transpose().as_slice().to_vec(),
        )
    };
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
    ];
    let arrays: Vec<npz::Array<'_>> = flat
        .iter()
        .map(|(name, (shape, data))| npz::Array { name, shape, data })
        .collect();
    let shapes = [
        [controller.inputs.len() as u64],
        [controller.outputs.len() as u64],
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
