//! Comments survive: for files with comments in every place a comment can stand, every
//! comment is in the canonical text and in the text of the file's YAML and JSON twins
//! imported back, and `fmt` is idempotent (issue 19, item 7).

use proptest::prelude::*;
use proptest::test_runner::RngSeed;

use super::print;
use crate::check::parse_str;
use crate::exchange::{Format, export, import};

/// A file with every item a comment can belong to, as (line, whether a comment may end it):
/// header lines, a multi-line description and a multi-line phrase that each hold a line
/// starting with `#` (string text, not comments), settings, dimensions with every item,
/// quality words, and a rule over three lines.
const LINES: &[(&str, bool)] = &[
    ("rulebase \"comments\"", true),
    ("description \"a description", false),
    ("# of two lines, this one in the string", false),
    ("that ends here\"", true),
    ("environment process \"python3 env.py\"", true),
    ("settings {", true),
    ("    alpha = 0.5", true),
    ("    dq_insert_above = 1", true),
    ("    dq_insert_below = -4", true),
    ("    stop_tolerance = 500", true),
    ("    success_above = -5000", true),
    ("}", true),
    ("state position \"the car is {term}\" {", true),
    ("    label \"position\"", true),
    ("    unit \"m\"", true),
    ("    universe -2 .. 2 step 0.1", true),
    ("    scaling 1", true),
    ("    resolution 0.2", true),
    ("    start -0.5 .. 0.5", true),
    ("    term left = -1 label \"left\" phrase \"on the", false),
    ("#left\"", true),
    ("    term right = 1", true),
    ("}", true),
    ("state velocity {", true),
    ("    universe -0.1 .. 0.1 step 0.005", true),
    ("    scaling 1", true),
    ("    term slow = 0", true),
    ("}", true),
    ("action push \"{term}\" {", true),
    ("    universe -1 .. 1 step 1", true),
    ("    scaling 1", true),
    ("    term back = -1", true),
    ("    term ahead = 1", true),
    ("}", true),
    ("quality {", true),
    ("    bad = -inf .. 0 typical -1", true),
    ("    good = 0 .. inf typical 1", true),
    ("}", true),
    ("if position is left", true),
    ("    and velocity is slow", true),
    ("    then ahead is good (q = 1)", true),
    ("if position is right then back (q = -1)", true),
];

/// Comment texts: plain, empty, with `#`, quotes, braces, a rule's syntax, non-ASCII,
/// leading spaces and a tab.
const TEXTS: &[&str] = &[
    "a note",
    "",
    "#hash",
    "\"quoted\"",
    "{term}",
    "if position is left then back (q = 2)",
    "ünïcödé δ → ∞",
    "  leading spaces",
    "tab\there",
    "} closing",
];

/// The file with an own-line comment before line `i` when `above[i]` says which, and one at
/// its end when `after[i]` does (where a comment may stand), and one more at the end.
fn file(
    above: &[Option<usize>],
    after: &[Option<usize>],
    last: Option<usize>,
    crlf: bool,
) -> String {
    let mut out = Vec::new();
    let mut may_precede = true;
    for (i, (line, may_end)) in LINES.iter().enumerate() {
        if let (true, Some(t)) = (may_precede, above[i]) {
            out.push(format!("# {}", TEXTS[t]));
        }
        match (may_end, after[i]) {
            (true, Some(t)) => out.push(format!("{line}  # {}", TEXTS[t])),
            _ => out.push(line.to_string()),
        }
        may_precede = *may_end;
    }
    if let Some(t) = last {
        out.push(format!("# {}", TEXTS[t]));
    }
    out.join(if crlf { "\r\n" } else { "\n" }) + "\n"
}

/// Every comment's text, in order, read as the language reads them.
fn comments(text: &str) -> Vec<String> {
    super::comments::scan(text)
        .into_iter()
        .map(|(_, c)| c)
        .collect()
}

fn sorted(mut v: Vec<String>) -> Vec<String> {
    v.sort();
    v
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 300,
        rng_seed: RngSeed::Fixed(19),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn every_comment_survives_and_fmt_is_idempotent(
        above in proptest::collection::vec(proptest::option::of(0..TEXTS.len()), LINES.len()),
        after in proptest::collection::vec(proptest::option::of(0..TEXTS.len()), LINES.len()),
        last in proptest::option::of(0..TEXTS.len()),
        crlf in any::<bool>(),
    ) {
        let text = file(&above, &after, last, crlf);
        let rb = parse_str("comments.frb", &text).map_err(|d| TestCaseError::fail(format!("{d:#}\n{text}")))?;
        let once = print(&rb);
        let want = sorted(comments(&text));
        prop_assert_eq!(&sorted(comments(&once)), &want, "fmt lost or made comments:\n{}\n---\n{}", text, once);
        let again = print(&parse_str("once.frb", &once).map_err(|d| TestCaseError::fail(format!("{d:#}")))?);
        prop_assert_eq!(&again, &once, "fmt is not idempotent");
        for format in [Format::Yaml, Format::Json] {
            let twin = import("twin", &export(&rb, format), format, None)
                .map_err(|d| TestCaseError::fail(format!("{d:#}")))?;
            prop_assert_eq!(&print(&twin), &once, "the {} twin differs", format);
        }
    }
}

#[test]
fn a_hash_line_in_a_string_stays_text() {
    let text = "rulebase \"x\"\ndescription \"one\n# two\nthree\"\n\nstate s {\n    universe 0 .. 1 step 1\n    scaling 1\n    term a = 0\n}\n\naction a {\n    universe 0 .. 1 step 1\n    scaling 1\n    term b = 1\n}\n";
    let rb = parse_str("x.frb", text).unwrap();
    assert_eq!(rb.description.as_deref(), Some("one\n# two\nthree"));
    assert!(rb.comments.is_empty() && rb.trailing_comments.is_empty());
    assert_eq!(print(&rb), text, "canonical, and unchanged by fmt");
}

#[test]
fn comments_with_newlines_stay_comments() {
    let mut rb = parse_str("x.frb", "rulebase x\nstate s {\n    universe 0 .. 1 step 1\n    scaling 1\n    term a = 0\n}\naction a {\n    universe 0 .. 1 step 1\n    scaling 1\n    term b = 1\n}\n").unwrap();
    rb.comments.push("one\nrulebase \"injected\"".into());
    let text = print(&rb);
    assert!(
        text.starts_with("# one\n# rulebase \"injected\"\nrulebase \"x\"\n"),
        "{text}"
    );
    assert_eq!(parse_str("y.frb", &text).unwrap().name, "x");
}
