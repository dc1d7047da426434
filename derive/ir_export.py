"""Writes the dfacs IR (codegen/IR.md, format version 2): the model's layout
(`layout.json`) and each CasADi SX Function (`NAME.json`)."""

import hashlib
import json
import struct
from pathlib import Path

import casadi as ca

FORMAT_VERSION = 2

UNARY = {
    "OP_ASSIGN", "OP_NEG", "OP_SQ", "OP_TWICE", "OP_INV", "OP_SQRT", "OP_EXP",
    "OP_LOG", "OP_SIN", "OP_COS", "OP_TAN", "OP_ASIN", "OP_ACOS", "OP_ATAN",
    "OP_SINH", "OP_COSH", "OP_TANH", "OP_ASINH", "OP_ACOSH", "OP_ATANH",
    "OP_FABS", "OP_FLOOR", "OP_CEIL", "OP_SIGN", "OP_NOT", "OP_ERF",
    "OP_LOG1P", "OP_EXPM1",
}
BINARY = {
    "OP_ADD", "OP_SUB", "OP_MUL", "OP_DIV", "OP_POW", "OP_CONSTPOW",
    "OP_ATAN2", "OP_FMIN", "OP_FMAX", "OP_FMOD", "OP_COPYSIGN", "OP_HYPOT",
    "OP_LT", "OP_LE", "OP_EQ", "OP_NE", "OP_AND", "OP_OR", "OP_IF_ELSE_ZERO",
}

# Op ids are looked up through the named constants: their order changed
# between CasADi versions.
_OP_NAME = {getattr(ca, name): name for name in dir(ca) if name.startswith("OP_")}


def derive_sha256(derive_dir: Path) -> str:
    """Hash of the derive sources, each as name NUL bytes NUL, sorted by name."""
    h = hashlib.sha256()
    for path in sorted(derive_dir.glob("*.py")):
        h.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


def _bits(value: float) -> str:
    return struct.pack(">d", value).hex()


def _instructions(f: ca.Function) -> list[dict]:
    out = []
    for k in range(f.n_instructions()):
        name = _OP_NAME.get(f.instruction_id(k))
        args = list(f.instruction_input(k))
        res = list(f.instruction_output(k))
        if name == "OP_INPUT":
            out.append({"op": name, "out": res[0], "input": args[0], "nz": args[1]})
        elif name == "OP_OUTPUT":
            out.append({"op": name, "arg": args[0], "output": res[0], "nz": res[1]})
        elif name == "OP_CONST":
            # instruction_constant returns 0.0 for non-constants, so only read it here.
            value = float(f.instruction_constant(k))
            out.append({"op": name, "out": res[0], "bits": _bits(value), "value": repr(value)})
        elif name in UNARY:
            out.append({"op": name, "out": res[0], "args": args[:1]})
        elif name in BINARY:
            out.append({"op": name, "out": res[0], "args": args[:2]})
        else:
            raise ValueError(f"{f.name()}: instruction {k}: unsupported op {name or f.instruction_id(k)}")
    return out


def _sparsity(sp: ca.Sparsity) -> dict:
    return {"nrow": sp.size1(), "ncol": sp.size2(), "colind": list(sp.colind()), "row": list(sp.row())}


def to_ir(f: ca.Function, doc: str, layouts: list, sha256: str) -> dict:
    """The IR of f, whose inputs are the layouts, in order."""
    if f.n_in() != len(layouts):
        raise ValueError("one layout per input")
    inputs = []
    for i, layout in enumerate(layouts):
        sp = f.sparsity_in(i)
        if not sp.is_dense() or sp.size2() != 1:
            raise ValueError(f"input {f.name_in(i)} must be a dense column")
        if f.name_in(i) != layout.name or sp.size1() != layout.size:
            raise ValueError(f"input {i} is {f.name_in(i)} of {sp.size1()}, its layout {layout.name} of {layout.size}")
        inputs.append({"name": layout.name, "size": layout.size})
    outputs = [{"name": f.name_out(i), **_sparsity(f.sparsity_out(i))} for i in range(f.n_out())]
    instructions = _instructions(f)
    n_work = 1 + max((ins["out"] for ins in instructions if "out" in ins), default=-1)
    written = sorted(ins["out"] for ins in instructions if "out" in ins)
    if written != list(range(n_work)):
        raise ValueError(f"{f.name()}: work registers are not written exactly once (build with live_variables False)")
    return {
        "format": "dfacs-ir",
        "format_version": FORMAT_VERSION,
        "casadi_version": ca.__version__,
        "derive_sha256": sha256,
        "name": f.name(),
        "doc": doc,
        "inputs": inputs,
        "outputs": outputs,
        "n_work": n_work,
        "instructions": instructions,
    }


def layout_ir(layouts: list, assemblies: int, defaults_name: str, sha256: str) -> dict:
    """The IR of the model's layout: every input's elements and blocks, with
    parameter defaults as exact bits beside their repr."""
    vectors = []
    for layout in layouts:
        meta = layout.meta()
        for block in meta["blocks"]:
            param = block.get("param")
            if param is not None:
                values = param.pop("default")
                param["default_bits"] = [_bits(v) for v in values]
                param["default"] = [repr(v) for v in values]
        vectors.append(meta)
    return {
        "format": "dfacs-layout",
        "format_version": FORMAT_VERSION,
        "casadi_version": ca.__version__,
        "derive_sha256": sha256,
        "assemblies": assemblies,
        "defaults_name": defaults_name,
        "vectors": vectors,
    }


def dumps(ir: dict) -> str:
    """Deterministic text: header keys one per line, one instruction per line."""
    compact = {"separators": (",", ":"), "ensure_ascii": True}
    lines = ["{"]
    for key, value in ir.items():
        if key == "instructions":
            body = ",\n".join("  " + json.dumps(ins, **compact) for ins in value)
            lines.append(f'"instructions":[\n{body}\n]')
        elif key in ("inputs", "outputs"):
            body = ",\n".join("  " + json.dumps(item, **compact) for item in value)
            lines.append(f'"{key}":[\n{body}\n],')
        elif key == "vectors":
            lines.append(f'"{key}":[\n' + ",\n".join(_vector_lines(v, compact) for v in value) + "\n],")
        else:
            lines.append(f'"{key}":{json.dumps(value, **compact)},')
    lines[-1] = lines[-1].rstrip(",")
    lines.append("}")
    return "\n".join(lines) + "\n"


def _vector_lines(vector: dict, compact: dict) -> str:
    """One layout vector: its keys on one line, then a block per line."""
    head = {k: v for k, v in vector.items() if k != "blocks"}
    blocks = ",\n".join("    " + json.dumps(b, **compact) for b in vector["blocks"])
    return "  " + json.dumps(head, **compact)[:-1] + ',"blocks":[\n' + blocks + "\n  ]}"


def function_options() -> dict:
    """Every work register written once, duplicate subexpressions merged."""
    return {"live_variables": False, "cse": True}
