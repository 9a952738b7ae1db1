//! The one CSV dialect of the command line (`run --trace`, `infer --csv`): comma-separated,
//! a field quoted with `"` when it holds a comma, a quote or a line break, a quote inside a
//! quoted field doubled (RFC 4180). Names are the only text fields, so a name with a comma
//! written by one command is read back by another.

/// A field as written: quoted when it holds a comma, a quote or a line break.
pub fn field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// The fields of one line, unquoted; an unquoted field is kept as written (spaces too).
///
/// # Errors
/// A quote that is not closed, or text after a closing quote, as a message naming the field
/// (1-based).
pub fn record(line: &str) -> Result<Vec<String>, String> {
    let mut fields = Vec::new();
    let mut rest = line;
    loop {
        let (value, after) = next_field(rest, fields.len() + 1)?;
        fields.push(value);
        match after {
            Some(after) => rest = after,
            None => return Ok(fields),
        }
    }
}

/// The first field of `text` and what follows its comma (`None` at the end of the line).
fn next_field(text: &str, number: usize) -> Result<(String, Option<&str>), String> {
    let trimmed = text.trim_start();
    if !trimmed.starts_with('"') {
        return Ok(match text.split_once(',') {
            Some((value, after)) => (value.to_string(), Some(after)),
            None => (text.to_string(), None),
        });
    }
    let (value, after) = quoted(&trimmed[1..], number)?;
    let after = after.trim_start();
    match after.strip_prefix(',') {
        Some(next) => Ok((value, Some(next))),
        None if after.trim().is_empty() => Ok((value, None)),
        None => Err(format!("field {number}: text after the closing quote")),
    }
}

/// A quoted field's value (after its opening quote) and the text after its closing quote.
fn quoted(text: &str, number: usize) -> Result<(String, &str), String> {
    let mut value = String::new();
    let mut chars = text.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        if c != '"' {
            value.push(c);
        } else if chars.peek().is_some_and(|&(_, n)| n == '"') {
            value.push('"');
            chars.next();
        } else {
            return Ok((value, &text[i + 1..]));
        }
    }
    Err(format!(
        "field {number}: the quote is not closed (write a quote inside a field as `\"\"`)"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_survive_a_round_trip() {
        let names = ["x", "left, right", "say \"hi\"", " spaced ", ""];
        let line = names.map(field).join(",");
        assert_eq!(line, "x,\"left, right\",\"say \"\"hi\"\"\", spaced ,");
        assert_eq!(record(&line).unwrap(), names);
    }

    #[test]
    fn unquoted_lines_split_at_every_comma() {
        assert_eq!(record("a, b ,c").unwrap(), ["a", " b ", "c"]);
        assert_eq!(record("").unwrap(), [""]);
    }

    #[test]
    fn bad_quotes_are_errors() {
        assert!(record("a,\"b").unwrap_err().contains("field 2"));
        assert!(
            record("\"a\"b,c")
                .unwrap_err()
                .contains("after the closing quote")
        );
    }
}
