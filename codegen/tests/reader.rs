//! The IR reader rejects every malformed file with a one-line message that
//! says what is wrong (and, through read_file/read_dir, in which file).

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "test helpers outside #[test] functions: a failed test is a panic"
)]

use std::path::{Path, PathBuf};

use dfacs_codegen::ir::{self, Instr};
use serde_json::{Value, json};

const TOY: &str = include_str!("fixtures/ir/rhs.json");

fn toy() -> Value {
    serde_json::from_str(TOY).expect("fixture is JSON")
}

/// The error for `ir`, which must be rejected.
fn rejected(ir: &Value) -> String {
    let bytes = serde_json::to_vec(ir).expect("serializes");
    match ir::parse(&bytes) {
        Ok(_) => panic!("accepted: {ir}"),
        Err(e) => {
            let message = e.to_string();
            assert!(!message.contains('\n'), "not one line: {message}");
            message
        }
    }
}

fn assert_rejected(ir: &Value, needle: &str) {
    let message = rejected(ir);
    assert!(
        message.contains(needle),
        "{message:?} does not contain {needle:?}"
    );
}

fn instructions(ir: &mut Value) -> &mut Vec<Value> {
    ir["instructions"].as_array_mut().expect("instructions")
}

#[test]
fn accepts_the_toy_with_exact_constants() {
    let f = ir::parse(TOY.as_bytes()).expect("valid");
    assert_eq!(f.name, "rhs");
    assert_eq!(f.n_work, 15);
    assert_eq!(f.instructions.len(), 18);
    assert_eq!(f.instructions[4], Instr::Const { out: 4, value: 1.5 });
    assert_eq!((f.inputs[1].name.as_str(), f.inputs[1].size), ("x", 3));
    assert_eq!(f.outputs[0].nnz(), 3);
}

#[test]
fn rejects_other_formats_and_versions() {
    let mut ir = toy();
    ir["format_version"] = json!(3);
    // Reported as a version mismatch even with keys that version 2 lacks.
    ir["new_key"] = json!(true);
    assert_rejected(&ir, "format_version is 3, this dfacs-codegen reads only 2");
    let mut ir = toy();
    ir["format"] = json!("casadi");
    assert_rejected(&ir, "format is \"casadi\"");
}

#[test]
fn rejects_unknown_fields() {
    let mut ir = toy();
    ir["extra"] = json!(1);
    assert_rejected(&ir, "unknown field `extra`");
    let mut ir = toy();
    ir["inputs"][1]["unit"] = json!("m");
    assert_rejected(&ir, "unknown field `unit`");
    let mut ir = toy();
    instructions(&mut ir)[1]["comment"] = json!("x");
    assert_rejected(&ir, "unknown field `comment`");
    let mut ir = toy();
    ir.as_object_mut().unwrap().remove("doc");
    assert_rejected(&ir, "missing field `doc`");
}

#[test]
fn rejects_unknown_ops_naming_op_and_index() {
    let mut ir = toy();
    instructions(&mut ir)[1]["op"] = json!("OP_CALL");
    assert_rejected(&ir, "instruction 1: unknown op \"OP_CALL\"");
    let mut ir = toy();
    instructions(&mut ir)[3]["op"] = json!(23);
    assert_rejected(&ir, "invalid type");
}

#[test]
fn rejects_wrong_keys_and_arity() {
    let mut ir = toy();
    instructions(&mut ir)[1]["nz"] = json!(0);
    assert_rejected(
        &ir,
        "instruction 1: OP_SIN needs the keys [\"out\", \"args\"]",
    );
    let mut ir = toy();
    instructions(&mut ir)[1]["args"] = json!([0, 0]);
    assert_rejected(&ir, "instruction 1: OP_SIN takes 1 argument(s), got 2");
    let mut ir = toy();
    instructions(&mut ir)[0]
        .as_object_mut()
        .unwrap()
        .remove("nz");
    assert_rejected(&ir, "instruction 0: OP_INPUT needs the keys");
}

#[test]
fn rejects_out_of_range_indices() {
    let cases = [
        (0, "input", json!(3), "input 3 out of range 0..3"),
        (0, "nz", json!(3), "nz 3 out of range 0..3 of input \"x\""),
        (5, "nz", json!(1), "nz 1 out of range 0..1 of input \"t\""),
        (8, "output", json!(1), "output 1 out of range 0..1"),
        (
            8,
            "nz",
            json!(3),
            "nz 3 out of range 0..3 of output \"xdot\"",
        ),
        (1, "args", json!([99]), "reads register 99, n_work is 15"),
        (1, "out", json!(15), "writes register 15, n_work is 15"),
        (0, "nz", json!(-1), "invalid value"),
    ];
    for (k, key, value, needle) in cases {
        let mut ir = toy();
        instructions(&mut ir)[k][key] = value;
        assert_rejected(&ir, needle);
    }
}

#[test]
fn rejects_read_before_write() {
    let mut ir = toy();
    instructions(&mut ir)[1]["args"] = json!([2]); // w2 is written by instruction 2
    assert_rejected(&ir, "instruction 1 (");
    assert_rejected(&ir, "reads register 2 before it is written");
}

#[test]
fn rejects_double_writes() {
    let mut ir = toy();
    instructions(&mut ir)[2]["out"] = json!(0);
    assert_rejected(&ir, "writes register 0 a second time");
    let mut ir = toy();
    instructions(&mut ir)[13]["nz"] = json!(0); // xdot[0] again, xdot[1] never
    assert_rejected(&ir, "writes nonzero 0 of output \"xdot\" a second time");
}

#[test]
fn rejects_missing_writes() {
    let mut ir = toy();
    instructions(&mut ir).remove(13); // the store of xdot[1]
    assert_rejected(&ir, "nonzero 1 of output \"xdot\" is never written");
    let mut ir = toy();
    ir["n_work"] = json!(16);
    assert_rejected(&ir, "register 15 of n_work = 16 is never written");
    ir["n_work"] = json!(1_u64 << 40);
    assert_rejected(
        &ir,
        "n_work is 1099511627776, more than the 18 instructions",
    );
}

#[test]
fn rejects_inconsistent_sparsity() {
    let cases = [
        (
            json!({"colind": [0, 3, 3]}),
            "colind has 3 entries, expected ncol + 1 = 2",
        ),
        (
            json!({"colind": [0, 2]}),
            "colind must run from 0 to nnz = 3",
        ),
        (
            json!({"row": [0, 2, 1]}),
            "column 0: rows are not strictly increasing",
        ),
        (
            json!({"row": [0, 1, 3]}),
            "column 0: row 3 out of range 0..3",
        ),
        (
            json!({"name": "Xdot"}),
            "output name \"Xdot\" is not a lower-case Rust identifier",
        ),
        (json!({"name": "x"}), "two inputs/outputs are named \"x\""),
        (json!({"name": "w3"}), "clashes with the work registers"),
    ];
    for (patch, needle) in cases {
        let mut ir = toy();
        for (key, value) in patch.as_object().unwrap() {
            ir["outputs"][0][key] = value.clone();
        }
        assert_rejected(&ir, needle);
    }
    let mut ir = toy();
    ir["outputs"][0] =
        json!({"name": "xdot", "nrow": 3, "ncol": 2, "colind": [0, 2, 1], "row": [0, 1, 2]});
    assert_rejected(&ir, "colind must run from 0 to nnz");
    // Would index past `row` if not caught before the columns are read.
    let mut ir = toy();
    ir["outputs"][0] =
        json!({"name": "xdot", "nrow": 3, "ncol": 2, "colind": [0, 5, 3], "row": [0, 1, 2]});
    assert_rejected(&ir, "colind decreases at column 1");
}

#[test]
fn rejects_bad_inputs() {
    let cases = [
        (json!({"size": 0}), "input \"x\": size is 0"),
        (
            json!({"name": "type"}),
            "input name \"type\" is not a lower-case Rust identifier",
        ),
        (json!({"elements": ["a"]}), "unknown field `elements`"),
    ];
    for (patch, needle) in cases {
        let mut ir = toy();
        for (key, value) in patch.as_object().unwrap() {
            ir["inputs"][1][key] = value.clone();
        }
        assert_rejected(&ir, needle);
    }
}

#[test]
fn rejects_bad_constants_and_header_fields() {
    let mut ir = toy();
    instructions(&mut ir)[4]["bits"] = json!("3FF8000000000000");
    assert_rejected(
        &ir,
        "instruction 4: bits \"3FF8000000000000\" is not 16 lower-case hex digits",
    );
    let mut ir = toy();
    instructions(&mut ir)[4]["value"] = json!("2.5");
    assert_rejected(
        &ir,
        "value \"2.5\" disagrees with bits 3ff8000000000000 (1.5)",
    );
    let mut ir = toy();
    ir["derive_sha256"] = json!("abc");
    assert_rejected(&ir, "derive_sha256 \"abc\" is not 64 lower-case hex digits");
    let mut ir = toy();
    ir["name"] = json!("rhs-2");
    assert_rejected(&ir, "function name \"rhs-2\"");
    let mut ir = toy();
    ir["doc"] = json!(" ");
    assert_rejected(&ir, "doc is empty");
    let mut ir = toy();
    ir["n_work"] = json!(1.5);
    assert_rejected(&ir, "invalid type: floating point");
}

#[test]
fn rejects_json_syntax_errors_with_position() {
    let message = ir::parse(b"{\"format\": \"dfacs-ir\",,}")
        .unwrap_err()
        .to_string();
    assert!(message.contains("line 1 column"), "{message}");
}

fn layout() -> Value {
    serde_json::from_str(include_str!("fixtures/ir/layout.json")).unwrap()
}

/// A folder of IR files; the toy layout comes with them unless one is given.
fn scratch(name: &str, files: &[(&str, &Value)]) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    if !files.iter().any(|(f, _)| *f == ir::LAYOUT_FILE) {
        std::fs::write(
            dir.join(ir::LAYOUT_FILE),
            serde_json::to_vec(&layout()).unwrap(),
        )
        .unwrap();
    }
    for (file, ir) in files {
        std::fs::write(dir.join(file), serde_json::to_vec(ir).unwrap()).unwrap();
    }
    dir
}

fn jac_x() -> Value {
    serde_json::from_str(include_str!("fixtures/ir/jac_x.json")).unwrap()
}

#[test]
fn read_dir_names_the_file() {
    let mut bad = jac_x();
    instructions(&mut bad)[2]["op"] = json!("OP_CALL");
    let dir = scratch(
        "names_the_file",
        &[("rhs.json", &toy()), ("jac_x.json", &bad)],
    );
    let message = ir::read_dir(&dir).unwrap_err().to_string();
    let expected = format!(
        "{}: instruction 2: unknown op \"OP_CALL\"",
        dir.join("jac_x.json").display()
    );
    assert_eq!(message, expected);

    let mut bad_layout = layout();
    bad_layout["vectors"][1]["blocks"][2]["kind"] = json!("vector");
    let dir = scratch(
        "names_the_layout",
        &[("rhs.json", &toy()), ("layout.json", &bad_layout)],
    );
    let message = ir::read_dir(&dir).unwrap_err().to_string();
    assert!(
        message.starts_with(&format!(
            "{}: vector \"x\": block \"b\"",
            dir.join("layout.json").display()
        )),
        "{message}"
    );
}

#[test]
fn read_dir_reads_sorted_and_checks_file_names() {
    let dir = scratch("sorted", &[("rhs.json", &toy()), ("jac_x.json", &jac_x())]);
    std::fs::write(dir.join("notes.txt"), "not IR").unwrap();
    let model = ir::read_dir(&dir).unwrap();
    let names: Vec<&str> = model
        .functions
        .iter()
        .map(|f| f.file_name.as_str())
        .collect();
    assert_eq!(names, ["jac_x.json", "rhs.json"]);
    assert_eq!(model.layout.vectors.len(), 3);

    let dir = scratch("misnamed", &[("other.json", &toy())]);
    let message = ir::read_dir(&dir).unwrap_err().to_string();
    assert!(
        message.ends_with("other.json: function name \"rhs\" does not match the file name"),
        "{message}"
    );

    let dir = scratch("empty", &[]);
    assert!(
        ir::read_dir(&dir)
            .unwrap_err()
            .to_string()
            .contains("no function IR files")
    );
    let dir = scratch("no_layout", &[("rhs.json", &toy())]);
    std::fs::remove_file(dir.join(ir::LAYOUT_FILE)).unwrap();
    let message = ir::read_dir(&dir).unwrap_err().to_string();
    assert!(message.contains("layout.json: cannot read"), "{message}");
    let missing = ir::read_dir(&dir.join("missing")).unwrap_err().to_string();
    assert!(missing.contains("cannot list the IR folder"), "{missing}");
}

#[test]
fn read_dir_rejects_inconsistent_inputs() {
    for (key, value) in [("name", json!("y")), ("size", json!(4))] {
        let mut other = jac_x();
        other["inputs"][1][key] = value;
        let dir = scratch(
            "inconsistent",
            &[("rhs.json", &toy()), ("jac_x.json", &other)],
        );
        let message = ir::read_dir(&dir).unwrap_err().to_string();
        let expected = format!(
            "{}: inputs (names or sizes) differ from those of layout.json",
            dir.join("jac_x.json").display()
        );
        assert_eq!(message, expected, "{key}");
    }
    let mut stale = jac_x();
    stale["derive_sha256"] = json!("1".repeat(64));
    let dir = scratch("stale", &[("rhs.json", &toy()), ("jac_x.json", &stale)]);
    let message = ir::read_dir(&dir).unwrap_err().to_string();
    assert!(message.contains("derive_sha256 (stale IR"), "{message}");
}

/// Every integer of the toy, jac_x and the layout set to each of a few
/// values: the readers and the emitters answer Ok or Err, never panic.
#[test]
fn never_panics_on_perturbed_integers() {
    fn integer_paths(value: &Value, path: &mut Vec<Value>, out: &mut Vec<Vec<Value>>) {
        match value {
            Value::Number(_) => out.push(path.clone()),
            Value::Array(items) => {
                for (k, item) in items.iter().enumerate() {
                    path.push(json!(k));
                    integer_paths(item, path, out);
                    path.pop();
                }
            }
            Value::Object(map) => {
                for (key, item) in map {
                    path.push(json!(key));
                    integer_paths(item, path, out);
                    path.pop();
                }
            }
            _ => {}
        }
    }
    fn at<'a>(value: &'a mut Value, path: &[Value]) -> &'a mut Value {
        path.iter().fold(value, |v, key| match key {
            Value::String(k) => &mut v[k.as_str()],
            other => &mut v[other.as_u64().unwrap() as usize],
        })
    }
    let toy_layout = dfacs_codegen::layout::parse(&serde_json::to_vec(&layout()).unwrap()).unwrap();
    let mut checked = 0;
    for base in [toy(), jac_x(), layout()] {
        let mut paths = Vec::new();
        integer_paths(&base, &mut Vec::new(), &mut paths);
        for path in &paths {
            for replacement in [0_u64, 1, 2, 3, 14, 15, 16, 1 << 40, u64::MAX] {
                let mut ir = base.clone();
                *at(&mut ir, path) = json!(replacement);
                let bytes = serde_json::to_vec(&ir).unwrap();
                if let Ok(function) = ir::parse(&bytes) {
                    let _ = dfacs_codegen::emit_function_module(&function, &toy_layout);
                }
                if let Ok(layout) = dfacs_codegen::layout::parse(&bytes) {
                    let model = ir::Model {
                        layout,
                        layout_sha256: "0".repeat(64),
                        functions: Vec::new(),
                    };
                    let _ = dfacs_codegen::emit_layout_crate(&model, "ir");
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 500, "{checked}");
}
