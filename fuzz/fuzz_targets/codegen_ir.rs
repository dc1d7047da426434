//! Codegen's IR reader: any bytes give a validated function or an error,
//! never a panic; what it accepts, the emitter turns into source or an error.
#![no_main]

use dfacs_codegen::ir::{self, IrFile};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    if let Ok(function) = ir::parse(bytes) {
        let file = IrFile {
            file_name: format!("{}.json", function.name),
            sha256: String::new(),
            function,
        };
        let _ = dfacs_codegen::emit(&[file], "fuzz");
    }
});
