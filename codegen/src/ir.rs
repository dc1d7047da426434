//! Reads and validates the IR (codegen/IR.md, format version 2): the model's
//! functions, and the folder of them with its layout. Everything the emitter
//! relies on is checked here, so emission cannot fail on a file that passed.

use std::path::Path;

use serde::Deserialize;

use crate::envelope::{check_format, check_provenance, constant, json_error};
use crate::error::{Error, bail};
use crate::ident;
use crate::layout::Layout;
use crate::ops::Op;

/// The `format` every function file declares.
pub const FORMAT: &str = "dfacs-ir";
pub use crate::envelope::FORMAT_VERSION;
/// The layout's file in an IR folder.
pub const LAYOUT_FILE: &str = "layout.json";

/// One validated IR file.
#[derive(Clone, Debug, PartialEq)]
pub struct Function {
    /// CasADi that produced the graph (`3.8.2`); the same in every file of a folder.
    pub casadi_version: String,
    /// SHA-256 (hex) over the derive sources; the same in every file of a folder.
    pub derive_sha256: String,
    /// The function's name (`rhs`, `jac_x`), a lower-case Rust identifier.
    pub name: String,
    /// What it computes, one line (the emitted function's doc).
    pub doc: String,
    /// Its inputs in call order, each one of the layout's vectors.
    pub inputs: Vec<Input>,
    /// Its outputs in order, each a compressed-column sparse matrix.
    pub outputs: Vec<Output>,
    /// Number of work registers; each is written by exactly one instruction.
    pub n_work: usize,
    /// The instructions in execution order.
    pub instructions: Vec<Instr>,
}

/// An input of the function: its names and blocks are the layout's.
#[derive(Clone, Debug, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Input {
    /// The layout vector it is (`x`).
    pub name: String,
    /// Number of entries, equal to the layout vector's size.
    pub size: usize,
}

/// A compressed-column sparse output.
#[derive(Clone, Debug, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// The output's name (`jac_x`).
    pub name: String,
    /// Number of rows.
    pub nrow: usize,
    /// Number of columns.
    pub ncol: usize,
    /// Column starts into `row` (`ncol + 1` entries, the last `nnz`).
    pub colind: Vec<usize>,
    /// Row of each nonzero, sorted within each column.
    pub row: Vec<usize>,
}

impl Output {
    /// Number of structural nonzeros.
    pub fn nnz(&self) -> usize {
        self.row.len()
    }
}

/// One instruction; register, input, output and nonzero indices are in range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Instr {
    /// Register `out` = nonzero `nz` of input `input`.
    Input {
        /// The register written.
        out: usize,
        /// Index of the input in the function's inputs.
        input: usize,
        /// Index of the entry within that input.
        nz: usize,
    },
    /// Nonzero `nz` of output `output` = register `arg`.
    Output {
        /// The register read.
        arg: usize,
        /// Index of the output in the function's outputs.
        output: usize,
        /// Index of the nonzero within that output.
        nz: usize,
    },
    /// Register `out` = the constant `value`.
    Const {
        /// The register written.
        out: usize,
        /// The constant, exact (read from its bit pattern).
        value: f64,
    },
    /// Register `out` = `op(a)`.
    Unary {
        /// The operation.
        op: crate::ops::UnaryOp,
        /// The register written.
        out: usize,
        /// The operand's register.
        a: usize,
    },
    /// Register `out` = `op(a, b)`.
    Binary {
        /// The operation.
        op: crate::ops::BinaryOp,
        /// The register written.
        out: usize,
        /// The first operand's register.
        a: usize,
        /// The second operand's register.
        b: usize,
    },
}

impl Instr {
    /// The register written, if any.
    pub fn out(&self) -> Option<usize> {
        match *self {
            Instr::Input { out, .. }
            | Instr::Const { out, .. }
            | Instr::Unary { out, .. }
            | Instr::Binary { out, .. } => Some(out),
            Instr::Output { .. } => None,
        }
    }

    /// The registers read.
    pub fn args(&self) -> Vec<usize> {
        match *self {
            Instr::Input { .. } | Instr::Const { .. } => vec![],
            Instr::Output { arg, .. } => vec![arg],
            Instr::Unary { a, .. } => vec![a],
            Instr::Binary { a, b, .. } => vec![a, b],
        }
    }

    /// An arithmetic op (not an input, output or constant load).
    pub fn is_op(&self) -> bool {
        matches!(self, Instr::Unary { .. } | Instr::Binary { .. })
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFunction {
    format: String,
    format_version: u64,
    casadi_version: String,
    derive_sha256: String,
    name: String,
    doc: String,
    inputs: Vec<Input>,
    outputs: Vec<Output>,
    n_work: usize,
    instructions: Vec<RawInstr>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInstr {
    op: String,
    out: Option<usize>,
    input: Option<usize>,
    nz: Option<usize>,
    arg: Option<usize>,
    output: Option<usize>,
    args: Option<Vec<usize>>,
    bits: Option<String>,
    value: Option<String>,
}

/// Parses and validates one IR file's bytes; errors are not yet prefixed
/// with the file name.
pub fn parse(bytes: &[u8]) -> Result<Function, Error> {
    check_format(bytes, FORMAT)?;
    let raw: RawFunction = serde_json::from_slice(bytes).map_err(json_error)?;
    debug_assert!(raw.format == FORMAT && raw.format_version == FORMAT_VERSION);
    check_header(&raw)?;
    for input in &raw.inputs {
        check_input(input).map_err(|e| e.context(format!("input {:?}", input.name)))?;
    }
    for output in &raw.outputs {
        check_output(output).map_err(|e| e.context(format!("output {:?}", output.name)))?;
    }
    check_distinct_names(&raw)?;
    let instructions = raw
        .instructions
        .iter()
        .enumerate()
        .map(|(k, ins)| convert(ins).map_err(|e| e.context(format!("instruction {k}"))))
        .collect::<Result<Vec<_>, _>>()?;
    check_dataflow(&raw.inputs, &raw.outputs, raw.n_work, &instructions)?;
    Ok(Function {
        casadi_version: raw.casadi_version,
        derive_sha256: raw.derive_sha256,
        name: raw.name,
        doc: raw.doc,
        inputs: raw.inputs,
        outputs: raw.outputs,
        n_work: raw.n_work,
        instructions,
    })
}

fn check_header(raw: &RawFunction) -> Result<(), Error> {
    check_provenance(&raw.derive_sha256, &raw.casadi_version)?;
    if raw.doc.trim().is_empty() || raw.doc.chars().any(|c| c.is_control() && c != '\n') {
        bail!("doc is empty or has control characters");
    }
    ident::check_snake("function name", &raw.name)
}

fn check_input(input: &Input) -> Result<(), Error> {
    ident::check_snake("input name", &input.name)?;
    if input.size == 0 {
        bail!("size is 0");
    }
    Ok(())
}

fn check_output(output: &Output) -> Result<(), Error> {
    ident::check_snake("output name", &output.name)?;
    if output.colind.len().checked_sub(1) != Some(output.ncol) {
        bail!(
            "colind has {} entries, expected ncol + 1 = {}",
            output.colind.len(),
            u128::from(output.ncol as u64) + 1
        );
    }
    if output.colind[0] != 0 || output.colind[output.ncol] != output.row.len() {
        bail!(
            "colind must run from 0 to nnz = {} (row entries), got {}..{}",
            output.row.len(),
            output.colind[0],
            output.colind[output.ncol]
        );
    }
    // All of colind first: then every column's range lies within `row`.
    if let Some(col) = output.colind.windows(2).position(|b| b[0] > b[1]) {
        bail!("colind decreases at column {col}");
    }
    for (col, bounds) in output.colind.windows(2).enumerate() {
        let rows = &output.row[bounds[0]..bounds[1]];
        if let Some(&r) = rows.iter().find(|&&r| r >= output.nrow) {
            bail!("column {col}: row {r} out of range 0..{}", output.nrow);
        }
        if rows.windows(2).any(|w| w[0] >= w[1]) {
            bail!("column {col}: rows are not strictly increasing");
        }
    }
    Ok(())
}

/// Inputs and outputs become parameters of one function: no two may share a
/// name, nor look like a work register.
fn check_distinct_names(raw: &RawFunction) -> Result<(), Error> {
    let mut seen: Vec<&str> = Vec::new();
    let names = raw.inputs.iter().map(|i| &i.name);
    for name in names.chain(raw.outputs.iter().map(|o| &o.name)) {
        if seen.contains(&name.as_str()) {
            bail!("two inputs/outputs are named {name:?}");
        }
        if ident::is_register_name(name) {
            bail!("input/output name {name:?} clashes with the work registers w0, w1, ...");
        }
        seen.push(name);
    }
    Ok(())
}

/// Checks that an instruction has exactly the keys its op needs, and types it.
fn convert(raw: &RawInstr) -> Result<Instr, Error> {
    let present: Vec<&str> = [
        ("out", raw.out.is_some()),
        ("input", raw.input.is_some()),
        ("nz", raw.nz.is_some()),
        ("arg", raw.arg.is_some()),
        ("output", raw.output.is_some()),
        ("args", raw.args.is_some()),
        ("bits", raw.bits.is_some()),
        ("value", raw.value.is_some()),
    ]
    .iter()
    .filter(|(_, is)| *is)
    .map(|(key, _)| *key)
    .collect();
    let expect = |keys: &[&str]| -> Result<(), Error> {
        if present != keys {
            bail!(
                "{} needs the keys {keys:?} besides \"op\", found {present:?}",
                raw.op
            );
        }
        Ok(())
    };
    let op = match raw.op.as_str() {
        "OP_INPUT" => {
            expect(&["out", "input", "nz"])?;
            return Ok(Instr::Input {
                out: raw.out.unwrap_or_default(),
                input: raw.input.unwrap_or_default(),
                nz: raw.nz.unwrap_or_default(),
            });
        }
        "OP_OUTPUT" => {
            expect(&["nz", "arg", "output"])?;
            return Ok(Instr::Output {
                arg: raw.arg.unwrap_or_default(),
                output: raw.output.unwrap_or_default(),
                nz: raw.nz.unwrap_or_default(),
            });
        }
        "OP_CONST" => {
            expect(&["out", "bits", "value"])?;
            let value = constant(
                raw.bits.as_deref().unwrap_or_default(),
                raw.value.as_deref().unwrap_or_default(),
            )?;
            return Ok(Instr::Const {
                out: raw.out.unwrap_or_default(),
                value,
            });
        }
        name => match Op::from_name(name) {
            Some(op) => op,
            None => bail!("unknown op {name:?}"),
        },
    };
    expect(&["out", "args"])?;
    let out = raw.out.unwrap_or_default();
    let args = raw.args.as_deref().unwrap_or_default();
    match (op, args) {
        (Op::Unary(op), &[a]) => Ok(Instr::Unary { op, out, a }),
        (Op::Binary(op), &[a, b]) => Ok(Instr::Binary { op, out, a, b }),
        _ => bail!(
            "{} takes {} argument(s), got {}",
            op.name(),
            op.arity(),
            args.len()
        ),
    }
}

/// Every register is written once before it is read, every output nonzero
/// written exactly once, and all indices are in range.
fn check_dataflow(
    inputs: &[Input],
    outputs: &[Output],
    n_work: usize,
    instructions: &[Instr],
) -> Result<(), Error> {
    // Bounds n_work before allocating for it.
    if n_work > instructions.len() {
        bail!(
            "n_work is {n_work}, more than the {} instructions that could write registers",
            instructions.len()
        );
    }
    let mut written = vec![false; n_work];
    let mut output_written: Vec<Vec<bool>> = outputs.iter().map(|o| vec![false; o.nnz()]).collect();
    for (k, ins) in instructions.iter().enumerate() {
        let fail = |msg: String| Err(Error::new(format!("instruction {k} ({ins:?}): {msg}")));
        for a in ins.args() {
            if a >= n_work {
                return fail(format!("reads register {a}, n_work is {n_work}"));
            }
            if !written[a] {
                return fail(format!("reads register {a} before it is written"));
            }
        }
        match *ins {
            Instr::Input { input, nz, .. } => match inputs.get(input) {
                None => return fail(format!("input {input} out of range 0..{}", inputs.len())),
                Some(i) if nz >= i.size => {
                    return fail(format!(
                        "nz {nz} out of range 0..{} of input {:?}",
                        i.size, i.name
                    ));
                }
                Some(_) => {}
            },
            Instr::Output { output, nz, .. } => match output_written.get_mut(output) {
                None => return fail(format!("output {output} out of range 0..{}", outputs.len())),
                Some(nzs) if nz >= nzs.len() => {
                    return fail(format!(
                        "nz {nz} out of range 0..{} of output {:?}",
                        nzs.len(),
                        outputs[output].name
                    ));
                }
                Some(nzs) if nzs[nz] => {
                    return fail(format!(
                        "writes nonzero {nz} of output {:?} a second time",
                        outputs[output].name
                    ));
                }
                Some(nzs) => nzs[nz] = true,
            },
            _ => {}
        }
        if let Some(out) = ins.out() {
            if out >= n_work {
                return fail(format!("writes register {out}, n_work is {n_work}"));
            }
            if written[out] {
                return fail(format!("writes register {out} a second time"));
            }
            written[out] = true;
        }
    }
    if let Some(r) = written.iter().position(|w| !w) {
        bail!("register {r} of n_work = {n_work} is never written");
    }
    for (output, nzs) in outputs.iter().zip(&output_written) {
        if let Some(nz) = nzs.iter().position(|w| !w) {
            bail!("nonzero {nz} of output {:?} is never written", output.name);
        }
    }
    Ok(())
}

/// One IR file as read from disk.
#[derive(Clone, Debug, PartialEq)]
pub struct IrFile {
    /// The file name, e.g. `rhs.json`.
    pub file_name: String,
    /// SHA-256 (hex) of the file's bytes.
    pub sha256: String,
    /// The function the file holds, validated against the folder's layout.
    pub function: Function,
}

/// A model's IR folder: its layout and its functions.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// The folder's `layout.json`, validated.
    pub layout: Layout,
    /// SHA-256 (hex) of `layout.json`'s bytes.
    pub layout_sha256: String,
    /// The functions, sorted by file name.
    pub functions: Vec<IrFile>,
}

impl Model {
    /// SHA-256 (hex) over every file of the folder, sorted by name, each as
    /// `name\0sha256-hex\0`: one hash for the whole IR.
    pub fn ir_sha256(&self) -> String {
        let mut files: Vec<(&str, &str)> = self
            .functions
            .iter()
            .map(|f| (f.file_name.as_str(), f.sha256.as_str()))
            .collect();
        files.push((LAYOUT_FILE, &self.layout_sha256));
        files.sort_unstable();
        let mut text = Vec::new();
        for (name, sha) in files {
            text.extend_from_slice(name.as_bytes());
            text.push(0);
            text.extend_from_slice(sha.as_bytes());
            text.push(0);
        }
        hex_sha256(&text)
    }
}

/// Reads `layout.json` and every other `*.json` in `dir` (the functions,
/// sorted by name), and checks that they describe one model: each function
/// takes the layout's inputs, all come from the same CasADi and derive run.
pub fn read_dir(dir: &Path) -> Result<Model, Error> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| Error::new(format!("{}: cannot list the IR folder: {e}", dir.display())))?;
    let mut paths = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| Error::new(format!("{}: {e}", dir.display())))?;
        let path = entry.path();
        let is_layout = path.file_name().is_some_and(|n| n == LAYOUT_FILE);
        if path.extension().is_some_and(|ext| ext == "json") && path.is_file() && !is_layout {
            paths.push(path);
        }
    }
    paths.sort();
    if paths.is_empty() {
        bail!("{}: no function IR files (*.json)", dir.display());
    }
    let layout_path = dir.join(LAYOUT_FILE);
    let in_layout = |e: Error| e.context(layout_path.display());
    let bytes = std::fs::read(&layout_path)
        .map_err(|e| in_layout(Error::new(format!("cannot read: {e}"))))?;
    let layout = crate::layout::parse(&bytes).map_err(in_layout)?;
    let functions = paths
        .iter()
        .map(|path| read_file(path))
        .collect::<Result<Vec<_>, _>>()?;
    check_consistent(dir, &layout, &functions)?;
    Ok(Model {
        layout,
        layout_sha256: hex_sha256(&bytes),
        functions,
    })
}

/// Reads and validates one function's IR file; its `name` must be its file stem.
pub fn read_file(path: &Path) -> Result<IrFile, Error> {
    let in_file = |e: Error| e.context(path.display());
    let bytes =
        std::fs::read(path).map_err(|e| in_file(Error::new(format!("cannot read: {e}"))))?;
    let function = parse(&bytes).map_err(in_file)?;
    let file_name = path
        .file_name()
        .and_then(|n| n.to_str())
        .map(str::to_owned)
        .ok_or_else(|| in_file(Error::new("file name is not UTF-8")))?;
    if file_name != format!("{}.json", function.name) {
        return Err(in_file(Error::new(format!(
            "function name {:?} does not match the file name",
            function.name
        ))));
    }
    Ok(IrFile {
        file_name,
        sha256: hex_sha256(&bytes),
        function,
    })
}

/// Every function takes the layout's vectors, in order, and comes from the
/// same derive run and CasADi as the layout.
pub fn check_consistent(dir: &Path, layout: &Layout, files: &[IrFile]) -> Result<(), Error> {
    for file in files {
        let f = &file.function;
        let inputs: Vec<(&str, usize)> =
            f.inputs.iter().map(|i| (i.name.as_str(), i.size)).collect();
        let vectors: Vec<(&str, usize)> = layout
            .vectors
            .iter()
            .map(|v| (v.name.as_str(), v.size))
            .collect();
        let differs = if inputs != vectors {
            Some("inputs (names or sizes)")
        } else if f.casadi_version != layout.casadi_version {
            Some("casadi_version")
        } else if f.derive_sha256 != layout.derive_sha256 {
            Some("derive_sha256 (stale IR: rerun the derivation)")
        } else {
            None
        };
        if let Some(what) = differs {
            bail!(
                "{}: {what} differ from those of {LAYOUT_FILE}",
                dir.join(&file.file_name).display()
            );
        }
    }
    Ok(())
}

/// SHA-256 of `bytes` as 64 lower-case hex digits.
pub(crate) fn hex_sha256(bytes: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}
