//! The workspace's floors: no import circle between the files of a crate,
//! no hand-written Rust file over 800 lines, plotters named in at most one
//! Cargo.toml. Each crate's module tree is read with syn from its `src/`
//! (every workspace member but the generated crates); a file imports
//! another where a `use` or an inline `crate::`/`self::`/`super::` path (or
//! a path through a child module) names an item defined in it. A re-export
//! of a module's own descendants (`pub use child::Item`, its surface) is a
//! name, not an import, unless the module's own code uses it.
#![allow(
    clippy::expect_used,
    clippy::panic,
    reason = "a check that fails names what it found"
)]

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

use syn::visit::Visit;

/// The repository root, two floors above this crate.
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The longest hand-written Rust file allowed.
const MAX_LINES: usize = 800;

/// A module: the file it is written in, the names it defines, its child
/// modules, and its `use` declarations.
#[derive(Default)]
struct Module {
    file: PathBuf,
    items: BTreeSet<String>,
    children: BTreeSet<String>,
    uses: Vec<Use>,
    /// Inline paths in its code (not in `use`), as written.
    paths: Vec<Vec<String>>,
    /// The first segment of every path in its code: what a re-export is
    /// used as.
    named: BTreeSet<String>,
}

/// One leaf of a `use` tree: `path` brought in as `name` (`None` for a glob).
struct Use {
    path: Vec<String>,
    name: Option<String>,
    public: bool,
}

/// One crate's modules, by path from the crate root.
#[derive(Default)]
struct Crate {
    modules: BTreeMap<Vec<String>, Module>,
}

/// Where a crate's errors of reading are collected.
type Problems = Vec<String>;

impl Crate {
    /// Reads the module tree rooted at `root_file`.
    fn read(root_file: &Path, problems: &mut Problems) -> Self {
        let mut krate = Crate::default();
        let dir = root_file.parent().unwrap_or(Path::new("")).to_path_buf();
        krate.read_file(root_file, &dir, Vec::new(), problems);
        krate
    }

    fn read_file(&mut self, file: &Path, dir: &Path, path: Vec<String>, problems: &mut Problems) {
        let parsed = fs::read_to_string(file)
            .map_err(|e| e.to_string())
            .and_then(|text| syn::parse_file(&text).map_err(|e| e.to_string()));
        match parsed {
            Ok(parsed) => self.read_items(&parsed.items, file, dir, path, problems),
            Err(e) => problems.push(format!("{}: {e}", file.display())),
        }
    }

    /// Registers the module at `path` written in `file`, whose `mod x;`
    /// children are in `dir`.
    fn read_items(
        &mut self,
        items: &[syn::Item],
        file: &Path,
        dir: &Path,
        path: Vec<String>,
        problems: &mut Problems,
    ) {
        let mut module = Module {
            file: file.to_path_buf(),
            ..Module::default()
        };
        let mut children = Vec::new();
        for item in items {
            match item {
                syn::Item::Mod(m) => {
                    let name = m.ident.to_string();
                    module.children.insert(name.clone());
                    children.push((name, m));
                }
                syn::Item::Use(u) => {
                    let public = !matches!(u.vis, syn::Visibility::Inherited);
                    flatten(&u.tree, Vec::new(), public, &mut module.uses);
                }
                other => {
                    if let Some(name) = item_name(other) {
                        module.items.insert(name);
                    }
                    let mut code = Code {
                        module: &mut module,
                    };
                    code.visit_item(other);
                }
            }
        }
        self.modules.insert(path.clone(), module);
        for (name, m) in children {
            let mut child = path.clone();
            child.push(name.clone());
            match &m.content {
                Some((_, items)) => {
                    self.read_items(items, file, &dir.join(&name), child, problems);
                }
                None => {
                    let flat = dir.join(format!("{name}.rs"));
                    let nested = dir.join(&name).join("mod.rs");
                    let found = if flat.is_file() { flat } else { nested };
                    self.read_file(&found, &dir.join(&name), child, problems);
                }
            }
        }
    }

    /// The file that defines what `path` names, seen from module `from`;
    /// `None` for another crate's item or a local name.
    fn resolve(&self, from: &[String], path: &[String], depth: usize) -> Option<&Path> {
        let (first, rest) = path.split_first()?;
        let start: Vec<String> = match first.as_str() {
            "crate" => Vec::new(),
            "self" => from.to_vec(),
            "super" => {
                let mut at = from.to_vec();
                let mut rest = rest;
                at.pop()?;
                while let Some(("super", tail)) = rest.split_first().map(|(h, t)| (h.as_str(), t)) {
                    at.pop()?;
                    rest = tail;
                }
                return self.walk(at, rest, depth);
            }
            _ => {
                let module = self.modules.get(from)?;
                if module.children.contains(first) {
                    return self.walk(from.to_vec(), path, depth);
                }
                // A name brought in by one of the module's own `use`s.
                let used = module
                    .uses
                    .iter()
                    .find(|u| u.name.as_deref() == Some(first.as_str()))?;
                let mut full = used.path.clone();
                full.extend(rest.iter().cloned());
                return self.resolve_use(from, &full, depth);
            }
        };
        self.walk(start, rest, depth)
    }

    /// A `use` path, as written in module `from`.
    fn resolve_use(&self, from: &[String], path: &[String], depth: usize) -> Option<&Path> {
        if depth > 32 {
            return None;
        }
        match path.first().map(String::as_str) {
            Some("crate" | "self" | "super") => self.resolve(from, path, depth + 1),
            Some(first) if self.modules.get(from)?.children.contains(first) => {
                self.walk(from.to_vec(), path, depth + 1)
            }
            _ => None,
        }
    }

    /// Follows `rest` down from the module `at`.
    fn walk(&self, at: Vec<String>, rest: &[String], depth: usize) -> Option<&Path> {
        let module = self.modules.get(&at)?;
        let Some((next, tail)) = rest.split_first() else {
            return Some(&module.file);
        };
        if module.children.contains(next) {
            let mut child = at.clone();
            child.push(next.clone());
            return self.walk(child, tail, depth);
        }
        if module.items.contains(next) {
            return Some(&module.file);
        }
        // A name the module brings in: the file that defines it.
        if let Some(used) = module
            .uses
            .iter()
            .find(|u| u.name.as_deref() == Some(next.as_str()))
        {
            let mut full = used.path.clone();
            full.extend(tail.iter().cloned());
            return self
                .resolve_use(&at, &full, depth + 1)
                .or(Some(&module.file));
        }
        for glob in module.uses.iter().filter(|u| u.name.is_none()) {
            let mut full = glob.path.clone();
            full.extend(rest.iter().cloned());
            if let Some(file) = self.resolve_use(&at, &full, depth + 1)
                && file != module.file
            {
                return Some(file);
            }
        }
        Some(&module.file)
    }

    /// The file-level imports: (importer, imported) pairs of distinct files.
    fn imports(&self) -> BTreeSet<(PathBuf, PathBuf)> {
        let mut edges = BTreeSet::new();
        for (at, module) in &self.modules {
            let mut add = |target: Option<&Path>| {
                if let Some(target) = target
                    && target != module.file
                {
                    edges.insert((module.file.clone(), target.to_path_buf()));
                }
            };
            for u in &module.uses {
                let surface = u.public
                    && descends(&u.path)
                    && !u.name.as_ref().is_some_and(|n| module.named.contains(n));
                if !surface {
                    add(self.resolve_use(at, &u.path, 0));
                }
            }
            for path in &module.paths {
                add(self.resolve(at, path, 0));
            }
        }
        edges
    }
}

/// Whether a `use` path leads into the module's own descendants (`self::x`
/// or a child's name, not `super::` nor `crate::`).
fn descends(path: &[String]) -> bool {
    !matches!(
        path.first().map(String::as_str),
        Some("crate" | "super") | None
    )
}

/// The leaves of a `use` tree under `prefix`.
fn flatten(tree: &syn::UseTree, prefix: Vec<String>, public: bool, out: &mut Vec<Use>) {
    let with = |segment: String| {
        let mut p = prefix.clone();
        p.push(segment);
        p
    };
    match tree {
        syn::UseTree::Path(p) => flatten(&p.tree, with(p.ident.to_string()), public, out),
        syn::UseTree::Name(n) if n.ident == "self" => out.push(Use {
            name: prefix.last().cloned(),
            path: prefix.clone(),
            public,
        }),
        syn::UseTree::Name(n) => out.push(Use {
            path: with(n.ident.to_string()),
            name: Some(n.ident.to_string()),
            public,
        }),
        syn::UseTree::Rename(r) => out.push(Use {
            path: with(r.ident.to_string()),
            name: Some(r.rename.to_string()),
            public,
        }),
        syn::UseTree::Glob(_) => out.push(Use {
            path: prefix.clone(),
            name: None,
            public,
        }),
        syn::UseTree::Group(g) => {
            for t in &g.items {
                flatten(t, prefix.clone(), public, out);
            }
        }
    }
}

/// The name an item defines in its module's namespace.
fn item_name(item: &syn::Item) -> Option<String> {
    let ident = match item {
        syn::Item::Const(i) => &i.ident,
        syn::Item::Enum(i) => &i.ident,
        syn::Item::Fn(i) => &i.sig.ident,
        syn::Item::Static(i) => &i.ident,
        syn::Item::Struct(i) => &i.ident,
        syn::Item::Trait(i) => &i.ident,
        syn::Item::TraitAlias(i) => &i.ident,
        syn::Item::Type(i) => &i.ident,
        syn::Item::Union(i) => &i.ident,
        syn::Item::Macro(i) => i.ident.as_ref()?,
        _ => return None,
    };
    Some(ident.to_string())
}

/// Collects the paths of one module's code; `use` inside a function body
/// counts as the module's.
struct Code<'m> {
    module: &'m mut Module,
}

impl<'ast> Visit<'ast> for Code<'_> {
    fn visit_path(&mut self, path: &'ast syn::Path) {
        let segments: Vec<String> = path.segments.iter().map(|s| s.ident.to_string()).collect();
        if let Some(first) = segments.first() {
            self.module.named.insert(first.clone());
        }
        if path.leading_colon.is_none() && segments.len() > 1 {
            self.module.paths.push(segments);
        }
        syn::visit::visit_path(self, path);
    }

    fn visit_item_use(&mut self, u: &'ast syn::ItemUse) {
        flatten(&u.tree, Vec::new(), false, &mut self.module.uses);
    }

    fn visit_item_mod(&mut self, _: &'ast syn::ItemMod) {}
}

/// The circles of a file graph: each strongly connected set of two or
/// more files, as a shortest chain from its first file back to it, then
/// the set's other files.
fn circles(edges: &BTreeSet<(PathBuf, PathBuf)>) -> Vec<Vec<PathBuf>> {
    let mut next: BTreeMap<&PathBuf, Vec<&PathBuf>> = BTreeMap::new();
    for (a, b) in edges {
        next.entry(a).or_default().push(b);
    }
    let reaches = |from: &PathBuf| {
        let mut seen = BTreeSet::new();
        let mut stack = vec![from];
        while let Some(at) = stack.pop() {
            for n in next.get(at).into_iter().flatten() {
                if seen.insert(*n) {
                    stack.push(n);
                }
            }
        }
        seen
    };
    let files: BTreeSet<&PathBuf> = edges.iter().flat_map(|(a, b)| [a, b]).collect();
    let reach: BTreeMap<&PathBuf, BTreeSet<&PathBuf>> =
        files.iter().map(|f| (*f, reaches(f))).collect();
    let mut done = BTreeSet::new();
    let mut out = Vec::new();
    for f in &files {
        if done.contains(f) || !reach[f].contains(f) {
            continue;
        }
        let set: BTreeSet<&PathBuf> = reach[f]
            .iter()
            .copied()
            .filter(|g| reach[g].contains(f))
            .collect();
        done.extend(set.iter().copied());
        let mut way = chain(f, &set, &next);
        let others: Vec<PathBuf> = set
            .iter()
            .filter(|g| !way.contains(g))
            .map(|g| (*g).clone())
            .collect();
        // A set larger than the chain: its other files follow the chain.
        way.extend(others);
        out.push(way);
    }
    out
}

/// A shortest way from `start` back to itself inside `set`.
fn chain(
    start: &PathBuf,
    set: &BTreeSet<&PathBuf>,
    next: &BTreeMap<&PathBuf, Vec<&PathBuf>>,
) -> Vec<PathBuf> {
    let mut from: BTreeMap<&PathBuf, &PathBuf> = BTreeMap::new();
    let mut queue = std::collections::VecDeque::from([start]);
    while let Some(at) = queue.pop_front() {
        for n in next.get(at).into_iter().flatten() {
            if *n == start {
                let mut way = vec![start.clone(), at.clone()];
                let mut back = at;
                while let Some(p) = from.get(back) {
                    way.push((*p).clone());
                    back = p;
                }
                way.reverse();
                if at == start {
                    way.pop();
                }
                return way;
            }
            if set.contains(n) && !from.contains_key(*n) && *n != start {
                from.insert(n, at);
                queue.push_back(n);
            }
        }
    }
    set.iter().map(|f| (*f).clone()).collect()
}

/// Every import circle among the crates rooted at `roots` (lib.rs,
/// main.rs), each as "a -> b -> a" with paths relative to `base`.
fn import_circles(base: &Path, roots: &[PathBuf]) -> Vec<String> {
    let mut problems = Vec::new();
    let mut found = Vec::new();
    for root_file in roots {
        let krate = Crate::read(root_file, &mut problems);
        for circle in circles(&krate.imports()) {
            let name = |f: &PathBuf| f.strip_prefix(base).unwrap_or(f).display().to_string();
            let closed = circle
                .iter()
                .skip(1)
                .position(|f| *f == circle[0])
                .map_or(0, |k| k + 2);
            let (way, others) = circle.split_at(closed);
            let mut text = way.iter().map(name).collect::<Vec<_>>().join(" -> ");
            if !others.is_empty() {
                let others: Vec<String> = others.iter().map(name).collect();
                text.push_str(&format!(" (in one circle with {})", others.join(", ")));
            }
            found.push(text);
        }
    }
    problems.into_iter().chain(found).collect()
}

/// The crate roots of the workspace's hand-written members.
fn workspace_roots(base: &Path) -> Vec<PathBuf> {
    let manifest = fs::read_to_string(base.join("Cargo.toml")).expect("the workspace Cargo.toml");
    let manifest: toml::Table = manifest.parse().expect("the workspace Cargo.toml parses");
    let members = manifest["workspace"]["members"]
        .as_array()
        .expect("workspace.members");
    let mut roots = Vec::new();
    for member in members.iter().filter_map(toml::Value::as_str) {
        if member.starts_with("generated/") {
            continue;
        }
        let src = base.join(member).join("src");
        for root in ["lib.rs", "main.rs"] {
            if src.join(root).is_file() {
                roots.push(src.join(root));
            }
        }
        if let Ok(bins) = fs::read_dir(src.join("bin")) {
            roots.extend(bins.flatten().map(|e| e.path()));
        }
    }
    assert!(roots.len() > 5, "found only {roots:?}");
    roots
}

/// Every file under `dir` whose name ends in `ext`, without build folders,
/// `.git` and generated code.
fn files(dir: &Path, ext: &str, out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        if path.is_dir() {
            if !matches!(
                name.as_str(),
                "target" | "generated" | ".git" | "node_modules"
            ) && !name.starts_with('.')
            {
                files(&path, ext, out);
            }
        } else if name.ends_with(ext) {
            out.push(path);
        }
    }
}

/// The hand-written Rust files over [`MAX_LINES`] lines.
fn long_files(base: &Path) -> Vec<String> {
    let mut rust = Vec::new();
    files(base, ".rs", &mut rust);
    rust.sort();
    rust.into_iter()
        .filter_map(|f| {
            let lines = fs::read_to_string(&f).ok()?.lines().count();
            let name = f.strip_prefix(base).unwrap_or(&f).display().to_string();
            (lines > MAX_LINES).then(|| format!("{name}: {lines} lines"))
        })
        .collect()
}

/// The Cargo.toml files that name `dependency` in a dependency table.
fn manifests_naming(base: &Path, dependency: &str) -> Vec<String> {
    let mut manifests = Vec::new();
    files(base, "Cargo.toml", &mut manifests);
    manifests.sort();
    let names = |table: &toml::Table| {
        ["dependencies", "dev-dependencies", "build-dependencies"]
            .iter()
            .any(|k| {
                table
                    .get(*k)
                    .and_then(|d| d.as_table())
                    .is_some_and(|d| d.contains_key(dependency))
            })
    };
    manifests
        .into_iter()
        .filter(|m| {
            let Ok(table) = fs::read_to_string(m).map(|t| t.parse::<toml::Table>()) else {
                return false;
            };
            let Ok(table) = table else { return false };
            let targets = table.get("target").and_then(|t| t.as_table());
            names(&table)
                || targets.is_some_and(|t| t.values().filter_map(|v| v.as_table()).any(names))
                || table
                    .get("workspace")
                    .and_then(|w| w.as_table())
                    .is_some_and(names)
        })
        .map(|m| m.strip_prefix(base).unwrap_or(&m).display().to_string())
        .collect()
}

#[test]
fn no_import_circle_in_any_crate() {
    let base = root();
    let circles = import_circles(&base, &workspace_roots(&base));
    assert!(
        circles.is_empty(),
        "import circles between the files of a crate (give what both sides share its own module):\n  {}",
        circles.join("\n  ")
    );
}

#[test]
fn no_hand_written_rust_file_over_800_lines() {
    let long = long_files(&root());
    assert!(
        long.is_empty(),
        "hand-written Rust files over {MAX_LINES} lines (split them along their blocks):\n  {}",
        long.join("\n  ")
    );
}

#[test]
fn plotters_in_at_most_one_manifest() {
    let naming = manifests_naming(&root(), "plotters");
    assert!(
        naming.len() <= 1,
        "plotters is named in {} manifests, one crate draws: {naming:?}",
        naming.len()
    );
}

/// Writes `files` (path, text) into a fresh directory.
fn synthetic(files: &[(&str, &str)]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("a temporary directory");
    for (path, text) in files {
        let path = dir.path().join(path);
        fs::create_dir_all(path.parent().expect("a parent")).expect("its folder");
        fs::write(path, text).expect("the file");
    }
    dir
}

fn circles_of(files: &[(&str, &str)]) -> Vec<String> {
    let dir = synthetic(files);
    import_circles(dir.path(), &[dir.path().join("src/lib.rs")])
}

#[test]
fn finds_a_circle_between_siblings_through_use_and_inline_paths() {
    let found = circles_of(&[
        ("src/lib.rs", "mod a;\nmod b;\nmod c;\n"),
        ("src/a.rs", "use crate::b::B;\npub struct A;\n"),
        (
            "src/b.rs",
            "pub struct B;\nfn f() { let _ = super::c::C; }\n",
        ),
        (
            "src/c.rs",
            "pub struct C;\nfn g() -> crate::a::A { crate::a::A }\n",
        ),
    ]);
    assert_eq!(found, ["src/a.rs -> src/b.rs -> src/c.rs -> src/a.rs"]);
}

#[test]
fn finds_a_circle_between_a_parent_and_its_child() {
    let found = circles_of(&[
        (
            "src/lib.rs",
            "mod m;\npub fn helper() {}\nfn run() { m::work() }\n",
        ),
        ("src/m/mod.rs", "mod inner;\npub use inner::work;\n"),
        (
            "src/m/inner.rs",
            "use crate::helper;\npub fn work() { helper() }\n",
        ),
    ]);
    assert_eq!(found, ["src/lib.rs -> src/m/inner.rs -> src/lib.rs"]);
}

#[test]
fn a_surface_of_re_exports_and_a_shared_floor_make_no_circle() {
    let found = circles_of(&[
        (
            "src/lib.rs",
            "mod error;\nmod reader;\npub use error::Error;\npub use reader::read;\n",
        ),
        ("src/error.rs", "pub struct Error;\n"),
        (
            "src/reader.rs",
            "use crate::Error;\npub fn read() -> Result<(), Error> { Ok(()) }\n\
             #[cfg(test)]\nmod tests { use super::*; #[test] fn t() { let _ = read(); } }\n",
        ),
    ]);
    assert!(found.is_empty(), "{found:?}");
}

#[test]
fn a_re_export_the_module_itself_uses_is_an_import() {
    let found = circles_of(&[
        (
            "src/lib.rs",
            "mod a;\npub use a::A;\npub struct Root;\nfn f() -> A { A }\n",
        ),
        (
            "src/a.rs",
            "pub struct A;\nfn g() -> crate::Root { crate::Root }\n",
        ),
    ]);
    assert_eq!(found, ["src/a.rs -> src/lib.rs -> src/a.rs"]);
}

#[test]
fn finds_long_files_and_a_second_plotters() {
    let long = "fn f() {}\n".repeat(MAX_LINES + 1);
    let dir = synthetic(&[
        ("src/long.rs", &long),
        ("src/short.rs", "fn f() {}\n"),
        ("generated/big.rs", &long),
        (
            "a/Cargo.toml",
            "[package]\nname = \"a\"\n[dependencies]\nplotters = \"0.3\"\n",
        ),
        (
            "b/Cargo.toml",
            "[package]\nname = \"b\"\n[dev-dependencies.plotters]\nversion = \"0.3\"\n",
        ),
        (
            "c/Cargo.toml",
            "[package]\nname = \"c\"\n# plotters is not here\n",
        ),
    ]);
    assert_eq!(
        long_files(dir.path()),
        [format!("src/long.rs: {} lines", MAX_LINES + 1)]
    );
    assert_eq!(
        manifests_naming(dir.path(), "plotters"),
        ["a/Cargo.toml", "b/Cargo.toml"]
    );
}
