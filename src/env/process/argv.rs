//! Splitting `environment process "COMMAND ARGS"` into a program and its arguments, as a POSIX
//! shell splits words, without running a shell: no variables, globs, pipes or redirections.
//!
//! - blanks (space, tab, newline) separate words;
//! - `'...'` keeps everything inside literally;
//! - `"..."` keeps everything inside except that a backslash escapes `"`, `\`, `$` and `` ` ``;
//! - a backslash outside quotes keeps the next character literally;
//! - quotes and plain text next to each other form one word (`a'b c'd` is `ab cd`), and `''`
//!   is an empty word.

/// Why a command line cannot be split.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SplitError {
    /// The line has no words.
    #[error("the command line is empty")]
    Empty,
    /// A quote is not closed.
    #[error("the {quote} quote at column {column} is not closed")]
    Unclosed {
        /// `single` or `double`.
        quote: &'static str,
        /// The 1-based column (in characters) of the opening quote.
        column: usize,
    },
    /// The line ends in a backslash that escapes nothing.
    #[error("the command line ends in a backslash that escapes nothing")]
    TrailingBackslash,
}

/// Splits `line` into words as a shell would (see the module docs).
///
/// # Errors
/// [`SplitError`] for an empty line, an unclosed quote or a trailing backslash.
pub fn split(line: &str) -> Result<Vec<String>, SplitError> {
    let mut words = Vec::new();
    // The word being built; `None` between words, so that `''` still makes an empty word.
    let mut word: Option<String> = None;
    let mut chars = line.chars().enumerate();
    while let Some((i, c)) = chars.next() {
        match c {
            ' ' | '\t' | '\n' => words.extend(word.take()),
            '\\' => match chars.next() {
                // A backslash-newline is a line continuation: it joins, adding nothing.
                Some((_, '\n')) => {}
                Some((_, next)) => word.get_or_insert_default().push(next),
                None => return Err(SplitError::TrailingBackslash),
            },
            '\'' => {
                let w = word.get_or_insert_default();
                loop {
                    match chars.next() {
                        Some((_, '\'')) => break,
                        Some((_, ch)) => w.push(ch),
                        None => return Err(unclosed("single", i)),
                    }
                }
            }
            '"' => {
                let w = word.get_or_insert_default();
                loop {
                    match chars.next() {
                        Some((_, '"')) => break,
                        Some((_, '\\')) => match chars.next() {
                            Some((_, ch @ ('"' | '\\' | '$' | '`'))) => w.push(ch),
                            Some((_, '\n')) => {}
                            Some((_, ch)) => {
                                w.push('\\');
                                w.push(ch);
                            }
                            None => return Err(unclosed("double", i)),
                        },
                        Some((_, ch)) => w.push(ch),
                        None => return Err(unclosed("double", i)),
                    }
                }
            }
            _ => word.get_or_insert_default().push(c),
        }
    }
    words.extend(word);
    if words.is_empty() {
        return Err(SplitError::Empty);
    }
    Ok(words)
}

fn unclosed(quote: &'static str, index: usize) -> SplitError {
    SplitError::Unclosed {
        quote,
        column: index + 1,
    }
}

/// The command line of `argv` for messages: words with blanks or quotes are quoted, and a
/// long or multi-line word (a script given with `-c`) is shortened to its length.
pub fn display(argv: &[String]) -> String {
    argv.iter()
        .map(|w| {
            if w.contains('\n') || w.chars().count() > 60 {
                format!("<{}-character argument>", w.chars().count())
            } else if w.is_empty() || w.contains([' ', '\t', '\'', '"', '\\']) {
                format!("'{}'", w.replace('\'', r"'\''"))
            } else {
                w.clone()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(line: &str) -> Vec<String> {
        split(line).unwrap()
    }

    #[test]
    fn splits_on_blanks_and_keeps_quoted_text() {
        assert_eq!(words("python3 corridor.py"), ["python3", "corridor.py"]);
        assert_eq!(words("  a \t b\nc  "), ["a", "b", "c"]);
        assert_eq!(words("sh -c 'echo \"hi\"; exit 1'"), [
            "sh",
            "-c",
            "echo \"hi\"; exit 1"
        ]);
        assert_eq!(words(r#"x "a b" "c\"d" "e\f" "$\$""#), [
            "x", "a b", "c\"d", r"e\f", "$$"
        ]);
        assert_eq!(words(r"my\ env.py a\\b \'"), ["my env.py", r"a\b", "'"]);
        assert_eq!(words("a'b c'd \"\" ''"), ["ab cd", "", ""]);
        assert_eq!(words("a \\\nb"), ["a", "b"]);
        assert_eq!(words("é 'ü ö'"), ["é", "ü ö"]);
    }

    #[test]
    fn refuses_what_a_shell_would_refuse() {
        assert_eq!(split(""), Err(SplitError::Empty));
        assert_eq!(split(" \t "), Err(SplitError::Empty));
        assert_eq!(
            split("python3 'env.py"),
            Err(SplitError::Unclosed {
                quote: "single",
                column: 9
            })
        );
        assert_eq!(
            split("a \"b\\\""),
            Err(SplitError::Unclosed {
                quote: "double",
                column: 3
            })
        );
        assert_eq!(split("a b\\"), Err(SplitError::TrailingBackslash));
        assert_eq!(
            split("x 'é").unwrap_err().to_string(),
            "the single quote at column 3 is not closed"
        );
    }

    #[test]
    fn display_quotes_and_shortens() {
        let argv: Vec<String> = ["python3", "-c", "import sys\nprint(1)", "a b", "it's"]
            .map(String::from)
            .into();
        assert_eq!(
            display(&argv),
            r"python3 -c <19-character argument> 'a b' 'it'\''s'"
        );
    }
}
