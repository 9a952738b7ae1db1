//! `textDocument/documentSymbol`: the settings, the dimensions with their terms, the quality
//! words and the rules, as an outline.

use lsp_types::{DocumentSymbol, SymbolKind};

use super::document::Document;
use super::library::{Named, Span, Spans};

/// The outline of a document whose text parsed into `spans`.
pub fn outline(doc: &Document, spans: &Spans) -> Vec<DocumentSymbol> {
    let mut symbols = Vec::new();
    if let Some(block) = &spans.settings {
        let children = spans
            .setting_lines
            .iter()
            .map(|s| {
                let value = Some(doc.text()[s.value.clone()].to_string());
                symbol(doc, &s.name, &s.span, SymbolKind::PROPERTY, value, None)
            })
            .collect();
        symbols.push(group(
            doc,
            "settings",
            block,
            SymbolKind::NAMESPACE,
            children,
        ));
    }
    for d in &spans.dimensions {
        let terms = d
            .terms
            .iter()
            .map(|t| {
                let rest = doc.text()[t.name.span.end..t.span.end].trim();
                let detail = Some(rest.to_string()).filter(|r| !r.is_empty());
                symbol(doc, &t.name, &t.span, SymbolKind::ENUM_MEMBER, detail, None)
            })
            .collect();
        let kind = if d.action { "action" } else { "state" };
        symbols.push(symbol(
            doc,
            &d.name,
            &d.span,
            SymbolKind::ENUM,
            Some(kind.into()),
            Some(terms),
        ));
    }
    if let Some(block) = &spans.quality {
        let words = spans
            .quality_words
            .iter()
            .map(|w| symbol(doc, &w.name, &w.span, SymbolKind::CONSTANT, None, None))
            .collect();
        symbols.push(group(doc, "quality", block, SymbolKind::NAMESPACE, words));
    }
    for (i, r) in spans.rules.iter().enumerate() {
        let name = Named {
            name: format!("rule {}", i + 1),
            span: r.span.clone(),
        };
        let text = doc.text()[r.span.clone()]
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ");
        symbols.push(symbol(
            doc,
            &name,
            &r.span,
            SymbolKind::FUNCTION,
            Some(text),
            None,
        ));
    }
    symbols
}

/// A block that holds other symbols (`settings`, `quality`).
fn group(
    doc: &Document,
    name: &str,
    span: &Span,
    kind: SymbolKind,
    children: Vec<DocumentSymbol>,
) -> DocumentSymbol {
    let keyword = Named {
        name: name.into(),
        span: span.start..span.start + name.len(),
    };
    symbol(doc, &keyword, span, kind, None, Some(children))
}

fn symbol(
    doc: &Document,
    name: &Named,
    span: &Span,
    kind: SymbolKind,
    detail: Option<String>,
    children: Option<Vec<DocumentSymbol>>,
) -> DocumentSymbol {
    // Clients refuse a symbol without a name: an empty name reads as its literal.
    let shown = if name.name.is_empty() {
        "\"\"".to_string()
    } else {
        name.name.clone()
    };
    // `deprecated` is a field of the struct, set to nothing.
    #[allow(deprecated)]
    DocumentSymbol {
        name: shown,
        detail,
        kind,
        tags: None,
        deprecated: None,
        range: doc.range(span),
        selection_range: doc.range(&name.span),
        children,
    }
}
