//! A process environment's command line as messages show it (the line is split into words
//! by [`crate::env::command::split`]).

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
