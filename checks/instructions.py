#!/usr/bin/env python3
"""Instructions per call of the embedded code, under valgrind's callgrind.

Builds `crates/ffi/tests/instructions.rs` (release; `--std`: with
`--features dfacs-generated/std`, glibc's math), runs it under callgrind on
N random admissible inputs (`--inputs`, 1000 by default) with one dump after
each call of `instruction_count_probe`, and prints, for each case, the
instructions per call (Ir): their least and greatest over the inputs, split
into the math library's (the libm crate's functions, or glibc's libm.so),
the C library's (memcpy, memset) and the rest (the generated code and its
callers), and lists the functions whose count varies. Exits 1 when the
rest varies from one input to another in any case but those
`DATA_DEPENDENT` names: the generated functions and the C ABI have no
input-dependent path of their own.

    python3 checks/instructions.py [--std] [--inputs N]
"""

import argparse
import glob
import json
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# The probe's demangled name: --dump-after takes no wildcard.
PROBE = "instructions::instruction_count_probe"


# The cases whose own code branches on the input, and why.
DATA_DEPENDENT = {
    "rk4_step": "each quaternion is renormalised only when its squared norm is off by more "
    "than 4 eps (dfacs_core::plant::QUATERNION_NORM_TOLERANCE), and the compensated "
    "sum's carry is cleared only for the entries that changed",
}


def build(std):
    features = ["--features", "dfacs-generated/std"] if std else []
    out = subprocess.run(
        ["cargo", "test", "--release", "-p", "dfacs-ffi", "--test", "instructions",
         "--no-run", "--message-format=json", *features],
        cwd=ROOT, check=True, capture_output=True, text=True,
    ).stdout
    for line in out.splitlines():
        message = json.loads(line)
        if message.get("reason") == "compiler-artifact" and message["target"]["name"] == "instructions":
            return message["executable"]
    sys.exit("cargo built no instructions test")


def group(obj, fn):
    """Which part of the count a function's own instructions belong to."""
    if os.path.basename(obj).startswith("libm.so") or fn.startswith("libm::"):
        return "math"
    if os.path.basename(obj).startswith("libc.so"):
        return "libc"
    return "rest"


def costs(dump):
    """{(object, function): Ir} of one callgrind dump (uncompressed names):
    each function's own cost lines, not the inclusive lines after `calls=`."""
    own = {}
    obj, fn, after_calls, summary = "", "", False, None
    for line in open(dump):
        if line.startswith("summary:"):
            summary = int(line.split()[1])
        elif line.startswith("ob="):
            obj = line[3:].strip()
        elif line.startswith("fn="):
            fn = line[3:].strip()
        elif line.startswith("calls="):
            after_calls = True
        elif line[:1].isdigit() or line[:1] in "+-*":
            if after_calls:
                after_calls = False
            else:
                fields = line.split()
                if len(fields) >= 2:
                    own[obj, fn] = own.get((obj, fn), 0) + int(fields[1])
    if summary != sum(own.values()):
        sys.exit(f"{dump}: the functions' own costs add up to {sum(own.values())}, not {summary}")
    return own


def parts(own):
    """{group: Ir} of one call."""
    split = {"math": 0, "libc": 0, "rest": 0}
    for (obj, fn), ir in own.items():
        split[group(obj, fn)] += ir
    return split


def spread(values):
    low, high = min(values), max(values)
    return f"{low}" if low == high else f"{low}-{high}"


def varying_functions(calls):
    """The functions whose own count differs between calls, with its range."""
    functions = set().union(*calls)
    found = []
    for key in sorted(functions):
        values = [call.get(key, 0) for call in calls]
        if min(values) != max(values):
            found.append(f"{key[1]} [{os.path.basename(key[0])}] {spread(values)}")
    return found


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--std", action="store_true", help="the std build (glibc's math)")
    parser.add_argument("--inputs", type=int, default=1000, help="random inputs per case")
    args = parser.parse_args()
    binary = build(args.std)
    with tempfile.TemporaryDirectory() as folder:
        out_file = os.path.join(folder, "callgrind.out")
        run = subprocess.run(
            ["valgrind", "--tool=callgrind", "--collect-atstart=no",
             f"--toggle-collect={PROBE}", f"--dump-after={PROBE}",
             "--compress-strings=no", "--compress-pos=no",
             f"--callgrind-out-file={out_file}", binary, "count", str(args.inputs)],
            capture_output=True, text=True,
        )
        if run.returncode != 0:
            sys.exit(f"the probe failed under callgrind:\n{run.stderr[-2000:]}")
        cases = [line.split()[1:] for line in run.stdout.splitlines() if line.startswith("case ")]
        dumps = sorted(
            (path for path in glob.glob(out_file + ".*") if re.fullmatch(r".*\.\d+", path)),
            key=lambda path: int(path.rsplit(".", 1)[1]),
        )
        expected = sum(int(n) for _, n in cases)
        if len(dumps) != expected:
            sys.exit(f"{len(dumps)} callgrind dumps for {expected} calls")
        counts = [costs(path) for path in dumps]
    build_name = "std (glibc's math)" if args.std else "default (libm crate)"
    print(f"instructions per call (Ir, callgrind), {build_name} build, {args.inputs} random inputs:")
    print(f"{'case':28} {'total':>19} {'math':>17} {'libc':>11} {'rest':>15}")
    unexplained, notes, start = [], [], 0
    for name, n in cases:
        calls = counts[start:start + int(n)]
        start += int(n)
        split = [parts(call) for call in calls]
        columns = [spread([sum(p.values()) for p in split])]
        columns += [spread([p[key] for p in split]) for key in ("math", "libc", "rest")]
        print(f"{name:28} {columns[0]:>19} {columns[1]:>17} {columns[2]:>11} {columns[3]:>15}")
        if len({p["rest"] for p in split}) > 1 and name not in DATA_DEPENDENT:
            unexplained.append(name)
        varying = varying_functions(calls)
        if varying:
            distinct = len({sum(p.values()) for p in split})
            notes.append(f"{name}: {distinct} distinct totals; varying: " + "; ".join(varying))
    for note in notes:
        print(note)
    for name, why in DATA_DEPENDENT.items():
        print(f"{name}'s own code has an input-dependent path: {why}")
    if unexplained:
        print(f"the count outside the math and C libraries varies with the input in: {', '.join(unexplained)}")
        sys.exit(1)
    print("outside the math and C libraries every other case's count is the same for every input")


if __name__ == "__main__":
    main()
