"""Regenerates the model: writes the layout and derives f and its exact Jacobians into
generated/ir/, then runs codegen, which emits generated/layout/ and generated/model/;
also writes CasADi's own C for the same functions into peers/casadi-c/c/ (benchmarks only).

Usage: python3 derive/generate.py

Everything is rebuilt from scratch on every run: no step is skipped because a
hash or a timestamp matches.
"""

import shutil
import subprocess
import sys
from pathlib import Path

import casadi as ca

import ir_export
import model
from layout import ASSEMBLIES, CONTROL, DEFAULTS_NAME, DISTURBANCE, INPUTS, PARAMS, STATE

DERIVE_DIR = Path(__file__).resolve().parent
ROOT = DERIVE_DIR.parent
IR_DIR = ROOT / "generated" / "ir"
# CasADi's own C for the same functions, for the side-by-side benchmarks only.
CASADI_C_DIR = ROOT / "peers" / "casadi-c" / "c"
CASADI_C_PREFIX = "casadi_c_"
CASADI_VERSION = "3.8.2"
# The functions that also get a batched form (dfacs-generated's `batch`
# feature): L points at once, their t and p shared.
BATCHED = ["rhs", "rhs_and_jacobians"]
SHARED = ["t", "p"]


def functions(prefix=""):
    """The generated functions: (CasADi Function, doc), all with inputs (t, x, u, w, p).

    `prefix` goes in front of each function's name (the C symbols).
    """
    t = ca.SX.sym("t")
    x = ca.SX.sym("x", STATE.size)
    u = ca.SX.sym("u", CONTROL.size)
    w = ca.SX.sym("w", DISTURBANCE.size)
    p = ca.SX.sym("p", PARAMS.size)
    xdot = model.rhs(t, x, u, w, p)
    jac = {"jac_x": ca.jacobian(xdot, x), "jac_u": ca.jacobian(xdot, u), "jac_w": ca.jacobian(xdot, w)}
    args, names_in = [t, x, u, w, p], ["t", "x", "u", "w", "p"]
    opts = ir_export.function_options()

    def function(name, outputs):
        return ca.Function(prefix + name, args, [v for _, v in outputs], names_in, [k for k, _ in outputs], opts)

    return [
        (function("rhs", [("xdot", xdot)]),
         "The right-hand side xdot = f(t, x, u, w, p) of the relative DFACS dynamics (docs/model.md section 6)."),
        (function("jac_x", [("jac_x", jac["jac_x"])]),
         f"The exact Jacobian df/dx ({STATE.size} x {STATE.size}) by CasADi's algorithmic differentiation."),
        (function("jac_u", [("jac_u", jac["jac_u"])]),
         f"The exact Jacobian df/du ({STATE.size} x {CONTROL.size}) by CasADi's algorithmic differentiation."),
        (function("jac_w", [("jac_w", jac["jac_w"])]),
         f"The exact Jacobian df/dw ({STATE.size} x {DISTURBANCE.size}) by CasADi's algorithmic differentiation."),
        (function("rhs_and_jacobians", [("xdot", xdot), *jac.items()]),
         "f and its three exact Jacobians in one pass, sharing common subexpressions."),
    ]


def write_casadi_c():
    """CasADi's C code (Function.generate's code generator) for the same functions, one file."""
    shutil.rmtree(CASADI_C_DIR, ignore_errors=True)
    CASADI_C_DIR.mkdir(parents=True)
    cg = ca.CodeGenerator("model.c", {"with_header": True})
    for f, _ in functions(CASADI_C_PREFIX):
        cg.add(f)
    cg.generate(str(CASADI_C_DIR) + "/")
    print(f"CasADi C: {CASADI_C_DIR.relative_to(ROOT)}/model.c")


def main() -> int:
    if ca.__version__ != CASADI_VERSION:
        print(f"error: CasADi {CASADI_VERSION} required (derive/requirements.txt), found {ca.__version__}", file=sys.stderr)
        return 1
    sha = ir_export.derive_sha256(DERIVE_DIR)
    shutil.rmtree(IR_DIR, ignore_errors=True)
    IR_DIR.mkdir(parents=True)
    layout = ir_export.layout_ir(INPUTS, ASSEMBLIES, DEFAULTS_NAME, sha)
    (IR_DIR / "layout.json").write_text(ir_export.dumps(layout))
    sizes = ", ".join(f"{v['name']} {v['size']}" for v in layout["vectors"])
    print(f"layout: {sizes}")
    for f, doc in functions():
        ir = ir_export.to_ir(f, doc, INPUTS, sha)
        (IR_DIR / f"{f.name()}.json").write_text(ir_export.dumps(ir))
        print(f"{f.name()}: {ir['n_work']} registers, {len(ir['instructions'])} instructions")
    write_casadi_c()
    codegen = ["cargo", "run", "--quiet", "--release", "-p", "dfacs-codegen", "--",
               "--ir", str(IR_DIR), "--out", str(ROOT / "generated"),
               "--batch", ",".join(BATCHED), "--shared", ",".join(SHARED)]
    return subprocess.run(codegen, cwd=ROOT).returncode


if __name__ == "__main__":
    sys.exit(main())
