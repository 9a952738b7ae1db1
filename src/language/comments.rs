//! Which comments belong to which item.
//!
//! Every comment belongs to exactly one *anchor*: the start of a header line, a block, a
//! setting, a dimension item, a term, a quality word or a rule, the closing `}` of a block, or
//! the end of the file. An item's anchor takes every comment not taken before it, up to its
//! last line (for a block, the line of its `{`): the comment lines above it, and the comments
//! at the end of its lines. So a comment on its own line belongs to the next item, one at the
//! end of a code line to the item on that line, and one after the last item of a block to
//! the block's end. The canonical form writes each comment on its own line above its item
//! (or above the block's `}`), so every comment survives `fmt --write` and every command
//! that writes a rule file.
//!
//! Text after `#` is kept as written, minus one leading space and trailing whitespace. A `#`
//! inside a string (which may span lines) is text, not a comment.

use std::collections::HashMap;

use pest::iterators::Pair;

use super::syntax::Rule as Grammar;

/// The comments of a source, by the anchor they belong to.
pub struct CommentIndex {
    /// Each anchor's comments, by the anchor's offset in the source.
    by_anchor: HashMap<usize, Vec<String>>,
    /// The anchors' offsets in source order, for the comments left after lowering.
    order: Vec<usize>,
    /// The comments after the last anchor.
    trailing: Vec<String>,
}

/// Where an anchor's comments end: they run up to the line of `last` (a byte offset).
struct Anchor {
    offset: usize,
    last: usize,
}

impl CommentIndex {
    /// The comments of `text`, assigned to the anchors of its parsed `file` pair.
    pub fn new(text: &str, file: &Pair<'_, Grammar>) -> CommentIndex {
        let starts = line_starts(text);
        let line_of = |offset: usize| starts.partition_point(|&s| s <= offset) - 1;
        let mut anchors = anchors(file);
        anchors.sort_by_key(|a| a.offset);
        let mut comments = scan(text).into_iter().peekable();
        let mut by_anchor = HashMap::new();
        let mut order = Vec::new();
        let mut last_line = 0;
        for a in &anchors {
            last_line = last_line.max(line_of(a.last));
            let mut taken = Vec::new();
            while let Some((_, c)) = comments.next_if(|(offset, _)| line_of(*offset) <= last_line) {
                taken.push(c);
            }
            by_anchor.insert(a.offset, taken);
            order.push(a.offset);
        }
        CommentIndex {
            by_anchor,
            order,
            trailing: comments.map(|(_, c)| c).collect(),
        }
    }

    /// The comments of the item (or block) starting at `offset`; empty for an offset that is
    /// no anchor or was asked for before.
    pub fn take(&mut self, offset: usize) -> Vec<String> {
        self.by_anchor.remove(&offset).unwrap_or_default()
    }

    /// The comments after the last item of the file, after those of every anchor that was
    /// never asked for (none in a file that lowers; so no comment is ever lost).
    pub fn trailing(&mut self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for offset in std::mem::take(&mut self.order) {
            out.extend(self.take(offset));
        }
        out.append(&mut self.trailing);
        out
    }
}

/// The byte offset of every line's start.
fn line_starts(text: &str) -> Vec<usize> {
    let mut starts = vec![0];
    starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
    starts
}

/// Every comment of `text` in order: the offset of its `#` and its text. Strings (`"..."`
/// with `\"` and `\\` escapes, across lines too) hold no comments.
pub(super) fn scan(text: &str) -> Vec<(usize, String)> {
    let bytes = text.as_bytes();
    let (mut i, mut in_string, mut out) = (0, false, Vec::new());
    while i < bytes.len() {
        match (in_string, bytes[i]) {
            (true, b'\\') => i += 1,
            (true, b'"') | (false, b'"') => in_string = !in_string,
            (false, b'#') => {
                let end = text[i..].find('\n').map_or(text.len(), |n| i + n);
                let rest = &text[i + 1..end];
                out.push((
                    i,
                    rest.strip_prefix(' ')
                        .unwrap_or(rest)
                        .trim_end()
                        .to_string(),
                ));
                i = end;
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    out
}

/// The anchors of a `file` pair: every item's start with its last content byte, every
/// block's start with its `{` and its `}`.
fn anchors(file: &Pair<'_, Grammar>) -> Vec<Anchor> {
    let mut out = Vec::new();
    for pair in file.clone().into_inner().flatten() {
        let span = pair.as_span();
        let offset = span.start();
        match pair.as_rule() {
            Grammar::name_decl
            | Grammar::description
            | Grammar::environment
            | Grammar::setting
            | Grammar::label
            | Grammar::unit
            | Grammar::universe
            | Grammar::scaling
            | Grammar::resolution
            | Grammar::start
            | Grammar::term
            | Grammar::quality_word
            | Grammar::rule => out.push(Anchor {
                offset,
                last: offset + super::lower::content_len(span.as_str()).saturating_sub(1),
            }),
            Grammar::settings | Grammar::state | Grammar::action | Grammar::quality => {
                let close = span.end() - 1;
                out.push(Anchor {
                    offset,
                    last: offset + open_brace(span.as_str()),
                });
                out.push(Anchor {
                    offset: close,
                    last: close,
                });
            }
            _ => {}
        }
    }
    out
}

/// The offset of a block's `{`: the first outside a string or comment.
fn open_brace(block: &str) -> usize {
    let bytes = block.as_bytes();
    let (mut i, mut in_string) = (0, false);
    while i < bytes.len() {
        match (in_string, bytes[i]) {
            (true, b'\\') => i += 1,
            (_, b'"') => in_string = !in_string,
            (false, b'#') => i += block[i..].find('\n').unwrap_or(block.len() - i),
            (false, b'{') => return i,
            _ => {}
        }
        i += 1;
    }
    0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comments_skip_strings_across_lines() {
        let text = "rulebase \"a # not\n# still not\" # yes\n# also\n";
        let found: Vec<String> = scan(text).into_iter().map(|(_, c)| c).collect();
        assert_eq!(found, ["yes", "also"]);
        assert_eq!(
            scan(r#"term a = 1 label "x # \" y"   # the note"#)[0].1,
            "the note"
        );
        assert_eq!(open_brace("state \"{x}\" \"{term}\" # {\n {"), 26);
    }
}
