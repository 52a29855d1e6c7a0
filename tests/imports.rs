//! The library's files import one another without cycles: every `use crate::…`/`use super::…` and
//! every inline `crate::…`/`super::…` path is resolved to the file that defines the item (through
//! `pub use` re-exports, which are aliases, not dependencies), and the file graph must have no
//! strongly connected component of more than one file. Unit-test modules (`#[cfg(test)] mod …`)
//! are left out: a test may reach across files.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type Module = Vec<String>;

struct File {
    path: String,
    /// Source with comments, strings and test modules blanked.
    code: String,
}

/// Blanks comments, string and char literals (keeping line structure).
fn strip(src: &str) -> String {
    let b = src.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            let mut depth = 0;
            while i < b.len() {
                if b[i..].starts_with(b"/*") {
                    depth += 1;
                    i += 2;
                } else if b[i..].starts_with(b"*/") {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    if b[i] == b'\n' {
                        out.push(b'\n');
                    }
                    i += 1;
                }
            }
        } else if b[i] == b'r' && i + 1 < b.len() && (b[i + 1] == b'"' || b[i + 1] == b'#') {
            // Raw string r"…" or r#"…"#.
            let mut j = i + 1;
            let mut hashes = 0;
            while j < b.len() && b[j] == b'#' {
                hashes += 1;
                j += 1;
            }
            if j < b.len() && b[j] == b'"' && (i == 0 || !(b[i - 1] as char).is_alphanumeric()) {
                let close: Vec<u8> = std::iter::once(b'"')
                    .chain(std::iter::repeat_n(b'#', hashes))
                    .collect();
                j += 1;
                while j < b.len() && !b[j..].starts_with(&close) {
                    if b[j] == b'\n' {
                        out.push(b'\n');
                    }
                    j += 1;
                }
                i = j + close.len();
                out.extend_from_slice(b"\"\"");
            } else {
                out.push(b[i]);
                i += 1;
            }
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                if b[i] == b'\\' {
                    i += 1;
                }
                if i < b.len() && b[i] == b'\n' {
                    out.push(b'\n');
                }
                i += 1;
            }
            i += 1;
            out.extend_from_slice(b"\"\"");
        } else if b[i] == b'\'' && i + 2 < b.len() && (b[i + 2] == b'\'' || b[i + 1] == b'\\') {
            // A char literal ('x' or '\n'); lifetimes ('a) pass through.
            let mut j = i + 1;
            if b[j] == b'\\' {
                j += 1;
            }
            while j < b.len() && b[j] != b'\'' {
                j += 1;
            }
            i = j + 1;
            out.extend_from_slice(b"' '");
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Removes `#[cfg(test)] mod name { … }` blocks.
fn drop_test_modules(code: &str) -> String {
    let mut out = String::with_capacity(code.len());
    let mut rest = code;
    while let Some(at) = rest.find("#[cfg(test)]") {
        let after = &rest[at + "#[cfg(test)]".len()..];
        let trimmed = after.trim_start();
        let is_mod = trimmed.starts_with("mod ") || trimmed.starts_with("pub mod ");
        let brace = trimmed.find('{');
        let semi = trimmed.find(';');
        if is_mod && brace.is_some_and(|b| semi.is_none_or(|s| b < s)) {
            out.push_str(&rest[..at]);
            let start = at + "#[cfg(test)]".len() + (after.len() - trimmed.len()) + brace.unwrap();
            let bytes = rest.as_bytes();
            let (mut depth, mut j) = (0usize, start);
            while j < bytes.len() {
                match bytes[j] {
                    b'{' => depth += 1,
                    b'}' => {
                        depth -= 1;
                        if depth == 0 {
                            break;
                        }
                    }
                    _ => {}
                }
                j += 1;
            }
            rest = &rest[(j + 1).min(rest.len())..];
        } else {
            out.push_str(&rest[..at + "#[cfg(test)]".len()]);
            rest = after;
        }
    }
    out.push_str(rest);
    out
}

fn module_of(src: &Path, file: &Path) -> Module {
    let rel = file.strip_prefix(src).unwrap();
    let mut parts: Vec<String> = rel
        .iter()
        .map(|s| s.to_string_lossy().to_string())
        .collect();
    let last = parts.pop().unwrap();
    let stem = last.trim_end_matches(".rs");
    if stem != "mod" && stem != "lib" {
        parts.push(stem.to_string());
    }
    parts
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// Expands a use tree (`a::{b, c::{d as e}, self}`) into full paths.
fn expand(tree: &str) -> Vec<Vec<String>> {
    // Whitespace matters only around `as`.
    let tree: String = tree.split_whitespace().collect::<Vec<_>>().join(" ");
    let tree = tree.replace(" as ", "@").replace(' ', "");
    fn go(t: &str, prefix: &[String], out: &mut Vec<Vec<String>>) {
        // Split at top-level commas.
        let mut depth = 0;
        let mut start = 0;
        let mut parts = Vec::new();
        for (i, c) in t.char_indices() {
            match c {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    parts.push(&t[start..i]);
                    start = i + 1;
                }
                _ => {}
            }
        }
        parts.push(&t[start..]);
        for part in parts.into_iter().filter(|p| !p.is_empty()) {
            if let Some(open) = part.find('{') {
                let head = part[..open].trim_end_matches("::");
                let mut p = prefix.to_vec();
                p.extend(head.split("::").filter(|s| !s.is_empty()).map(String::from));
                go(&part[open + 1..part.len() - 1], &p, out);
            } else {
                let part = part.split('@').next().unwrap_or(part);
                let mut p = prefix.to_vec();
                for s in part.split("::").filter(|s| !s.is_empty()) {
                    if s != "self" {
                        p.push(s.to_string());
                    }
                }
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    go(&tree, &[], &mut out);
    out
}

struct Crate {
    /// Module path → file index.
    modules: BTreeMap<Module, usize>,
    files: Vec<File>,
    /// Per file: the items it defines.
    items: Vec<BTreeSet<String>>,
    /// Per file: re-exported name → the full path it aliases.
    reexports: Vec<BTreeMap<String, Vec<String>>>,
}

fn absolute(module: &Module, path: &[String]) -> Option<Vec<String>> {
    let mut out = module.clone();
    let mut it = path.iter().peekable();
    match it.peek().map(|s| s.as_str()) {
        Some("crate") => {
            out.clear();
            it.next();
        }
        Some("super") => {
            while it.peek().map(|s| s.as_str()) == Some("super") {
                out.pop();
                it.next();
            }
        }
        Some("self") => {
            it.next();
        }
        _ => return None,
    }
    out.extend(it.cloned());
    Some(out)
}

impl Crate {
    /// The file that defines what `path` (absolute) names.
    fn resolve(&self, path: &[String], depth: usize) -> Option<usize> {
        if depth > 8 {
            return None;
        }
        // Longest module prefix.
        let mut k = path.len();
        while k > 0 && !self.modules.contains_key(&path[..k]) {
            k -= 1;
        }
        let file = *self.modules.get(&path[..k])?;
        if k == path.len() {
            return Some(file);
        }
        let item = &path[k];
        if self.items[file].contains(item) || item == "*" {
            return Some(file);
        }
        if let Some(target) = self.reexports[file].get(item) {
            let mut full = target.clone();
            full.extend(path[k + 1..].iter().cloned());
            return self.resolve(&full, depth + 1).or(Some(file));
        }
        Some(file)
    }
}

fn load(src: &Path) -> Crate {
    let mut paths = Vec::new();
    rust_files(src, &mut paths);
    paths.retain(|p| !p.starts_with(src.join("bin")) && p != &src.join("main.rs"));
    paths.sort();
    let mut c = Crate {
        modules: BTreeMap::new(),
        files: Vec::new(),
        items: Vec::new(),
        reexports: Vec::new(),
    };
    let item_re = [
        "struct",
        "enum",
        "fn",
        "type",
        "const",
        "static",
        "trait",
        "mod",
        "union",
        "macro_rules!",
    ];
    for p in &paths {
        let text = std::fs::read_to_string(p).unwrap();
        let code = drop_test_modules(&strip(&text));
        let module = module_of(src, p);
        let mut items = BTreeSet::new();
        for line in code.lines() {
            let words: Vec<&str> = line
                .split(|ch: char| !(ch.is_alphanumeric() || ch == '_' || ch == '!'))
                .filter(|w| !w.is_empty())
                .collect();
            for w in words.windows(2) {
                if item_re.contains(&w[0]) {
                    items.insert(w[1].to_string());
                }
            }
        }
        let mut reexports = BTreeMap::new();
        for stmt in use_statements(&code)
            .into_iter()
            .filter(|(public, _)| *public)
        {
            for path in expand(&stmt.1) {
                if let (Some(last), Some(abs)) = (path.last(), absolute(&module, &path)) {
                    reexports.insert(last.clone(), abs);
                } else if let Some(last) = path.last() {
                    // `pub use child::Item` in a module file: relative to the module.
                    let mut abs = module.clone();
                    abs.extend(path.iter().cloned());
                    reexports.insert(last.clone(), abs);
                }
            }
        }
        c.modules.insert(module, c.files.len());
        c.files.push(File {
            path: p
                .strip_prefix(src.parent().unwrap())
                .unwrap()
                .display()
                .to_string(),
            code,
        });
        c.items.push(items);
        c.reexports.push(reexports);
    }
    c
}

/// `(is pub, tree)` of every `use …;` statement.
fn use_statements(code: &str) -> Vec<(bool, String)> {
    let mut out = Vec::new();
    let bytes = code.as_bytes();
    let mut i = 0;
    while let Some(at) = code[i..].find("use ") {
        let at = i + at;
        let before_ok =
            at == 0 || !(bytes[at - 1] as char).is_alphanumeric() && bytes[at - 1] != b'_';
        if !before_ok {
            i = at + 4;
            continue;
        }
        let Some(end) = code[at..].find(';') else {
            break;
        };
        let tree = code[at + 4..at + end].to_string();
        let head = code[..at].trim_end();
        let public = head.ends_with("pub") || head.ends_with(')') && head.contains("pub(");
        out.push((public, tree));
        i = at + end;
    }
    out
}

/// Inline paths in code: `crate::a::b` and `super::a` outside `use` statements.
fn inline_paths(code: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let no_use: String = {
        let mut s = code.to_string();
        for (_, tree) in use_statements(code) {
            s = s.replacen(&tree, "", 1);
        }
        s
    };
    for start in ["crate::", "super::"] {
        let mut i = 0;
        while let Some(at) = no_use[i..].find(start) {
            let at = i + at;
            let prev = no_use[..at].chars().last();
            if prev.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':' || c == '$') {
                i = at + start.len();
                continue;
            }
            let tail: String = no_use[at..]
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
                .collect();
            out.push(
                tail.split("::")
                    .filter(|s| !s.is_empty())
                    .map(String::from)
                    .collect(),
            );
            i = at + tail.len().max(1);
        }
    }
    out
}

fn graph(c: &Crate) -> Vec<BTreeSet<usize>> {
    let modules: Vec<Module> = {
        let mut m = vec![Vec::new(); c.files.len()];
        for (k, &v) in &c.modules {
            m[v] = k.clone();
        }
        m
    };
    let mut edges = vec![BTreeSet::new(); c.files.len()];
    for (f, file) in c.files.iter().enumerate() {
        let mut paths: Vec<Vec<String>> = use_statements(&file.code)
            .into_iter()
            .filter(|(public, _)| !public)
            .flat_map(|(_, t)| expand(&t))
            .collect();
        paths.extend(inline_paths(&file.code));
        for p in paths {
            let Some(abs) = absolute(&modules[f], &p) else {
                continue;
            };
            if let Some(t) = c.resolve(&abs, 0) {
                // The crate root only declares modules.
                if t != f && !modules[t].is_empty() {
                    edges[f].insert(t);
                }
            }
        }
    }
    edges
}

/// Strongly connected components with more than one file (Tarjan).
fn cycles(edges: &[BTreeSet<usize>]) -> Vec<Vec<usize>> {
    struct T<'a> {
        e: &'a [BTreeSet<usize>],
        index: Vec<Option<usize>>,
        low: Vec<usize>,
        on: Vec<bool>,
        stack: Vec<usize>,
        next: usize,
        out: Vec<Vec<usize>>,
    }
    fn visit(t: &mut T, v: usize) {
        t.index[v] = Some(t.next);
        t.low[v] = t.next;
        t.next += 1;
        t.stack.push(v);
        t.on[v] = true;
        for &w in t.e[v].clone().iter() {
            match t.index[w] {
                None => {
                    visit(t, w);
                    t.low[v] = t.low[v].min(t.low[w]);
                }
                Some(iw) if t.on[w] => t.low[v] = t.low[v].min(iw),
                _ => {}
            }
        }
        if Some(t.low[v]) == t.index[v] {
            let mut comp = Vec::new();
            loop {
                let w = t.stack.pop().unwrap();
                t.on[w] = false;
                comp.push(w);
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                t.out.push(comp);
            }
        }
    }
    let n = edges.len();
    let mut t = T {
        e: edges,
        index: vec![None; n],
        low: vec![0; n],
        on: vec![false; n],
        stack: Vec::new(),
        next: 0,
        out: Vec::new(),
    };
    for v in 0..n {
        if t.index[v].is_none() {
            visit(&mut t, v);
        }
    }
    t.out
}

#[test]
fn library_files_import_each_other_without_cycles() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let c = load(&src);
    assert!(c.files.len() > 50, "read {} files", c.files.len());
    let edges = graph(&c);
    let total: usize = edges.iter().map(BTreeSet::len).sum();
    assert!(
        total > 100,
        "only {total} imports resolved: the scan is broken"
    );
    let found = cycles(&edges);
    let report: Vec<String> = found
        .iter()
        .map(|comp| {
            let set: BTreeSet<usize> = comp.iter().copied().collect();
            let mut lines = Vec::new();
            for &f in &set {
                for &t in edges[f].intersection(&set) {
                    lines.push(format!("  {} -> {}", c.files[f].path, c.files[t].path));
                }
            }
            lines.join("\n")
        })
        .collect();
    assert!(found.is_empty(), "import cycles:\n{}", report.join("\n\n"));
}

#[test]
fn the_cycle_scan_finds_a_cycle() {
    let edges = vec![
        BTreeSet::from([1]),
        BTreeSet::from([2]),
        BTreeSet::from([0]),
        BTreeSet::new(),
    ];
    assert_eq!(cycles(&edges).len(), 1);
    assert_eq!(
        expand("super::{a::B, c::{D, E as F}, self}"),
        vec![
            vec!["super", "a", "B"],
            vec!["super", "c", "D"],
            vec!["super", "c", "E"],
            vec!["super"],
        ]
    );
}
