//! Codegen's IR readers: any bytes give a validated function or layout, or
//! an error, never a panic; what they accept, the emitters turn into source
//! or an error. A function is emitted against the committed model's layout.
#![no_main]
#![forbid(unsafe_code)]

use std::sync::OnceLock;

use dfacs_codegen::{emit_function_module, emit_layout_crate, ir, layout};
use libfuzzer_sys::fuzz_target;

fn committed_layout() -> &'static Option<layout::Layout> {
    static LAYOUT: OnceLock<Option<layout::Layout>> = OnceLock::new();
    LAYOUT.get_or_init(|| layout::parse(include_bytes!("../../generated/ir/layout.json")).ok())
}

fuzz_target!(|bytes: &[u8]| {
    if let Ok(function) = ir::parse(bytes)
        && let Some(layout) = committed_layout()
    {
        let _ = emit_function_module(&function, layout);
    }
    if let Ok(layout) = layout::parse(bytes) {
        let model = ir::Model {
            layout,
            layout_sha256: "0".repeat(64),
            functions: Vec::new(),
        };
        let _ = emit_layout_crate(&model, "fuzz");
    }
});
