//! The shape every crate's `src/` keeps (the parts issue's "what must
//! hold"): no file over 600 lines, no function over 60, no `unsafe` in the
//! core, and no import circle between the top-level modules of a crate.
//!
//! Nothing breaks a rule ([`KNOWN`] is empty since the parts redesign); the
//! list stays for a breach one must carry for a while: the test fails on
//! anything new and on a listed entry that no longer breaks it, so the list
//! only shrinks.
//!
//! The scan reads rustfmt's layout (`cargo fmt --check` runs first in CI): a
//! function ends at the first `}` at its own indentation.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Most lines of a source file.
const MAX_FILE_LINES: usize = 600;
/// Most lines of a function, from its `fn` line to its closing brace.
const MAX_FN_LINES: usize = 60;

/// The breaches still to mend: `file:PATH`, `fn:PATH:NAME`, `cycle:CRATE:A,B,...`.
const KNOWN: &[&str] = &[];

/// The workspace's crates (each `crates/NAME/src`).
fn crates() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("crates/").to_path_buf();
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(&root)
        .expect("crates/")
        .filter_map(|e| e.ok().map(|e| e.path().join("src")))
        .filter(|p| p.is_dir())
        .collect();
    dirs.sort();
    dirs
}

/// Every `.rs` file under `dir`, sorted.
fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).expect("a readable source folder").flatten() {
            let p = entry.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|e| e == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// `crates/NAME/src/...` of a path, for messages and [`KNOWN`].
fn short(path: &Path) -> String {
    let s = path.to_string_lossy().replace('\\', "/");
    s.find("crates/").map_or(s.clone(), |i| s[i..].to_string())
}

/// The name of a function whose definition starts on `line` (not a
/// declaration ending in `;`), and its indentation.
fn fn_start(line: &str) -> Option<(usize, &str)> {
    let indent = line.len() - line.trim_start().len();
    let mut rest = line.trim_start();
    for prefix in ["pub(crate) ", "pub(super) ", "pub ", "const ", "async ", "unsafe ", "extern \"C\" "] {
        rest = rest.strip_prefix(prefix).unwrap_or(rest);
    }
    let name = rest.strip_prefix("fn ")?;
    let end = name.find(|c: char| !(c.is_alphanumeric() || c == '_')).unwrap_or(name.len());
    (!line.trim_end().ends_with(';')).then_some((indent, &name[..end]))
}

/// The breaches of the file and function rules in `path`.
fn size_breaches(path: &Path, text: &str, out: &mut BTreeSet<String>) {
    let lines: Vec<&str> = text.lines().collect();
    if lines.len() > MAX_FILE_LINES {
        out.insert(format!("file:{}", short(path)));
    }
    for (i, line) in lines.iter().enumerate() {
        let Some((indent, name)) = fn_start(line) else { continue };
        if line.trim_end().ends_with('}') {
            continue; // a one-line function
        }
        let close = format!("{}}}", " ".repeat(indent));
        let end = lines[i..].iter().position(|l| *l == close).map_or(lines.len() - i, |k| k + 1);
        if end > MAX_FN_LINES {
            out.insert(format!("fn:{}:{name}", short(path)));
        }
    }
}

/// The code of `text` without comments and without its test module.
fn code(text: &str) -> String {
    let cut = text.find("#[cfg(test)]\nmod tests").unwrap_or(text.len());
    text[..cut].lines().map(|l| l.split("//").next().unwrap_or("")).collect::<Vec<_>>().join("\n")
}

/// Top-level module of a file under `src`: `src/foo.rs` and `src/foo/...`
/// are `foo`; `lib.rs` and `main.rs` are the root (None).
fn top_module(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).ok()?;
    let first = rel.components().next()?.as_os_str().to_string_lossy().into_owned();
    let name = first.strip_suffix(".rs").unwrap_or(&first).to_string();
    (name != "lib" && name != "main").then_some(name)
}

/// The words after each `crate::` in `code` (`crate::a::b` gives `a`,
/// `crate::{a, b::c}` gives `a` and `b`).
fn crate_paths(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    for piece in code.split("crate::").skip(1) {
        if let Some(group) = piece.strip_prefix('{') {
            let inner = &group[..group.find('}').unwrap_or(group.len())];
            for item in inner.split(',') {
                let word: String = item.trim().chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
                out.push(word);
            }
        } else {
            out.push(piece.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect());
        }
    }
    out
}

/// The names the crate root re-exports, with the module each comes from
/// (`pub use foo::{A, B}`), so that `crate::A` counts as an import of `foo`.
fn reexports(root: &str) -> BTreeMap<String, String> {
    let mut names = BTreeMap::new();
    for piece in root.split("pub use ").skip(1) {
        let stmt = &piece[..piece.find(';').unwrap_or(piece.len())];
        let Some((module, items)) = stmt.split_once("::") else { continue };
        for word in items.split(|c: char| !(c.is_alphanumeric() || c == '_')).filter(|w| !w.is_empty()) {
            names.entry(word.to_string()).or_insert_with(|| module.trim().to_string());
        }
    }
    names
}

/// The import circles between the top-level modules of the crate at `src`:
/// each strongly connected set of two or more modules, sorted.
fn cycles(src: &Path) -> Vec<Vec<String>> {
    let files = sources(src);
    let modules: BTreeSet<String> = files.iter().filter_map(|f| top_module(src, f)).collect();
    let root: String = files
        .iter()
        .filter(|f| top_module(src, f).is_none())
        .map(|f| std::fs::read_to_string(f).unwrap_or_default())
        .collect();
    let names = reexports(&code(&root));
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in &files {
        let Some(from) = top_module(src, f) else { continue };
        let text = std::fs::read_to_string(f).expect("a readable source file");
        for word in crate_paths(&code(&text)) {
            let to = if modules.contains(&word) { Some(word) } else { names.get(&word).cloned() };
            if let Some(to) = to.filter(|t| *t != from && modules.contains(t)) {
                edges.entry(from.clone()).or_default().insert(to);
            }
        }
    }
    // Two modules are in one circle if each reaches the other.
    let reach = |start: &String| {
        let mut seen = BTreeSet::new();
        let mut stack = vec![start.clone()];
        while let Some(m) = stack.pop() {
            for next in edges.get(&m).into_iter().flatten() {
                if seen.insert(next.clone()) {
                    stack.push(next.clone());
                }
            }
        }
        seen
    };
    let reached: BTreeMap<&String, BTreeSet<String>> = modules.iter().map(|m| (m, reach(m))).collect();
    let mut out: Vec<Vec<String>> = Vec::new();
    for m in &modules {
        let set: Vec<String> =
            modules.iter().filter(|o| reached[m].contains(*o) && reached[*o].contains(m)).cloned().collect();
        if set.len() > 1 && !out.contains(&set) {
            out.push(set);
        }
    }
    out
}

/// Every breach of the rules in the workspace.
fn breaches() -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for src in crates() {
        let crate_name = src.parent().and_then(Path::file_name).map_or(String::new(), |n| n.to_string_lossy().into());
        for file in sources(&src) {
            let text = std::fs::read_to_string(&file).expect("a readable source file");
            size_breaches(&file, &text, &mut out);
            let unsafe_code = ["unsafe {", "unsafe fn", "unsafe impl"].iter().any(|u| code(&text).contains(u));
            if crate_name == "vdsim" && unsafe_code {
                out.insert(format!("unsafe:{}", short(&file)));
            }
        }
        for set in cycles(&src) {
            out.insert(format!("cycle:{crate_name}:{}", set.join(",")));
        }
    }
    out
}

#[test]
fn every_crate_keeps_its_files_and_functions_short_and_its_modules_in_layers() {
    let found = breaches();
    let known: BTreeSet<String> = KNOWN.iter().map(|s| s.to_string()).collect();
    let new: Vec<&String> = found.difference(&known).collect();
    let mended: Vec<&String> = known.difference(&found).collect();
    assert!(
        new.is_empty(),
        "new breaches of the source rules (files <= {MAX_FILE_LINES} lines, functions <= {MAX_FN_LINES}, no unsafe \
         in crates/vdsim, no import circle between a crate's modules):\n  {}",
        new.iter().map(|s| s.as_str()).collect::<Vec<_>>().join("\n  ")
    );
    assert!(
        mended.is_empty(),
        "mended, so take them off KNOWN in tests/it/source_shape.rs:\n  {}",
        mended.iter().map(|s| s.as_str()).collect::<Vec<_>>().join("\n  ")
    );
}

#[test]
fn the_scan_finds_a_long_function_a_long_file_and_a_circle() {
    let long_fn = format!("fn long() {{\n{}}}\nfn short() {{\n}}\n", "    let a = 1;\n".repeat(MAX_FN_LINES));
    let mut out = BTreeSet::new();
    size_breaches(Path::new("crates/x/src/a.rs"), &long_fn, &mut out);
    assert_eq!(out.into_iter().collect::<Vec<_>>(), ["fn:crates/x/src/a.rs:long"]);
    let mut out = BTreeSet::new();
    size_breaches(Path::new("crates/x/src/b.rs"), &"// a line\n".repeat(MAX_FILE_LINES + 1), &mut out);
    assert_eq!(out.into_iter().collect::<Vec<_>>(), ["file:crates/x/src/b.rs"]);
    let dir = std::env::temp_dir().join(format!("vdsim-source-shape-{}", std::process::id()));
    let src = dir.join("src");
    std::fs::create_dir_all(src.join("b")).unwrap();
    std::fs::write(src.join("lib.rs"), "mod a;\nmod b;\nmod c;\npub use b::Thing;\n").unwrap();
    std::fs::write(src.join("a.rs"), "use crate::Thing;\n").unwrap();
    std::fs::write(src.join("b").join("mod.rs"), "use crate::{c::X, d};\n").unwrap();
    std::fs::write(src.join("c.rs"), "// crate::b in a comment\nuse crate::a::Y;\n").unwrap();
    let found = cycles(&src);
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(found, [["a", "b", "c"]]);
}
