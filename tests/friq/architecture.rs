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

/// A publicly reachable item: the path a user names it by (`env::Quantiser`), what it is
/// (`fn`, `struct`, `enum`, `trait`, `type`, `const`, `static`) and where it is defined.
#[derive(Debug)]
struct Public {
    path: String,
    kind: &'static str,
    file: std::path::PathBuf,
    line: usize,
}

/// A module's own code: the file that holds it and, for a module written inline
/// (`pub mod reduction { … }`), the names of the inline blocks within that file.
#[derive(Clone)]
struct Scope {
    module: Vec<String>,
    file: std::path::PathBuf,
    inline: Vec<String>,
}

impl Scope {
    /// The file-backed module at `module` (`src/a/b.rs` or `src/a/b/mod.rs`; `src/lib.rs` for the
    /// crate root).
    fn of(module: Vec<String>) -> Scope {
        let base = root().join("src").join(module.join("/"));
        let file = if module.is_empty() {
            root().join("src/lib.rs")
        } else if base.with_extension("rs").is_file() {
            base.with_extension("rs")
        } else {
            base.join("mod.rs")
        };
        Scope {
            module,
            file,
            inline: Vec::new(),
        }
    }

    /// The lines of the module's own code: `from..to` of the file's lines, at `indent`.
    fn region(&self, lines: &[&str]) -> (usize, usize, usize) {
        let (mut from, mut to, mut indent) = (0, lines.len(), 0);
        for name in &self.inline {
            let open = format!("{}pub mod {name} {{", " ".repeat(indent));
            let close = format!("{}}}", " ".repeat(indent));
            from += lines[from..to].iter().position(|l| *l == open).unwrap() + 1;
            to = from + lines[from..to].iter().position(|l| *l == close).unwrap();
            indent += 4;
        }
        (from, to, indent)
    }

    /// The module's statements at its own level, each with its line: a `use` whole (over as
    /// many lines as it takes), any other item by its first line. Unit tests
    /// (`#[cfg(test)] mod tests …`, body and all) are left out.
    fn statements(&self) -> Vec<(usize, String)> {
        let text = std::fs::read_to_string(&self.file)
            .unwrap_or_else(|e| panic!("{}: {e}", self.file.display()));
        let lines: Vec<&str> = text.lines().collect();
        let (from, to, indent) = self.region(&lines);
        let own = |raw: &str| raw.len() - raw.trim_start().len() == indent;
        let mut out: Vec<(usize, String)> = Vec::new();
        let (mut open_use, mut test, mut test_body) = (false, false, false);
        for (i, raw) in lines.iter().enumerate().take(to).skip(from) {
            let line = raw.trim();
            if test_body {
                test_body = !(own(raw) && line == "}");
            } else if own(raw) && line == "#[cfg(test)]" {
                test = true;
            } else if test && own(raw) {
                (test, test_body) = (false, line.ends_with('{'));
            } else if open_use {
                out.last_mut().unwrap().1.push_str(line);
            } else if own(raw) && !line.is_empty() && !line.starts_with("//") {
                out.push((i, line.to_string()));
            }
            let last = out.last().map_or("", |(_, s)| s.as_str());
            open_use = split_visibility(last).is_some_and(|(_, r)| r.starts_with("use "))
                && !last.ends_with(';');
        }
        out
    }
}

/// A statement's visibility (`pub`, `pub(crate)`, …) and the rest, if it has one.
fn split_visibility(statement: &str) -> Option<(&str, &str)> {
    let rest = statement.strip_prefix("pub")?;
    if let Some(inner) = rest.strip_prefix('(') {
        let end = inner.find(')')?;
        return Some((&statement[..3 + end + 2], inner[end + 1..].trim_start()));
    }
    rest.strip_prefix(' ').map(|r| ("pub", r))
}

/// What an item statement (visibility taken off) defines: its kind and name.
fn definition(rest: &str) -> Option<(&'static str, String)> {
    let kinds = [
        ("const fn ", "fn"),
        ("unsafe fn ", "fn"),
        ("fn ", "fn"),
        ("struct ", "struct"),
        ("enum ", "enum"),
        ("trait ", "trait"),
        ("type ", "type"),
        ("const ", "const"),
        ("static ", "static"),
        ("mod ", "mod"),
    ];
    let (head, kind) = kinds.iter().find(|(head, _)| rest.starts_with(head))?;
    let name: String = rest[head.len()..]
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect();
    Some((kind, name))
}

/// The paths a `use` statement brings in, each with the name it is known by there:
/// `a::{b::C, d as e}` gives `a::b::C` as `C` and `a::d` as `e`.
fn use_paths(statement: &str) -> Vec<(Vec<String>, String)> {
    let body = statement.trim_start_matches("use ").trim_end_matches(';');
    let (prefix, group) = match body.split_once('{') {
        Some((prefix, group)) => (prefix, group.trim_end_matches('}')),
        None => ("", body),
    };
    assert!(
        !group.contains('{'),
        "nested groups are not read: {statement}"
    );
    let mut out = Vec::new();
    for entry in group.split(',').map(str::trim).filter(|e| !e.is_empty()) {
        let (path, alias) = match entry.split_once(" as ") {
            Some((path, alias)) => (path, alias.to_string()),
            None => (entry, entry.rsplit("::").next().unwrap().to_string()),
        };
        let full = format!("{prefix}{path}");
        out.push((full.split("::").map(str::to_string).collect(), alias));
    }
    out
}

/// A `use` path taken from inside `module`, as a path from the crate root.
fn absolute(module: &[String], path: &[String]) -> Vec<String> {
    let mut out = module.to_vec();
    let rest = match path[0].as_str() {
        "crate" => {
            out.clear();
            &path[1..]
        }
        "self" => &path[1..],
        _ => path,
    };
    for segment in rest {
        if segment == "super" {
            out.pop();
        } else {
            out.push(segment.clone());
        }
    }
    out
}

/// Where the item `path` (from the crate root) is defined: in its module's file, or through
/// that module's own re-exports.
fn resolve(path: &[String], public: String) -> Public {
    let (name, module) = path.split_last().unwrap();
    let scope = Scope::of(module.to_vec());
    let statements = scope.statements();
    for (line, statement) in &statements {
        let Some((_, rest)) = split_visibility(statement) else {
            continue;
        };
        if let Some((kind, _)) = definition(rest).filter(|(_, n)| n == name) {
            return Public {
                path: public,
                kind,
                file: scope.file,
                line: *line,
            };
        }
        let Some(used) = rest.strip_prefix("use ") else {
            continue;
        };
        if let Some((target, _)) = use_paths(used).into_iter().find(|(_, a)| a == name) {
            return resolve(&absolute(module, &target), public);
        }
    }
    within_macro(&scope.file, name, &public).unwrap_or_else(|| {
        panic!(
            "`{}` is not defined in {}",
            path.join("::"),
            scope.file.display()
        )
    })
}

/// The definition of `name` anywhere in `file`, at any depth: an item a `macro_rules!`
/// writes (`SettingName`) is defined within the macro's body.
fn within_macro(file: &Path, name: &str, public: &str) -> Option<Public> {
    let text = std::fs::read_to_string(file).unwrap();
    text.lines().enumerate().find_map(|(line, l)| {
        let (_, rest) = split_visibility(l.trim())?;
        let (kind, defined) = definition(rest)?;
        (defined == name).then(|| Public {
            path: public.to_string(),
            kind,
            file: file.to_path_buf(),
            line,
        })
    })
}

/// Every item a user can name, from the crate root down through its public modules
/// (`friq::unstable` aside): a module's own `pub` items and its `pub use` re-exports, followed
/// to their definitions. Items of private modules that no public module re-exports are not
/// reachable and not listed.
fn public_items() -> Vec<Public> {
    let mut out = Vec::new();
    collect_public(&Scope::of(Vec::new()), &mut out);
    out
}

/// The public items of `scope` into `out`, and those of its public modules.
fn collect_public(scope: &Scope, out: &mut Vec<Public>) {
    let named = |name: &str| {
        let mut path = scope.module.clone();
        path.push(name.to_string());
        path.join("::")
    };
    for (line, statement) in scope.statements() {
        let Some(("pub", rest)) = split_visibility(&statement) else {
            continue;
        };
        if let Some(used) = rest.strip_prefix("use ") {
            for (path, alias) in use_paths(used) {
                out.push(resolve(&absolute(&scope.module, &path), named(&alias)));
            }
            continue;
        }
        match definition(rest) {
            Some(("mod", name)) if scope.module.is_empty() && name == "unstable" => {}
            Some(("mod", name)) => {
                let mut inner = scope.clone();
                inner.module.push(name.clone());
                if rest.ends_with('{') {
                    inner.inline.push(name);
                } else {
                    inner = Scope::of(inner.module);
                }
                collect_public(&inner, out);
            }
            Some((kind, name)) => out.push(Public {
                path: named(&name),
                kind,
                file: scope.file.clone(),
                line,
            }),
            None => {}
        }
    }
}

/// Whether the documentation right above line `at` of `file` (attributes aside) holds a
/// doc test: a code block that is Rust and is compiled and run (or compiled, `no_run`), not a
/// `text` block or an `ignore`d one.
fn has_example(file: &Path, at: usize) -> bool {
    let text = std::fs::read_to_string(file).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    doc_has_example(&lines[..at])
}

/// Whether the doc comment that ends `lines` (attributes aside) holds a doc test.
fn doc_has_example(lines: &[&str]) -> bool {
    let mut doc: Vec<&str> = lines
        .iter()
        .rev()
        .map(|l| l.trim())
        .skip_while(|l| l.starts_with("#["))
        .take_while(|l| l.starts_with("///"))
        .collect();
    doc.reverse();
    let mut inside = false;
    for line in doc {
        let Some(fence) = line.trim_start_matches("///").trim().strip_prefix("```") else {
            continue;
        };
        if !inside && ["", "rust", "no_run", "rust,no_run"].contains(&fence) {
            return true;
        }
        inside = !inside;
    }
    false
}

/// The types, traits and free functions among the public items (constants need no example).
fn callable(items: &[Public]) -> Vec<&Public> {
    let kinds = ["fn", "struct", "enum", "trait", "type"];
    items.iter().filter(|i| kinds.contains(&i.kind)).collect()
}

/// The items among `items` whose definitions show no example, as `path (file:line)`.
fn without_example(items: &[&Public]) -> Vec<String> {
    items
        .iter()
        .filter(|i| !has_example(&i.file, i.line))
        .map(|i| format!("`{}` ({}:{})", i.path, i.file.display(), i.line + 1))
        .collect()
}

/// Every item of the crate root shows how a user calls it: its definition's documentation
/// holds an example (a doc test, compiled and run by `cargo test --doc`).
#[test]
fn every_root_item_has_an_example() {
    let items = public_items();
    let root: Vec<&Public> = callable(&items)
        .into_iter()
        .filter(|i| !i.path.contains("::"))
        .collect();
    assert!(root.len() > 10, "the re-exports were read: {root:?}");
    let missing = without_example(&root);
    assert!(missing.is_empty(), "no example:\n{}", missing.join("\n"));
}

/// Every type, trait and free function a user reaches through a public module
/// (`friq::env`, `friq::workflow::reduction`, …; `friq::unstable` aside) shows how a user
/// calls it, as the crate root's items do.
#[test]
fn every_public_module_item_has_an_example() {
    let items = public_items();
    let modules: Vec<&Public> = callable(&items)
        .into_iter()
        .filter(|i| i.path.contains("::"))
        .collect();
    assert!(modules.len() > 100, "the modules were read: {modules:?}");
    let missing = without_example(&modules);
    assert!(
        missing.is_empty(),
        "{} of {} public items have no example:\n{}",
        missing.len(),
        modules.len(),
        missing.join("\n")
    );
}

/// The scanner follows re-exports through private modules to the definition, and leaves
/// `friq::unstable` out.
#[test]
fn the_public_item_scanner_follows_re_exports() {
    let items = public_items();
    let find = |path: &str| items.iter().find(|i| i.path == path);
    let quantiser = find("env::Quantiser").expect("a re-export of a private submodule");
    assert!(
        quantiser.file.ends_with("src/env/quantiser.rs"),
        "{quantiser:?}"
    );
    assert_eq!(find("workflow::reduction::Verdict").unwrap().kind, "enum");
    assert_eq!(find("report::escape_markdown").unwrap().kind, "fn");
    assert_eq!(find("RuleBase").unwrap().kind, "struct");
    assert!(items.iter().all(|i| !i.path.starts_with("unstable")));
    assert!(doc_has_example(&[
        "/// A.",
        "/// ```",
        "/// f();",
        "/// ```",
        "#[derive(Debug)]"
    ]));
    assert!(doc_has_example(&[
        "/// ```no_run",
        "/// serve();",
        "/// ```"
    ]));
    assert!(!doc_has_example(&["/// ```text", "/// a | b", "/// ```"]));
    assert!(!doc_has_example(&["/// ```ignore", "/// f();", "/// ```"]));
    assert!(!doc_has_example(&[
        "/// ```", "/// f();", "/// ```", "", "/// B."
    ]));
    assert_eq!(
        use_paths("use a::{b::C, d as e};"),
        [
            (vec!["a".into(), "b".into(), "C".into()], "C".into()),
            (vec!["a".into(), "d".into()], "e".to_string()),
        ]
    );
}
