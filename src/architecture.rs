//! Checks that ARCHITECTURE.md's map is true of the code: every module is named there, no
//! module imports one in a layer above it, and no two files import each other, directly or
//! through a loop. An import is any path into another module (`use crate::a::b`, `super::x`,
//! a child's `name::item`), read from the source text outside comments, strings and the tests
//! at a file's end.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

type Module = Vec<String>;

/// The library's modules and their source, from `src/` (the binary's `main.rs` and `cli/` are
/// outside the layers).
fn library() -> BTreeMap<Module, String> {
    fn walk(dir: &Path, prefix: &[String], out: &mut BTreeMap<Module, String>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            let name = entry.file_name().to_string_lossy().into_owned();
            if path.is_dir() {
                if prefix.is_empty() && name == "cli" {
                    continue;
                }
                let mut inner = prefix.to_vec();
                inner.push(name);
                walk(&path, &inner, out);
            } else if let Some(stem) = name.strip_suffix(".rs") {
                let mut module = prefix.to_vec();
                match stem {
                    "mod" => {}
                    "lib" | "main" if prefix.is_empty() => {
                        if stem == "main" {
                            continue;
                        }
                    }
                    _ => module.push(stem.to_string()),
                }
                if let Ok(text) = std::fs::read_to_string(&path) {
                    out.insert(module, text);
                }
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("src"),
        &[],
        &mut out,
    );
    out
}

/// The text without comments and string literals (which may mention paths in prose), and
/// without the test module at the file's end (a test's `use super::*` is no import of the
/// file's parent).
fn code_only(text: &str) -> String {
    let text = text
        .find("#[cfg(test)]\nmod tests")
        .map_or(text, |end| &text[..end]);
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let mut in_string = false;
        let mut chars = line.chars().peekable();
        while let Some(c) = chars.next() {
            match c {
                // A character literal: '"', '\'', 'x'.
                '\'' if !in_string => {
                    let mut ahead = chars.clone();
                    match (ahead.next(), ahead.next()) {
                        (Some('\\'), _) => {
                            chars.next();
                            chars.next();
                            chars.next();
                        }
                        (Some(_), Some('\'')) => {
                            chars.next();
                            chars.next();
                        }
                        // A lifetime.
                        _ => out.push(c),
                    }
                }
                '"' => in_string = !in_string,
                '\\' if in_string => {
                    chars.next();
                }
                '/' if !in_string && chars.peek() == Some(&'/') => break,
                _ if in_string => {}
                _ => out.push(c),
            }
        }
        out.push('\n');
    }
    out
}

/// The module paths a file's code names: `crate::…`, `super::…`, `self::…` and `child::…`.
fn named_paths(module: &Module, text: &str, children: &BTreeSet<String>) -> Vec<Module> {
    let code = code_only(text);
    let bytes = code.as_bytes();
    let ident = |b: u8| b.is_ascii_alphanumeric() || b == b'_';
    let mut found = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let starts_word = i == 0 || !(ident(bytes[i - 1]) || bytes[i - 1] == b':');
        if !starts_word || !ident(bytes[i]) {
            i += 1;
            continue;
        }
        // Read a path a::b::c of lower-case segments.
        let mut segments: Vec<String> = Vec::new();
        let mut j = i;
        loop {
            let start = j;
            while j < bytes.len() && ident(bytes[j]) {
                j += 1;
            }
            segments.push(code[start..j].to_string());
            if code[j..].starts_with("::") && j + 2 < bytes.len() && ident(bytes[j + 2]) {
                j += 2;
            } else {
                break;
            }
        }
        i = j.max(i + 1);
        let followed_by_path = code[j..].starts_with("::");
        let mut path: Module = match segments.first().map(String::as_str) {
            Some("crate") => Vec::new(),
            Some("super") => module[..module.len().saturating_sub(1)].to_vec(),
            Some("self") => module.clone(),
            Some(name) if children.contains(name) && (segments.len() > 1 || followed_by_path) => {
                let mut m = module.clone();
                m.push(name.to_string());
                found.push(m);
                continue;
            }
            _ => continue,
        };
        if segments.len() == 1 && !followed_by_path {
            continue;
        }
        for s in segments.iter().skip(1) {
            if s.chars().next().is_some_and(|c| c.is_ascii_lowercase()) {
                path.push(s.clone());
            } else {
                break;
            }
        }
        found.push(path);
    }
    found
}

/// Each module and the other modules it imports.
fn imports() -> BTreeMap<Module, BTreeSet<Module>> {
    let lib = library();
    let known: BTreeSet<Module> = lib.keys().cloned().collect();
    let mut graph = BTreeMap::new();
    for (module, text) in &lib {
        let children: BTreeSet<String> = known
            .iter()
            .filter(|m| m.len() == module.len() + 1 && m.starts_with(module))
            .filter_map(|m| m.last().cloned())
            .collect();
        let mut targets = BTreeSet::new();
        for path in named_paths(module, text, &children) {
            // The longest prefix that is a module of ours.
            let target = (0..=path.len())
                .rev()
                .map(|n| path[..n].to_vec())
                .find(|m| known.contains(m));
            if let Some(t) = target
                && &t != module
                && !t.is_empty()
            {
                targets.insert(t);
            }
        }
        graph.insert(module.clone(), targets);
    }
    graph
}

/// Layers as ARCHITECTURE.md's table gives them: top-level module → layer number.
fn layers(architecture: &str) -> BTreeMap<String, u32> {
    let mut out = BTreeMap::new();
    for line in architecture.lines() {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let (Some(first), Some(modules)) = (cells.get(1), cells.get(2)) else {
            continue;
        };
        let Some(layer) = first
            .split_whitespace()
            .next()
            .and_then(|n| n.parse::<u32>().ok())
        else {
            continue;
        };
        // Top-level names are the backticked ones outside parentheses.
        let mut depth = 0;
        let mut rest = *modules;
        while let Some(c) = rest.chars().next() {
            match c {
                '(' => depth += 1,
                ')' => depth -= 1,
                '`' if depth == 0 => {
                    let inner = &rest[1..];
                    if let Some(end) = inner.find('`') {
                        out.insert(inner[..end].to_string(), layer);
                        rest = &inner[end + 1..];
                        continue;
                    }
                }
                _ => {}
            }
            rest = &rest[c.len_utf8()..];
        }
    }
    out
}

fn architecture() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("ARCHITECTURE.md"))
        .unwrap_or_default()
}

#[test]
fn architecture_md_names_every_module_and_its_layer() {
    let text = architecture();
    let layers = layers(&text);
    for module in library().keys() {
        let Some(last) = module.last() else { continue };
        assert!(
            text.contains(&format!("`{last}`")) || text.contains(&format!("{last}.rs")),
            "ARCHITECTURE.md does not name the module {}",
            module.join("::")
        );
        // This check itself is test code, outside the layers.
        if module.len() == 1 && last != "architecture" {
            assert!(layers.contains_key(last), "no layer for {last}");
        }
    }
}

#[test]
fn no_module_imports_a_layer_above_it() {
    let layers = layers(&architecture());
    let layer_of = |m: &Module| m.first().and_then(|top| layers.get(top)).copied();
    for (from, targets) in imports() {
        for to in targets {
            let (Some(a), Some(b)) = (layer_of(&from), layer_of(&to)) else {
                continue;
            };
            assert!(
                a >= b,
                "{} (layer {a}) imports {} (layer {b}), a layer above it",
                from.join("::"),
                to.join("::")
            );
        }
    }
}

#[test]
fn no_two_files_import_each_other_even_through_a_loop() {
    let graph = imports();
    // Depth-first search for a back edge; report the loop it closes.
    fn visit(
        m: &Module,
        graph: &BTreeMap<Module, BTreeSet<Module>>,
        stack: &mut Vec<Module>,
        done: &mut BTreeSet<Module>,
    ) -> Option<Vec<Module>> {
        if let Some(at) = stack.iter().position(|s| s == m) {
            let mut cycle = stack[at..].to_vec();
            cycle.push(m.clone());
            return Some(cycle);
        }
        if done.contains(m) {
            return None;
        }
        stack.push(m.clone());
        for next in graph.get(m).into_iter().flatten() {
            if let Some(c) = visit(next, graph, stack, done) {
                return Some(c);
            }
        }
        stack.pop();
        done.insert(m.clone());
        None
    }
    let mut done = BTreeSet::new();
    for m in graph.keys() {
        if let Some(cycle) = visit(m, &graph, &mut Vec::new(), &mut done) {
            let names: Vec<String> = cycle.iter().map(|m| m.join("::")).collect();
            panic!("an import loop: {}", names.join(" → "));
        }
    }
}

#[test]
fn the_reader_finds_imports_of_every_kind() {
    let module: Module = vec!["render".into(), "lines".into()];
    let children = BTreeSet::from(["inner".to_string()]);
    let text = "use super::gpu_data::FlatVertex;\nuse crate::grid::{Cell, Grid};\n\
                let x = crate::style::rgba(a);\nlet y = inner::f();\n// crate::app::nothing\n\
                let s = \"crate::app::nor_this\";\nuse super::Palette;";
    let found = named_paths(&module, text, &children);
    let want: Vec<Module> = vec![
        vec!["render".into(), "gpu_data".into()],
        vec!["grid".into()],
        vec!["style".into(), "rgba".into()],
        vec!["render".into(), "lines".into(), "inner".into()],
        vec!["render".into()],
    ];
    assert_eq!(found, want);
    let table = "| 0 base | `grid`, `units` | x |\n| 2 models | `plan` (`astar`), `fire` | y |";
    let l = layers(table);
    assert_eq!(l.get("grid"), Some(&0));
    assert_eq!(l.get("fire"), Some(&2));
    assert_eq!(l.get("astar"), None, "a submodule has its parent's layer");
}
