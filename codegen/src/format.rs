//! Token streams to source text: prettyplease, then rustfmt, so that the
//! files are exactly what `cargo fmt` would leave.

use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

use proc_macro2::TokenStream;

use crate::error::Error;

/// The edition the generated crate inherits from the workspace.
pub const EDITION: &str = "2024";

/// Prints `tokens` as a Rust file with prettyplease, `header` (comment lines)
/// and a blank line first.
pub fn unparse(header: &str, tokens: TokenStream, what: &str) -> Result<String, Error> {
    let file: syn::File = syn::parse2(tokens)
        .map_err(|e| Error::new(format!("internal: the emitted {what} does not parse: {e}")))?;
    Ok(format!(
        "{header}\n{}",
        space_items(&prettyplease::unparse(&file))
    ))
}

/// Adds the blank lines that prettyplease leaves out (rustfmt keeps but does
/// not add them): between documented items, after the crate attributes, and
/// between groups of `use`, `mod` and `extern crate` lines. Item starts are
/// recognised by their first characters, which is safe here: emitted
/// function bodies hold only `let` and assignment statements, and an `impl`
/// block starts at the first column.
pub fn space_items(text: &str) -> String {
    fn kind(line: &str) -> Option<&'static str> {
        let kinds = [
            ("use ", "use"),
            ("pub use ", "pub use"),
            ("mod ", "mod"),
            ("pub mod ", "mod"),
            ("extern crate ", "extern"),
        ];
        let kind = kinds.iter().find(|(prefix, _)| line.starts_with(prefix));
        kind.filter(|_| line.ends_with(';')).map(|&(_, kind)| kind)
    }
    let mut out = String::with_capacity(text.len() + text.len() / 16);
    let mut prev = "";
    for line in text.lines() {
        let cur = line.trim_start();
        let starts_item = cur.starts_with("///")
            || (cur.starts_with("#[") && !cur.starts_with("#!["))
            || line.starts_with("impl");
        let prev_ends_item = prev.ends_with(';') || prev.ends_with('}');
        let after_crate_attrs =
            prev.starts_with("#![") && !cur.starts_with("#![") && !cur.starts_with("//");
        let after_crate_doc = prev.starts_with("//!") && !cur.starts_with("//!");
        let new_group = matches!((kind(prev), kind(cur)), (Some(a), Some(b)) if a != b);
        let blank = !prev.is_empty()
            && !cur.is_empty()
            && ((starts_item && (prev_ends_item || prev.starts_with("//!")))
                || after_crate_attrs
                || after_crate_doc
                || new_group);
        if blank {
            out.push('\n');
        }
        out.push_str(line);
        out.push('\n');
        prev = cur;
    }
    out
}

/// Puts `comment` on the line above each line that is exactly `line`;
/// every line must be found.
pub fn annotate(text: &str, comments: &[(String, String)]) -> Result<String, Error> {
    let mut out = String::with_capacity(text.len());
    let mut found = vec![false; comments.len()];
    for line in text.lines() {
        for (k, (target, comment)) in comments.iter().enumerate() {
            if line == target {
                out.push_str(comment);
                out.push('\n');
                found[k] = true;
            }
        }
        out.push_str(line);
        out.push('\n');
    }
    if let Some(k) = found.iter().position(|f| !f) {
        return Err(Error::new(format!(
            "internal: no line {:?} to annotate",
            comments[k].0
        )));
    }
    Ok(out)
}

/// `text` as rustfmt formats it, run in `dir` so that it finds the same
/// rustfmt.toml (if any) that `cargo fmt` would.
pub fn rustfmt(text: &str, dir: &Path, what: &str) -> Result<String, Error> {
    if !dir.is_dir() {
        // Spawning in a missing folder fails as if rustfmt were missing.
        return Err(Error::new(format!(
            "{}: no such folder to run rustfmt in",
            dir.display()
        )));
    }
    let mut child = Command::new("rustfmt")
        .args(["--edition", EDITION])
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| {
            Error::new(format!(
                "cannot run rustfmt ({e}): it must be on PATH (rustup component add rustfmt) \
                 so that the emitted {what} is what cargo fmt leaves"
            ))
        })?;
    // Write from a thread while wait_with_output reads stdout and stderr.
    let mut stdin = child.stdin.take();
    let input = text.to_owned();
    let writer = std::thread::spawn(move || stdin.as_mut().map(|s| s.write_all(input.as_bytes())));
    let output = child
        .wait_with_output()
        .map_err(|e| Error::new(format!("rustfmt on the emitted {what}: {e}")))?;
    let wrote = writer.join().ok().flatten();
    let formatted = String::from_utf8(output.stdout).ok();
    match (output.status.success(), wrote, formatted) {
        (true, Some(Ok(())), Some(formatted)) => Ok(formatted),
        _ => {
            let errors = String::from_utf8_lossy(&output.stderr);
            let first = errors
                .lines()
                .find(|l| !l.trim().is_empty())
                .unwrap_or("no message");
            Err(Error::new(format!(
                "rustfmt failed on the emitted {what} ({}): {first}",
                output.status
            )))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{annotate, space_items};

    #[test]
    fn spaces_items() {
        let text = "//! Doc.\n#![no_std]\n#[cfg(x)]\nextern crate std;\nmod a;\npub mod b;\npub use b::b;\n\
                    /// One.\npub const A: usize = 1;\n/// Two.\npub fn f() {\n    let w0 = 1.0;\n    y[0] = w0;\n}\n";
        let expected = "//! Doc.\n\n#![no_std]\n\n#[cfg(x)]\nextern crate std;\n\nmod a;\npub mod b;\n\npub use b::b;\n\n\
                        /// One.\npub const A: usize = 1;\n\n/// Two.\npub fn f() {\n    let w0 = 1.0;\n    y[0] = w0;\n}\n";
        assert_eq!(space_items(text), expected);
    }

    #[test]
    fn annotates_exact_lines() {
        let comments = [("#![a]".to_owned(), "// why".to_owned())];
        assert_eq!(
            annotate("x\n#![a]\n", &comments).as_deref(),
            Ok("x\n// why\n#![a]\n")
        );
        assert!(annotate("#![ab]\n", &comments).is_err());
    }
}
