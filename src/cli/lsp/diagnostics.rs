//! `friq check`'s findings as LSP diagnostics, and their "did you mean" as quick fixes.
//!
//! A diagnostic's range is the span `check`'s caret underlines ([`Document::caret`]), its
//! severity `check`'s (error or warning), its message `check`'s message; the notes and the
//! hint are its related information (`note: ...`, `hint: ...`), at the place a note points
//! at or else at the diagnostic itself.

use std::collections::HashMap;

use lsp_types::{
    CodeAction, CodeActionKind, CodeActionOrCommand, Diagnostic, DiagnosticRelatedInformation,
    DiagnosticSeverity, Location, Range, TextEdit, Uri, WorkspaceEdit,
};

use super::document::Document;
use super::library::{Finding, quote_name, quote_string};

/// The diagnostics of an analysed document.
pub fn diagnostics(doc: &Document, uri: &Uri) -> Vec<Diagnostic> {
    let Some(analysis) = doc.analysis() else {
        return Vec::new();
    };
    analysis
        .findings
        .iter()
        .map(|f| diagnostic(doc, uri, f))
        .collect()
}

fn diagnostic(doc: &Document, uri: &Uri, f: &Finding) -> Diagnostic {
    let range = doc.caret(&f.span);
    let at = |span: Option<&std::ops::Range<usize>>| Location {
        uri: uri.clone(),
        range: span.map_or(range, |s| doc.range(s)),
    };
    let mut related: Vec<DiagnosticRelatedInformation> = f
        .notes
        .iter()
        .map(|(span, note)| DiagnosticRelatedInformation {
            location: at(span.as_ref()),
            message: format!("note: {note}"),
        })
        .collect();
    if let Some(hint) = &f.hint {
        related.push(DiagnosticRelatedInformation {
            location: at(None),
            message: format!("hint: {hint}"),
        });
    }
    Diagnostic {
        range,
        severity: Some(if f.warning {
            DiagnosticSeverity::WARNING
        } else {
            DiagnosticSeverity::ERROR
        }),
        source: Some("friq".into()),
        message: f.message.clone(),
        related_information: (!related.is_empty()).then_some(related),
        ..Diagnostic::default()
    }
}

/// The quick fixes of the analysed document's findings whose caret meets `range`: each
/// replaces the offending token with what its "did you mean" suggests.
pub fn quick_fixes(doc: &Document, uri: &Uri, range: Range) -> Vec<CodeActionOrCommand> {
    let Some(analysis) = doc.analysis() else {
        return Vec::new();
    };
    analysis
        .findings
        .iter()
        .filter_map(|f| {
            let suggested = f.suggestion.as_deref()?;
            let caret = doc.caret(&f.span);
            if caret.end < range.start || range.end < caret.start {
                return None;
            }
            let new_text = replacement(&doc.text()[f.span.clone()], suggested);
            let edit = TextEdit {
                range: doc.range(&f.span),
                new_text: new_text.clone(),
            };
            Some(CodeActionOrCommand::CodeAction(CodeAction {
                title: format!("replace with `{new_text}`"),
                kind: Some(CodeActionKind::QUICKFIX),
                diagnostics: Some(vec![diagnostic(doc, uri, f)]),
                edit: Some(WorkspaceEdit {
                    changes: Some(HashMap::from([(uri.clone(), vec![edit])])),
                    ..WorkspaceEdit::default()
                }),
                is_preferred: Some(true),
                ..CodeAction::default()
            }))
        })
        .collect()
}

/// The suggested name written as the text wrote the offending token: quoted if it was, bare
/// where a bare word is (keywords too: `thn` becomes `then`), else quoted.
fn replacement(written: &str, suggested: &str) -> String {
    let bare = suggested
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if written.starts_with('"') {
        quote_string(suggested)
    } else if bare && !suggested.is_empty() {
        suggested.to_string()
    } else {
        quote_name(suggested)
    }
}

#[cfg(test)]
mod tests {
    use super::replacement;

    #[test]
    fn replacements_are_written_as_the_token_was() {
        assert_eq!(replacement("thn", "then"), "then");
        assert_eq!(replacement("\"far lft\"", "far left"), "\"far left\"");
        assert_eq!(replacement("far_lft", "far left"), "\"far left\"");
        assert_eq!(replacement("min_q", "min-q"), "min-q");
    }
}
