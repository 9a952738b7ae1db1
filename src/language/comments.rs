//! Which comment lines belong to which item.
//!
//! A comment on its own line belongs to the next item that starts a line: the run of comment
//! and blank lines directly above an item's first line is its comment block. Comments after
//! the last item of a block belong to the block's end; after the last item of the file, to the
//! file. Text after `#` is kept as written, minus one leading space.

/// Classification of every line of a source.
pub struct CommentIndex {
    lines: Vec<Line>,
    starts: Vec<usize>,
}

enum Line {
    Comment(String),
    Blank,
    Code,
}

impl CommentIndex {
    /// Classify the lines of a text.
    pub fn new(text: &str) -> CommentIndex {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        let lines = text
            .split('\n')
            .map(|line| {
                let t = line.trim();
                match t.strip_prefix('#') {
                    Some(rest) => Line::Comment(
                        rest.strip_prefix(' ')
                            .unwrap_or(rest)
                            .trim_end()
                            .to_string(),
                    ),
                    None if t.is_empty() => Line::Blank,
                    None => Line::Code,
                }
            })
            .collect();
        CommentIndex { lines, starts }
    }

    fn line_of(&self, offset: usize) -> usize {
        self.starts.partition_point(|&s| s <= offset) - 1
    }

    /// The comment block above the item starting at `offset`, if the item starts its line.
    pub fn above(&self, text: &str, offset: usize) -> Vec<String> {
        let line = self.line_of(offset);
        if !text[self.starts[line]..offset].trim().is_empty() {
            return Vec::new();
        }
        self.run_above(line)
    }

    fn run_above(&self, line: usize) -> Vec<String> {
        let mut out = Vec::new();
        for l in self.lines[..line].iter().rev() {
            match l {
                Line::Comment(c) => out.push(c.clone()),
                Line::Blank => {}
                Line::Code => break,
            }
        }
        out.reverse();
        out
    }

    /// The comments after the last code line of the text.
    pub fn trailing(&self) -> Vec<String> {
        self.run_above(self.lines.len())
    }
}
