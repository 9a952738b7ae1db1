//! `textDocument/completion`: names where the grammar wants them.
//!
//! - after `DIM is ` in a rule's conditions: the terms of `DIM` and `any`;
//! - after `then `: the action's terms; after `then TERM is `: the quality words;
//! - after `if ` or `and `: the state dimensions;
//! - in `settings { ... }`: at a line's start the settings with their documentation, after
//!   `NAME = ` the words a setting takes.
//!
//! The place is read from the text itself (the line up to the cursor, and which block the
//! line is in), so it works while the line is half typed and the file does not parse; the
//! names come from the last text that parsed. A rule is completed on its own line.

use lsp_types::{
    CompletionItem, CompletionItemKind, CompletionTextEdit, Documentation, MarkupContent,
    MarkupKind, TextEdit,
};

use super::document::Document;
use super::library::{self, Spans, quote_name};
use super::navigation::{action_dimension, state_dimension};

/// What the grammar wants at the cursor.
#[derive(Debug, PartialEq)]
enum Wanted {
    /// A term of the state dimension written so (as the text writes its name).
    Term(String),
    ActionTerm,
    QualityWord,
    Dimension,
    SettingName,
    /// A word of the setting written so.
    SettingWord(String),
}

/// The completions at a byte offset.
pub fn complete(doc: &Document, offset: usize) -> Vec<CompletionItem> {
    let text = doc.text();
    let Some((wanted, typed)) = wanted(text, offset) else {
        return Vec::new();
    };
    let replace = doc.range(&(typed..offset));
    let quoted = text[typed..offset].starts_with('"');
    let item = |name: &str, kind, detail: Option<String>, docs: Option<String>| {
        let insert = quote_name(name);
        CompletionItem {
            label: name.to_string(),
            kind: Some(kind),
            detail,
            documentation: docs.map(|value| {
                Documentation::MarkupContent(MarkupContent {
                    kind: MarkupKind::Markdown,
                    value,
                })
            }),
            filter_text: Some(if quoted {
                library::quote_string(name)
            } else {
                insert.clone()
            }),
            text_edit: Some(CompletionTextEdit::Edit(TextEdit {
                range: replace,
                new_text: insert,
            })),
            ..CompletionItem::default()
        }
    };
    match wanted {
        Wanted::SettingName => library::settings()
            .into_iter()
            .map(|s| {
                let mut i = item(
                    s.name,
                    CompletionItemKind::PROPERTY,
                    Some(s.expected.clone()),
                    Some(s.description.to_string()),
                );
                i.text_edit = Some(CompletionTextEdit::Edit(TextEdit {
                    range: replace,
                    new_text: format!("{} = ", s.name),
                }));
                i
            })
            .collect(),
        Wanted::SettingWord(name) => library::setting(&name)
            .map(|s| s.words)
            .unwrap_or_default()
            .iter()
            .map(|w| item(w, CompletionItemKind::ENUM_MEMBER, None, None))
            .collect(),
        names => {
            let Some(spans) = doc.last_parsed() else {
                return Vec::new();
            };
            let mut items: Vec<CompletionItem> = Vec::new();
            for (name, kind, detail) in candidates(spans, doc, &names) {
                items.push(item(&name, kind, detail, None));
            }
            if matches!(names, Wanted::Term(_)) {
                items.push(item(
                    "any",
                    CompletionItemKind::KEYWORD,
                    Some("don't care".into()),
                    None,
                ));
                if let Some(any) = items.last_mut() {
                    any.text_edit = Some(CompletionTextEdit::Edit(TextEdit {
                        range: replace,
                        new_text: "any".into(),
                    }));
                    any.filter_text = Some("any".into());
                }
            }
            items
        }
    }
}

/// The names a place wants, each with its kind and a detail line.
fn candidates(
    spans: &Spans,
    doc: &Document,
    wanted: &Wanted,
) -> Vec<(String, CompletionItemKind, Option<String>)> {
    let dims = &spans.dimensions;
    let terms = |d: Option<usize>| -> Vec<(String, CompletionItemKind, Option<String>)> {
        let Some(d) = d else { return Vec::new() };
        let model = doc
            .last_checked()
            .and_then(|rb| rb.dimensions().find(|m| m.name == dims[d].name.name));
        dims[d]
            .terms
            .iter()
            .map(|t| {
                let detail = model
                    .and_then(|m| m.term_named(&t.name.name))
                    .map(|m| format!("= {}  {}", library::number(m.value), m.display_phrase()));
                (t.name.name.clone(), CompletionItemKind::ENUM_MEMBER, detail)
            })
            .collect()
    };
    match wanted {
        Wanted::Term(written) => {
            let d = dims
                .iter()
                .position(|d| !d.action && written_as(&d.name.name, written));
            terms(d)
        }
        Wanted::ActionTerm => terms(action_dimension(spans)),
        Wanted::QualityWord => spans
            .quality_words
            .iter()
            .map(|w| (w.name.name.clone(), CompletionItemKind::VALUE, None))
            .collect(),
        Wanted::Dimension => dims
            .iter()
            .filter(|d| !d.action && state_dimension(spans, &d.name.name).is_some())
            .map(|d| {
                let detail = Some(format!("{} terms", d.terms.len()));
                (d.name.name.clone(), CompletionItemKind::STRUCT, detail)
            })
            .collect(),
        Wanted::SettingName | Wanted::SettingWord(_) => Vec::new(),
    }
}

/// Whether a token is how a file may write `name`: bare or quoted.
fn written_as(name: &str, token: &str) -> bool {
    token == quote_name(name) || token == library::quote_string(name)
}

/// What the grammar wants at `offset`, and where the name being typed there starts.
fn wanted(text: &str, offset: usize) -> Option<(Wanted, usize)> {
    let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let (block, in_string) = block_at(&text[..line_start]);
    if in_string {
        return None;
    }
    let tokens: Vec<Token<'_>> = Lexer::new(&text[line_start..offset], line_start).collect();
    // The cursor in a comment wants nothing; a token touching it is the name being typed.
    if tokens.last().is_some_and(|t| t.kind == Kind::Comment) {
        return None;
    }
    let (before, typed) = match tokens.split_last() {
        Some((last, rest)) if last.end() == offset && last.kind != Kind::Punct => {
            (rest, last.start)
        }
        _ => (&tokens[..], offset),
    };
    let words: Vec<&str> = before.iter().map(|t| t.text).collect();
    let wanted = match block {
        Block::Top => in_rule(&words)?,
        Block::Settings => in_settings(&words)?,
        Block::Other => return None,
    };
    Some((wanted, typed))
}

/// A rule's place from the tokens of its line before the name being typed.
fn in_rule(words: &[&str]) -> Option<Wanted> {
    let start = words.iter().rposition(|w| *w == "if")?;
    match &words[start..] {
        [.., "if" | "and"] => Some(Wanted::Dimension),
        [.., "then"] => Some(Wanted::ActionTerm),
        [.., "then", _, "is"] => Some(Wanted::QualityWord),
        [.., "if" | "and", dim, "is"] => Some(Wanted::Term((*dim).to_string())),
        _ => None,
    }
}

/// A setting line's place from its tokens before the name being typed.
fn in_settings(words: &[&str]) -> Option<Wanted> {
    let words = match words.iter().rposition(|w| *w == "{") {
        Some(i) => &words[i + 1..],
        None => words,
    };
    match words {
        [] => Some(Wanted::SettingName),
        [name, "="] => Some(Wanted::SettingWord((*name).to_string())),
        _ => None,
    }
}

/// The block a place is in.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Block {
    /// Outside every block: the header and the rules.
    Top,
    /// `settings { ... }`.
    Settings,
    /// A dimension or `quality` block.
    Other,
}

/// The block the end of `text` is in, and whether it ends inside a string.
fn block_at(text: &str) -> (Block, bool) {
    let mut block = Block::Top;
    let mut opener = Block::Other;
    let mut in_string = false;
    for token in Lexer::new(text, 0) {
        in_string = token.kind == Kind::OpenString;
        match (token.kind, token.text) {
            (Kind::Punct, "{") => block = std::mem::replace(&mut opener, Block::Other),
            (Kind::Punct, "}") => block = Block::Top,
            (Kind::Word, "settings") if block == Block::Top => opener = Block::Settings,
            (Kind::Word, "state" | "action" | "quality") if block == Block::Top => {
                opener = Block::Other;
            }
            _ => {}
        }
    }
    (block, in_string)
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// Letters, digits and `_ - + .`: identifiers, keywords and numbers.
    Word,
    /// A closed string literal.
    String,
    /// A string literal the text ends in.
    OpenString,
    /// A comment to the end of the line (or of the text).
    Comment,
    /// Any other character.
    Punct,
}

/// A token of the text, at a byte offset.
#[derive(Debug)]
struct Token<'t> {
    kind: Kind,
    text: &'t str,
    start: usize,
}

impl Token<'_> {
    fn end(&self) -> usize {
        self.start + self.text.len()
    }
}

/// The tokens of a text, good enough to tell places apart; `base` is its offset.
struct Lexer<'t> {
    text: &'t str,
    at: usize,
    base: usize,
}

impl<'t> Lexer<'t> {
    fn new(text: &'t str, base: usize) -> Lexer<'t> {
        Lexer { text, at: 0, base }
    }
}

impl<'t> Iterator for Lexer<'t> {
    type Item = Token<'t>;

    fn next(&mut self) -> Option<Token<'t>> {
        let bytes = self.text.as_bytes();
        while self.at < bytes.len() && bytes[self.at].is_ascii_whitespace() {
            self.at += 1;
        }
        let start = self.at;
        let first = *bytes.get(start)?;
        let word = |b: u8| b.is_ascii_alphanumeric() || matches!(b, b'_' | b'-' | b'+' | b'.');
        let (kind, len) = match first {
            b'"' => string_len(&bytes[start..]),
            b'#' => (
                Kind::Comment,
                bytes[start..]
                    .iter()
                    .position(|&b| b == b'\n')
                    .unwrap_or(bytes.len() - start),
            ),
            b if word(b) => (
                Kind::Word,
                bytes[start..]
                    .iter()
                    .position(|&b| !word(b))
                    .unwrap_or(bytes.len() - start),
            ),
            _ => (
                Kind::Punct,
                self.text[start..].chars().next().map_or(1, char::len_utf8),
            ),
        };
        self.at = start + len;
        Some(Token {
            kind,
            text: &self.text[start..start + len],
            start: self.base + start,
        })
    }
}

/// The kind and length of the string literal at the start of `bytes`.
fn string_len(bytes: &[u8]) -> (Kind, usize) {
    let mut i = 1;
    while i < bytes.len() {
        match bytes[i] {
            b'\\' => i += 2,
            b'"' => return (Kind::String, i + 1),
            _ => i += 1,
        }
    }
    (Kind::OpenString, bytes.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at_end(text: &str) -> Option<(Wanted, usize)> {
        wanted(text, text.len())
    }

    const HEAD: &str = "rulebase t\nsettings {\n    alpha = 0.5 # a { brace\n}\nstate \"x y\" \"the {term}\" { term a = 1 }\n";

    #[test]
    fn places_in_rules() {
        let rule = |line: &str| at_end(&format!("{HEAD}{line}")).map(|(w, _)| w);
        assert_eq!(rule("if "), Some(Wanted::Dimension));
        assert_eq!(rule("if \"x y\" is "), Some(Wanted::Term("\"x y\"".into())));
        assert_eq!(rule("if a is b and "), Some(Wanted::Dimension));
        assert_eq!(
            rule("if a is b and c is any then "),
            Some(Wanted::ActionTerm)
        );
        assert_eq!(rule("if a is b then go is "), Some(Wanted::QualityWord));
        assert_eq!(rule("if a is b then go (q = "), None);
        assert_eq!(rule("if a is b # then "), None);
        let typed = format!("{HEAD}if a is \"lit");
        assert_eq!(
            at_end(&typed),
            Some((Wanted::Term("a".into()), typed.len() - 4))
        );
    }

    #[test]
    fn places_in_settings() {
        let settings = "rulebase t\nsettings {\n    alpha = 0.5\n    ";
        assert_eq!(
            at_end(settings),
            Some((Wanted::SettingName, settings.len()))
        );
        let typed = format!("{settings}comp");
        assert_eq!(
            at_end(&typed).map(|(w, at)| (w, typed.len() - at)),
            Some((Wanted::SettingName, 4))
        );
        assert_eq!(
            at_end(&format!("{settings}compat = ")).map(|(w, _)| w),
            Some(Wanted::SettingWord("compat".into()))
        );
        // In a dimension block, and in a string that spans lines: nothing.
        assert_eq!(at_end("rulebase t\nstate x {\n  "), None);
        assert_eq!(at_end("rulebase t\ndescription \"a\nif "), None);
    }
}
