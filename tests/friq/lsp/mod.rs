//! `friq lsp`: the real server driven over stdio by a small JSON-RPC client ([`client`]):
//! diagnostics against `friq check`, quick fixes, incremental edits, hover, completion,
//! formatting against `friq fmt`, definition, references, rename, document symbols, and
//! malformed messages.

pub mod client;

use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use crate::cli::{friq, stderr, stdout};
use crate::common::root;
use client::Client;

fn server() -> Client {
    Client::initialized(Path::new(env!("CARGO_BIN_EXE_friq")))
}

fn uri(path: &Path) -> String {
    format!("file://{}", path.display())
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).expect("the fixture reads")
}

fn cartpole() -> (PathBuf, String) {
    let path = root().join("rulebases/cartpole.frb");
    let text = read(&path);
    (path, text)
}

/// One diagnostic as `friq check` prints it, or as the server publishes it in `check`'s
/// terms: severity, message, 1-based line and character column, caret width in characters,
/// hint and notes with their 1-based line and column.
#[derive(Debug, PartialEq)]
struct Seen {
    severity: String,
    message: String,
    line: usize,
    column: usize,
    width: usize,
    hint: Option<String>,
    notes: Vec<(String, Option<(usize, usize)>)>,
}

/// Parse `friq check`'s stderr (the `{:#}` rendering of each error).
fn check_diagnostics(path: &Path, stderr: &str) -> Vec<Seen> {
    let file = path.display().to_string();
    let position = |text: &str| -> (usize, usize) {
        let at = text
            .strip_prefix(&format!("{file}:"))
            .expect("a position in the file");
        let (l, c) = at.split_once(':').expect("line:col");
        (l.parse().unwrap(), c.parse().unwrap())
    };
    let mut seen: Vec<Seen> = Vec::new();
    for line in stderr.lines() {
        let trimmed = line.trim_start();
        if let Some((severity, message)) = ["error", "warning"]
            .iter()
            .find_map(|s| line.strip_prefix(&format!("{s}: ")).map(|m| (*s, m)))
        {
            seen.push(Seen {
                severity: severity.to_string(),
                message: message.to_string(),
                line: 0,
                column: 0,
                width: 0,
                hint: None,
                notes: Vec::new(),
            });
        } else if let Some(d) = seen.last_mut() {
            if let Some(at) = trimmed.strip_prefix("--> ") {
                (d.line, d.column) = position(at);
            } else if let Some(hint) = trimmed.strip_prefix("= hint: ") {
                d.hint = Some(hint.to_string());
            } else if let Some(note) = trimmed.strip_prefix("= note: ") {
                let located = note
                    .strip_suffix(')')
                    .and_then(|n| n.rsplit_once(&format!(" ({file}:")))
                    .map(|(text, at)| (text.to_string(), Some(position(&format!("{file}:{at}")))));
                d.notes.push(located.unwrap_or((note.to_string(), None)));
            } else if let Some((_, marks)) =
                line.split_once(" | ").filter(|(g, _)| g.trim().is_empty())
            {
                if marks.contains('^') && marks.trim().chars().all(|c| c == '^') {
                    d.width = marks.trim().len();
                }
            }
        }
    }
    seen
}

/// A UTF-16 column of a line as a character column (units past the line's end count one
/// character each).
fn characters(text: &str, line: usize, units: usize) -> usize {
    let line_text = text.split('\n').nth(line).unwrap_or("");
    let (mut seen, mut chars) = (0, 0);
    for c in line_text.chars() {
        if seen >= units {
            return chars;
        }
        seen += c.len_utf16();
        chars += 1;
    }
    chars + units.saturating_sub(seen)
}

/// The server's diagnostics in `check`'s terms.
fn server_diagnostics(text: &str, published: &Value) -> Vec<Seen> {
    let position = |p: &Value| -> (usize, usize) {
        let line = p["line"].as_u64().unwrap() as usize;
        let units = p["character"].as_u64().unwrap() as usize;
        (line + 1, characters(text, line, units) + 1)
    };
    let diagnostics = published["diagnostics"].as_array().expect("diagnostics");
    diagnostics
        .iter()
        .map(|d| {
            let (line, column) = position(&d["range"]["start"]);
            let (end_line, end) = position(&d["range"]["end"]);
            assert_eq!(end_line, line, "a caret stays on its line: {d}");
            let related = d["relatedInformation"]
                .as_array()
                .cloned()
                .unwrap_or_default();
            let hint = related.iter().find_map(|r| {
                r["message"]
                    .as_str()
                    .unwrap()
                    .strip_prefix("hint: ")
                    .map(str::to_string)
            });
            let own = (line, column);
            let notes = related
                .iter()
                .filter_map(|r| {
                    let note = r["message"].as_str().unwrap().strip_prefix("note: ")?;
                    let at = position(&r["location"]["range"]["start"]);
                    Some((note.to_string(), (at != own).then_some(at)))
                })
                .collect();
            Seen {
                severity: match d["severity"].as_u64() {
                    Some(1) => "error".into(),
                    Some(2) => "warning".into(),
                    s => panic!("severity {s:?}"),
                },
                message: d["message"].as_str().unwrap().to_string(),
                line,
                column,
                width: end - column,
                hint,
                notes,
            }
        })
        .collect()
}

fn fixtures(folder: &str) -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(root().join("tests/fixtures").join(folder))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "frb"))
        .collect();
    paths.sort();
    paths
}

#[test]
fn diagnostics_are_friq_check_s() {
    let mut server = server();
    let paths: Vec<PathBuf> = fixtures("diagnostics")
        .into_iter()
        .chain(fixtures("warnings"))
        .collect();
    assert!(paths.len() > 30);
    for path in &paths {
        let relative = path.strip_prefix(root()).unwrap();
        let checked = friq(&["check", relative.to_str().unwrap()]);
        let expected = check_diagnostics(relative, &stderr(&checked));
        assert!(
            !expected.is_empty(),
            "{}: check found nothing",
            relative.display()
        );
        let text = read(path);
        // A note that points at a place the server shows at that place; one without a
        // place `check` prints bare, and the server shows at the diagnostic itself.
        server.open(&uri(path), &text);
        let published = server.diagnostics(&uri(path));
        let got = server_diagnostics(&text, &published);
        assert_eq!(got, expected, "{}", relative.display());
    }
    assert!(server.shutdown().success());
}

#[test]
fn positions_are_utf16_and_carets_are_check_s() {
    // Two unknown terms on one line, the second after a `𝜃` (two UTF-16 units, four bytes,
    // one character): `check` and the server agree on both carets in characters, and the
    // server's columns count UTF-16 units.
    let (_, cartpole) = cartpole();
    let text = cartpole.replacen(
        "pole is \"max left\" and fall is left then left10",
        "pole is \"max 𝜃 left\" and fall is lft then left10",
        1,
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("theta.frb");
    std::fs::write(&path, &text).unwrap();
    let expected = check_diagnostics(&path, &stderr(&friq(&["check", path.to_str().unwrap()])));
    assert_eq!(expected.len(), 2, "{expected:?}");
    let mut server = server();
    server.open(&uri(&path), &text);
    let published = server.diagnostics(&uri(&path));
    assert_eq!(server_diagnostics(&text, &published), expected);
    let line = text.lines().find(|l| l.contains("fall is lft")).unwrap();
    let lft = line[..line.find("lft").unwrap()].chars().count();
    assert_eq!(
        published["diagnostics"][1]["range"]["start"]["character"],
        lft + 1
    );
    assert_eq!(
        published["diagnostics"][1]["range"]["end"]["character"],
        lft + 4
    );
    assert!(server.shutdown().success());
}

#[test]
fn incremental_edits_that_fix_an_error_clear_it() {
    let (path, text) = cartpole();
    let broken = text.replacen("pole is \"max left\"", "pole is \"max lft\"", 1);
    let uri = uri(&path);
    let mut server = server();
    server.open(&uri, &broken);
    let first = server.diagnostics(&uri);
    assert_eq!(first["diagnostics"].as_array().unwrap().len(), 1, "{first}");
    assert_eq!(first["version"], 1);
    let d = &first["diagnostics"][0];
    assert_eq!(d["message"], "unknown term `max lft` of `pole`");
    // The quick fix replaces the name with its "did you mean".
    let actions = server.request(
        "textDocument/codeAction",
        json!({"textDocument": {"uri": uri}, "range": d["range"], "context": {"diagnostics": [d]}}),
    );
    let fix = &actions["result"][0];
    assert_eq!(fix["kind"], "quickfix", "{actions}");
    let edit = &fix["edit"]["changes"][&uri][0];
    assert_eq!(edit["newText"], "\"max left\"");
    // Typing the fix in two edits: the first leaves the error, the second clears it.
    let line = d["range"]["start"]["line"].as_u64().unwrap() as u32;
    let col = d["range"]["start"]["character"].as_u64().unwrap() as u32;
    server.change(&uri, 2, (line, col + 5), (line, col + 5), "e");
    let second = server.diagnostics(&uri);
    assert_eq!(second["version"], 2);
    assert_eq!(
        second["diagnostics"][0]["message"],
        "unknown term `max elft` of `pole`"
    );
    server.change(&uri, 3, (line, col + 5), (line, col + 6), "");
    server.change(&uri, 4, (line, col + 6), (line, col + 6), "e");
    // Version 3 is published too if the machine paused between the two edits.
    let fixed = loop {
        let d = server.diagnostics(&uri);
        if d["version"] == 4 {
            break d;
        }
    };
    assert_eq!(fixed["diagnostics"], json!([]), "{fixed}");
    // Edits after non-ASCII text in UTF-16 units: `α` is one unit and two bytes.
    let alpha = text
        .lines()
        .position(|l| l.ends_with("learning rate α"))
        .unwrap() as u32;
    let end = "    # learning rate α".encode_utf16().count() as u32;
    server.change(&uri, 5, (alpha, end), (alpha, end), " (𝜃)");
    server.change(&uri, 6, (alpha, end + 5), (alpha, end + 5), "!");
    // An indented line, so that the formatted text differs and shows the comment.
    let gamma = text.lines().position(|l| l == "    gamma = 1").unwrap() as u32;
    server.change(&uri, 7, (gamma, 0), (gamma, 0), "  ");
    let formatted = server.request(
        "textDocument/formatting",
        json!({"textDocument": {"uri": uri}, "options": {"tabSize": 4, "insertSpaces": true}}),
    );
    let new_text = formatted["result"][0]["newText"]
        .as_str()
        .expect("a non-canonical text");
    assert!(new_text.contains("# learning rate α (𝜃)!\n"), "{new_text}");
    assert!(server.shutdown().success());
}

fn hover_text(server: &mut Client, uri: &str, line: usize, character: usize) -> String {
    let reply = server.request(
        "textDocument/hover",
        Client::at(uri, line as u32, character as u32),
    );
    reply["result"]["contents"]["value"]
        .as_str()
        .unwrap_or_else(|| panic!("a hover at {line}:{character}: {reply}"))
        .to_string()
}

/// Markdown as text: the backslash escapes removed.
fn unescape(markdown: &str) -> String {
    let mut out = String::new();
    let mut chars = markdown.chars();
    while let Some(c) = chars.next() {
        match c {
            '\\' => out.extend(chars.next()),
            c => out.push(c),
        }
    }
    out
}

/// The line and column of the `n`-th occurrence of `needle` (columns in characters, the
/// same as UTF-16 units in the ASCII lines looked up).
fn find(text: &str, needle: &str, n: usize) -> (usize, usize) {
    let at = text
        .match_indices(needle)
        .nth(n)
        .expect("the needle occurs")
        .0;
    let line = text[..at].matches('\n').count();
    let start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    (line, text[start..at].chars().count())
}

#[test]
fn hovers_explain_terms_dimensions_rules_and_settings() {
    let (path, text) = cartpole();
    let uri = uri(&path);
    let mut server = server();
    server.open(&uri, &text);
    // A term's use in a rule and its declaration.
    let (l, c) = find(&text, "\"max left\" and fall", 0);
    let term = unescape(&hover_text(&mut server, &uri, l, c + 2));
    for part in [
        "`max left` of `pole`",
        "value: -0.2094 rad",
        "phrase: the pole is far to the left",
        "label: fall left",
        "membership: a crisp point",
    ] {
        assert!(term.contains(part), "{part:?} in {term}");
    }
    let (l, c) = find(&text, "term \"max left\"", 0);
    assert_eq!(unescape(&hover_text(&mut server, &uri, l, c + 7)), term);
    // A dimension.
    let (l, c) = find(&text, "state speed", 0);
    let dim = unescape(&hover_text(&mut server, &uri, l, c + 7));
    assert!(
        dim.contains("universe: -16 .. 16 step 0.032") && dim.contains("unit: m/s"),
        "{dim}"
    );
    // A rule: its sentence as `friq sentences` reads it, its q and standing.
    let sentences = stdout(&friq(&["sentences", "rulebases/cartpole.frb"]));
    let fifth = sentences
        .lines()
        .find_map(|l| l.strip_prefix("5. "))
        .expect("rule 5");
    let (l, _) = find(
        &text,
        "if shift is left and speed is left and pole is \"max right\"",
        0,
    );
    let rule = unescape(&hover_text(&mut server, &uri, l, 1));
    assert!(
        rule.starts_with(&format!("**rule 5**\n\n{fifth}\n\nq = 0 (neutral)")),
        "{rule}\n{fifth}"
    );
    assert!(rule.contains("standing: "), "{rule}");
    // Settings: documentation, default and the value in effect.
    let (l, c) = find(&text, "alpha = 0.3", 0);
    let alpha = unescape(&hover_text(&mut server, &uri, l, c));
    for part in [
        "learning rate α",
        "takes: a number in (0, 1]",
        "default: none",
        "in effect: 0.3",
    ] {
        assert!(alpha.contains(part), "{part:?} in {alpha}");
    }
    let (l, c) = find(&text, "shepard_power = 5", 0);
    let power = unescape(&hover_text(&mut server, &uri, l, c));
    assert!(
        power.contains("default: 5, the number of antecedent dimensions"),
        "{power}"
    );
    // Nothing on a comment or past the end.
    let nothing = server.request("textDocument/hover", Client::at(&uri, 0, 3));
    assert_eq!(nothing["result"], Value::Null);
    let past = server.request("textDocument/hover", Client::at(&uri, 9999, 9999));
    assert_eq!(past["result"], Value::Null, "{past}");
    assert!(server.shutdown().success());
}

fn labels(reply: &Value) -> Vec<String> {
    reply["result"]
        .as_array()
        .unwrap_or_else(|| panic!("completions: {reply}"))
        .iter()
        .map(|i| i["label"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn completion_offers_names_where_they_belong() {
    let (path, text) = cartpole();
    let uri = uri(&path);
    let mut server = server();
    server.open(&uri, &text);
    let last = text.lines().count() as u32;
    let version = std::cell::Cell::new(1);
    let complete = |server: &mut Client, typed: &str| {
        version.set(version.get() + 1);
        server.change(&uri, version.get(), (last, 0), (last, 200), typed);
        let at = Client::at(&uri, last, typed.encode_utf16().count() as u32);
        labels(&server.request("textDocument/completion", at))
    };
    let pole = complete(&mut server, "if shift is left and pole is ");
    let terms: Vec<String> = ["max left", "far left", "left", "little left", "upright"]
        .iter()
        .chain(&["little right", "right", "far right", "max right", "any"])
        .map(|s| s.to_string())
        .collect();
    assert_eq!(pole, terms);
    assert_eq!(
        complete(&mut server, "if shift is left and "),
        ["shift", "speed", "pole", "fall"]
    );
    assert_eq!(
        complete(&mut server, "if "),
        ["shift", "speed", "pole", "fall"]
    );
    let actions = complete(&mut server, "if shift is left then ");
    assert_eq!(actions.len(), 21);
    assert_eq!(
        (actions[0].as_str(), actions[20].as_str()),
        ("left10", "right10")
    );
    assert_eq!(
        complete(&mut server, "if shift is left then stop is "),
        ["very bad", "bad", "neutral", "good"]
    );
    // A quoted name being typed is replaced whole.
    version.set(version.get() + 1);
    server.change(
        &uri,
        version.get(),
        (last, 0),
        (last, 200),
        "if pole is \"far",
    );
    let reply = server.request("textDocument/completion", Client::at(&uri, last, 15));
    let far = reply["result"]
        .as_array()
        .unwrap()
        .iter()
        .find(|i| i["label"] == "far left")
        .unwrap();
    assert_eq!(far["textEdit"]["newText"], "\"far left\"");
    assert_eq!(far["textEdit"]["range"]["start"]["character"], 11);
    assert_eq!(far["filterText"], "\"far left\"");
    // Settings at a line's start in the block, with their documentation; a word setting's words.
    let (l, _) = find(&text, "    alpha = 0.3", 0);
    let settings = server.request("textDocument/completion", Client::at(&uri, l as u32, 4));
    let names = labels(&settings);
    assert!(
        names.contains(&"alpha".to_string()) && names.contains(&"reduction_strategy".to_string())
    );
    let alpha = settings["result"]
        .as_array()
        .unwrap()
        .iter()
        .find(|i| i["label"] == "alpha")
        .unwrap();
    assert_eq!(
        alpha["documentation"]["value"],
        "learning rate α (docs/friq-spec.md 3.6)"
    );
    let (l, c) = find(&text, "compat = reference", 0);
    let words = server.request(
        "textDocument/completion",
        Client::at(&uri, l as u32, c as u32 + 9),
    );
    assert_eq!(labels(&words), ["reference", "clean"]);
    // Nowhere else.
    assert_eq!(
        complete(&mut server, "if shift is left then stop (q = "),
        Vec::<String>::new()
    );
    assert!(server.shutdown().success());
}

#[test]
fn formatting_is_friq_fmt() {
    let mut server = server();
    let mut paths = crate::common::shipped_rulebases();
    paths.push(root().join("tests/fixtures/warnings/duplicate_rule.frb"));
    for path in paths {
        let relative = path
            .strip_prefix(root())
            .unwrap()
            .to_str()
            .unwrap()
            .to_string();
        // The file as it is, and with odd spacing (formatted by `friq fmt` from a file).
        let text = read(&path);
        let messy = text
            .replace(" = ", "  =  ")
            .replace("\n    term", "\n  term");
        let dir = tempfile::tempdir().unwrap();
        let messy_path = dir.path().join("messy.frb");
        std::fs::write(&messy_path, &messy).unwrap();
        for (version, text, file) in [
            (1, text, relative.clone()),
            (2, messy, messy_path.display().to_string()),
        ] {
            let expected = stdout(&friq(&["fmt", &file]));
            assert!(!expected.is_empty(), "{file}");
            let uri = format!("{}#{version}", uri(&path));
            server.open(&uri, &text);
            let reply = server.request(
                "textDocument/formatting",
                json!({"textDocument": {"uri": uri}, "options": {"tabSize": 4, "insertSpaces": true}}),
            );
            let edits = reply["result"]
                .as_array()
                .unwrap_or_else(|| panic!("{reply}"));
            let formatted = match edits.as_slice() {
                [] => text.clone(),
                [edit] => {
                    assert_eq!(edit["range"]["start"], json!({"line": 0, "character": 0}));
                    edit["newText"].as_str().unwrap().to_string()
                }
                more => panic!("one edit of the whole text, got {}", more.len()),
            };
            assert_eq!(formatted, expected, "{relative} ({version})");
        }
    }
    // A file with errors is not formatted, with a message.
    let bad = root().join("tests/fixtures/diagnostics/unknown_term.frb");
    server.open(&uri(&bad), &read(&bad));
    let reply = server.request(
        "textDocument/formatting",
        json!({"textDocument": {"uri": uri(&bad)}, "options": {"tabSize": 4, "insertSpaces": true}}),
    );
    assert_eq!(reply["error"]["code"], -32803, "{reply}");
    assert!(
        reply["error"]["message"]
            .as_str()
            .unwrap()
            .contains("unknown term"),
        "{reply}"
    );
    assert!(server.shutdown().success());
}

fn ranges(reply: &Value) -> Vec<(u64, u64)> {
    let mut found: Vec<(u64, u64)> = reply["result"]
        .as_array()
        .unwrap_or_else(|| panic!("{reply}"))
        .iter()
        .map(|l| {
            let s = &l["range"]["start"];
            (
                s["line"].as_u64().unwrap(),
                s["character"].as_u64().unwrap(),
            )
        })
        .collect();
    found.sort();
    found
}

#[test]
fn definition_references_and_rename_follow_one_dimension() {
    let (path, text) = cartpole();
    let uri = uri(&path);
    let mut server = server();
    server.open(&uri, &text);
    // `fall is left` in the first rule: its definition is fall's `term left`.
    let (l, c) = find(&text, "fall is left", 0);
    let at = Client::at(&uri, l as u32, c as u32 + 9);
    let definition = server.request("textDocument/definition", at.clone());
    let (dl, dc) = find(&text, "term left = -1 phrase \"to the left\"", 1);
    assert_eq!(
        definition["result"]["range"]["start"],
        json!({"line": dl, "character": dc + 5}),
        "{definition}"
    );
    // References: the declaration and the 16 rules with `fall is left`, no other `left`.
    let mut params = at.clone();
    params["context"] = json!({"includeDeclaration": true});
    let refs = ranges(&server.request("textDocument/references", params));
    let mut expected: Vec<(u64, u64)> = text
        .match_indices("fall is left")
        .map(|(i, _)| {
            let line = text[..i].matches('\n').count() as u64;
            let start = text[..i].rfind('\n').map_or(0, |j| j + 1);
            (line, (i - start + 8) as u64)
        })
        .collect();
    expected.push((dl as u64, dc as u64 + 5));
    expected.sort();
    assert_eq!(refs.len(), 17);
    assert_eq!(refs, expected);
    // Rename: the same places; the result checks clean and has no other `left` renamed.
    let mut rename = at.clone();
    rename["newName"] = json!("falling left");
    let reply = server.request("textDocument/rename", rename);
    let edits = reply["result"]["changes"][&uri]
        .as_array()
        .unwrap_or_else(|| panic!("{reply}"))
        .clone();
    assert_eq!(edits.len(), 17);
    assert!(edits.iter().all(|e| e["newText"] == "\"falling left\""));
    let renamed = apply(&text, &edits);
    assert_eq!(renamed.matches("fall is \"falling left\"").count(), 16);
    assert_eq!(
        renamed.matches("speed is left").count(),
        text.matches("speed is left").count()
    );
    server.open(&format!("{uri}#renamed"), &renamed);
    assert_eq!(
        server.diagnostics(&format!("{uri}#renamed"))["diagnostics"],
        json!([])
    );
    // A dimension: its declaration and its 32 conditions.
    let (l, c) = find(&text, "state pole", 0);
    let mut rename = Client::at(&uri, l as u32, c as u32 + 7);
    rename["newName"] = json!("angle");
    let reply = server.request("textDocument/rename", rename);
    assert_eq!(
        reply["result"]["changes"][&uri].as_array().map(Vec::len),
        Some(33),
        "{reply}"
    );
    let prepared = server.request(
        "textDocument/prepareRename",
        Client::at(&uri, l as u32, c as u32 + 7),
    );
    assert_eq!(prepared["result"]["placeholder"], "pole", "{prepared}");
    // A clash is refused with a message; so is a rule.
    let (l, c) = find(&text, "term \"far left\"", 0);
    let mut clash = Client::at(&uri, l as u32, c as u32 + 6);
    clash["newName"] = json!("left");
    let refused = server.request("textDocument/rename", clash);
    let (left_line, _) = find(&text, "term left = -0.1047", 0);
    assert_eq!(refused["error"]["code"], -32803, "{refused}");
    assert_eq!(
        refused["error"]["message"],
        format!("`pole` already has a term `left` on line {}", left_line + 1)
    );
    let (l, _) = find(&text, "if shift", 0);
    let mut rule = Client::at(&uri, l as u32, 0);
    rule["newName"] = json!("x");
    assert!(
        server.request("textDocument/rename", rule)["error"]["message"]
            .as_str()
            .unwrap()
            .contains("only a dimension, a term or a quality word")
    );
    assert!(server.shutdown().success());
}

/// Apply a client's text edits (in UTF-16 positions) to a text.
fn apply(text: &str, edits: &[Value]) -> String {
    let offset = |p: &Value| -> usize {
        let line = p["line"].as_u64().unwrap() as usize;
        let start: usize = text.split_inclusive('\n').take(line).map(str::len).sum();
        let units = p["character"].as_u64().unwrap() as usize;
        let mut seen = 0;
        let rest = &text[start..];
        for (i, c) in rest.char_indices() {
            if seen >= units {
                return start + i;
            }
            seen += c.len_utf16();
        }
        text.len()
    };
    let mut spans: Vec<(usize, usize, &str)> = edits
        .iter()
        .map(|e| {
            (
                offset(&e["range"]["start"]),
                offset(&e["range"]["end"]),
                e["newText"].as_str().unwrap(),
            )
        })
        .collect();
    spans.sort_by_key(|s| std::cmp::Reverse(s.0));
    let mut out = text.to_string();
    for (a, b, new) in spans {
        out.replace_range(a..b, new);
    }
    out
}

#[test]
fn document_symbols_outline_the_file() {
    let (path, text) = cartpole();
    let uri = uri(&path);
    let mut server = server();
    server.open(&uri, &text);
    let reply = server.request(
        "textDocument/documentSymbol",
        json!({"textDocument": {"uri": uri}}),
    );
    let symbols = reply["result"]
        .as_array()
        .unwrap_or_else(|| panic!("{reply}"));
    let names: Vec<&str> = symbols
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names[..7],
        [
            "settings", "shift", "speed", "pole", "fall", "force", "quality"
        ]
    );
    assert_eq!(names.len(), 7 + 32);
    assert_eq!(names[7], "rule 1");
    assert_eq!(symbols[0]["children"].as_array().unwrap().len(), 14);
    let shift: Vec<&Value> = symbols[1]["children"].as_array().unwrap().iter().collect();
    assert_eq!(
        shift
            .iter()
            .map(|t| t["name"].as_str().unwrap())
            .collect::<Vec<_>>(),
        ["left", "right"]
    );
    assert_eq!(shift[0]["detail"], "= -1 phrase \"to the left\"");
    assert_eq!(symbols[1]["detail"], "state");
    assert_eq!(symbols[5]["detail"], "action");
    assert!(server.shutdown().success());
}

#[test]
fn malformed_messages_never_stop_the_server() {
    let friq = Path::new(env!("CARGO_BIN_EXE_friq"));
    let mut server = Client::start(friq);
    // Before `initialize` a request is refused, and initialize then works.
    let early = server.request("textDocument/hover", Client::at("file:///x.frb", 0, 0));
    assert_eq!(early["error"]["code"], -32002, "{early}");
    let init = server.request("initialize", json!({"capabilities": {}}));
    assert_eq!(init["result"]["capabilities"]["positionEncoding"], "utf-16");
    assert_eq!(
        init["result"]["capabilities"]["textDocumentSync"]["change"],
        2
    );
    server.notify("initialized", json!({}));
    // Garbage: a header line without a length, a body that is no JSON, JSON that is no
    // message, a request whose method is no string, a frame glued to garbage.
    server.send_raw(b"hello there\r\n\r\n");
    server.send_raw(b"Content-Length: 9\r\n\r\n{not json");
    server.send_raw(b"Content-Length: 7\r\n\r\n[1,2,3]");
    server.send(&json!({"jsonrpc": "2.0", "id": 41, "method": 5}));
    let invalid = server.response(&json!(41));
    assert_eq!(invalid["error"]["code"], -32600, "{invalid}");
    let body = json!({"jsonrpc": "2.0", "id": 42, "method": "no/such"}).to_string();
    server.send_raw(format!("junk Content-Length: {}\r\n\r\n{body}", body.len()).as_bytes());
    assert_eq!(server.response(&json!(42))["error"]["code"], -32601);
    // Parameters that do not fit, a document never opened, notifications that do not fit.
    let bad = server.request("textDocument/hover", json!("not an object"));
    assert_eq!(bad["error"]["code"], -32602, "{bad}");
    let unopened = server.request(
        "textDocument/hover",
        Client::at("file:///nowhere.frb", 0, 0),
    );
    assert_eq!(unopened["error"]["code"], -32602, "{unopened}");
    server.notify("textDocument/didOpen", json!({"textDocument": 3}));
    server.notify("textDocument/didChange", json!({}));
    server.notify("$/unknown", json!(null));
    // An edit past the end is clamped, and the server still answers as it should.
    let (path, text) = cartpole();
    let uri = uri(&path);
    server.open(&uri, &text);
    assert_eq!(server.diagnostics(&uri)["diagnostics"], json!([]));
    server.change(&uri, 2, (5000, 3), (9000, 0), "\n# the end\n");
    let (l, c) = find(&text, "alpha = 0.3", 0);
    let hover = server.request("textDocument/hover", Client::at(&uri, l as u32, c as u32));
    assert!(
        hover["result"]["contents"]["value"]
            .as_str()
            .unwrap()
            .contains("learning rate")
    );
    assert_eq!(server.diagnostics(&uri)["version"], 2);
    // After `shutdown` requests are refused; `exit` then ends with 0.
    let reply = server.request("shutdown", Value::Null);
    assert_eq!(reply["result"], Value::Null);
    let late = server.request("textDocument/hover", Client::at(&uri, 0, 0));
    assert_eq!(late["error"]["code"], -32600, "{late}");
    server.notify("exit", Value::Null);
    assert_eq!(server.wait().code(), Some(0));
}

#[test]
fn the_server_ends_with_its_input() {
    // Without `shutdown`: exit code 1, on `exit` and at the end of the input alike.
    let friq = Path::new(env!("CARGO_BIN_EXE_friq"));
    let mut server = Client::initialized(friq);
    server.notify("exit", Value::Null);
    assert_eq!(server.wait().code(), Some(1));
    assert_eq!(Client::initialized(friq).wait().code(), Some(1));
}
