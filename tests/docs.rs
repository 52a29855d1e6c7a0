//! The documents: every relative link and image in README.md, VALIDATION.md, CHANGELOG.md,
//! tests/README.md and docs/**/*.md resolves to a file or directory inside the repository, and the
//! parameter table in docs/ros.md holds exactly the parameters `fluid_node --help` prints, in the
//! same order, with the same type, unit, range, runtime flag, default and description.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The documents whose links are checked, relative to the repository root.
fn documents() -> Vec<PathBuf> {
    let root = repo();
    let mut files: Vec<PathBuf> = [
        "README.md",
        "VALIDATION.md",
        "CHANGELOG.md",
        "tests/README.md",
    ]
    .iter()
    .map(|f| root.join(f))
    .filter(|p| p.is_file())
    .collect();
    let mut dirs = vec![root.join("docs")];
    while let Some(dir) = dirs.pop() {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|e| e.expect("a directory entry").path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "md") {
                files.push(p);
            }
        }
    }
    files
}

/// `line` without its inline code spans (a link inside backticks is no link).
fn without_code_spans(line: &str) -> String {
    let mut out = String::new();
    let mut rest = line;
    while let Some(start) = rest.find('`') {
        out.push_str(&rest[..start]);
        let ticks = rest[start..].chars().take_while(|&c| c == '`').count();
        let fence = &rest[start..start + ticks];
        let after = &rest[start + ticks..];
        match after.find(fence) {
            Some(end) => rest = &after[end + ticks..],
            None => {
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

/// The targets of the inline links and images `[text](target)` / `![alt](target)` on a line,
/// and of a reference definition `[label]: target`.
fn link_targets(line: &str) -> Vec<String> {
    let line = without_code_spans(line);
    let mut targets = Vec::new();
    let trimmed = line.trim_start();
    if trimmed.starts_with('[') {
        if let Some(close) = trimmed.find("]:") {
            let t = trimmed[close + 2..].split_whitespace().next().unwrap_or("");
            if !t.is_empty() {
                targets.push(t.trim_matches(|c| c == '<' || c == '>').to_string());
            }
        }
    }
    let bytes = line.as_bytes();
    let mut i = 0;
    while let Some(k) = line[i..].find("](") {
        let start = i + k + 2;
        // The target runs to the matching ')' (targets may hold balanced parentheses).
        let mut depth = 1;
        let mut end = start;
        while end < bytes.len() {
            match bytes[end] {
                b'(' => depth += 1,
                b')' => {
                    depth -= 1;
                    if depth == 0 {
                        break;
                    }
                }
                _ => {}
            }
            end += 1;
        }
        let inner = line[start..end.min(line.len())].trim();
        // An optional title: `(path "title")`.
        let t = inner.split_whitespace().next().unwrap_or("");
        targets.push(t.trim_matches(|c| c == '<' || c == '>').to_string());
        i = end.min(line.len());
    }
    targets
}

#[test]
fn relative_links_resolve_inside_the_repository() {
    let root = repo().canonicalize().expect("the repository root");
    let mut broken = Vec::new();
    let mut checked = 0;
    for file in documents() {
        let text = std::fs::read_to_string(&file).expect("a readable document");
        let rel = file
            .strip_prefix(repo())
            .unwrap_or(&file)
            .display()
            .to_string();
        let mut in_fence = false;
        for (n, line) in text.lines().enumerate() {
            if line.trim_start().starts_with("```") {
                in_fence = !in_fence;
                continue;
            }
            if in_fence {
                continue;
            }
            for target in link_targets(line) {
                let lower = target.to_ascii_lowercase();
                if lower.starts_with("http://")
                    || lower.starts_with("https://")
                    || lower.starts_with("mailto:")
                {
                    continue;
                }
                let path = target.split('#').next().unwrap_or("");
                if path.is_empty() {
                    continue; // an anchor in the same document
                }
                checked += 1;
                let resolved = if let Some(abs) = path.strip_prefix('/') {
                    root.join(abs)
                } else {
                    file.parent().expect("a document's directory").join(path)
                };
                let ok = resolved
                    .canonicalize()
                    .map(|p| p.starts_with(&root))
                    .unwrap_or(false);
                if !ok {
                    broken.push(format!("{rel}:{}: {target}", n + 1));
                }
            }
        }
    }
    assert!(checked > 20, "only {checked} relative links found");
    assert!(
        broken.is_empty(),
        "links that resolve to no file or directory in the repository:\n  {}",
        broken.join("\n  ")
    );
}

/// One parameter as `--help` prints it, or as a row of the table in docs/ros.md.
#[derive(Debug, Clone, PartialEq)]
struct Param {
    name: String,
    ty: String,
    unit: String,
    range: String,
    runtime: String,
    default: String,
    description: String,
}

/// Whether a fact of a `--help` parameter line is a range rather than a unit (units are single
/// words such as `s`, `Hz`, `m/s`, `B`).
fn is_range(fact: &str) -> bool {
    fact.contains(' ') || fact == "finite"
}

/// The parameter rows of `fluid_node --help`: a line `  NAME  type[, unit][, range], runtime|read-only`,
/// then the description on lines indented six spaces, the last of them `default: ...`. The list
/// ends at the `<scene field>` row.
fn help_params(help: &str) -> Vec<Param> {
    let mut lines = help
        .lines()
        .skip_while(|l| !l.starts_with("parameters ("))
        .skip(1)
        .peekable();
    let mut params = Vec::new();
    while let Some(line) = lines.next() {
        assert!(
            line.starts_with("  ") && !line.starts_with("   "),
            "--help: expected a parameter line, got {line:?}"
        );
        let row = line.trim_start();
        if row.starts_with('<') {
            break;
        }
        let (name, facts) = row.split_once(' ').expect("a name and its facts");
        let facts: Vec<&str> = facts.trim().split(", ").collect();
        assert!(facts.len() >= 2, "--help: {name}: facts {facts:?}");
        let ty = facts[0].to_string();
        let runtime = facts[facts.len() - 1].to_string();
        let mut middle: &[&str] = &facts[1..facts.len() - 1];
        let mut unit = String::new();
        if let Some(first) = middle.first() {
            if !is_range(first) {
                unit = first.to_string();
                middle = &middle[1..];
            }
        }
        let range = middle.join(", ");
        let mut text = Vec::new();
        while let Some(l) = lines.peek() {
            if !l.starts_with("      ") {
                break;
            }
            text.push(l.trim().to_string());
            lines.next();
        }
        let default = text
            .pop()
            .and_then(|d| d.strip_prefix("default: ").map(str::to_string))
            .unwrap_or_else(|| panic!("--help: {name}: no default line"));
        params.push(Param {
            name: name.to_string(),
            ty,
            unit,
            range,
            runtime,
            default,
            description: text.join(" "),
        });
    }
    params
}

/// The cells of a markdown table row, with `\|` and the HTML entities undone.
fn cells(row: &str) -> Vec<String> {
    let row = row.trim();
    let row = row.strip_prefix('|').unwrap_or(row);
    let row = row.strip_suffix('|').unwrap_or(row);
    let mut out = vec![String::new()];
    let mut chars = row.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&'|') => {
                out.last_mut().expect("a cell").push('|');
                chars.next();
            }
            '|' => out.push(String::new()),
            _ => out.last_mut().expect("a cell").push(c),
        }
    }
    out.iter()
        .map(|c| {
            c.trim()
                .replace("&lt;", "<")
                .replace("&gt;", ">")
                .replace("&amp;", "&")
        })
        .collect()
}

const TABLE_HEADER: [&str; 7] = [
    "name",
    "type",
    "unit",
    "range",
    "runtime",
    "default",
    "description",
];

/// The parameter table of docs/ros.md: the table whose header is [`TABLE_HEADER`].
fn ros_md_params(text: &str) -> Vec<Param> {
    let mut lines = text.lines().enumerate();
    for (_, line) in lines.by_ref() {
        if line.trim_start().starts_with('|') && cells(line) == TABLE_HEADER {
            break;
        }
    }
    let mut params = Vec::new();
    let mut separator_seen = false;
    for (n, line) in lines {
        if !line.trim_start().starts_with('|') {
            break;
        }
        let c = cells(line);
        if !separator_seen {
            separator_seen = true;
            if c.iter().all(|s| s.chars().all(|ch| ch == '-' || ch == ':')) {
                continue;
            }
        }
        assert_eq!(
            c.len(),
            TABLE_HEADER.len(),
            "docs/ros.md:{}: a parameter row needs {} cells: {line}",
            n + 1,
            TABLE_HEADER.len()
        );
        let name = c[0].trim_matches('`').to_string();
        params.push(Param {
            name,
            ty: c[1].clone(),
            unit: c[2].clone(),
            range: c[3].clone(),
            runtime: c[4].clone(),
            default: c[5].clone(),
            description: c[6].clone(),
        });
    }
    params
}

#[test]
fn ros_md_parameter_table_matches_help() {
    let out = Command::new(env!("CARGO_BIN_EXE_fluid_node"))
        .arg("--help")
        .output()
        .expect("fluid_node --help runs");
    assert!(out.status.success(), "fluid_node --help: {:?}", out.status);
    let help = String::from_utf8(out.stdout).expect("UTF-8 help");
    let from_help = help_params(&help);
    assert!(
        from_help.len() > 10,
        "--help lists only {} parameters",
        from_help.len()
    );

    let path: &Path = &repo().join("docs/ros.md");
    let text = std::fs::read_to_string(path).expect("docs/ros.md");
    let from_doc = ros_md_params(&text);

    let mut problems = Vec::new();
    let names = |v: &[Param]| v.iter().map(|p| p.name.clone()).collect::<Vec<_>>();
    let (help_names, doc_names) = (names(&from_help), names(&from_doc));
    for n in &help_names {
        if !doc_names.contains(n) {
            problems.push(format!("missing from docs/ros.md: {n}"));
        }
    }
    for n in &doc_names {
        if !help_names.contains(n) {
            problems.push(format!("in docs/ros.md but not in --help: {n}"));
        }
    }
    let common_help: Vec<&String> = help_names
        .iter()
        .filter(|n| doc_names.contains(n))
        .collect();
    let common_doc: Vec<&String> = doc_names
        .iter()
        .filter(|n| help_names.contains(n))
        .collect();
    if common_help != common_doc {
        problems.push(format!(
            "order differs:\n    --help:      {common_help:?}\n    docs/ros.md: {common_doc:?}"
        ));
    }
    for h in &from_help {
        if let Some(d) = from_doc.iter().find(|d| d.name == h.name) {
            let fields = [
                ("type", &h.ty, &d.ty),
                ("unit", &h.unit, &d.unit),
                ("range", &h.range, &d.range),
                ("runtime", &h.runtime, &d.runtime),
                ("default", &h.default, &d.default),
                ("description", &h.description, &d.description),
            ];
            for (field, a, b) in fields {
                if a != b {
                    problems.push(format!(
                        "{}: {field}: --help says {a:?}, docs/ros.md says {b:?}",
                        h.name
                    ));
                }
            }
        }
    }
    assert!(
        problems.is_empty(),
        "docs/ros.md's parameter table does not match `fluid_node --help`:\n  {}\n\
         The table as --help has it:\n{}",
        problems.join("\n  "),
        markdown_table(&from_help)
    );
}

/// The parameter table in markdown, as docs/ros.md holds it.
fn markdown_table(params: &[Param]) -> String {
    let esc = |s: &str| {
        s.replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
            .replace('|', "\\|")
    };
    let mut t = format!(
        "| {} |\n|{}\n",
        TABLE_HEADER.join(" | "),
        " --- |".repeat(TABLE_HEADER.len())
    );
    for p in params {
        let cells = [
            &p.ty,
            &p.unit,
            &p.range,
            &p.runtime,
            &p.default,
            &p.description,
        ]
        .map(|c| esc(c));
        t.push_str(&format!("| `{}` | {} |\n", p.name, cells.join(" | ")));
    }
    t
}

#[test]
fn link_parser_finds_links_and_skips_code() {
    assert_eq!(
        link_targets("see [a](docs/a.md#x) and ![b](p.png \"t\") but not `[c](d.md)`"),
        vec!["docs/a.md#x", "p.png"]
    );
    assert_eq!(link_targets("[ref]: ../x.md"), vec!["../x.md"]);
    assert!(link_targets("no links | a table | `x](y)`").is_empty());
}
