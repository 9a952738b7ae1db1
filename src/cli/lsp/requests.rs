//! The requests, each on the document it names: positions in, LSP results out.

use std::collections::HashMap;

use lsp_server::ErrorCode;
use lsp_types::{
    CodeActionParams, CodeActionResponse, CompletionParams, CompletionResponse,
    DocumentSymbolResponse, GotoDefinitionParams, GotoDefinitionResponse, Hover, HoverParams,
    Location, PrepareRenameResponse, ReferenceParams, RenameParams, TextDocumentPositionParams,
    TextEdit, Uri, WorkspaceEdit,
};

use super::document::Document;
use super::library::{self, Spans, quote_name};
use super::navigation::{self, Symbol, symbol_at};
use super::server::Failure;

pub fn hover(doc: &mut Document, p: HoverParams) -> Result<Option<Hover>, Failure> {
    let offset = doc.offset(p.text_document_position_params.position);
    Ok(super::hover::hover(doc, offset))
}

pub fn completion(doc: &mut Document, p: CompletionParams) -> Result<CompletionResponse, Failure> {
    let offset = doc.offset(p.text_document_position.position);
    Ok(CompletionResponse::Array(super::completion::complete(
        doc, offset,
    )))
}

/// `friq fmt`'s output as one edit of the whole text (none if the text is canonical).
pub fn formatting(doc: &mut Document) -> Result<Vec<TextEdit>, Failure> {
    let canonical = library::format(doc.name(), doc.text()).map_err(|first| {
        Failure::new(
            ErrorCode::RequestFailed,
            format!("`friq fmt` formats a file without errors; this one has: {first}"),
        )
    })?;
    if canonical == doc.text() {
        return Ok(Vec::new());
    }
    Ok(vec![TextEdit {
        range: doc.whole(),
        new_text: canonical,
    }])
}

/// The current spans and the symbol at a position, if the text parses and one is there.
fn symbol(
    doc: &mut Document,
    p: &TextDocumentPositionParams,
) -> Option<(Symbol, std::ops::Range<usize>)> {
    let offset = doc.offset(p.position);
    let spans = doc.analysed().analysis()?.spans.as_ref()?;
    symbol_at(spans, offset)
}

fn spans(doc: &Document) -> Option<&Spans> {
    doc.analysis()?.spans.as_ref()
}

pub fn definition(
    doc: &mut Document,
    uri: &Uri,
    p: GotoDefinitionParams,
) -> Result<Option<GotoDefinitionResponse>, Failure> {
    let Some((symbol, _)) = symbol(doc, &p.text_document_position_params) else {
        return Ok(None);
    };
    let declared = spans(doc).and_then(|s| navigation::declaration(s, symbol));
    Ok(declared.map(|span| {
        GotoDefinitionResponse::Scalar(Location {
            uri: uri.clone(),
            range: doc.range(&span),
        })
    }))
}

pub fn references(
    doc: &mut Document,
    uri: &Uri,
    p: ReferenceParams,
) -> Result<Option<Vec<Location>>, Failure> {
    let Some((symbol, _)) = symbol(doc, &p.text_document_position) else {
        return Ok(None);
    };
    let Some(spans) = spans(doc) else {
        return Ok(None);
    };
    let declared = navigation::declaration(spans, symbol).filter(|_| p.context.include_declaration);
    let found = declared.into_iter().chain(navigation::uses(spans, symbol));
    let locations = found
        .map(|span| Location {
            uri: uri.clone(),
            range: doc.range(&span),
        })
        .collect();
    Ok(Some(locations))
}

pub fn prepare_rename(
    doc: &mut Document,
    p: TextDocumentPositionParams,
) -> Result<Option<PrepareRenameResponse>, Failure> {
    let Some((symbol, span)) = symbol(doc, &p) else {
        return Err(not_renamable());
    };
    let name = spans(doc)
        .and_then(|s| navigation::declaration(s, symbol))
        .and_then(|_| name_of(spans(doc)?, symbol))
        .ok_or_else(not_renamable)?;
    Ok(Some(PrepareRenameResponse::RangeWithPlaceholder {
        range: doc.range(&span),
        placeholder: name,
    }))
}

fn not_renamable() -> Failure {
    Failure::new(
        ErrorCode::RequestFailed,
        "only a dimension, a term or a quality word can be renamed",
    )
}

/// The declared name of a dimension, term or quality word.
fn name_of(spans: &Spans, symbol: Symbol) -> Option<String> {
    Some(match symbol {
        Symbol::Dimension(d) => spans.dimensions[d].name.name.clone(),
        Symbol::Term(d, t) => spans.dimensions[d].terms[t].name.name.clone(),
        Symbol::Quality(q) => spans.quality_words[q].name.name.clone(),
        Symbol::Setting(_) | Symbol::Rule(_) => return None,
    })
}

/// The declaration and every use renamed, the new name quoted where it must be; a clash
/// with another name is refused with a message that says where that name is declared.
pub fn rename(
    doc: &mut Document,
    uri: &Uri,
    p: RenameParams,
) -> Result<Option<WorkspaceEdit>, Failure> {
    let Some((symbol, _)) = symbol(doc, &p.text_document_position) else {
        return Err(not_renamable());
    };
    let spans = spans(doc).ok_or_else(not_renamable)?;
    let edits = navigation::rename(spans, symbol, &p.new_name).map_err(|refusal| {
        let line = refusal
            .clash
            .map(|c| format!(" on line {}", doc.position(c.start).line + 1))
            .unwrap_or_default();
        Failure::new(
            ErrorCode::RequestFailed,
            format!("{}{line}", refusal.message),
        )
    })?;
    let new_text = quote_name(&p.new_name);
    let edits = edits
        .iter()
        .map(|span| TextEdit {
            range: doc.range(span),
            new_text: new_text.clone(),
        })
        .collect();
    Ok(Some(WorkspaceEdit {
        changes: Some(HashMap::from([(uri.clone(), edits)])),
        ..WorkspaceEdit::default()
    }))
}

pub fn symbols(doc: &mut Document) -> Result<Option<DocumentSymbolResponse>, Failure> {
    let doc = doc.analysed();
    Ok(spans(doc).map(|s| DocumentSymbolResponse::Nested(super::outline::outline(doc, s))))
}

/// The quick fixes of the current diagnostics; none while an edit waits for its check (the
/// client asks again when the new diagnostics come), so that clients asking after every
/// keystroke do not check the file on every keystroke.
pub fn code_actions(
    doc: &mut Document,
    uri: &Uri,
    p: CodeActionParams,
) -> Result<Option<CodeActionResponse>, Failure> {
    Ok(Some(super::diagnostics::quick_fixes(doc, uri, p.range)))
}
