//! User text in generated code: a name is data, never code.
//!
//! The only user text a controller carries is the rule-base's and the dimensions' names, in
//! comments. They are held as [`CommentText`], which can only be built by escaping, so no
//! emitter can paste a raw name: the same text is safe inside a C `/* */` comment (also with
//! trigraphs on) and a Rust `//` or `//!` comment (also as rustdoc Markdown).

use std::fmt;

/// Text escaped so that it stays inside any comment of the generated C or Rust, on one line.
///
/// - `\` becomes `\\`; newline, carriage return and tab become `\n`, `\r`, `\t`; every other
///   character that is not printable ASCII or a Unicode letter or digit (controls, line and
///   paragraph separators, bidirectional overrides, byte-order marks, ...) becomes `\u{XXXX}`;
/// - `*/` and `/*` become `*\/` and `/\*` (a C comment neither ends nor nests);
/// - `??` becomes `?\?` (no trigraph, e.g. `??/`, a line splice);
/// - `<`, `>`, `&`, `[`, `]` and `` ` `` get a backslash (rustdoc reads `//!` as Markdown with
///   HTML).
///
/// ```
/// use friq::codegen::CommentText;
/// let t = CommentText::new("a */ int x; /* ??/\nb");
/// assert_eq!(t.to_string(), r"a *\/ int x; /\* ?\?/\nb");
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CommentText(String);

impl CommentText {
    /// The escaped form of `raw`.
    pub fn new(raw: &str) -> CommentText {
        let mut out = String::with_capacity(raw.len());
        let mut last = None;
        for c in raw.chars() {
            escape(&mut out, last, c);
            last = Some(c);
        }
        CommentText(out)
    }

    /// The escaped text.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl fmt::Display for CommentText {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// Appends `c`, escaped, after the raw character `last`.
fn escape(out: &mut String, last: Option<char>, c: char) {
    match (last, c) {
        (_, '\\') => out.push_str("\\\\"),
        (_, '\n') => out.push_str("\\n"),
        (_, '\r') => out.push_str("\\r"),
        (_, '\t') => out.push_str("\\t"),
        (Some('*'), '/') | (Some('/'), '*') | (Some('?'), '?') => {
            out.push('\\');
            out.push(c);
        }
        (_, '<' | '>' | '&' | '[' | ']' | '`') => {
            out.push('\\');
            out.push(c);
        }
        (_, ' '..='~') => out.push(c),
        _ if c.is_alphanumeric() => out.push(c),
        _ => {
            use fmt::Write as _;
            let _ = write!(out, "\\u{{{:x}}}", u32::from(c));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_comment_breaker_is_escaped() {
        let t = |s: &str| CommentText::new(s).to_string();
        assert_eq!(t("cart-pole"), "cart-pole");
        assert_eq!(t("Δv (m/s)"), "Δv (m/s)");
        assert_eq!(t("a */ b /* c"), r"a *\/ b /\* c");
        assert_eq!(t("/*/"), r"/\*\/");
        assert_eq!(t("// x"), "// x");
        assert_eq!(t("??/ ???"), r"?\?/ ?\?\?");
        assert_eq!(t("a\nb\r\tc\\"), r"a\nb\r\tc\\");
        assert_eq!(
            t("\u{2028}\u{2029}\u{202e}\u{feff}\u{1b}"),
            r"\u{2028}\u{2029}\u{202e}\u{feff}\u{1b}"
        );
        assert_eq!(t("<script>&[x](y)`"), r"\<script\>\&\[x\](y)\`");
        // What is left can close no comment and start no line.
        for hostile in ["*/", "a*/", "*\\/", "\n", "\u{2028}", "??/\n"] {
            let s = t(hostile);
            assert!(
                !s.contains("*/") && !s.contains('\n') && !s.contains("??"),
                "{s}"
            );
        }
    }
}
