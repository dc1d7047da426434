//! Compiles CasADi's C (`c/model.c`, written by `derive/generate.py`) the way
//! CasADi's documentation suggests for speed, gcc -O3, for the CPU the Rust
//! is built for: `-march=native` when the Rust build has
//! `-C target-cpu=native`, `-march=CPU` for another `-C target-cpu=CPU`, and
//! without one the x86-64 baseline (cc's `-march=x86-64`, as rustc's
//! default), so that a benchmark compares the two compilers, not two CPU
//! settings. The compiler and its arguments, and the rustflags they were
//! chosen from, are exported to the library (`DFACS_CASADI_C_COMPILER`,
//! `DFACS_CASADI_C_FLAGS`, `DFACS_RUSTFLAGS`) for the benchmark to print.

/// The CPU of the last `-C target-cpu=` in cargo's encoded rustflags (the
/// one rustc uses), if any.
fn rustc_target_cpu(encoded: &str) -> Option<String> {
    let args: Vec<&str> = encoded.split('\u{1f}').filter(|a| !a.is_empty()).collect();
    let mut cpu = None;
    for (i, arg) in args.iter().enumerate() {
        let codegen = match *arg {
            "-C" | "--codegen" => args.get(i + 1).copied(),
            a => a
                .strip_prefix("-C")
                .or_else(|| a.strip_prefix("--codegen="))
                .map(str::trim_start),
        };
        if let Some(value) = codegen.and_then(|c| c.strip_prefix("target-cpu=")) {
            cpu = Some(value.to_string());
        }
    }
    cpu
}

fn main() {
    println!("cargo::rerun-if-changed=c/model.c");
    println!("cargo::rerun-if-env-changed=CARGO_ENCODED_RUSTFLAGS");
    let rustflags = std::env::var("CARGO_ENCODED_RUSTFLAGS").unwrap_or_default();
    if rustflags.contains("target-feature") {
        println!(
            "cargo::warning=-C target-feature is not passed to CasADi's C: only -C target-cpu is"
        );
    }

    let mut build = cc::Build::new();
    build
        .file("c/model.c")
        .opt_level(3)
        // CasADi's C declares registers it never reads back; its warnings are not ours.
        .warnings(false);
    if let Some(cpu) = rustc_target_cpu(&rustflags).filter(|cpu| cpu != "x86-64") {
        build.flag(format!("-march={cpu}"));
    }

    // The compiler's first line of `--version`, else its path.
    let compiler = build.get_compiler();
    let version = compiler
        .to_command()
        .arg("--version")
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .and_then(|s| s.lines().next().map(str::to_string))
        .unwrap_or_else(|| compiler.path().display().to_string());
    let flags: Vec<String> = compiler
        .args()
        .iter()
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    println!("cargo::rustc-env=DFACS_CASADI_C_COMPILER={version}");
    println!("cargo::rustc-env=DFACS_CASADI_C_FLAGS={}", flags.join(" "));
    println!(
        "cargo::rustc-env=DFACS_RUSTFLAGS={}",
        rustflags.replace('\u{1f}', " ")
    );
    build.compile("casadi_model");
}
