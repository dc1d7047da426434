#!/usr/bin/env python3
"""A model change as a user makes it: edit derive/ only, regenerate, build.

    python3 tests/model_change.py reordered   # blocks reordered, whole suite
    python3 tests/model_change.py variant     # a new force term, CLI checks

Each works on a copy of the checkout (the files git tracks, and those it
does not ignore) in a temporary folder, so the checkout is never touched.
Both share one Cargo target folder, target/model-change/ (override with
CARGO_TARGET_DIR), so the dependencies are built once.

reordered: derive/layout.py flattens the test masses and optical
assemblies in the order 2, 1 and puts q_s first in x; after regenerating,
`cargo test --workspace --release` must pass unchanged (but for the
documentation's examples, written in the default layout). It passes only
if no hand-written code knows an offset.

variant: a charge force on test mass 1, F_Q1 = q_1 E_1 (docs/changing-the-
model.md): a new parameter q_1 [C] and a new disturbance block E_1 [V/m],
declared in derive/layout.py and added to TM1's force in derive/model.py,
nothing else edited. The rebuilt `dfacs` must then take both by name in
`dfacs rhs` and in a scenario, the force must act exactly as an equal
disturbance force F_DM1 = q_1 E_1 does (bit for bit in f and in a short
simulation), and the hand-written reference and validation arbiter, which
do not have the term, must refuse by name rather than leave it out.
"""

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(os.path.realpath(__file__)).parent.parent


def run(cmd, cwd, **kw):
    print("+", " ".join(map(str, cmd)), flush=True)
    return subprocess.run(cmd, cwd=cwd, check=True, **kw)


def copy_checkout(dest):
    listed = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        cwd=ROOT, check=True, capture_output=True).stdout.split(b"\0")
    for name in filter(None, listed):
        src = ROOT / os.fsdecode(name)
        if src.is_file():  # a deleted, not yet committed file is listed too
            (dest / os.fsdecode(name)).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / os.fsdecode(name))


def edit(path, old, new):
    """Replaces the one occurrence of old; fails if derive/ changed shape."""
    text = path.read_text()
    if text.count(old) != 1:
        sys.exit(f"{path}: expected exactly one {old!r}; update tests/model_change.py")
    path.write_text(text.replace(old, new))


def statement(text, start):
    """The extent of the call beginning at text[start:], to its closing
    parenthesis and the comma after it."""
    depth = 0
    for i in range(start, len(text)):
        depth += {"(": 1, ")": -1}.get(text[i], 0)
        if depth == 0 and text[i] == ")":
            end = i + 1
            return text[start:end + (text[end] == ",")]
    sys.exit("unbalanced parentheses in derive/layout.py")


def reorder(tree):
    layout = tree / "derive/layout.py"
    edit(layout, "INSTANCE_ORDER = tuple(range(1, ASSEMBLIES + 1))",
         "INSTANCE_ORDER = tuple(reversed(range(1, ASSEMBLIES + 1)))")
    text = layout.read_text()
    q_s = statement(text, text.index('Block("q_s"'))
    text = text.replace("    " + q_s + "\n", "", 1)
    r_s = text.index('    Block("r_s"')
    layout.write_text(text[:r_s] + "    " + q_s + "\n" + text[r_s:])


def variant(tree):
    layout, model = tree / "derive/layout.py", tree / "derive/model.py"
    edit(layout, '''    Group("tm", "TestMassDisturbance",''',
         '''    Block("E_1", VECTOR, "V/m", "electric field at TM1, ORF_1"),
    Group("tm", "TestMassDisturbance",''')
    edit(layout, '''    Group("assemblies", "Assembly",''',
         '''    Block("q_1", SCALAR, "C", "electric charge of TM1",
          default=[0.0], source="variant: an uncharged test mass"),
    Group("assemblies", "Assembly",''')
    edit(model, '''    f_s, m_s = spacecraft_loads(''',
         '''    # Charge force on TM1 in its field, F_Q1 = q_1 E_1 (ORF_1).
    per_asm[0][2]["F_M"] = per_asm[0][2]["F_M"] + prm.q_1 * wv.e_1

    f_s, m_s = spacecraft_loads(''')


def layout_vector(tree, vector):
    """One vector of the regenerated layout (generated/ir/layout.json)."""
    ir = json.loads((tree / "generated/ir/layout.json").read_text())
    (v,) = [v for v in ir["vectors"] if v["name"] == vector]
    return v


def layout_blocks(tree, vector):
    return [b["name"] for b in layout_vector(tree, vector)["blocks"]]


def dfacs(tree, target, args, stdin=None, expect=0):
    out = subprocess.run([target / "release/dfacs", *args], cwd=tree, input=stdin,
                         capture_output=True, text=True)
    if out.returncode != expect:
        sys.exit(f"dfacs {' '.join(args)}: exit {out.returncode}, expected {expect}\n"
                 f"{out.stdout}{out.stderr}")
    return out


def check_reordered(tree, target, env):
    x = layout_blocks(tree, "x")
    if x[0] != "q_s" or x.index("r_M2") > x.index("r_M1"):
        sys.exit(f"the reordering did not take: x = {x}")
    # The documentation's examples are written in the default layout (the
    # `dfacs rhs` state vector of docs/command-line.md):
    # tests/interfaces/documentation.rs still checks their markers here, but
    # runs them in the default layout alone.
    run(["cargo", "test", "--workspace", "--release", "--", "--skip", "docs_run_"], tree, env=env)


def check_variant(tree, target, env):
    if "E_1" not in layout_blocks(tree, "w") or "q_1" not in layout_blocks(tree, "p"):
        sys.exit("the variant's blocks are not in the generated layout")
    run(["cargo", "build", "--release", "-p", "dfacs"], tree, env=env)

    q, e = 2.5e-12, [120.0, -35.0, 8.0]
    force = [q * c for c in e]
    nominal = nominal_state(tree, target)
    by_charge = json.loads(dfacs(tree, target, ["rhs"], json.dumps(
        {"t": 1e4, "x": nominal, "params": {"q_1": q}, "w": {"E_1": e},
         "jacobians": True})).stdout)
    by_force = json.loads(dfacs(tree, target, ["rhs"], json.dumps(
        {"t": 1e4, "x": nominal, "w": {"F_DM1": force}, "jacobians": True})).stdout)
    if by_charge["xdot"] != by_force["xdot"]:
        sys.exit("q_1 E_1 does not act as the equal force F_DM1")
    names = layout_vector(tree, "w")["elements"]
    for k in range(3):
        e_col = names.index(f"E_1.{k + 1}")
        f_col = names.index(f"F_DM1.{k + 1}")
        for row in by_charge["jac_w"]:
            want = q * row[f_col]
            if abs(row[e_col] - want) > 4 * sys.float_info.epsilon * abs(want):
                sys.exit(f"df/dE_1.{k + 1} is not q_1 df/dF_DM1.{k + 1}: {row[e_col]} vs {want}")
    unmoved = json.loads(dfacs(tree, target, ["rhs"], json.dumps(
        {"t": 1e4, "x": nominal, "w": {"E_1": e}})).stdout)
    plain = json.loads(dfacs(tree, target, ["rhs"], json.dumps({"t": 1e4, "x": nominal})).stdout)
    if unmoved["xdot"] != plain["xdot"]:
        sys.exit("the field moves an uncharged test mass (q_1 defaults to 0)")

    refused = dfacs(tree, target, ["rhs"], json.dumps(
        {"t": 0, "x": nominal, "model": "reference"}), expect=2).stderr
    for name in ("w.E_1", "p.q_1", "docs/changing-the-model.md"):
        if name not in refused:
            sys.exit(f"the reference's refusal does not name {name}: {refused}")
    refused = dfacs(tree, target, ["validate", "--case", "5", "-o", "validation-variant"],
                    expect=2).stderr
    if "the absolute path" not in refused or "w.E_1" not in refused:
        sys.exit(f"validate did not refuse the unimplemented term by name: {refused}")

    scenario = '''name = "variant-{kind}"
span = 600.0
output_interval = 10.0
{params}
[[disturbance]]
type = "constant"
w = {{ {w} }}
'''
    runs = {}
    for kind, params, w in [
        ("charge", f"[params]\nq_1 = {q!r}\n", f"E_1 = {e!r}"),
        ("force", "", f"F_DM1 = {force!r}"),
    ]:
        path = tree / f"variant-{kind}.toml"
        path.write_text(scenario.format(kind=kind, params=params, w=w))
        out = tree / f"runs/variant-{kind}"
        dfacs(tree, target, ["simulate", str(path), "-o", str(out), "-q"])
        runs[kind] = out
    record = json.loads((runs["charge"] / "run.json").read_text())
    recorded = record["scenario"]["params"]
    if recorded.get("q_1") != q:
        sys.exit(f"run.json does not record q_1 = {q}: {recorded}")
    # t and the state, the columns before u's first (w differs by name:
    # E_1 against F_DM1).
    def trajectory(run):
        lines = (run / "history.csv").read_text().splitlines()
        end = next(i for i, h in enumerate(lines[0].split(",")) if h.startswith("F_T_"))
        return [",".join(line.split(",")[:end]) for line in lines]

    charge, force_run = (trajectory(runs[k]) for k in ("charge", "force"))
    if charge != force_run:
        sys.exit("the charge run's trajectory differs from the equal-force run's")
    rows = len(charge) - 1
    print(f"variant: dfacs rhs and a {rows}-row simulation take q_1 and E_1 by name; "
          "the force moves the state as F_DM1 does, bit for bit; the reference and the "
          "arbiter refuse it")


def nominal_state(tree, target):
    """The nominal operating point, as `dfacs linearize` records it."""
    out = tree / "linear-variant"
    dfacs(tree, target, ["linearize", "-o", str(out), "-q"])
    return json.loads((out / "linear.json").read_text())["operating_point"]["x"]


def main():
    if len(sys.argv) != 2 or sys.argv[1] not in ("reordered", "variant"):
        sys.exit(__doc__)
    kind = sys.argv[1]
    env = dict(os.environ)
    target = Path(env.setdefault("CARGO_TARGET_DIR", str(ROOT / "target/model-change")))
    start = time.monotonic()
    with tempfile.TemporaryDirectory(prefix=f"dfacs-{kind}-") as tmp:
        tree = Path(tmp)
        copy_checkout(tree)
        (reorder if kind == "reordered" else variant)(tree)
        run([sys.executable, "derive/generate.py"], tree, env=env)
        (check_reordered if kind == "reordered" else check_variant)(tree, target, env)
    print(f"{kind}: passed in {time.monotonic() - start:.0f} s wall")


if __name__ == "__main__":
    main()
