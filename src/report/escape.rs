//! Every value a template prints is escaped for its document: names are data, never markup.
//!
//! The templates render with auto-escaping by file name ([`mode`]): `*.md.j2` escape every
//! printed value for Markdown ([`markdown`]), `*.txt.j2` for a terminal ([`plain`]). A value
//! is printed raw only when a filter made it safe (`code`, `link`, or minijinja's `safe`), so a
//! new field in a template is escaped without anyone thinking of it.

use std::fmt::Write as _;

use minijinja::value::Value;
use minijinja::{AutoEscape, Output, State};

/// The auto-escape mode of a template, by its file name.
pub fn mode(name: &str) -> AutoEscape {
    if name.ends_with(".md.j2") {
        AutoEscape::Custom(MARKDOWN.into())
    } else if name.ends_with(".txt.j2") {
        AutoEscape::Custom(TEXT.into())
    } else {
        // Imported templates (`macros.j2`) print in the mode of the template that calls them.
        AutoEscape::None
    }
}

const MARKDOWN: &str = "markdown";
const TEXT: &str = "text";

/// The formatter of printed values: escaped by the mode in effect, safe values as they are.
pub fn format(
    out: &mut Output<'_>,
    state: &mut State<'_, '_>,
    value: &Value,
) -> Result<(), minijinja::Error> {
    let escape: fn(&str) -> String = match state.auto_escape() {
        AutoEscape::Custom(mode) if mode == MARKDOWN => markdown,
        AutoEscape::Custom(mode) if mode == TEXT => plain,
        _ => return minijinja::escape_formatter(out, state, value),
    };
    let text = match value.as_str() {
        Some(s) if value.is_safe() => return Ok(out.write_str(s)?),
        Some(s) => escape(s),
        None => escape(&value.to_string()),
    };
    Ok(out.write_str(&text)?)
}

/// Text for Markdown, as CommonMark and GitHub read it: shown as written, in running text and
/// in a table cell alike.
///
/// - `<`, `>`, `&` become `&lt;`, `&gt;`, `&amp;` (no HTML, no entity);
/// - `\`, `` ` ``, `[`, `]`, `|`, `~`, `$`, and `*` or `_` that could start or end emphasis
///   (not `_` inside a word, not a `*` or `_` standing alone) get a backslash, as does a `#`
///   that starts the text (no link, image, code span, table cell, strike-through, math or
///   heading);
/// - a line break (`\n`, `\r\n`, `\r`, U+2028, U+2029, U+0085) becomes `<br>`, other control
///   characters and bidirectional overrides `\u{XXXX}`.
///
/// ```
/// use friq::report::escape_markdown;
/// assert_eq!(escape_markdown("shepard_power"), "shepard_power");
/// assert_eq!(escape_markdown("<img onerror=x> a|b"), r"&lt;img onerror=x&gt; a\|b");
/// ```
pub fn markdown(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let (before, after) = (
            i.checked_sub(1).map(|j| chars[j]),
            chars.get(i + 1).copied(),
        );
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '\\' | '`' | '[' | ']' | '|' | '~' | '$' => escaped(&mut out, c),
            '#' if i == 0 => escaped(&mut out, c),
            '*' | '_' if may_delimit(c, before, after) => escaped(&mut out, c),
            '\r' if after == Some('\n') => {}
            '\n' | '\r' | '\u{2028}' | '\u{2029}' | '\u{85}' => out.push_str("<br>"),
            '\t' => out.push('\t'),
            _ if hidden(c) => visible(&mut out, c),
            _ => out.push(c),
        }
        i += 1;
    }
    out
}

/// Text for a terminal: control characters (but newline and tab) and bidirectional overrides
/// become `\u{XXXX}`, so that no name moves the cursor, colours the screen or reorders what
/// is shown.
///
/// ```
/// use friq::report::escape_plain;
/// assert_eq!(escape_plain("a\u{1b}[31mb\rc\nd"), "a\\u{1b}[31mb\\u{d}c\nd");
/// ```
pub fn plain(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if c != '\n' && c != '\t' && hidden(c) {
            visible(&mut out, c);
        } else {
            out.push(c);
        }
    }
    out
}

/// A Markdown code span showing `text` as written (the `code` filter): fenced by more
/// backticks than any run inside, padded when it starts or ends with one; control
/// characters and line breaks as `\n`, `\u{XXXX}`.
///
/// ```
/// use friq::report::code_span;
/// assert_eq!(code_span("position"), "`position`");
/// assert_eq!(code_span("a`b"), "``a`b``");
/// ```
pub fn code_span(text: &str) -> String {
    let mut inner = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '\n' => inner.push_str("\\n"),
            '\r' => inner.push_str("\\r"),
            '\t' => inner.push_str("\\t"),
            '\u{2028}' | '\u{2029}' | '\u{85}' => visible(&mut inner, c),
            _ if hidden(c) => visible(&mut inner, c),
            _ => inner.push(c),
        }
    }
    let longest = inner.split(|c| c != '`').map(str::len).max().unwrap_or(0);
    let fence = "`".repeat(longest + 1);
    if inner.is_empty() {
        return "` `".into();
    }
    let pad = if inner.starts_with('`') || inner.ends_with('`') {
        " "
    } else {
        ""
    };
    format!("{fence}{pad}{inner}{pad}{fence}")
}

/// A Markdown link destination (the `link` filter): every byte outside `A-Z a-z 0-9 - . _ ~ /`
/// percent-encoded, so the destination is one URL path whatever the file is called.
///
/// ```
/// use friq::report::link_destination;
/// assert_eq!(link_destination("pole_angle.svg"), "pole_angle.svg");
/// assert_eq!(link_destination("a b).svg"), "a%20b%29.svg");
/// ```
pub fn link_destination(path: &str) -> String {
    let mut out = String::with_capacity(path.len());
    for b in path.bytes() {
        if b.is_ascii_alphanumeric() || matches!(b, b'-' | b'.' | b'_' | b'~' | b'/') {
            out.push(char::from(b));
        } else {
            let _ = write!(out, "%{b:02X}");
        }
    }
    out
}

/// The `link` filter: [`link_destination`], safe.
pub fn link_filter(path: String) -> Value {
    Value::from_safe_string(link_destination(&path))
}

/// The `code` filter: [`code_span`], safe.
pub fn code_filter(text: String) -> Value {
    Value::from_safe_string(code_span(&text))
}

fn escaped(out: &mut String, c: char) {
    out.push('\\');
    out.push(c);
}

fn visible(out: &mut String, c: char) {
    let _ = write!(out, "\\u{{{:x}}}", u32::from(c));
}

/// Characters that do not show as themselves: controls, bidirectional embeddings, overrides
/// and isolates, and the byte-order mark.
fn hidden(c: char) -> bool {
    c.is_control()
        || matches!(c, '\u{200e}' | '\u{200f}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}' | '\u{feff}')
}

/// Whether a `*` or `_` between `before` and `after` (inside the text; `None` at its ends)
/// could open or close emphasis: not when both sides are blank (or an end), and for `_` not
/// inside a word.
fn may_delimit(c: char, before: Option<char>, after: Option<char>) -> bool {
    let blank = |x: Option<char>| x.is_none_or(char::is_whitespace);
    if blank(before) && blank(after) {
        return false;
    }
    let word = |x: Option<char>| x.is_some_and(char::is_alphanumeric);
    !(c == '_' && word(before) && word(after))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_keeps_plain_words_and_escapes_markup() {
        for plain in [
            "far left",
            "mountain-car",
            "R#",
            "*",
            "0.5",
            "a_b",
            "(m/s)",
            "96.3%",
        ] {
            assert_eq!(markdown(plain), plain);
        }
        assert_eq!(markdown("#1"), r"\#1");
        assert_eq!(markdown("<script>"), "&lt;script&gt;");
        assert_eq!(markdown("&amp;"), "&amp;amp;");
        assert_eq!(markdown("[x](javascript:y)"), r"\[x\](javascript:y)");
        assert_eq!(markdown("*em* _u_ a*b"), r"\*em\* \_u\_ a\*b");
        assert_eq!(markdown("a\nb\r\nc\rd\u{2028}e"), "a<br>b<br>c<br>d<br>e");
        assert_eq!(markdown("\u{1b}[2J\u{202e}"), r"\u{1b}\[2J\u{202e}");
        assert_eq!(markdown("a\\|b"), r"a\\\|b");
    }

    #[test]
    fn code_spans_hold_any_backticks() {
        assert_eq!(code_span(""), "` `");
        assert_eq!(code_span("`"), "`` ` ``");
        assert_eq!(code_span("a``b`"), "``` a``b` ```");
        assert_eq!(code_span("x\ny"), r"`x\ny`");
        assert_eq!(code_span("<b>"), "`<b>`");
    }

    #[test]
    fn plain_text_shows_controls() {
        assert_eq!(plain("tab\there\nnewline"), "tab\there\nnewline");
        assert_eq!(plain("\u{9b}31m\u{7f}"), r"\u{9b}31m\u{7f}");
    }
}
