//! The layers of docs/architecture.md hold: every `crate::…` path in the library's code
//! (comments and unit tests aside) names a module of a lower layer, and no built-in
//! environment's name is written outside `src/env`.

use std::collections::HashMap;
use std::path::Path;

use crate::common::root;

/// The layer of every top-level module, from the `layer N name name …` lines of
/// docs/architecture.md.
fn layers() -> HashMap<String, usize> {
    let doc = std::fs::read_to_string(root().join("docs/architecture.md")).unwrap();
    let mut layers = HashMap::new();
    for line in doc.lines() {
        let mut words = line.split_whitespace();
        if words.next() != Some("layer") {
            continue;
        }
        let n: usize = words.next().unwrap().parse().unwrap();
        for module in words {
            assert!(
                layers.insert(module.to_string(), n).is_none(),
                "{module} twice"
            );
        }
    }
    assert!(layers.len() > 20, "the table was read: {layers:?}");
    layers
}

/// The modules a line of code names through `crate::` (`crate::a::…`, `crate::{a, b::c}`).
fn named(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (i, _) in line.match_indices("crate::") {
        let rest = &line[i + "crate::".len()..];
        // A group lists several paths; otherwise the path's first segment is the module.
        let items: Vec<&str> = match rest.strip_prefix('{') {
            Some(group) => group.split('}').next().unwrap_or("").split(',').collect(),
            None => vec![rest],
        };
        for item in items {
            let word: String = item
                .trim()
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if word.starts_with(|c: char| c.is_ascii_lowercase()) {
                out.push(word);
            }
        }
    }
    out
}

/// The lines of a file's code with their numbers: unit tests (from the first
/// `#[cfg(test)]`) and comments are left out.
fn code(path: &Path) -> Vec<(usize, String)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.starts_with("#[cfg(test)]") {
            break;
        }
        if !line.starts_with("//") {
            out.push((i + 1, line.to_string()));
        }
    }
    out
}

/// The `crate::` modules a file's code names, with their line numbers.
fn imports(path: &Path) -> Vec<(usize, String)> {
    code(path)
        .into_iter()
        .flat_map(|(i, line)| named(&line).into_iter().map(move |m| (i, m)))
        .collect()
}

/// Every `.rs` file under `dir`, with the top-level module it belongs to.
fn files(dir: &Path, module: Option<&str>, out: &mut Vec<(String, std::path::PathBuf)>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let owner = module.map_or(name.clone(), str::to_string);
        if path.is_dir() {
            files(&path, Some(&owner), out);
        } else if path.extension().is_some_and(|e| e == "rs") && name != "tests" {
            out.push((owner, path));
        }
    }
}

#[test]
fn every_module_imports_only_lower_layers() {
    let layers = layers();
    let above = ["lib", "main", "cli", "unstable"];
    let mut all = Vec::new();
    files(&root().join("src"), None, &mut all);
    let mut broken = Vec::new();
    for (module, path) in all.iter().filter(|(m, _)| !above.contains(&m.as_str())) {
        let Some(&own) = layers.get(module) else {
            broken.push(format!(
                "module `{module}` is in no layer of docs/architecture.md"
            ));
            continue;
        };
        for (line, target) in imports(path) {
            let ok = target == *module || layers.get(&target).is_some_and(|&l| l < own);
            if !ok {
                broken.push(format!(
                    "{}:{line}: `{module}` (layer {own}) imports `{target}` (layer {:?})",
                    path.display(),
                    layers.get(&target)
                ));
            }
        }
    }
    assert!(broken.is_empty(), "{}", broken.join("\n"));
}

#[test]
fn the_import_scanner_reads_grouped_and_nested_paths() {
    assert_eq!(named("use crate::{plot, usage};"), ["plot", "usage"]);
    assert_eq!(named("use crate::model::{Rule, RuleBase};"), ["model"]);
    assert_eq!(
        named("let e = crate::Error::new(crate::five::x);"),
        ["five"]
    );
    assert_eq!(named("f(crate::env::NAMES, learn)"), ["env"]);
}

/// Whether a line of code names an environment's name constant (`cartpole::NAME`, a preset's
/// `<CartPole as Dynamics>::ID`), as a match arm or comparison on names would.
fn names_a_name_constant(text: &str) -> bool {
    let constant = |token: &str| {
        text.match_indices(token).any(|(i, _)| {
            !text[i + token.len()..].starts_with(|c: char| c.is_alphanumeric() || c == '_')
        })
    };
    constant("::NAME") || constant("Dynamics>::ID")
}

/// The registry in `src/env` (`env::builtin`) says what a built-in's name stands for (its
/// shape, dynamics, quantiser and preset); every other module asks it, so no other code
/// writes one of the names as a string or names their constants (comments, docs and unit
/// tests may).
#[test]
fn no_built_in_name_is_spelled_outside_the_environments() {
    let quoted: Vec<String> = friq::env::NAMES
        .iter()
        .map(|n| format!("\"{n}\""))
        .collect();
    let mut all = Vec::new();
    files(&root().join("src"), None, &mut all);
    files(&root().join("python/src"), Some("python"), &mut all);
    let mut spelled = Vec::new();
    for (_, path) in all.iter().filter(|(m, _)| m != "env") {
        for (line, text) in code(path) {
            for q in quoted.iter().filter(|q| text.contains(q.as_str())) {
                spelled.push(format!("{}:{line}: {q}", path.display()));
            }
            if names_a_name_constant(&text) {
                spelled.push(format!("{}:{line}: {text}", path.display()));
            }
        }
    }
    assert!(spelled.is_empty(), "{}", spelled.join("\n"));
}

#[test]
fn the_name_constant_scanner_reads_paths_not_prefixes() {
    assert!(names_a_name_constant("env::cartpole::NAME => x,"));
    assert!(names_a_name_constant("<CartPole as Dynamics>::ID,"));
    assert!(!names_a_name_constant("let n = env::NAMES[0];"));
    assert!(!names_a_name_constant("Foo::IDENT"));
}

/// An import is renamed to a word, never a letter (`Rule as Grammar`, not `Rule as G`).
#[test]
fn no_import_is_renamed_to_a_single_letter() {
    let mut all = Vec::new();
    files(&root().join("src"), None, &mut all);
    files(&root().join("python/src"), Some("python"), &mut all);
    let mut short = Vec::new();
    for (_, path) in &all {
        for (line, text) in code(path).into_iter().filter(|(_, t)| t.contains("use ")) {
            for (i, _) in text.match_indices(" as ") {
                let alias: String = text[i + 4..]
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                // `as _` imports a trait for its methods alone: no name at all.
                if alias.chars().count() == 1 && alias != "_" {
                    short.push(format!("{}:{line}: `{alias}`", path.display()));
                }
            }
        }
    }
    assert!(short.is_empty(), "{}", short.join("\n"));
}

/// The items `src/lib.rs` re-exports at the crate root (`pub use a::b::{C, d};`), each with
/// the top-level module it comes from.
fn root_items() -> Vec<(String, String)> {
    let lib = std::fs::read_to_string(root().join("src/lib.rs")).unwrap();
    let mut items = Vec::new();
    for line in lib.lines().filter_map(|l| l.strip_prefix("pub use ")) {
        let path = line.trim_end_matches(';');
        let module = path.split("::").next().unwrap().to_string();
        let last = path.rsplit("::").next().unwrap();
        let names = last.trim_start_matches('{').trim_end_matches('}');
        for name in names.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            items.push((module.clone(), name.to_string()));
        }
    }
    items
}

/// Whether the doc comment right above line `at` of `lines` (attributes aside) holds a code
/// example.
fn has_example(lines: &[&str], at: usize) -> bool {
    lines[..at]
        .iter()
        .rev()
        .map(|l| l.trim())
        .skip_while(|l| l.starts_with("#["))
        .take_while(|l| l.starts_with("///"))
        .any(|l| l.starts_with("/// ```"))
}

/// Every item of the crate root shows how a user calls it: its definition's documentation
/// holds an example (a doc test, compiled and run by `cargo test --doc`).
#[test]
fn every_root_item_has_an_example() {
    let items = root_items();
    assert!(items.len() > 10, "the re-exports were read: {items:?}");
    let mut missing = Vec::new();
    for (module, name) in &items {
        let mut all = Vec::new();
        let dir = root().join("src").join(module);
        if dir.is_dir() {
            files(&dir, Some(module), &mut all);
        } else {
            all.push((
                module.clone(),
                root().join("src").join(format!("{module}.rs")),
            ));
        }
        let heads = ["fn", "struct", "enum", "trait", "type"].map(|k| format!("pub {k} {name}"));
        let mut found = Vec::new();
        for (_, path) in &all {
            let text = std::fs::read_to_string(path).unwrap();
            let lines: Vec<&str> = text.lines().collect();
            for (i, line) in lines.iter().enumerate() {
                let line = line.trim();
                let defines = heads.iter().any(|h| {
                    line.strip_prefix(h.as_str())
                        .is_some_and(|rest| rest.starts_with(['(', '<', ' ', '{', ';']))
                });
                if defines {
                    found.push(has_example(&lines, i));
                }
            }
        }
        assert_eq!(found.len(), 1, "`{name}` is defined once in `{module}`");
        if !found[0] {
            missing.push(format!("`{module}`: `{name}`"));
        }
    }
    assert!(missing.is_empty(), "no example:\n{}", missing.join("\n"));
}
