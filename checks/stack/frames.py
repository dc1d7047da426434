#!/usr/bin/env python3
"""The worst-case static stack of each function of the probe program.

Builds checks/stack with the nightly toolchain and `-Z emit-stack-sizes`
(`--std`: with the platform's math, `--features std`), reads each function's
frame from the binary's `.stack_sizes` section (LLVM's static frame, without
the return address), finds what each function calls in `objdump -d` (direct
calls and tail jumps, calls through the GOT, and calls through a register
loaded from the GOT in the same function), and prints, for each entry, the
deepest chain: its frames plus 8 bytes of return address per call.

A function without a frame in the section is code the build did not
compile (std's precompiled library, glibc's memcpy, sin and cos): it is
listed by name under `unseen`, counted as 0 bytes, so each bound holds for
the compiled code only. An indirect call the GOT does not resolve (a
function pointer) is listed as `indirect`.

    python3 checks/stack/frames.py [--std]
"""

import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
BINARY = os.path.join(HERE, "target", "release", "dfacs-stack-frames")
WRAPPERS = ["rhs", "jac_x", "jac_u", "jac_w", "rhs_and_jacobians", "rk4_step_plant"]
C_ABI = [
    "dfacs_nx", "dfacs_nu", "dfacs_nw", "dfacs_np", "dfacs_name", "dfacs_taiji_params",
    "dfacs_nominal_state", "dfacs_rhs", "dfacs_jacobians", "dfacs_rhs_and_jacobians",
    "dfacs_jacobian_nnz", "dfacs_jacobian_pattern",
]


def run(*command):
    return subprocess.run(command, check=True, capture_output=True, text=True).stdout


def build(std):
    env = dict(os.environ, RUSTFLAGS="-Z emit-stack-sizes")
    features = ["--features", "std"] if std else []
    subprocess.run(
        ["cargo", "+nightly", "build", "--release", "--locked", *features],
        cwd=HERE, env=env, check=True,
    )


def stack_sizes(binary):
    """Address -> frame bytes, from `.stack_sizes` (u64 address, ULEB128 size)."""
    dump = os.path.join(os.path.dirname(binary), "stack_sizes.bin")
    subprocess.run(
        ["objcopy", "--dump-section", f".stack_sizes={dump}", binary, dump + ".elf"],
        check=True,
    )
    data = open(dump, "rb").read()
    sizes, i = {}, 0
    while i < len(data):
        address = int.from_bytes(data[i:i + 8], "little")
        i += 8
        size, shift = 0, 0
        while True:
            byte = data[i]
            i += 1
            size |= (byte & 0x7F) << shift
            shift += 7
            if byte < 0x80:
                break
        sizes[address] = size
    return sizes


def got_slots(binary):
    """GOT slot address -> the function address it holds, or an outside name."""
    slots = {}
    for line in run("objdump", "-R", binary).splitlines():
        fields = line.split()
        if len(fields) != 3 or not re.fullmatch(r"[0-9a-f]{16}", fields[0]):
            continue
        slot, kind, value = int(fields[0], 16), fields[1], fields[2]
        if kind == "R_X86_64_RELATIVE":
            slots[slot] = int(value.split("+")[1], 16)
        else:
            slots[slot] = value
    return slots


def symbols(binary):
    """Function address -> its first demangled name, and every name ->
    its address (two entry points of the same code share one)."""
    names, by_name = {}, {}
    for line in run("nm", "-C", "--defined-only", binary).splitlines():
        address, kind, name = line.split(" ", 2)
        if kind in "tTW":
            names.setdefault(int(address, 16), name)
            by_name[name] = int(address, 16)
    return names, by_name


def call_graph(binary, slots):
    """Function address -> set of callees (addresses, or outside names), and
    the indirect calls left unresolved, per function."""
    header = re.compile(r"^([0-9a-f]+) <(.*)>:$")
    instruction = re.compile(r"^\s*[0-9a-f]+:\s+(\S+)\s+(.*)$")
    direct = re.compile(r"^([0-9a-f]+) <([^>]*)>")
    via_got = re.compile(r"^\*0x[0-9a-f]+\(%rip\)\s+# ([0-9a-f]+)")
    load_got = re.compile(r"^0x[0-9a-f]+\(%rip\),(%\w+)\s+# ([0-9a-f]+)")
    callees, indirect = {}, {}
    current, current_name, loaded, pending = None, None, {}, []

    def close():
        # A call through a register reaches what the function loaded into it.
        for register in pending:
            if register in loaded:
                callees[current] |= loaded[register]
            else:
                indirect[current] = indirect.get(current, 0) + 1

    for line in run("objdump", "-d", "--no-show-raw-insn", binary).splitlines():
        if m := header.match(line):
            if current is not None:
                close()
            current, current_name = int(m.group(1), 16), m.group(2)
            loaded, pending = {}, []
            callees[current] = set()
            continue
        m = instruction.match(line)
        if current is None or not m:
            continue
        op, args = m.group(1), m.group(2)
        if op == "mov" and (g := load_got.match(args)):
            slot = int(g.group(2), 16)
            if slot in slots:
                loaded.setdefault(g.group(1), set()).add(slots[slot])
        if op not in ("call", "jmp"):
            continue
        if d := direct.match(args):
            target, label = int(d.group(1), 16), d.group(2)
            # A jump inside the function is a branch, not a tail call.
            if op == "jmp" and label.split("+")[0] == current_name:
                continue
            callees[current].add(label.removesuffix("@plt") if label.endswith("@plt") else target)
        elif g := via_got.match(args):
            slot = int(g.group(1), 16)
            callees[current].add(slots.get(slot, f"GOT slot {slot:x}"))
        elif args.startswith("*%"):
            register = args[1:].split()[0]
            if op == "call":
                pending.append(register)
            elif register in loaded:
                callees[current] |= loaded[register]
            # Any other `jmp *%reg` is a jump table of the function itself.
    if current is not None:
        close()
    return callees, indirect


def bounds(callees, indirect, sizes, names, entry, without=frozenset()):
    """(bytes, chain, unseen, unresolved) of the deepest chain from `entry`,
    never entering a function named in `without`."""
    memo, on_path = {}, set()

    def deepest(callee):
        if isinstance(callee, str):
            return 0, (callee + " (?)",), frozenset([callee]), 0
        name = names.get(callee, f"{callee:x}")
        own = sizes.get(callee)
        if own is None:
            # Not compiled here: its frame, and what it calls, unseen.
            return 0, (name + " (?)",), frozenset([name]), 0
        if callee in memo:
            return memo[callee]
        if callee in on_path:
            return 0, (name + " (recursion)",), frozenset([name + " (recursion)"]), 0
        on_path.add(callee)
        best, chain, unseen, lost = 0, (), frozenset(), indirect.get(callee, 0)
        for next_callee in callees.get(callee, ()):
            if names.get(next_callee) in without:
                continue
            depth, sub, sub_unseen, sub_lost = deepest(next_callee)
            unseen |= sub_unseen
            lost += sub_lost
            if 8 + depth > best:
                best, chain = 8 + depth, sub
        on_path.discard(callee)
        memo[callee] = (own + best, (f"{name} ({own})",) + chain, unseen, lost)
        return memo[callee]

    depth, chain, unseen, lost = deepest(entry)
    # The call into the entry pushes its return address.
    return depth + 8, chain, sorted(unseen), lost


# dfacs_jacobians asks `Model::Generated` for the Jacobians; the match's
# other arm, the reference's dual numbers, is compiled in but never taken.
UNTAKEN = {"dfacs_jacobians": frozenset(["dfacs_physics::jacobian::reference_jacobians"])}


def analyse(binary):
    """(entry, bytes, chain, unseen, unresolved, bytes on the path taken)."""
    sizes, slots, (names, by_name) = stack_sizes(binary), got_slots(binary), symbols(binary)
    callees, indirect = call_graph(binary, slots)
    rows = []
    for entry in [f"dfacs_stack_frames::{w}" for w in WRAPPERS] + C_ABI:
        address = by_name[entry]
        depth, chain, unseen, lost = bounds(callees, indirect, sizes, names, address)
        taken = None
        if entry in UNTAKEN:
            taken = bounds(callees, indirect, sizes, names, address, UNTAKEN[entry])
        rows.append((entry, depth, chain, unseen, lost, taken))
    return rows


def main():
    std = "--std" in sys.argv[1:]
    build(std)
    print(f"static stack, {'std (glibc math)' if std else 'default (libm crate)'} build")
    for entry, depth, chain, unseen, lost, taken in analyse(BINARY):
        print(f"{entry}: {depth} bytes")
        print(f"  deepest chain: {' -> '.join(chain)}")
        if unseen:
            print(f"  unseen (no frame in .stack_sizes): {', '.join(unseen)}")
        if lost:
            print(f"  indirect calls unresolved: {lost}")
        if taken:
            print(f"  without {', '.join(sorted(UNTAKEN[entry]))} (never taken): {taken[0]} bytes")
            print(f"    deepest chain: {' -> '.join(taken[1])}")


if __name__ == "__main__":
    main()
