//! Compiles CasADi's C (`c/model.c`, written by `derive/generate.py`) the way
//! CasADi's documentation suggests for speed: gcc -O3 -march=native.

fn main() {
    println!("cargo::rerun-if-changed=c/model.c");
    cc::Build::new()
        .file("c/model.c")
        .opt_level(3)
        .flag("-march=native")
        // CasADi's C declares registers it never reads back; its warnings are not ours.
        .warnings(false)
        .compile("casadi_model");
}
