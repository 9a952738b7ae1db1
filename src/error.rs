//! One error type for the whole crate.
//!
//! An [`Error`] has a [`ErrorKind`], a lowercase one-line message, and optionally a location in
//! a source, a hint and notes. `{}` prints one line (`file:line:col: message`); `{:#}` adds the
//! source line with a caret under the span, as a compiler does. [`Diagnostics`] carries every
//! error of one file, so that all of them are reported at once.

use std::fmt;

use crate::source::Location;

/// What went wrong. New kinds may be added: match with a `_` arm.
///
/// ```
/// let errors = friq::load("tests/fixtures/diagnostics/syntax_missing_then.frb".as_ref()).unwrap_err();
/// match errors.errors()[0].kind() {
///     friq::ErrorKind::Syntax => {}
///     other => panic!("{other:?}"),
/// }
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The text does not follow the grammar.
    Syntax,
    /// A name (dimension, term, setting, quality word, environment) is not known.
    UnknownName,
    /// Something is given twice.
    Duplicate,
    /// A value lies outside its dimension's universe.
    OutOfUniverse,
    /// Terms, points or quality ranges are not in ascending order or leave gaps.
    OutOfOrder,
    /// A universe step does not divide its range.
    StepDoesNotDivide,
    /// A required setting or declaration is missing.
    Missing,
    /// NaN or an infinite number where a finite one is required.
    NonFinite,
    /// A setting or parameter is out of its range.
    InvalidValue,
    /// A rule's q and quality word disagree.
    QualityMismatch,
    /// A file could not be read or written.
    Io,
    /// An imported table does not fit the rule-base.
    Import,
    /// A template could not be loaded or rendered.
    Template,
    /// A plot could not be drawn.
    Plot,
    /// An environment failed: a process that died, hung or answered nonsense.
    Environment,
}

/// A located, explained error: `{}` prints one line (`file:line:col: message`), `{:#}` the
/// source line with a caret, the notes and the hint.
///
/// ```
/// let errors = friq::load("tests/fixtures/diagnostics/unknown_term.frb".as_ref()).unwrap_err();
/// let e = &errors.errors()[0];
/// assert!(e.to_string().starts_with("tests/fixtures/diagnostics/unknown_term.frb:"));
/// assert!(format!("{e:#}").starts_with("error: "));
/// assert!(e.hint_text().is_some());
///
/// let mine = friq::Error::new(friq::ErrorKind::InvalidValue, "`episodes` must be at least 1")
///     .hint("give a positive number");
/// assert_eq!(format!("{mine:#}"), "error: `episodes` must be at least 1\n  = hint: give a positive number");
/// ```
#[derive(Debug, Clone)]
pub struct Error(Box<Inner>);

/// An error's payload, boxed: a `Result<T, Error>` is a pointer wider than `T`.
#[derive(Debug, Clone)]
struct Inner {
    kind: ErrorKind,
    message: String,
    location: Option<Location>,
    hint: Option<String>,
    notes: Vec<(Option<Location>, String)>,
    warning: bool,
    /// The operating system's error behind an [`ErrorKind::Io`] error.
    source: Option<std::sync::Arc<std::io::Error>>,
}

impl Error {
    /// An error without a location.
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> Error {
        Error(Box::new(Inner {
            kind,
            message: message.into(),
            location: None,
            hint: None,
            notes: Vec::new(),
            warning: false,
            source: None,
        }))
    }

    /// The same error with `context` before its message (`context: message`): an error of a
    /// stage seen from the caller, which knows what it was doing ("dimension `x`",
    /// "episode 3, step 12").
    pub fn within(mut self, context: impl std::fmt::Display) -> Error {
        self.0.message = format!("{context}: {}", self.0.message);
        self
    }

    /// Make this a warning: something worth a look that does not stop the input from being
    /// used. `{:#}` prints it as `warning:`.
    pub fn warning(mut self) -> Error {
        self.0.warning = true;
        self
    }

    /// Whether this is a warning rather than an error.
    pub fn is_warning(&self) -> bool {
        self.0.warning
    }

    /// Attach the place the error points at.
    pub fn at(mut self, location: Location) -> Error {
        self.0.location = Some(location);
        self
    }

    /// Attach a hint ("did you mean `right`?").
    pub fn hint(mut self, hint: impl Into<String>) -> Error {
        self.0.hint = Some(hint.into());
        self
    }

    /// Attach a note, optionally pointing at another place ("first given here").
    pub fn note(mut self, location: Option<Location>, note: impl Into<String>) -> Error {
        self.0.notes.push((location, note.into()));
        self
    }

    /// The kind.
    pub fn kind(&self) -> ErrorKind {
        self.0.kind
    }

    /// The one-line message, without location.
    pub fn message(&self) -> &str {
        &self.0.message
    }

    /// The location, if any.
    pub fn location(&self) -> Option<&Location> {
        self.0.location.as_ref()
    }

    /// The hint, if any.
    pub fn hint_text(&self) -> Option<&str> {
        self.0.hint.as_deref()
    }

    /// The notes, each with the place it points at, if any.
    pub fn notes(&self) -> &[(Option<Location>, String)] {
        &self.0.notes
    }

    /// An I/O error on a path.
    pub fn io(path: &std::path::Path, action: &str, err: std::io::Error) -> Error {
        let mut e = Error::new(
            ErrorKind::Io,
            format!("cannot {action} `{}`: {}", path.display(), os_reason(&err)),
        );
        if err.kind() == std::io::ErrorKind::NotFound {
            e = e.hint("check the path (relative paths start in the current directory)");
        }
        e.0.source = Some(std::sync::Arc::new(err));
        e
    }

    /// An [`ErrorKind::Io`] error with its own message, keeping the operating system's error.
    pub fn from_io(message: impl Into<String>, err: std::io::Error) -> Error {
        let mut e = Error::new(ErrorKind::Io, message);
        e.0.source = Some(std::sync::Arc::new(err));
        e
    }

    /// The kind of the operating system's error behind an io error
    /// ([`std::error::Error::source`] gives the error itself).
    pub fn io_kind(&self) -> Option<std::io::ErrorKind> {
        self.0.source.as_ref().map(|e| e.kind())
    }
}

/// The operating system's reason in friq's style: lowercase, without the "(os error N)" tail
/// ("No such file or directory (os error 2)" reads "no such file or directory").
fn os_reason(err: &std::io::Error) -> String {
    let text = err.to_string();
    let text = match text.rfind(" (os error ") {
        Some(i) if text.ends_with(')') => &text[..i],
        _ => &text,
    };
    let mut chars = text.chars();
    match chars.next() {
        Some(c) if !chars.as_str().starts_with(|n: char| n.is_uppercase()) => {
            c.to_lowercase().chain(chars).collect()
        }
        _ => text.to_owned(),
    }
}

fn excerpt(f: &mut fmt::Formatter<'_>, location: &Location) -> fmt::Result {
    let (line, col) = location.source.line_col(location.span.start);
    let text = location.source.line_text(line);
    let end = location.span.end.max(location.span.start + 1);
    let (end_line, end_col) = location.source.line_col(end);
    // A span that runs past its first line is underlined to the end of that line.
    let last_col = if end_line == line {
        end_col
    } else {
        text.trim_end().chars().count() + 1
    };
    let width = last_col.saturating_sub(col).max(1);
    let gutter = line.to_string().len();
    writeln!(f, "{:gutter$}--> {}", "", location.position())?;
    writeln!(f, "{:gutter$} |", "")?;
    writeln!(f, "{line} | {text}")?;
    let pad: String = text
        .chars()
        .take(col - 1)
        .map(|c| if c == '\t' { '\t' } else { ' ' })
        .collect();
    write!(f, "{:gutter$} | {pad}{}", "", "^".repeat(width))
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if !f.alternate() {
            if let Some(loc) = &self.0.location {
                write!(f, "{}: ", loc.position())?;
            }
            return f.write_str(&self.0.message);
        }
        let severity = if self.0.warning { "warning" } else { "error" };
        write!(f, "{severity}: {}", self.0.message)?;
        if let Some(loc) = &self.0.location {
            writeln!(f)?;
            excerpt(f, loc)?;
        }
        for (loc, note) in &self.0.notes {
            write!(f, "\n  = note: {note}")?;
            if let Some(loc) = loc {
                write!(f, " ({})", loc.position())?;
            }
        }
        if let Some(hint) = &self.0.hint {
            write!(f, "\n  = hint: {hint}")?;
        }
        Ok(())
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.0
            .source
            .as_deref()
            .map(|e| e as &(dyn std::error::Error + 'static))
    }
}

/// Diagnostics for a person to read: each with its excerpt, but at most `per_kind` of one
/// kind and severity, then one line for the rest of each ("warning: and 9,990 more duplicate
/// rules"), so a file with ten thousand of them gives a screenful. The blank line between two
/// is `{:#}` of [`Diagnostics`]'s. O(total length) for any number of diagnostics.
pub fn render_capped(list: &[Error], per_kind: usize) -> String {
    // Per kind and severity: how many, and the first (whose message names the rest).
    let mut groups: Vec<((bool, ErrorKind), usize, &Error)> = Vec::new();
    let mut parts = Vec::new();
    for e in list {
        let key = (e.0.warning, e.0.kind);
        let i = match groups.iter().position(|(k, _, _)| *k == key) {
            Some(i) => i,
            None => {
                groups.push((key, 0, e));
                groups.len() - 1
            }
        };
        groups[i].1 += 1;
        if groups[i].1 <= per_kind {
            parts.push(format!("{e:#}"));
        }
    }
    for ((warning, _), n, first) in groups.into_iter().filter(|(_, n, _)| *n > per_kind) {
        let severity = if warning { "warning" } else { "error" };
        let more = crate::number::thousands((n - per_kind) as f64);
        parts.push(format!("{severity}: and {more} more {}", plural_of(first)));
    }
    parts.join("\n\n")
}

/// What the rest of `first`'s kind are called: its message's lead ("duplicate rule: ...")
/// made plural, or "warnings (errors) of this kind".
fn plural_of(first: &Error) -> String {
    match first.0.message.split_once(": ") {
        Some((lead, _)) if lead.split(' ').count() <= 3 && !lead.contains('`') => {
            format!("{lead}s")
        }
        _ if first.0.warning => "warnings of this kind".to_owned(),
        _ => "errors of this kind".to_owned(),
    }
}

/// Every error found in one input, in source order.
///
/// ```
/// let errors = friq::load("tests/fixtures/diagnostics/many_errors.frb".as_ref()).unwrap_err();
/// assert!(errors.errors().len() > 1);
/// // `{:#}` prints each with its excerpt, separated by blank lines.
/// assert!(format!("{errors:#}").contains("\n\nerror: "));
/// ```
#[derive(Debug, Clone)]
pub struct Diagnostics(pub Vec<Error>);

impl Diagnostics {
    /// The errors.
    pub fn errors(&self) -> &[Error] {
        &self.0
    }
}

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str(if f.alternate() { "\n\n" } else { "\n" })?;
            }
            if f.alternate() {
                write!(f, "{e:#}")?
            } else {
                write!(f, "{e}")?
            }
        }
        Ok(())
    }
}

impl std::error::Error for Diagnostics {}

impl From<Error> for Diagnostics {
    fn from(e: Error) -> Diagnostics {
        Diagnostics(vec![e])
    }
}

/// "`a`, `b` or `c`".
pub fn list_words<S: AsRef<str>>(words: &[S]) -> String {
    list_joined(words, "or")
}

/// "`a`, `b` and `c`" (`last` is the word before the last item).
pub fn list_joined<S: AsRef<str>>(words: &[S], last: &str) -> String {
    let quoted: Vec<String> = words.iter().map(|w| format!("`{}`", w.as_ref())).collect();
    match quoted.split_last() {
        None => String::new(),
        Some((only, [])) => only.clone(),
        Some((end, rest)) => format!("{} {last} {end}", rest.join(", ")),
    }
}

/// The closest candidate by edit distance, if it is close enough to be a likely typo.
pub fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    // Among equally close candidates, the one sharing the longer prefix (`gud` → `good`, not
    // `bad`): a typo rarely hits the first letters.
    let prefix = |c: &str| {
        name.chars()
            .zip(c.chars())
            .take_while(|(a, b)| a.eq_ignore_ascii_case(b))
            .count()
    };
    candidates
        .into_iter()
        .map(|c| (strsim::levenshtein(name, c), c))
        .filter(|(d, c)| *d <= 2.max(c.len() / 3) && *d < c.len().max(name.len()))
        .min_by_key(|(d, c)| (*d, std::cmp::Reverse(prefix(c))))
        .map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    #[test]
    fn os_reasons_read_in_friq_style() {
        let e = super::Error::io(
            std::path::Path::new("no.frb"),
            "read",
            std::io::Error::from_raw_os_error(2),
        );
        assert_eq!(
            e.message(),
            "cannot read `no.frb`: no such file or directory"
        );
        assert!(e.hint_text().is_some_and(|h| h.contains("check the path")));
        let other = std::io::Error::other("HTTP went away");
        assert_eq!(super::os_reason(&other), "HTTP went away");
    }

    use super::*;

    #[test]
    fn many_diagnostics_of_a_kind_are_capped_with_a_count() {
        let dup = |i: usize| {
            Error::new(
                ErrorKind::Duplicate,
                format!("duplicate rule: the same as rule {i}"),
            )
            .warning()
        };
        let mut list: Vec<Error> = (1..=25).map(dup).collect();
        list.insert(3, Error::new(ErrorKind::Syntax, "expected `then`"));
        list.push(Error::new(ErrorKind::InvalidValue, "term `a` is odd").warning());
        list.push(Error::new(ErrorKind::InvalidValue, "term `b` is odd").warning());
        let shown = render_capped(&list, 2);
        assert_eq!(
            shown,
            "warning: duplicate rule: the same as rule 1\n\nwarning: duplicate rule: the same as rule 2\n\n\
             error: expected `then`\n\nwarning: term `a` is odd\n\nwarning: term `b` is odd\n\n\
             warning: and 23 more duplicate rules"
        );
        assert_eq!(
            render_capped(&list[..2], 2),
            format!("{:#}", Diagnostics(list[..2].to_vec()))
        );
        let odd: Vec<Error> = (0..3).map(|_| list[26].clone()).collect();
        assert!(render_capped(&odd, 1).ends_with("warning: and 2 more warnings of this kind"));
    }

    #[test]
    fn io_errors_keep_their_source() {
        use std::error::Error as _;
        let os = std::io::Error::new(std::io::ErrorKind::BrokenPipe, "gone");
        let e = Error::io(std::path::Path::new("out"), "write", os);
        assert_eq!(e.io_kind(), Some(std::io::ErrorKind::BrokenPipe));
        assert_eq!(e.source().unwrap().to_string(), "gone");
        assert!(Error::new(ErrorKind::Syntax, "x").source().is_none());
    }

    #[test]
    fn suggestions() {
        assert_eq!(did_you_mean("rigth", ["left", "right"]), Some("right"));
        assert_eq!(did_you_mean("xyz", ["left", "right"]), None);
        assert_eq!(did_you_mean("gud", ["bad", "good"]), Some("good"));
        assert_eq!(list_words(&["a", "b", "c"]), "`a`, `b` or `c`");
    }
}
