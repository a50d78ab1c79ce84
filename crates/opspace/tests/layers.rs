//! The layer order of docs/architecture.md, checked on the source text: every `crate::x`
//! (and every `super::` path that leaves its top-level module) in a file of module `m` names
//! a module that `m` may import. It reads `src/` as text (comments dropped, `use` groups
//! `crate::{a, b::c}` split), so a new import that runs up the layers fails here, with the
//! file and line.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Leaves every layer may use; they import only each other.
const LEAVES: &[&str] = &["error", "rng", "cancel"];

/// What each top-level module may import besides the leaves (the table of
/// docs/architecture.md, "Layers and what each may import").
fn allowed(module: &str) -> Option<&'static [&'static str]> {
    const L1_4: &[&str] = &["spatial", "model", "io", "linalg"];
    Some(match module {
        "spatial" => &[],
        "model" => &["spatial"],
        "io" => &["spatial", "model"],
        "linalg" => &["spatial"],
        "kinematics" => L1_4,
        "dynamics" => &["spatial", "model", "io", "linalg", "kinematics"],
        "task" => &["spatial", "model", "io", "linalg", "kinematics", "dynamics"],
        "data" | "ik" | "control" => &["spatial", "model", "io", "linalg", "kinematics", "dynamics", "task", "data"],
        "sim" => &["spatial", "model", "io", "linalg", "kinematics", "dynamics", "task", "data", "ik", "control"],
        "error" | "rng" | "cancel" => &[],
        _ => return None,
    })
}

/// The crate root's re-exports, by the module they come from.
fn root_item(name: &str) -> &str {
    match name {
        "Data" => "data",
        "Error" | "Result" => "error",
        "Model" | "ModelBuilder" => "model",
        other => other,
    }
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a file below src/ (`a.rs`, `a/mod.rs` → [a]; `a/b.rs` → [a, b]).
fn module_path(rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> = rel.iter().map(|s| s.to_string_lossy().into_owned()).collect();
    let last = parts.pop().unwrap();
    if last != "mod.rs" && last != "lib.rs" {
        parts.push(last.trim_end_matches(".rs").to_string());
    }
    parts
}

fn ident_at(s: &str) -> String {
    s.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect()
}

/// The first path segments a path starting at `rest` names (one, or each item of a group).
fn first_segments(rest: &str) -> Vec<String> {
    let Some(group) = rest.strip_prefix('{') else { return vec![ident_at(rest)] };
    let (mut depth, mut items, mut start) = (1, Vec::new(), true);
    for (i, c) in group.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if depth == 0 {
                    break;
                }
            }
            ',' if depth == 1 => start = true,
            c if start && depth == 1 && !c.is_whitespace() => {
                items.push(ident_at(&group[i..]));
                start = false;
            }
            _ => {}
        }
    }
    items
}

/// The top-level modules a line refers to (through `crate::` or an escaping `super::`).
fn references(code: &str, path: &[String]) -> Vec<String> {
    let mut refs = Vec::new();
    for (i, _) in code.match_indices("crate::") {
        if i > 0 && code[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_' || c == '$') {
            continue; // `$crate::` in a macro, or part of a longer name
        }
        refs.extend(first_segments(&code[i + 7..]).into_iter().map(|s| root_item(&s).to_string()));
    }
    let mut rest = code;
    while let Some(i) = rest.find("super::") {
        if i > 0 && rest[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_' || c == ':') {
            rest = &rest[i + 7..];
            continue; // counted with the first `super::` of the chain
        }
        let mut tail = &rest[i..];
        let mut k = 0;
        while let Some(t) = tail.strip_prefix("super::") {
            k += 1;
            tail = t;
        }
        if k >= path.len() {
            // leaves the top-level module: the remainder names a module of the crate root
            refs.extend(first_segments(tail).into_iter().filter(|s| allowed(root_item(s)).is_some()).map(|s| root_item(&s).to_string()));
        }
        rest = tail;
    }
    refs
}

#[test]
fn no_import_runs_up_the_layers() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut bad = Vec::new();
    let mut seen: BTreeMap<(String, String), usize> = BTreeMap::new();
    for f in &files {
        let rel = f.strip_prefix(&src).unwrap();
        let path = module_path(rel);
        let Some(top) = path.first().cloned() else { continue }; // lib.rs declares the modules
        let may = allowed(&top).unwrap_or_else(|| panic!("{}: module '{top}' is not in the layer table of this test and docs/architecture.md", rel.display()));
        for (n, line) in std::fs::read_to_string(f).unwrap().lines().enumerate() {
            let code = line.split("//").next().unwrap();
            for r in references(code, &path) {
                if r == top || r.is_empty() || r == "*" {
                    continue;
                }
                *seen.entry((top.clone(), r.clone())).or_default() += 1;
                let ok = if LEAVES.contains(&top.as_str()) { LEAVES.contains(&r.as_str()) } else { LEAVES.contains(&r.as_str()) || may.contains(&r.as_str()) };
                if !ok {
                    bad.push(format!("{}:{}: `{top}` imports `{r}`: {}", rel.display(), n + 1, line.trim()));
                }
            }
        }
    }
    assert!(bad.is_empty(), "imports against the layer order of docs/architecture.md:\n{}", bad.join("\n"));
    // the check reads what it should: the known downward imports are seen
    for (a, b) in [("task", "dynamics"), ("dynamics", "kinematics"), ("sim", "control"), ("data", "task"), ("linalg", "spatial")] {
        assert!(seen.contains_key(&(a.to_string(), b.to_string())), "the scan missed `{a}` → `{b}`: {seen:?}");
    }
}

#[test]
fn the_scanner_reads_groups_and_escaping_super_paths() {
    let linalg_file = vec!["linalg".to_string(), "eigen".to_string()];
    assert_eq!(references("use crate::{model::Model, data::{Data, X}, spatial};", &linalg_file), ["model", "data", "spatial"]);
    assert_eq!(references("let d: crate::Data = x; crate::Result<()>", &linalg_file), ["data", "error"]);
    assert_eq!(references("use super::cholesky; super::super::task::f()", &linalg_file), ["task"]);
    assert!(references("$crate::error::X; mycrate::y", &linalg_file).is_empty());
}
