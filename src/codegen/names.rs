//! The names a generated controller declares: `--name` checked into a file stem and symbol
//! prefix that are valid, unreserved identifiers in C, C++ and Rust.
//!
//! The prefix `P` is only ever used as `P_...` (functions and tables), `P_...` upper-cased
//! (macros, the include guard) and, alone, as the Rust module name. So it must be a Rust
//! identifier that is not a keyword; and no `P_...` may be reserved by C (a leading `_`,
//! the future library directions of C99 7.26 and C11 7.31, for the headers the controller
//! includes and those a program is likely to include beside it) or C++ (`__` anywhere).

use std::ops::Range;
use std::sync::Arc;

use crate::error::{Error, ErrorKind};
use crate::source::{Location, Source};

/// The file stem and symbol prefix when `--name` is not given: files `friq_controller.*`,
/// symbols `friq_q`, `FRIQ_ACTIONS`.
pub const DEFAULT_STEM: &str = "friq_controller";
const DEFAULT_PREFIX: &str = "friq";

/// The longest name: the file names and every identifier stay short.
const MAX_LEN: usize = 64;

/// The names a generated controller uses.
///
/// ```
/// use friq::codegen::{DEFAULT_STEM, Names};
///
/// let names = Names::new(None)?;
/// assert_eq!(names.stem, DEFAULT_STEM);
/// assert_eq!(names.prefix, "friq");
/// assert_eq!(Names::new(Some("pole"))?.stem, "pole");
/// # Ok::<(), friq::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Names {
    /// File stem (the Rust module name).
    pub stem: String,
    /// Symbol prefix of the C functions (`friq` in `friq_q`), upper-cased for macros.
    pub prefix: String,
}

/// Rust keywords (strict and reserved, every edition) and the crates every program can name:
/// none of them can be a module's name.
const RUST_WORDS: &str = concat!(
    "abstract alloc as async await become box break const continue core crate do dyn ",
    "else enum extern false final fn for gen if impl in let loop macro match mod move ",
    "mut override priv proc_macro pub ref return self static std struct super trait true ",
    "try type typeof unsafe unsized use virtual where while yield"
);

/// Prefixes C reserves, as (the start of the prefix, whether a lowercase letter must follow
/// it, where C reserves it). A prefix `P` is refused when `P_` starts with one of them.
const C_RESERVED: &[(&str, bool, &str)] = &[
    ("is", true, "<ctype.h>"),
    ("to", true, "<ctype.h>"),
    ("str", true, "<stdlib.h> and <string.h>"),
    ("mem", true, "<string.h>"),
    ("wcs", true, "<string.h>"),
    ("atomic_", true, "<stdatomic.h>"),
    ("memory_order_", true, "<stdatomic.h>"),
    ("cnd_", true, "<threads.h>"),
    ("mtx_", true, "<threads.h>"),
    ("thrd_", true, "<threads.h>"),
    ("tss_", true, "<threads.h>"),
];

/// Macro prefixes C reserves, as (the prefix, what must follow it, where C reserves it): an
/// upper-case letter or a digit, or (`PRI`, `SCN`) an `X` (the macros `P_...` start with `P`
/// upper-cased, so no lower-case letter can follow).
const C_RESERVED_MACROS: &[(&str, &str, &str)] = &[
    ("E", CAPITAL, "<errno.h>"),
    ("FP_", CAPITAL, "<math.h>"),
    ("LC_", CAPITAL, "<locale.h>"),
    ("SIG", CAPITAL, "<signal.h>"),
    ("SIG_", CAPITAL, "<signal.h>"),
    ("PRI", "X", "<inttypes.h>"),
    ("SCN", "X", "<inttypes.h>"),
    ("FLT_", CAPITAL, "<float.h>"),
    ("DBL_", CAPITAL, "<float.h>"),
    ("LDBL_", CAPITAL, "<float.h>"),
    ("TIME_", CAPITAL, "<time.h>"),
    ("ATOMIC_", CAPITAL, "<stdatomic.h>"),
];

/// What follows a reserved macro prefix: a capital letter or a digit.
const CAPITAL: &str = "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";

impl Names {
    /// `--name PREFIX` gives both the file stem and the symbol prefix; without it the stem is
    /// `friq_controller` and the prefix `friq`.
    ///
    /// ```
    /// use friq::codegen::Names;
    /// assert_eq!(Names::new(Some("cartpole")).unwrap().prefix, "cartpole");
    /// assert!(Names::new(Some("_")).is_err()); // `__pow`: reserved, and glibc's
    /// assert!(Names::new(Some("type")).is_err()); // `mod type;`
    /// ```
    ///
    /// # Errors
    /// A name that is not a lowercase C and Rust identifier (letters, digits, `_`, starting
    /// with a letter, no `__`, not ending in `_`, at most 64 characters), a Rust keyword, or
    /// one whose symbols C reserves (`isx` gives `isx_q`, `engine` gives `ENGINE_ACTIONS`).
    pub fn new(name: Option<&str>) -> Result<Names, Error> {
        let Some(name) = name else {
            return Ok(Names {
                stem: DEFAULT_STEM.into(),
                prefix: DEFAULT_PREFIX.into(),
            });
        };
        if let Some(problem) = problem(name) {
            return Err(problem.error(name));
        }
        Ok(Names {
            stem: name.into(),
            prefix: name.into(),
        })
    }
}

/// What is wrong with a name, and where.
struct Problem {
    span: Range<usize>,
    message: String,
}

impl Problem {
    fn new(span: Range<usize>, message: impl Into<String>) -> Option<Problem> {
        Some(Problem {
            span,
            message: message.into(),
        })
    }

    fn error(self, name: &str) -> Error {
        let source: Arc<Source> = Source::new("--name", name);
        Error::new(
            ErrorKind::InvalidValue,
            format!("`{name}` is not a valid controller name: {}", self.message),
        )
        .at(Location {
            source,
            span: self.span,
        })
        .hint(format!(
            "the name is the file stem, the Rust module and the prefix of every C symbol; use lowercase letters, digits and single `_`, e.g. `{}`",
            suggestion(name)
        ))
    }
}

/// The first problem of `name`, if any.
fn problem(name: &str) -> Option<Problem> {
    if name.is_empty() {
        return Problem::new(0..0, "it is empty");
    }
    if let Some((i, c)) = name
        .char_indices()
        .find(|&(_, c)| !(c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_'))
    {
        return Problem::new(
            i..i + c.len_utf8(),
            format!("{} is not a lowercase letter, a digit or `_`", shown(c)),
        );
    }
    if !name.starts_with(|c: char| c.is_ascii_lowercase()) {
        return Problem::new(0..1, "it must start with a letter");
    }
    if name.len() > MAX_LEN {
        return Problem::new(
            MAX_LEN..name.len(),
            format!(
                "it has {} characters, at most {MAX_LEN} are allowed",
                name.len()
            ),
        );
    }
    if let Some(i) = name.find("__") {
        return Problem::new(i..i + 2, "C++ reserves every name with `__`");
    }
    if name.ends_with('_') {
        return Problem::new(
            name.len() - 1..name.len(),
            format!("it ends in `_`, so its symbols (`{name}_q`) would hold `__`"),
        );
    }
    if RUST_WORDS.split(' ').any(|w| w == name) {
        return Problem::new(
            0..name.len(),
            format!("`mod {name};` is not valid Rust (a keyword or a built-in crate)"),
        );
    }
    reserved(name)
}

/// The C reservation `name`'s symbols fall into, if any.
fn reserved(name: &str) -> Option<Problem> {
    let symbol = format!("{name}_q");
    for (start, lowercase_follows, header) in C_RESERVED {
        let Some(rest) = symbol.strip_prefix(start) else {
            continue;
        };
        if !lowercase_follows || rest.starts_with(|c: char| c.is_ascii_lowercase()) {
            return Problem::new(
                0..name.len().min(start.len()),
                format!(
                    "C reserves names that start with `{start}` and a lowercase letter ({header}), such as `{symbol}`"
                ),
            );
        }
    }
    let mac = format!("{}_ACTIONS", name.to_ascii_uppercase());
    for (start, follow, header) in C_RESERVED_MACROS {
        let Some(rest) = mac.strip_prefix(start) else {
            continue;
        };
        if rest.starts_with(|c: char| follow.contains(c)) {
            let what = if *follow == "X" {
                "an `X`"
            } else {
                "a capital letter or a digit"
            };
            return Problem::new(
                0..name.len().min(start.len()),
                format!(
                    "C reserves macros that start with `{start}` and {what} ({header}), such as `{mac}`"
                ),
            );
        }
    }
    None
}

/// A character for a message: itself in backticks, or its code point when it would not show.
fn shown(c: char) -> String {
    if c.is_ascii_graphic() || (c.is_alphanumeric() && !c.is_ascii()) {
        format!("`{c}`")
    } else {
        format!("U+{:04X}", u32::from(c))
    }
}

/// A valid name close to `name`: lowercase, other characters as `_`, prefixed with `ctl_`
/// when it still is not valid.
fn suggestion(name: &str) -> String {
    let mut s = String::new();
    for c in name.chars() {
        let c = match c.to_ascii_lowercase() {
            c @ ('a'..='z' | '0'..='9') => c,
            _ => '_',
        };
        if !(c == '_' && (s.is_empty() || s.ends_with('_'))) {
            s.push(c);
        }
    }
    let s: String = s.trim_end_matches('_').chars().take(MAX_LEN - 4).collect();
    let s = s.trim_end_matches('_');
    if !s.is_empty() && problem(s).is_none() {
        return s.to_string();
    }
    let prefixed = format!("ctl_{s}");
    if problem(&prefixed).is_none() {
        prefixed
    } else {
        DEFAULT_PREFIX.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(name: &str) -> String {
        let e = Names::new(Some(name)).unwrap_err();
        format!("{} | {}", e.message(), e.hint_text().unwrap_or_default())
    }

    #[test]
    fn valid_names_pass() {
        let valid =
            "cartpole mc seed_cartpole x1 e is to_go pri fpx int double main policy sqrt pow union";
        for name in valid.split(' ') {
            assert!(Names::new(Some(name)).is_ok(), "{name}: {}", message(name));
        }
        assert_eq!(Names::new(None).unwrap().stem, DEFAULT_STEM);
    }

    #[test]
    fn invalid_and_reserved_names_are_refused_with_a_valid_suggestion() {
        for (name, says) in [
            ("", "it is empty"),
            ("_", "must start with a letter"),
            ("_x", "must start with a letter"),
            ("9x", "must start with a letter"),
            ("Cart", "`C` is not a lowercase letter"),
            ("a-b", "`-` is not"),
            ("a b", "U+0020 is not"),
            ("a\u{2028}", "U+2028 is not"),
            ("ä", "`ä` is not"),
            ("a__b", "`__`"),
            ("cart_", "ends in `_`"),
            ("type", "`mod type;`"),
            ("std", "`mod std;`"),
            ("isx", "`isx_q`"),
            ("tox", "`tox_q`"),
            ("strange", "`strange_q`"),
            ("memo", "`memo_q`"),
            ("atomic", "`atomic_q`"),
            ("cnd", "`cnd_q`"),
            ("engine", "`ENGINE_ACTIONS`"),
            ("e1", "`E1_ACTIONS`"),
            ("fp", "`FP_ACTIONS`"),
            ("sig", "`SIG_ACTIONS`"),
            ("prix", "`PRIX_ACTIONS`"),
            ("dbl", "`DBL_ACTIONS`"),
        ] {
            let m = message(name);
            assert!(m.contains(says), "{name:?}: {m}");
            let fix = m.rsplit("e.g. `").next().unwrap().trim_end_matches('`');
            assert!(Names::new(Some(fix)).is_ok(), "{name:?} suggests {fix:?}");
        }
        assert!(message(&"a".repeat(65)).contains("65 characters"));
        assert!(Names::new(Some(&"a".repeat(64))).is_ok());
    }
}
