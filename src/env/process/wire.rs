//! The line layer of the protocol, shared by both ends (a [`Process`](super::Process) reading
//! its child's replies and [`serve`](super::serve) reading requests): one JSON object per
//! line, lines capped at [`MAX_LINE`] bytes so that a runaway writer cannot exhaust memory.

use std::io::{self, BufRead};

/// The longest line accepted, in bytes (1 MiB): far above any observation a rule-base can use.
pub const MAX_LINE: usize = 1 << 20;

/// How many characters of an offending line an error shows.
const SHOWN: usize = 200;

/// What reading one line gave.
#[derive(Debug, Clone, PartialEq)]
pub enum Line {
    /// A complete line, without its `\n` (or `\r\n`).
    Text(String),
    /// The line is not UTF-8; its text with the bad bytes replaced.
    NotUtf8(String),
    /// The line grew past the cap before it ended; its first bytes (lossy UTF-8). The rest of
    /// the line is still unread: [`skip_line`] discards it.
    TooLong(String),
    /// The stream ended (a partial last line is returned as [`Line::Text`] first).
    Eof,
}

/// Reads one line of at most `cap` bytes from `reader`, reusing `buf`.
///
/// O(length of the line); never holds more than `cap` bytes plus one buffer of the reader.
///
/// # Errors
/// The reader's I/O error.
pub fn read_line(reader: &mut impl BufRead, buf: &mut Vec<u8>, cap: usize) -> io::Result<Line> {
    buf.clear();
    loop {
        let available = fill(reader)?;
        if available.is_empty() {
            return Ok(if buf.is_empty() {
                Line::Eof
            } else {
                finish(buf)
            });
        }
        let (taken, ended) = match available.iter().position(|&b| b == b'\n') {
            Some(i) => (i + 1, true),
            None => (available.len(), false),
        };
        let room = cap.saturating_sub(buf.len());
        if taken.min(available.len()) > room + usize::from(ended) {
            buf.extend_from_slice(&available[..room]);
            reader.consume(room);
            return Ok(Line::TooLong(String::from_utf8_lossy(buf).into_owned()));
        }
        buf.extend_from_slice(&available[..taken]);
        reader.consume(taken);
        if ended {
            buf.pop();
            return Ok(finish(buf));
        }
    }
}

/// The reader's buffered bytes, reading more when it is empty (empty at the end), retrying
/// an interrupted read.
fn fill(reader: &mut impl BufRead) -> io::Result<&[u8]> {
    loop {
        match reader.fill_buf() {
            Ok(_) => break,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    // Buffered now (or at the end): this call reads again only at the end.
    reader.fill_buf()
}

/// The line in `buf` (its `\n` removed) as text, dropping a `\r` before the end.
fn finish(buf: &mut Vec<u8>) -> Line {
    if buf.last() == Some(&b'\r') {
        buf.pop();
    }
    match std::str::from_utf8(buf) {
        Ok(s) => Line::Text(s.to_owned()),
        Err(_) => Line::NotUtf8(String::from_utf8_lossy(buf).into_owned()),
    }
}

/// Discards the rest of the current line (after [`Line::TooLong`]), holding nothing of it.
///
/// # Errors
/// The reader's I/O error.
pub fn skip_line(reader: &mut impl BufRead) -> io::Result<()> {
    loop {
        let available = fill(reader)?;
        if available.is_empty() {
            return Ok(());
        }
        match available.iter().position(|&b| b == b'\n') {
            Some(i) => {
                reader.consume(i + 1);
                return Ok(());
            }
            None => {
                let n = available.len();
                reader.consume(n);
            }
        }
    }
}

/// A line for an error message: at most 200 characters, with the length when cut.
pub fn shown(line: &str) -> String {
    let total = line.chars().count();
    if total <= SHOWN {
        line.to_owned()
    } else {
        let head: String = line.chars().take(SHOWN).collect();
        format!("{head}… ({total} characters)")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines(input: &[u8], cap: usize) -> Vec<Line> {
        let mut r = io::BufReader::with_capacity(4, input);
        let mut buf = Vec::new();
        let mut out = Vec::new();
        loop {
            let line = read_line(&mut r, &mut buf, cap).unwrap();
            if line == Line::Eof {
                return out;
            }
            if matches!(line, Line::TooLong(_)) {
                skip_line(&mut r).unwrap();
            }
            out.push(line);
        }
    }

    #[test]
    fn reads_lines_up_to_the_cap() {
        let text = |s: &str| Line::Text(s.to_owned());
        assert_eq!(
            lines(b"ab\r\ncdefg\n\nlast", 8),
            [text("ab"), text("cdefg"), text(""), text("last")]
        );
        // Exactly the cap fits (the newline is not counted); one more byte does not.
        assert_eq!(
            lines(b"12345678\n123456789\nok\n", 8),
            [
                text("12345678"),
                Line::TooLong("12345678".to_owned()),
                text("ok")
            ]
        );
        assert_eq!(
            lines(b"\xff\xfe\n", 8),
            [Line::NotUtf8("\u{fffd}\u{fffd}".to_owned())]
        );
        assert_eq!(lines(b"", 8), []);
    }

    #[test]
    fn a_line_without_end_is_cut_at_the_cap() {
        let mut r = io::repeat(b'x');
        let mut buf = Vec::new();
        let line = read_line(&mut io::BufReader::new(&mut r), &mut buf, 1000).unwrap();
        assert_eq!(line, Line::TooLong("x".repeat(1000)));
        assert!(buf.capacity() < 1 << 14);
    }

    #[test]
    fn shown_cuts_long_lines() {
        assert_eq!(shown("{}"), "{}");
        let long = "é".repeat(250);
        assert_eq!(
            shown(&long),
            format!("{}… (250 characters)", "é".repeat(200))
        );
    }
}
