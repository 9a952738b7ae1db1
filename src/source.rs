//! Source text and locations: what diagnostics point at.

use std::ops::Range;
use std::sync::{Arc, OnceLock};

/// A named text (a file's contents, or `--set` input).
///
/// ```
/// let source = friq::Source::new("notes.frb", "rulebase \"x\"\n# é\n");
/// assert_eq!(source.line_col(13), (2, 1));
/// assert_eq!(source.line_text(2), "# é");
/// ```
#[derive(Debug)]
pub struct Source {
    /// The name errors show (a path, or `<set>`).
    pub name: String,
    /// The whole text.
    pub text: String,
    /// The byte offset of every line's start, made on the first look-up: each diagnostic then
    /// finds its line in O(log lines), so rendering many is linear in their number.
    line_starts: OnceLock<Vec<usize>>,
}

impl Source {
    /// Wrap a text under a display name (usually the path).
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> Arc<Source> {
        Arc::new(Source {
            name: name.into(),
            text: text.into(),
            line_starts: OnceLock::new(),
        })
    }

    fn line_starts(&self) -> &[usize] {
        self.line_starts.get_or_init(|| {
            std::iter::once(0)
                .chain(self.text.match_indices('\n').map(|(i, _)| i + 1))
                .collect()
        })
    }

    /// 1-based line and column (in characters) of a byte offset.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let starts = self.line_starts();
        // The last line starting at or before `offset`.
        let line = starts.partition_point(|&s| s <= offset);
        let line_start = starts[line - 1];
        (line, self.text[line_start..offset].chars().count() + 1)
    }

    /// The text of the 1-based line (without its newline, as `str::lines` gives it).
    pub fn line_text(&self, line: usize) -> &str {
        let starts = self.line_starts();
        let Some(&start) = line.checked_sub(1).and_then(|i| starts.get(i)) else {
            return "";
        };
        match starts.get(line) {
            // A line ended by `\n` or `\r\n`.
            Some(&next) => {
                let text = &self.text[start..next - 1];
                text.strip_suffix('\r').unwrap_or(text)
            }
            None => &self.text[start..],
        }
    }
}

/// A span of a source: where an [`Error`](crate::Error) points.
///
/// ```
/// let errors = friq::parse_str("x.frb", "rulebase \"x\"\nstate s {\n}\n").unwrap_err();
/// let e = errors.errors().iter().find(|e| e.message().contains("no universe")).unwrap();
/// let at = e.location().expect("located");
/// assert_eq!(at.position(), "x.frb:2:7");
/// assert_eq!(&at.source.text[at.span.clone()], "s");
/// ```
#[derive(Debug, Clone)]
pub struct Location {
    /// The source.
    pub source: Arc<Source>,
    /// The byte range in the source's text.
    pub span: Range<usize>,
}

impl Location {
    /// `file:line:col`.
    pub fn position(&self) -> String {
        let (line, col) = self.source.line_col(self.span.start);
        format!("{}:{line}:{col}", self.source.name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_and_columns_are_found_as_a_scan_finds_them() {
        for text in [
            "",
            "a",
            "a\n",
            "ab\ncd\n\nef",
            "x\r\ny\r\n",
            "é\nüx\n",
            "\n\n",
            "a\r",
            "a\r\rb\n",
        ] {
            let s = Source::new("t", text);
            for offset in 0..=text.len() + 1 {
                let clamped = (0..=offset.min(text.len()))
                    .rev()
                    .find(|&o| text.is_char_boundary(o))
                    .unwrap();
                let before = &text[..clamped];
                let line = before.matches('\n').count() + 1;
                let start = before.rfind('\n').map_or(0, |i| i + 1);
                let col = before[start..].chars().count() + 1;
                assert_eq!(s.line_col(offset), (line, col), "{text:?} at {offset}");
            }
            for line in 1..=text.lines().count() + 2 {
                let expected = text.lines().nth(line - 1).unwrap_or("");
                assert_eq!(s.line_text(line), expected, "{text:?} line {line}");
            }
        }
    }
}
