//! Start overrides from the command line: `--start "shift=-1.5..1.5,pole=0.1"` sets the
//! `start` of the named state dimensions, as a `start` line in the file would (README "The
//! file format").

use friq::model::Start;
use friq::unstable::number;
use friq::unstable::text::{did_you_mean, list_words};
use friq::{Error, ErrorKind, RuleBase};

/// Parses `NAME=V` or `NAME=LOW..HIGH`, comma-separated.
///
/// # Errors
/// A part without `=`, a value that is not a finite number, or an empty range.
pub(crate) fn parse_starts(text: &str) -> Result<Vec<(String, Start)>, Error> {
    let bad = |part: &str, why: &str| {
        Error::new(
            ErrorKind::InvalidValue,
            format!("`--start` part `{part}` {why}"),
        )
        .hint("write `--start NAME=VALUE` or `--start NAME=LOW..HIGH`, several separated by commas, e.g. `--start \"shift=-1.5..1.5,pole=0\"`")
    };
    let finite = |part: &str, v: &str| {
        number::parse(v.trim())
            .filter(|x| x.is_finite())
            .ok_or_else(|| {
                bad(
                    part,
                    &format!("has `{}`, which is not a finite number", v.trim()),
                )
            })
    };
    text.split(',')
        .filter(|p| !p.trim().is_empty())
        .map(|part| {
            let (name, value) = part
                .split_once('=')
                .ok_or_else(|| bad(part, "has no `=`"))?;
            let start = match value.split_once("..") {
                None => Start::Fixed(finite(part, value)?),
                Some((low, high)) => {
                    let (low, high) = (finite(part, low)?, finite(part, high)?);
                    if low > high {
                        return Err(bad(part, "is an empty range: give the smaller value first"));
                    }
                    Start::Uniform { low, high }
                }
            };
            Ok((name.trim().to_owned(), start))
        })
        .collect()
}

/// Sets the `start` of each named state dimension of `rb`.
///
/// # Errors
/// A name that is not a state dimension of `rb` (with "did you mean").
pub(crate) fn apply_starts(rb: &mut RuleBase, starts: &[(String, Start)]) -> Result<(), Error> {
    for (name, start) in starts {
        let Some(d) = rb.states.iter_mut().find(|d| &d.name == name) else {
            let names: Vec<&str> = rb.states.iter().map(|d| d.name.as_str()).collect();
            let mut e = Error::new(
                ErrorKind::UnknownName,
                format!(
                    "`--start` names `{name}`, which is not a state dimension of `{}`",
                    rb.name
                ),
            );
            e = match did_you_mean(name, names.iter().copied()) {
                Some(s) => e.hint(format!(
                    "did you mean `{s}`? state dimensions: {}",
                    list_words(&names)
                )),
                None => e.hint(format!("state dimensions: {}", list_words(&names))),
            };
            return Err(e);
        };
        d.start = Some(*start);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn starts_parse_fixed_values_and_ranges() {
        let s = parse_starts("shift=-1.5..1.5, pole = 0.1").unwrap();
        assert_eq!(
            s,
            [
                (
                    "shift".to_owned(),
                    Start::Uniform {
                        low: -1.5,
                        high: 1.5
                    }
                ),
                ("pole".to_owned(), Start::Fixed(0.1)),
            ]
        );
        assert!(
            parse_starts("shift")
                .unwrap_err()
                .to_string()
                .contains("has no `=`")
        );
        assert!(
            parse_starts("x=1..0")
                .unwrap_err()
                .to_string()
                .contains("empty range")
        );
        assert!(
            parse_starts("x=inf")
                .unwrap_err()
                .to_string()
                .contains("not a finite number")
        );
    }
}
