//! Scenario loading on arbitrary text: bytes that are not UTF-8 are skipped (a scenario file is
//! text: `load_file` refuses them with an I/O error before parsing); any text must give a
//! `Definition` or a one-line `LoadError`, never a panic.
//!
//! `extends` resolves built-in names, and file names in `scenarios/data/` (the folder the text
//! is loaded as if it were in), so that both kinds of parent are reached. An input may take at
//! most 10 s of CPU ([`cpu_limit`]).

#![no_main]

#[path = "cpu_limit.rs"]
mod cpu_limit;

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/data"));
    match cpu_limit::limited(|| scenarios::load_str(text, "fuzz.toml", dir)) {
        Ok(def) => {
            // What load accepts is inside the model's range.
            scenarios::bounds::check(&def.scenario).expect("a loaded scenario is in range");
        }
        Err(e) => {
            let message = e.to_string();
            assert!(
                !message.contains('\n') && !message.trim().is_empty(),
                "not a one-line error: {message:?}"
            );
        }
    }
});
