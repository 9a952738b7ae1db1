//! Command lines of process environments (`environment process "COMMAND ARGS"`), split into
//! a program and its arguments as a POSIX shell would, without running a shell: no
//! variables, globs, pipes or redirections, so what runs is exactly what the file says.

/// Splits `line` into words: blanks separate words; `'...'` keeps everything literally;
/// `"..."` keeps everything but `\"`, `\\`, `\$` and `` \` ``, which lose their backslash;
/// outside quotes a backslash keeps the next character. `None` for an unclosed quote or a
/// trailing backslash. O(len).
pub fn split(line: &str) -> Option<Vec<String>> {
    let mut words = Vec::new();
    let mut word: Option<String> = None;
    let mut chars = line.chars();
    while let Some(c) = chars.next() {
        match c {
            ' ' | '\t' | '\n' | '\r' => {
                if let Some(w) = word.take() {
                    words.push(w);
                }
            }
            '\'' => {
                let w = word.get_or_insert_with(String::new);
                loop {
                    match chars.next()? {
                        '\'' => break,
                        c => w.push(c),
                    }
                }
            }
            '"' => {
                let w = word.get_or_insert_with(String::new);
                loop {
                    match chars.next()? {
                        '"' => break,
                        '\\' => match chars.next()? {
                            c @ ('"' | '\\' | '$' | '`') => w.push(c),
                            '\n' => {}
                            c => {
                                w.push('\\');
                                w.push(c);
                            }
                        },
                        c => w.push(c),
                    }
                }
            }
            '\\' => word.get_or_insert_with(String::new).push(chars.next()?),
            c => word.get_or_insert_with(String::new).push(c),
        }
    }
    words.extend(word);
    Some(words)
}

#[cfg(test)]
mod tests {
    use super::split;

    #[test]
    fn splits_as_a_shell_would() {
        let s = |l: &str| split(l).map(|w| w.join("|"));
        assert_eq!(
            s("python3 env.py --fast").as_deref(),
            Some("python3|env.py|--fast")
        );
        assert_eq!(s("  a   b  ").as_deref(), Some("a|b"));
        assert_eq!(
            s("run 'my env.py' \"x \\\"y\\\" $z\"").as_deref(),
            Some("run|my env.py|x \"y\" $z")
        );
        assert_eq!(s("a\\ b c").as_deref(), Some("a b|c"));
        assert_eq!(s("'' x").as_deref(), Some("|x"));
        assert_eq!(s("\"a\\nb\"").as_deref(), Some("a\\nb"));
        assert_eq!(s(""), Some(String::new()));
        assert_eq!(split("'open"), None);
        assert_eq!(split("\"open"), None);
        assert_eq!(split("end\\"), None);
    }
}
