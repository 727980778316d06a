//! The workspace's architecture, checked on its sources (docs/architecture.md):
//!
//! - no import circle among the files of any crate: a file's `crate::`, `super::` and `self::` paths name the
//!   files it imports (a name re-exported by the crate root counts as the file that defines it); `mod`
//!   declarations and `#[cfg(test)]` modules do not count;
//! - no source file over 600 lines, and no file of the command-line crate over 200;
//! - the search engine's state in at most 8 fields.
//!
//! It reads the workspace's `crates/` and skips (saying so) where they are absent, as in a packaged crate.
//! `CLAMBER_WORKSPACE=DIR` checks another checkout.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The workspace checked: this one, or the one `CLAMBER_WORKSPACE` names (to check another checkout).
fn workspace() -> Option<PathBuf> {
    let root = match std::env::var_os("CLAMBER_WORKSPACE") {
        Some(dir) => PathBuf::from(dir),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."),
    };
    root.join("crates/clamber-search/src/lib.rs").exists().then_some(root)
}

/// Every `.rs` file under `dir`, sorted.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let p = entry.unwrap().path();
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

/// The module path of a source file relative to `src/`: `lib.rs` is the root, `a/mod.rs` and `a.rs` are `a`.
fn module_of(rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> = rel.iter().map(|s| s.to_string_lossy().into_owned()).collect();
    let last = parts.pop().unwrap();
    let stem = last.trim_end_matches(".rs");
    if !matches!(stem, "mod" | "lib" | "main") {
        parts.push(stem.to_string());
    }
    parts
}

/// The code of a file without comments, string literals' contents and `#[cfg(test)]` modules.
fn code(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let b = text.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            i += 2;
            while i < b.len() && !b[i..].starts_with(b"*/") {
                i += 1;
            }
            i += 2;
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if b[i] == b'\'' && i + 2 < b.len() && (b[i + 2] == b'\'' || (b[i + 1] == b'\\' && b[i + 3] == b'\'')) {
            // A char literal (`'"'`, `'\''`); lifetimes pass through.
            i += if b[i + 1] == b'\\' { 4 } else { 3 };
            out.push_str("' '");
        } else {
            out.push(b[i] as char);
            i += 1;
        }
    }
    strip_test_modules(&out)
}

/// Removes every `#[cfg(test)] mod NAME { ... }`.
fn strip_test_modules(code: &str) -> String {
    let mut out = code.to_string();
    while let Some(at) = out.find("#[cfg(test)]") {
        let rest = &out[at..];
        let Some(open) = rest.find('{') else { break };
        let header = &rest[..open];
        if !header.contains("mod ") || header.contains(';') {
            out.replace_range(at..at + "#[cfg(test)]".len(), "");
            continue;
        }
        let mut depth = 0;
        let mut end = rest.len();
        for (k, c) in rest[open..].char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = open + k + 1;
                        break;
                    }
                }
                _ => {}
            }
        }
        out.replace_range(at..at + end, "");
    }
    out
}

fn ident_at(s: &str) -> (&str, &str) {
    let n = s.find(|c: char| !(c.is_alphanumeric() || c == '_')).unwrap_or(s.len());
    (&s[..n], &s[n..])
}

/// The paths of a use tree after `crate::` (or `super::`, `self::`): `a::b`, `{a, b::{c, d}}`.
fn paths(s: &str, prefix: Vec<String>, out: &mut Vec<Vec<String>>) -> usize {
    let s0 = s.len();
    let mut s = s.trim_start();
    if let Some(inner) = s.strip_prefix('{') {
        let mut rest = inner;
        loop {
            rest = rest.trim_start();
            if let Some(r) = rest.strip_prefix('}') {
                rest = r;
                break;
            }
            if rest.is_empty() {
                break;
            }
            let used = paths(rest, prefix.clone(), out);
            rest = rest[used..].trim_start();
            rest = rest.strip_prefix(',').unwrap_or(rest);
        }
        return s0 - rest.len();
    }
    let mut p = prefix;
    loop {
        let (id, rest) = ident_at(s);
        if id.is_empty() {
            break;
        }
        p.push(id.to_string());
        s = rest;
        match s.strip_prefix("::") {
            Some(r) if r.starts_with('{') => {
                let used = paths(r, p.clone(), out);
                return s0 - (r.len() - used);
            }
            Some(r) => s = r,
            None => break,
        }
    }
    out.push(p);
    // `path as alias`
    if let Some(r) = s.trim_start().strip_prefix("as ") {
        s = ident_at(r.trim_start()).1;
    }
    s0 - s.len()
}

/// The root's re-exports: a name to the module path it comes from (`pub use a::{B, C}`).
fn reexports(root_code: &str) -> BTreeMap<String, Vec<String>> {
    let mut map = BTreeMap::new();
    for stmt in root_code.split(';') {
        let Some(at) = stmt.find("pub use ") else { continue };
        let tree = stmt[at + "pub use ".len()..].trim_start_matches("crate::");
        let mut found = Vec::new();
        paths(tree, Vec::new(), &mut found);
        for p in found {
            if let Some((name, module)) = p.split_last() {
                map.insert(name.clone(), module.to_vec());
            }
        }
    }
    map
}

struct Crate {
    name: String,
    files: BTreeMap<Vec<String>, PathBuf>,
}

/// Each file's imports of other files of its crate.
fn imports(krate: &Crate) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let root_code =
        krate.files.get(&Vec::new()).map(|p| code(&std::fs::read_to_string(p).unwrap())).unwrap_or_default();
    let reexported = reexports(&root_code);
    let resolve = |mut p: Vec<String>| -> Option<Vec<String>> {
        if let Some(m) = p.first().and_then(|first| reexported.get(first))
            && !krate.files.contains_key(&p[..1])
        {
            p = m.clone();
        }
        while !p.is_empty() {
            if krate.files.contains_key(&p) {
                return Some(p);
            }
            p.pop();
        }
        None
    };
    let mut graph = BTreeMap::new();
    for (module, path) in &krate.files {
        let text = code(&std::fs::read_to_string(path).unwrap());
        let is_dir_module = path.file_name().is_some_and(|f| f == "mod.rs" || f == "lib.rs" || f == "main.rs");
        let mut found = Vec::new();
        for (key, base) in [("crate::", Vec::new()), ("super::", Vec::new()), ("self::", Vec::new())] {
            let mut from = 0;
            while let Some(at) = text[from..].find(key).map(|i| i + from) {
                from = at + key.len();
                let before = text[..at].chars().next_back();
                if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                    continue;
                }
                let prefix = match key {
                    "crate::" => base.clone(),
                    "self::" if is_dir_module => module.clone(),
                    "self::" => module[..module.len().saturating_sub(1)].to_vec(),
                    // super:: of `a/b.rs` (module a::b) is a; of `a/mod.rs` (module a) the root.
                    _ => module[..module.len().saturating_sub(1)].to_vec(),
                };
                paths(&text[from..], prefix, &mut found);
            }
        }
        let targets: BTreeSet<Vec<String>> =
            found.into_iter().filter_map(resolve).filter(|t| t != module && !t.is_empty()).collect();
        graph.insert(module.clone(), targets);
    }
    graph
}

/// The import circles of a graph: its strongly connected components of more than one file (Tarjan).
fn circles(graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Vec<Vec<Vec<String>>> {
    struct State<'g> {
        graph: &'g BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        index: BTreeMap<&'g Vec<String>, (usize, usize)>,
        stack: Vec<&'g Vec<String>>,
        on_stack: BTreeSet<&'g Vec<String>>,
        next: usize,
        out: Vec<Vec<Vec<String>>>,
    }
    fn visit<'g>(s: &mut State<'g>, v: &'g Vec<String>) {
        s.index.insert(v, (s.next, s.next));
        s.next += 1;
        s.stack.push(v);
        s.on_stack.insert(v);
        for w in s.graph.get(v).into_iter().flatten() {
            if !s.graph.contains_key(w) {
                continue;
            }
            if !s.index.contains_key(w) {
                visit(s, w);
                let low = s.index[w].1.min(s.index[v].1);
                s.index.get_mut(v).unwrap().1 = low;
            } else if s.on_stack.contains(w) {
                let low = s.index[w].0.min(s.index[v].1);
                s.index.get_mut(v).unwrap().1 = low;
            }
        }
        if s.index[v].0 == s.index[v].1 {
            let mut component = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on_stack.remove(w);
                component.push(w.clone());
                if w == v {
                    break;
                }
            }
            if component.len() > 1 {
                component.sort();
                s.out.push(component);
            }
        }
    }
    let mut s =
        State { graph, index: BTreeMap::new(), stack: Vec::new(), on_stack: BTreeSet::new(), next: 0, out: Vec::new() };
    for v in graph.keys() {
        if !s.index.contains_key(v) {
            visit(&mut s, v);
        }
    }
    s.out
}

fn crates(root: &Path) -> Vec<Crate> {
    let mut out = Vec::new();
    let mut dirs: Vec<PathBuf> =
        std::fs::read_dir(root.join("crates")).unwrap().map(|e| e.unwrap().path()).filter(|p| p.is_dir()).collect();
    dirs.push(root.join("benches"));
    dirs.sort();
    for dir in dirs {
        let src = dir.join("src");
        if !src.is_dir() {
            continue;
        }
        let files = rust_files(&src).into_iter().map(|p| (module_of(p.strip_prefix(&src).unwrap()), p)).collect();
        out.push(Crate { name: dir.file_name().unwrap().to_string_lossy().into_owned(), files });
    }
    out
}

#[test]
fn no_crate_has_an_import_circle() {
    let Some(root) = workspace() else {
        eprintln!("skipped: not in the workspace");
        return;
    };
    let mut found = Vec::new();
    let all = crates(&root);
    assert!(all.len() >= 7, "{} crates found", all.len());
    for krate in &all {
        let graph = imports(krate);
        let edges: usize = graph.values().map(BTreeSet::len).sum();
        if krate.name == "clamber-search" {
            // The check sees the imports: the search crate's files import one another dozens of times.
            assert!(edges > 40, "only {edges} imports found in clamber-search");
        }
        for circle in circles(&graph) {
            let names: Vec<String> = circle.iter().map(|m| m.join("::")).collect();
            found.push(format!("{}: {}", krate.name, names.join(", ")));
        }
    }
    assert!(found.is_empty(), "import circles:\n{}", found.join("\n"));
}

#[test]
fn the_check_finds_a_circle_and_reads_use_trees() {
    let mut found = Vec::new();
    paths("{a::{B, c::D}, e, f::G as H};", Vec::new(), &mut found);
    let joined: Vec<String> = found.iter().map(|p| p.join("::")).collect();
    assert_eq!(joined, ["a::B", "a::c::D", "e", "f::G"]);
    let text = "use x; // crate::gone\n\"crate::nor\"; #[cfg(test)]\nmod tests { use crate::y; }\nfn f() {}";
    assert_eq!(code(text).matches("crate::").count(), 0, "{}", code(text));
    let g: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = [
        (vec!["a".to_string()], BTreeSet::from([vec!["b".to_string()]])),
        (vec!["b".to_string()], BTreeSet::from([vec!["c".to_string()]])),
        (vec!["c".to_string()], BTreeSet::from([vec!["a".to_string()]])),
        (vec!["d".to_string()], BTreeSet::from([vec!["a".to_string()]])),
    ]
    .into();
    assert_eq!(circles(&g).len(), 1);
    assert_eq!(circles(&g)[0].len(), 3);
}

#[test]
fn files_stay_small() {
    let Some(root) = workspace() else {
        eprintln!("skipped: not in the workspace");
        return;
    };
    let mut dirs: Vec<PathBuf> =
        std::fs::read_dir(root.join("crates")).unwrap().map(|e| e.unwrap().path()).filter(|p| p.is_dir()).collect();
    dirs.push(root.join("benches"));
    let mut long = Vec::new();
    let mut seen = 0;
    for dir in dirs {
        let cli = dir.ends_with("clamber-cli");
        for file in rust_files(&dir) {
            seen += 1;
            let lines = std::fs::read_to_string(&file).unwrap().lines().count();
            let in_src = file.strip_prefix(&dir).unwrap().starts_with("src");
            let limit = if cli && in_src { 200 } else { 600 };
            if lines > limit {
                long.push(format!("{}: {lines} lines (at most {limit})", file.strip_prefix(&root).unwrap().display()));
            }
        }
    }
    assert!(seen > 80, "{seen} files found");
    assert!(long.is_empty(), "files over their limit:\n{}", long.join("\n"));
}

#[test]
fn the_search_engine_keeps_at_most_eight_fields() {
    let Some(root) = workspace() else {
        eprintln!("skipped: not in the workspace");
        return;
    };
    let text = code(&std::fs::read_to_string(root.join("crates/clamber-search/src/engine.rs")).unwrap());
    let at = text.find("pub(crate) struct Engine<").expect("the engine's struct");
    let body = &text[at..];
    let body = &body[body.find('{').unwrap() + 1..body.find('}').unwrap()];
    let fields = body.split(',').filter(|f| f.contains(':')).count();
    assert!((1..=8).contains(&fields), "Engine has {fields} fields");
}
