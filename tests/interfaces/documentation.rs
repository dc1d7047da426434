//! Every fenced code block of README.md, CHANGELOG.md and docs/ (every `.md`
//! in it and its subfolders) carries a marker on
//! the line before its fence, an HTML comment that GitHub does not render,
//! and runs as it says:
//!
//! - `<!-- run -->`: run as written, in a copy of the repository (its
//!   files without `.git`, `runs` and build folders; `target` links to a
//!   target folder of the blocks' own, `target/doc-blocks`).
//! - `<!-- run-reduced: CLAUSES -->`: run so, with the reduction its
//!   clauses state (the prose beside the block says it in words).
//! - `<!-- check -->`, `<!-- check: CLAUSES -->`: parsed or compiled only.
//!
//! Anything after ` # ` is a note for the reader of the source.
//!
//! Clauses, separated by `; `, each quoting in backticks:
//!
//! - ``after `CMD` ``: CMD runs first (through bash, in the same folder):
//!   what the prose says the block needs (`dfacs linearize -o .`).
//! - ``replace `A` with `B` ``: in the block's text, a reduction.
//! - ``in `FILE` replace `A` with `B` ``: in the copy's FILE, a reduction.
//! - `scenario`: a TOML block is a scenario, flown by `run`
//!   (`dfacs simulate`) and checked by `check` (`dfacs scenario --check`);
//!   any other TOML block is parsed as TOML.
//! - ``excerpt of `FILE` ``: the block's lines are consecutive lines of
//!   FILE, as written (FILE is compiled or run by its own test): the check
//!   of a C fragment, and of an example a test runs from its own file
//!   (`examples/scenario.toml`), whatever the block's language.
//! - ``values of `FILE` ``: every number of the block is one that FILE
//!   writes (the same double), the check of a table of numbers.
//!
//! Blocks run by language: `sh` through `bash -e -o pipefail` (check: `bash
//! -n`), `python` through `python3` (check: `ast.parse`), `matlab` through
//! GNU Octave (skipped without it or its control package, a failure under
//! `CI=true`, as `tests/octave.rs`), `toml` as above. A block without a
//! language is plain text, checked by its `values of` alone. A Python block
//! that imports `dfacs` needs the package (the README's test command
//! installs it): skipped without it, a failure under `CI=true`.
//!
//! In a shell block `dfacs` is this build's binary, and `cargo run
//! --release [-q] -- ARGS` runs it: the binary cargo would build and start,
//! without a second cargo waiting for this build's lock. Any other cargo
//! command goes to cargo itself.
//!
//! Every relative link of those documents, `[text](path)` and
//! `[text](path#anchor)`, points at a file of the repository and, for an
//! anchor, at a heading of the markdown file it names (GitHub's anchors).
//!
//! The examples are written in the default layout (the `dfacs rhs` state
//! vector of docs/command-line.md): tests/model_change.py's reordered layout skips
//! the `docs_run_` tests.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The most seconds one command of a block may take, far above the longest
/// (the closed-loop day, under half a minute on 2 shared cores): a block
/// that hangs (a cluster that never closes) fails instead.
const LIMIT_S: u32 = 300;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Run,
    RunReduced,
    Check,
}

#[derive(Debug, Clone, PartialEq)]
enum Clause {
    After(String),
    Replace(String, String),
    InFile(String, String, String),
    Scenario,
    ExcerptOf(String),
    ValuesOf(String),
}

#[derive(Debug)]
struct Block {
    /// `README.md:152`, the fence's line.
    place: String,
    lang: String,
    text: String,
    kind: Kind,
    clauses: Vec<Clause>,
}

/// The markdown files whose blocks and links are checked: README.md,
/// CHANGELOG.md and every `.md` under docs/.
fn documents() -> Vec<PathBuf> {
    let root = Path::new(ROOT);
    let mut docs = vec![root.join("README.md"), root.join("CHANGELOG.md")];
    let mut folders = vec![root.join("docs")];
    let mut found = Vec::new();
    while let Some(folder) = folders.pop() {
        for entry in std::fs::read_dir(&folder).expect("a docs/ folder") {
            let path = entry.expect("a docs/ entry").path();
            if path.is_dir() {
                folders.push(path);
            } else if path.extension().is_some_and(|e| e == "md") {
                found.push(path);
            }
        }
    }
    found.sort();
    docs.extend(found);
    docs
}

/// `doc`'s path from the repository's root, as messages name it.
fn name_of(doc: &Path) -> String {
    doc.strip_prefix(ROOT)
        .unwrap_or(doc)
        .display()
        .to_string()
        .trim_start_matches('/')
        .to_owned()
}

/// The lines of `text` outside its fenced blocks, with their numbers from 1.
fn prose(text: &str) -> Vec<(usize, &str)> {
    let mut inside = false;
    let mut lines = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.starts_with("```") {
            inside = !inside;
        } else if !inside {
            lines.push((i + 1, line));
        }
    }
    lines
}

/// `s` without its leading backtick-quoted text, and that text.
fn quoted(s: &str) -> Result<(String, &str), String> {
    let rest = s
        .strip_prefix('`')
        .ok_or_else(|| format!("expected `...` at `{s}`"))?;
    let end = rest
        .find('`')
        .ok_or_else(|| format!("unclosed ` in `{s}`"))?;
    Ok((rest[..end].to_owned(), &rest[end + 1..]))
}

/// `` `A` with `B` `` at the start of `s`, and what follows it.
fn replacement(s: &str) -> Result<(String, String, &str), String> {
    let (a, rest) = quoted(s)?;
    let rest = rest
        .strip_prefix(" with ")
        .ok_or_else(|| format!("expected ` with ` after `{a}`"))?;
    let (b, rest) = quoted(rest)?;
    Ok((a, b, rest))
}

/// One clause at the start of `s`, and what follows it.
fn clause(s: &str) -> Result<(Clause, &str), String> {
    if let Some(rest) = s.strip_prefix("scenario") {
        return Ok((Clause::Scenario, rest));
    }
    if let Some(rest) = s.strip_prefix("after ") {
        let (cmd, rest) = quoted(rest)?;
        return Ok((Clause::After(cmd), rest));
    }
    if let Some(rest) = s.strip_prefix("excerpt of ") {
        let (file, rest) = quoted(rest)?;
        return Ok((Clause::ExcerptOf(file), rest));
    }
    if let Some(rest) = s.strip_prefix("values of ") {
        let (file, rest) = quoted(rest)?;
        return Ok((Clause::ValuesOf(file), rest));
    }
    if let Some(rest) = s.strip_prefix("replace ") {
        let (a, b, rest) = replacement(rest)?;
        return Ok((Clause::Replace(a, b), rest));
    }
    if let Some(rest) = s.strip_prefix("in ") {
        let (file, rest) = quoted(rest)?;
        let rest = rest
            .strip_prefix(" replace ")
            .ok_or_else(|| format!("expected ` replace ` after `{file}`"))?;
        let (a, b, rest) = replacement(rest)?;
        return Ok((Clause::InFile(file, a, b), rest));
    }
    Err(format!("unknown clause at `{s}`"))
}

/// The marker `<!-- KIND[: CLAUSES] -->` of `line`.
fn marker(line: &str) -> Result<(Kind, Vec<Clause>), String> {
    let inner = line
        .trim()
        .strip_prefix("<!--")
        .and_then(|s| s.strip_suffix("-->"))
        .ok_or("no marker (`<!-- run -->`, `<!-- run-reduced: ... -->` or `<!-- check -->`) on the line before the fence")?
        .trim();
    // A note for the reader of the source, after ` # `.
    let inner = inner.split_once(" # ").map_or(inner, |(m, _)| m).trim_end();
    let (kind, mut rest) = match inner.split_once(':') {
        Some((kind, rest)) => (kind, rest.trim_start()),
        None => (inner, ""),
    };
    let kind = match kind {
        "run" => Kind::Run,
        "run-reduced" => Kind::RunReduced,
        "check" => Kind::Check,
        other => return Err(format!("unknown marker `{other}`")),
    };
    let mut clauses = Vec::new();
    while !rest.is_empty() {
        let (c, after) = clause(rest)?;
        clauses.push(c);
        rest = match after.strip_prefix("; ") {
            Some(next) => next,
            None if after.is_empty() => after,
            None => return Err(format!("expected `; ` or the end at `{after}`")),
        };
    }
    let reductions = clauses
        .iter()
        .filter(|c| matches!(c, Clause::Replace(..) | Clause::InFile(..)))
        .count();
    match kind {
        Kind::RunReduced if reductions == 0 => {
            Err("run-reduced states no reduction (`replace` or `in ... replace`)".to_owned())
        }
        Kind::Run | Kind::Check if reductions > 0 => {
            Err("a reduction belongs to run-reduced alone".to_owned())
        }
        _ => Ok((kind, clauses)),
    }
}

/// Every fenced block of the documents, or what is wrong with the markers.
fn blocks() -> (Vec<Block>, Vec<String>) {
    let (mut blocks, mut errors) = (Vec::new(), Vec::new());
    for doc in documents() {
        let name = name_of(&doc);
        let text = std::fs::read_to_string(&doc).expect("a document");
        let lines: Vec<&str> = text.lines().collect();
        let mut i = 0;
        while i < lines.len() {
            let Some(info) = lines[i].strip_prefix("```") else {
                i += 1;
                continue;
            };
            let place = format!("{name}:{}", i + 1);
            let lang = info.trim().to_owned();
            let end = (i + 1..lines.len())
                .find(|&k| lines[k].starts_with("```"))
                .unwrap_or(lines.len());
            let body: String = lines[i + 1..end].iter().map(|l| format!("{l}\n")).collect();
            let before = if i == 0 { "" } else { lines[i - 1] };
            match marker(before) {
                Ok((kind, clauses)) => {
                    let known = ["sh", "python", "toml", "matlab", "c", ""];
                    if !known.contains(&lang.as_str()) {
                        errors.push(format!("{place}: no runner for `{lang}` blocks"));
                    } else if (lang == "c" || lang.is_empty()) && kind != Kind::Check {
                        errors.push(format!("{place}: a `{lang}` block can only be checked"));
                    }
                    blocks.push(Block {
                        place,
                        lang,
                        text: body,
                        kind,
                        clauses,
                    });
                }
                Err(e) => errors.push(format!("{place}: {e}")),
            }
            i = end + 1;
        }
    }
    (blocks, errors)
}

fn ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true")
}

/// Ok, or why a tool is missing: a skip, or under CI=true a failure.
fn needs(tool: &str, probe: &mut Command) -> Result<bool, String> {
    let ok = probe.output().is_ok_and(|o| o.status.success());
    if ok {
        return Ok(true);
    }
    if ci() {
        return Err(format!("CI=true: {tool} is required"));
    }
    eprintln!("skipped: no {tool}");
    Ok(false)
}

/// A scratch folder holding `repo` (a copy of the repository, for a block
/// that runs; empty for one that is checked) and `bin` (this build's
/// `dfacs` and the cargo shim), removed on drop.
struct Workspace {
    dir: tempfile::TempDir,
}

impl Workspace {
    fn new(copy: bool) -> Self {
        let dir = tempfile::tempdir().expect("temp dir");
        if copy {
            copy_tree(Path::new(ROOT), &dir.path().join("repo"), true);
        } else {
            std::fs::create_dir(dir.path().join("repo")).expect("repo");
        }
        // A block's own cargo (`cargo build --release -p dfacs-ffi`) builds in
        // a target folder of the blocks' own: in this build's, it would
        // rebuild in place, with other features, artifacts that the running
        // `cargo test` links later (its doctests).
        let target = Path::new(env!("CARGO_BIN_EXE_dfacs"))
            .parent()
            .and_then(Path::parent)
            .expect("the target folder")
            .join("doc-blocks");
        std::fs::create_dir_all(&target).expect("the blocks' target folder");
        std::os::unix::fs::symlink(target, dir.path().join("repo/target")).expect("target link");
        let bin = dir.path().join("bin");
        std::fs::create_dir(&bin).expect("bin");
        std::os::unix::fs::symlink(env!("CARGO_BIN_EXE_dfacs"), bin.join("dfacs"))
            .expect("dfacs link");
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
        let shim = format!(
            "#!/usr/bin/env bash\n\
             # `cargo run --release [-q] -- ARGS`: this build's dfacs.\n\
             if [ \"$1\" = run ]; then\n\
               shift\n\
               while [ \"$#\" -gt 0 ] && [ \"$1\" != -- ]; do\n\
                 case \"$1\" in --release|-q|--quiet) shift ;;\n\
                   *) echo \"the documentation test runs no cargo run $1\" >&2; exit 2 ;; esac\n\
               done\n\
               shift\n\
               exec dfacs \"$@\"\n\
             fi\n\
             exec '{cargo}' \"$@\"\n"
        );
        let path = bin.join("cargo");
        std::fs::write(&path, shim).expect("cargo shim");
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).expect("chmod");
        Workspace { dir }
    }

    fn repo(&self) -> PathBuf {
        self.dir.path().join("repo")
    }

    /// `program ARGS` in the copy, `bin` first on the PATH, stopped by
    /// coreutils' `timeout` (exit status 124) after [`LIMIT_S`].
    fn command(&self, program: &str) -> Command {
        let path = std::env::var("PATH").unwrap_or_default();
        let mut c = Command::new("timeout");
        c.arg(LIMIT_S.to_string()).arg(program);
        c.current_dir(self.repo()).env(
            "PATH",
            format!("{}:{path}", self.dir.path().join("bin").display()),
        );
        c
    }

    /// `text` written to the scratch file `name`, outside the copy.
    fn file(&self, name: &str, text: &str) -> PathBuf {
        let path = self.dir.path().join(name);
        std::fs::write(&path, text).expect("a scratch file");
        path
    }
}

fn copy_tree(from: &Path, to: &Path, top: bool) {
    std::fs::create_dir_all(to).expect("a folder of the copy");
    for entry in std::fs::read_dir(from).expect("a folder") {
        let entry = entry.expect("an entry");
        let name = entry.file_name();
        // Build folders, caches and run outputs, none of which a block reads.
        let skip = [".git", "target", "__pycache__", ".pytest_cache"]
            .iter()
            .any(|s| name == *s)
            || (top && (name == "runs" || name == "validation"));
        let kind = entry.file_type().expect("a file type");
        if skip || kind.is_symlink() {
            continue;
        }
        if kind.is_dir() {
            copy_tree(&entry.path(), &to.join(&name), false);
        } else {
            std::fs::copy(entry.path(), to.join(&name)).expect("a file copied");
        }
    }
}

/// What a failed command printed, its last lines.
fn failure(out: &Output) -> Option<String> {
    if out.status.success() {
        return None;
    }
    let tail = |b: &[u8]| {
        let s = String::from_utf8_lossy(b);
        let lines: Vec<&str> = s.lines().collect();
        lines[lines.len().saturating_sub(20)..].join("\n")
    };
    Some(format!(
        "{}\n--- stdout\n{}\n--- stderr\n{}",
        out.status,
        tail(&out.stdout),
        tail(&out.stderr)
    ))
}

/// The block's text with its reductions, the copy's files edited, and its
/// `after` commands run; the block's text to run.
fn prepare(block: &Block, ws: &Workspace) -> Result<String, String> {
    for c in &block.clauses {
        if let Clause::ExcerptOf(file) = c {
            let whole = std::fs::read_to_string(Path::new(ROOT).join(file))
                .map_err(|e| format!("{file}: {e}"))?;
            if !excerpt(&block.text, &whole) {
                return Err(format!("the block is not in {file} as written"));
            }
        }
    }
    let mut text = block.text.clone();
    for c in &block.clauses {
        match c {
            Clause::Replace(a, b) => {
                if !text.contains(a.as_str()) {
                    return Err(format!("`{a}` is not in the block"));
                }
                text = text.replace(a.as_str(), b);
            }
            Clause::InFile(file, a, b) => {
                let path = ws.repo().join(file);
                let content = std::fs::read_to_string(&path).map_err(|e| format!("{file}: {e}"))?;
                if !content.contains(a.as_str()) {
                    return Err(format!("`{a}` is not in {file}"));
                }
                std::fs::write(&path, content.replace(a.as_str(), b))
                    .map_err(|e| format!("{file}: {e}"))?;
            }
            Clause::After(cmd) => {
                let out = ws
                    .command("bash")
                    .args(["-e", "-o", "pipefail", "-c", cmd])
                    .output()
                    .map_err(|e| e.to_string())?;
                if let Some(why) = failure(&out) {
                    return Err(format!("`{cmd}` failed: {why}"));
                }
            }
            Clause::Scenario | Clause::ExcerptOf(_) | Clause::ValuesOf(_) => {}
        }
    }
    Ok(text)
}

/// Runs or checks each block of language `lang` by `run(block, text,
/// workspace)`; panics listing every failure.
fn each(lang: &str, run: impl Fn(&Block, &str, &Workspace) -> Result<(), String>) {
    let (blocks, errors) = blocks();
    assert!(errors.is_empty(), "{}", errors.join("\n"));
    let mut failures = String::new();
    let mut count = 0;
    for block in blocks.iter().filter(|b| b.lang == lang) {
        count += 1;
        let ws = Workspace::new(block.kind != Kind::Check);
        let outcome = prepare(block, &ws).and_then(|text| run(block, &text, &ws));
        if let Err(why) = outcome {
            let _ = writeln!(failures, "{} ({:?}): {why}\n", block.place, block.kind);
        }
    }
    assert!(count > 0, "no `{lang}` block found");
    assert!(failures.is_empty(), "{failures}");
}

fn output(c: &mut Command) -> Result<(), String> {
    let out = c.output().map_err(|e| e.to_string())?;
    failure(&out).map_or(Ok(()), Err)
}

/// Whether the lines of `block` are consecutive lines of `whole`, each
/// indented there by the same whitespace.
fn excerpt(block: &str, whole: &str) -> bool {
    let (block, whole): (Vec<&str>, Vec<&str>) = (block.lines().collect(), whole.lines().collect());
    let Some(first) = block.first() else {
        return false;
    };
    (0..whole.len().saturating_sub(block.len() - 1)).any(|start| {
        let Some(indent) = whole[start].strip_suffix(first) else {
            return false;
        };
        indent.trim().is_empty()
            && block.iter().zip(&whole[start..]).all(|(b, w)| {
                w.strip_prefix(indent) == Some(b) || (b.is_empty() && w.trim().is_empty())
            })
    })
}

#[test]
fn an_excerpt_is_found_at_any_indentation() {
    let file = "int f(void) {\n    int a = 1;\n    return a;\n}\n";
    assert!(excerpt("int a = 1;\nreturn a;\n", file));
    assert!(!excerpt("int a = 1;\n}\n", file));
    assert!(!excerpt("return a;\nint a = 1;\n", file));
}

#[test]
fn docs_every_block_has_a_marker() {
    let (blocks, errors) = blocks();
    assert!(errors.is_empty(), "{}", errors.join("\n"));
    assert!(blocks.len() >= 10, "only {} blocks found", blocks.len());
}

#[test]
fn a_marker_says_how_a_block_runs() {
    assert_eq!(marker("<!-- run -->"), Ok((Kind::Run, vec![])));
    assert_eq!(
        marker("<!-- run-reduced: in `a.toml` replace `runs = 200` with `runs = 2`; after `x` -->"),
        Ok((
            Kind::RunReduced,
            vec![
                Clause::InFile("a.toml".into(), "runs = 200".into(), "runs = 2".into()),
                Clause::After("x".into())
            ]
        ))
    );
    assert_eq!(
        marker("<!-- check: scenario # why not -->"),
        Ok((Kind::Check, vec![Clause::Scenario]))
    );
    assert!(marker("```").is_err());
    assert!(marker("<!-- run-reduced: scenario -->").is_err());
    assert!(marker("<!-- run: replace `a` with `b` -->").is_err());
    assert!(marker("<!-- check: scenaria -->").is_err());
    assert!(marker("<!-- check: scenario, -->").is_err());
}

#[test]
fn docs_run_shell_blocks() {
    each("sh", |block, text, ws| {
        let script = ws.file("block.sh", text);
        match block.kind {
            Kind::Check => output(ws.command("bash").arg("-n").arg(&script)),
            Kind::Run | Kind::RunReduced => output(
                ws.command("bash")
                    .args(["-e", "-o", "pipefail"])
                    .arg(&script),
            ),
        }
    });
}

#[test]
fn docs_run_python_blocks() {
    each("python", |block, text, ws| {
        let script = ws.file("block.py", text);
        if block.kind == Kind::Check {
            let parse = "import ast, sys; ast.parse(open(sys.argv[1]).read(), sys.argv[1])";
            return output(ws.command("python3").args(["-c", parse]).arg(&script));
        }
        let imports_dfacs = text
            .lines()
            .any(|l| l.trim() == "import dfacs" || l.trim_start().starts_with("from dfacs"));
        if imports_dfacs
            && !needs(
                "dfacs Python package (python3 -m pip install ./python)",
                Command::new("python3").args(["-c", "import dfacs"]),
            )?
        {
            return Ok(());
        }
        output(ws.command("python3").arg(&script))
    });
}

#[test]
fn docs_run_octave_blocks() {
    each("matlab", |block, text, ws| {
        if block.kind == Kind::Check {
            return Err("a MATLAB block is run, not checked".to_owned());
        }
        let probe = Command::new("octave")
            .args(["--no-gui", "--quiet", "--no-window-system", "--eval"])
            .arg("pkg load control")
            .output();
        let available = probe.is_ok_and(|o| o.status.success());
        if !available {
            if ci() {
                return Err(
                    "CI=true: GNU Octave with octave-control is required (apt-get install \
                     --no-install-recommends octave octave-control)"
                        .to_owned(),
                );
            }
            eprintln!("skipped {}: no GNU Octave with octave-control", block.place);
            return Ok(());
        }
        output(ws.command("octave").args([
            "--no-gui",
            "--quiet",
            "--no-window-system",
            "--eval",
            text,
        ]))
    });
}

#[test]
fn docs_run_toml_blocks() {
    each("toml", |block, text, ws| {
        let file = ws.file("block.toml", text);
        let scenario = block.clauses.contains(&Clause::Scenario);
        match (scenario, block.kind) {
            (false, Kind::Check) => toml::from_str::<toml::Table>(text)
                .map(|_| ())
                .map_err(|e| e.to_string()),
            (false, _) => Err("only a scenario (`scenario`) is run".to_owned()),
            (true, Kind::Check) => {
                output(ws.command("dfacs").args(["scenario", "--check"]).arg(&file))
            }
            (true, _) => output(ws.command("dfacs").arg("simulate").arg(&file).args([
                "-o",
                "runs/block",
                "-q",
            ])),
        }
    });
}

/// The numbers of `text`: its words that read as a double, with a digit
/// and a decimal point or an exponent (a unit's power, `s^-2`, is none).
fn numbers(text: &str) -> Vec<f64> {
    text.split(|c: char| !(c.is_ascii_digit() || "eE.+-".contains(c)))
        .filter(|w| w.contains(|c: char| c.is_ascii_digit()) && w.contains(['.', 'e', 'E']))
        .filter_map(|w| w.parse().ok())
        .collect()
}

#[test]
fn numbers_are_the_values_not_the_units() {
    assert_eq!(
        numbers("K_RT [s^-2 m/rad]  rows x\n   4.0031e-10  -3.4E+2  7 2.5\n"),
        [4.0031e-10, -340.0, 2.5]
    );
}

#[test]
fn docs_text_blocks_hold_the_values_of_their_source() {
    each("", |block, text, _| {
        let mut checked = false;
        for c in &block.clauses {
            let Clause::ValuesOf(file) = c else { continue };
            let source = std::fs::read_to_string(Path::new(ROOT).join(file))
                .map_err(|e| format!("{file}: {e}"))?;
            let known: Vec<u64> = numbers(&source).iter().map(|v| v.to_bits()).collect();
            let missing: Vec<f64> = numbers(text)
                .into_iter()
                .filter(|v| !known.contains(&v.to_bits()))
                .collect();
            if !missing.is_empty() {
                return Err(format!("{missing:?} are not in {file}"));
            }
            checked = true;
        }
        if checked {
            Ok(())
        } else {
            Err("a text block names the file of its values (`values of`)".to_owned())
        }
    });
}

#[test]
fn docs_c_fragments_are_excerpts_of_compiled_files() {
    // `prepare` has checked the excerpt against its file.
    each("c", |block, _, _| {
        if block
            .clauses
            .iter()
            .any(|c| matches!(c, Clause::ExcerptOf(_)))
        {
            Ok(())
        } else {
            Err("a C block names the file it is an excerpt of".to_owned())
        }
    });
}

/// GitHub's anchor of a heading's text: lower case, every character but
/// letters, digits, `-`, `_` and spaces dropped, spaces made `-`.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, '-' | '_' | ' '))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors of a markdown text's headings; a repeated one takes `-1`,
/// `-2`, ... as on GitHub.
fn anchors(text: &str) -> Vec<String> {
    let mut found = Vec::new();
    let mut seen = std::collections::HashMap::<String, usize>::new();
    for (_, line) in prose(text) {
        let hashes = line.chars().take_while(|&c| c == '#').count();
        let Some(heading) = line[hashes..].strip_prefix(' ') else {
            continue;
        };
        if !(1..=6).contains(&hashes) {
            continue;
        }
        let base = anchor(heading);
        let times = seen.entry(base.clone()).or_insert(0);
        found.push(if *times == 0 {
            base
        } else {
            format!("{base}-{times}")
        });
        *times += 1;
    }
    found
}

#[test]
fn anchors_are_githubs() {
    assert_eq!(
        anchors(
            "# Guarantees, and the command that checks each\n## `dfacs rhs`: one call\n## Notes\n## Notes\n```\n# not a heading\n```\n"
        ),
        [
            "guarantees-and-the-command-that-checks-each",
            "dfacs-rhs-one-call",
            "notes",
            "notes-1"
        ]
    );
}

/// The targets of the inline links `[text](target)` of a line.
fn links(line: &str) -> Vec<&str> {
    let mut targets = Vec::new();
    let mut rest = line;
    while let Some(at) = rest.find("](") {
        let after = &rest[at + 2..];
        let Some(end) = after.find(')') else { break };
        targets.push(&after[..end]);
        rest = &after[end..];
    }
    targets
}

#[test]
fn docs_links_resolve() {
    let mut broken = Vec::new();
    for doc in documents() {
        let text = std::fs::read_to_string(&doc).expect("a document");
        let folder = doc.parent().expect("a document's folder");
        for (number, line) in prose(&text) {
            for target in links(line) {
                if target.contains("://") || target.starts_with("mailto:") {
                    continue;
                }
                let (path, fragment) = target.split_once('#').unwrap_or((target, ""));
                let file = if path.is_empty() {
                    doc.clone()
                } else {
                    folder.join(path)
                };
                let place = format!("{}:{number}: `{target}`", name_of(&doc));
                if !file.exists() {
                    broken.push(format!("{place}: no file {}", file.display()));
                    continue;
                }
                if fragment.is_empty() {
                    continue;
                }
                let heads = std::fs::read_to_string(&file).map(|t| anchors(&t));
                if !heads.is_ok_and(|h| h.iter().any(|a| a == fragment)) {
                    broken.push(format!("{place}: no heading #{fragment}"));
                }
            }
        }
    }
    assert!(broken.is_empty(), "{}", broken.join("\n"));
}
