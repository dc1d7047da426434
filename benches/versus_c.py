"""The generated Rust against CasADi's C, both builds, median over runs.

Usage: python3 benches/versus_c.py [--runs N] [--rounds R] [-- CARGO_ARGS...]

Builds `benches/model.rs` twice, the default build (x86-64 baseline: cc
compiles the C with -march=x86-64) in target/ and `RUSTFLAGS="-C
target-cpu=native"` (the C with -march=native) in target/native, then runs
each N times (3 by default), the builds alternating, every run R interleaved
rounds (the benchmark's default without --rounds). Each run's
target/.../tmp/model-bench.json is kept as target/tmp/versus-c/BUILD-I.json.
Prints, per function and build, the median over the runs of each run's
median ns per call and of its ratios (each a median over the run's rounds of
a ratio within one round): generated Rust / CasADi C and central differences
/ generated Rust, with the runs' range; docs/benchmarks.md's table. Then every
implementation's median over the runs, in ns per call and against CasADi's
C. CARGO_ARGS go to both `cargo bench` calls (e.g. `--features
dfacs-generated/std`).
"""

import argparse
import json
import os
import shutil
import statistics
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BUILDS = {
    "native": ("-C target-cpu=native", ROOT / "target" / "native"),
    "default": (None, ROOT / "target"),
}


def cargo_env(rustflags):
    env = dict(os.environ)
    for name in ("RUSTFLAGS", "CARGO_ENCODED_RUSTFLAGS", "CARGO_BUILD_RUSTFLAGS"):
        env.pop(name, None)
    if rustflags:
        env["RUSTFLAGS"] = rustflags
    return env


def bench(build, extra, rounds, no_run=False):
    rustflags, target = BUILDS[build]
    cmd = ["cargo", "bench", "--bench", "model", *extra]
    if no_run:
        cmd.append("--no-run")
    elif rounds:
        cmd += ["--", "--rounds", str(rounds)]
    env = cargo_env(rustflags)
    env["CARGO_TARGET_DIR"] = str(target)
    subprocess.run(cmd, cwd=ROOT, env=env, check=True,
                   stdout=subprocess.DEVNULL if not no_run else None)
    return target / "tmp" / "model-bench.json"


def load():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def rows(report):
    """{function: (ops, {implementation: row})} of one run."""
    return {
        f["name"]: (f["operations"], {r["name"]: r for r in f["implementations"]})
        for f in report["functions"]
    }


def summary(values, digits):
    med = statistics.median(values)
    if len(values) == 1:
        return f"{med:.{digits}f}"
    return f"{med:.{digits}f} ({min(values):.{digits}f}-{max(values):.{digits}f})"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--rounds", type=int)
    parser.add_argument("cargo_args", nargs="*")
    args = parser.parse_args()

    for build in BUILDS:
        bench(build, args.cargo_args, None, no_run=True)
    kept = ROOT / "target" / "tmp" / "versus-c"
    kept.mkdir(parents=True, exist_ok=True)
    reports = {build: [] for build in BUILDS}
    print(f"load average before: {load()}")
    for i in range(args.runs):
        for build in BUILDS:
            path = bench(build, args.cargo_args, args.rounds)
            shutil.copy(path, kept / f"{build}-{i + 1}.json")
            with open(path) as f:
                reports[build].append(json.load(f))
            print(f"run {i + 1} {build}: load average {load()}", flush=True)

    for build, runs in reports.items():
        first = runs[0]
        features = " ".join(
            ("+" if on else "-") + name for name, on in first["rust_target_features"].items()
        )
        print(f"\n{build}: rustflags {first['rustflags'] or '(none)'}; {features}")
        print(f"  C: {first['c_compiler']}, {first['c_flags']}")

    cargo = " ".join(args.cargo_args)
    print(f"\nmedian of {args.runs} runs (range){'; cargo bench ' + cargo if cargo else ''}\n")
    header = ["function", "ops"]
    for build in BUILDS:
        header += [f"generated Rust ns, {build}", f"CasADi C ns, {build}",
                   f"generated / C, {build}", f"central differences / generated, {build}"]
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    per_run = {build: [rows(r) for r in runs] for build, runs in reports.items()}
    for function, (ops, _) in per_run["native"][0].items():
        cells = [function, str(ops) if ops is not None else "-"]
        for build in BUILDS:
            impls = [run[function][1] for run in per_run[build]]
            cells.append(summary([r["generated Rust"]["median_ns"] for r in impls], 0))
            cells.append(summary([r["CasADi C"]["median_ns"] for r in impls], 0))
            cells.append(summary([r["generated Rust"]["ratio_to_casadi_c"] for r in impls], 2))
            central = [r["central differences"]["ratio_to_generated"]
                       for r in impls if "central differences" in r]
            cells.append(summary(central, 1) if central else "-")
        print("| " + " | ".join(cells) + " |")

    print("\nevery implementation: median of the runs, ns per call (÷ CasADi C)\n")
    print("| function | implementation | " + " | ".join(BUILDS) + " |")
    print("|---|---|" + "---|" * len(BUILDS))
    for function, (_, implementations) in per_run["native"][0].items():
        for name in implementations:
            cells = [function, name]
            for build in BUILDS:
                rs = [run[function][1][name] for run in per_run[build]]
                ns = statistics.median(r["median_ns"] for r in rs)
                to_c = [r["ratio_to_casadi_c"] for r in rs if r["ratio_to_casadi_c"] is not None]
                cells.append(f"{ns:.0f} ({statistics.median(to_c):.2f})" if to_c else f"{ns:.0f}")
            print("| " + " | ".join(cells) + " |")
    print(f"\nload average after: {load()}")


if __name__ == "__main__":
    main()
