//! An open document: its text, the edits the client sends, and positions in UTF-16.
//!
//! LSP positions are a line and a column in UTF-16 code units (the protocol's default, the
//! only encoding this server announces); the library works in byte offsets. A line index
//! (the byte offset of each line's start) turns one into the other in O(log lines + line
//! length). A position past the end of its line means the line's end, a line past the last
//! means the end of the text, as the protocol says.

use lsp_types::{Position, Range, TextDocumentContentChangeEvent};

use super::library::{Analysis, RuleBase, Span, Spans, analyse};

/// An open `.frb` document.
pub struct Document {
    /// The name diagnostics and the library know the text by.
    name: String,
    text: String,
    version: i32,
    /// Byte offset of each line's start; the first is 0.
    lines: Vec<usize>,
    /// The analysis of the current text; `None` after an edit until it is analysed again.
    analysis: Option<Analysis>,
    /// The spans of an older text that followed the grammar, for completion while a line is
    /// half typed.
    parsed: Option<Spans>,
    /// The rule-base of an older text without errors, for hovers while the file has errors.
    checked: Option<RuleBase>,
}

impl Document {
    /// A document as `textDocument/didOpen` gives it.
    pub fn new(name: String, text: String, version: i32) -> Document {
        let lines = line_starts(&text);
        Document {
            name,
            text,
            version,
            lines,
            analysis: None,
            parsed: None,
            checked: None,
        }
    }

    /// The text.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The version of the last edit.
    pub fn version(&self) -> i32 {
        self.version
    }

    /// The name the library knows the text by.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Apply `textDocument/didChange` edits in order: a change without a range replaces the
    /// whole text; a range is clamped to the text.
    pub fn edit(&mut self, version: i32, changes: Vec<TextDocumentContentChangeEvent>) {
        for change in changes {
            match change.range {
                Some(range) => {
                    let span = self.span(range);
                    self.text.replace_range(span, &change.text);
                }
                None => self.text = change.text,
            }
            self.lines = line_starts(&self.text);
        }
        self.version = version;
        // The last spans and rule-base stay at hand while the new text is half typed.
        if let Some(old) = self.analysis.take() {
            if old.spans.is_some() {
                self.parsed = old.spans;
            }
            if old.rulebase.is_some() {
                self.checked = old.rulebase;
            }
        }
    }

    /// Whether the current text is analysed.
    pub fn is_analysed(&self) -> bool {
        self.analysis.is_some()
    }

    /// The document with its current text analysed (now, if it changed since the last).
    pub fn analysed(&mut self) -> &Document {
        if self.analysis.is_none() {
            self.analysis = Some(analyse(&self.name, &self.text));
        }
        self
    }

    /// The analysis of the current text, if [`Document::analysed`] made it.
    pub fn analysis(&self) -> Option<&Analysis> {
        self.analysis.as_ref()
    }

    /// The spans of the last text that followed the grammar (maybe an older one).
    pub fn last_parsed(&self) -> Option<&Spans> {
        let current = self.analysis.as_ref().and_then(|a| a.spans.as_ref());
        current.or(self.parsed.as_ref())
    }

    /// The last rule-base without errors (maybe of an older text).
    pub fn last_checked(&self) -> Option<&RuleBase> {
        let current = self.analysis.as_ref().and_then(|a| a.rulebase.as_ref());
        current.or(self.checked.as_ref())
    }

    /// The byte offset of a position, clamped to the text.
    pub fn offset(&self, position: Position) -> usize {
        let Some(&start) = self.lines.get(position.line as usize) else {
            return self.text.len();
        };
        let line = &self.text[start..self.line_end(position.line as usize)];
        let mut units = 0;
        for (i, c) in line.char_indices() {
            if units >= position.character as usize {
                return start + i;
            }
            units += c.len_utf16();
        }
        start + line.len()
    }

    /// The byte span of a range, clamped to the text (and ordered).
    pub fn span(&self, range: Range) -> Span {
        let (a, b) = (self.offset(range.start), self.offset(range.end));
        a.min(b)..a.max(b)
    }

    /// The position of a byte offset (clamped to the text, rounded down to a character).
    pub fn position(&self, offset: usize) -> Position {
        let offset = self.floor(offset);
        let line = self.lines.partition_point(|&s| s <= offset) - 1;
        let units: usize = self.text[self.lines[line]..offset]
            .chars()
            .map(char::len_utf16)
            .sum();
        Position::new(line as u32, units as u32)
    }

    /// The range of a byte span.
    pub fn range(&self, span: &Span) -> Range {
        Range::new(self.position(span.start), self.position(span.end))
    }

    /// The range `friq check`'s caret underlines for a span: from its start, as many
    /// characters as the span has on its first line (to the end of that line, trailing
    /// whitespace left out, when it runs on), and at least one.
    pub fn caret(&self, span: &Span) -> Range {
        let start = self.floor(span.start);
        let line = self.lines.partition_point(|&s| s <= start) - 1;
        let line_text = &self.text[self.lines[line]..self.line_end(line)];
        let column = self.text[self.lines[line]..start].chars().count();
        let end = self.floor(span.end.max(start + 1));
        let newline = self.lines.get(line + 1).map_or(self.text.len(), |n| n - 1);
        let last = if end <= newline {
            column + self.text[start..end].chars().count()
        } else {
            line_text.trim_end().chars().count()
        };
        let width = last.saturating_sub(column).max(1);
        // Columns in UTF-16 units; a caret past the line's end counts one unit a column.
        let units = |chars: usize| -> u32 {
            let within: usize = line_text.chars().take(chars).map(char::len_utf16).sum();
            (within + chars.saturating_sub(line_text.chars().count())) as u32
        };
        Range::new(
            Position::new(line as u32, units(column)),
            Position::new(line as u32, units(column + width)),
        )
    }

    /// The range of the whole text.
    pub fn whole(&self) -> Range {
        Range::new(Position::new(0, 0), self.position(self.text.len()))
    }

    /// The end of a line's text: before its `\n` (and a `\r` before that).
    fn line_end(&self, line: usize) -> usize {
        let end = self
            .lines
            .get(line + 1)
            .map_or(self.text.len(), |next| next - 1);
        let start = self.lines[line];
        if end > start && self.text.as_bytes()[end - 1] == b'\r' {
            end - 1
        } else {
            end
        }
    }

    /// The offset clamped to the text and rounded down to a character boundary.
    fn floor(&self, offset: usize) -> usize {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        offset
    }
}

/// The byte offset of each line's start.
fn line_starts(text: &str) -> Vec<usize> {
    std::iter::once(0)
        .chain(text.match_indices('\n').map(|(i, _)| i + 1))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc(text: &str) -> Document {
        Document::new("t.frb".into(), text.into(), 1)
    }

    #[test]
    fn positions_count_utf16_units() {
        // `θ` is one unit, `𝜃` (outside the BMP) two.
        let d = doc("# θ𝜃x\nab\r\nc");
        let x = d.text().find('x').unwrap();
        assert_eq!(d.position(x), Position::new(0, 5));
        assert_eq!(d.offset(Position::new(0, 5)), x);
        assert_eq!(d.offset(Position::new(1, 1)), d.text().find('b').unwrap());
        // Past a line's end: its end (before `\r\n`); past the last line: the text's end.
        assert_eq!(d.offset(Position::new(1, 99)), d.text().find('\r').unwrap());
        assert_eq!(d.offset(Position::new(9, 0)), d.text().len());
        assert_eq!(d.position(d.text().len()), Position::new(2, 1));
    }

    #[test]
    fn incremental_edits_apply_in_order() {
        let mut d = doc("if a is b\nthen c\n");
        let at = |l, c| Position::new(l, c);
        d.edit(
            2,
            vec![
                TextDocumentContentChangeEvent {
                    range: Some(Range::new(at(0, 8), at(0, 9))),
                    range_length: None,
                    text: "\"θ b\"".into(),
                },
                TextDocumentContentChangeEvent {
                    range: Some(Range::new(at(1, 5), at(1, 6))),
                    range_length: None,
                    text: "d (q = 1)".into(),
                },
            ],
        );
        assert_eq!(d.text(), "if a is \"θ b\"\nthen d (q = 1)\n");
        assert_eq!(d.version(), 2);
        d.edit(
            3,
            vec![TextDocumentContentChangeEvent {
                range: None,
                range_length: None,
                text: "x".into(),
            }],
        );
        assert_eq!(d.text(), "x");
    }

    #[test]
    fn carets_are_those_of_friq_check() {
        let d = doc("ab θcd  \nx");
        let r = |a: u32, b: u32| Range::new(Position::new(0, a), Position::new(0, b));
        let theta = d.text().find('θ').unwrap();
        assert_eq!(d.caret(&(theta..theta + 4)), r(3, 6));
        // Empty: one column; running on: to the end of the line without its trailing spaces.
        assert_eq!(d.caret(&(theta..theta)), r(3, 4));
        assert_eq!(d.caret(&(0..d.text().len())), r(0, 6));
        // In the trailing spaces and at the line's end: one column.
        assert_eq!(d.caret(&(8..8)), r(7, 8));
        assert_eq!(d.caret(&(9..9)), r(8, 9));
    }
}
