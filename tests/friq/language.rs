//! The rule-base language: shipped files, canonical form, diagnostics.

use crate::common::{load, root, shipped_rulebases};
use friq::{parse_str, print};

#[test]
fn shipped_rulebases_check_clean_and_format_to_themselves() {
    for path in shipped_rulebases() {
        let text = std::fs::read_to_string(&path).unwrap();
        let rb = load(&path);
        assert_eq!(
            print(&rb),
            text,
            "{} is not in canonical form",
            path.display()
        );
        let m = rb.antecedent_dims() as u32;
        assert_eq!(
            rb.rules.len(),
            2usize.pow(m),
            "{}: the 2^(n+1) corner rules",
            path.display()
        );
        assert!(rb.rules.iter().all(|r| r.q == 0.0));
    }
}

#[test]
fn corner_rules_follow_the_reference_order() {
    // docs/friq-spec.md 3.3: rule 0 = (-1,-1,-0.2094,-1,-1), rule 1 the same with action +1.
    let rb = load(&root().join("rulebases/cartpole.frb"));
    assert_eq!(rb.rules[0].states, [-1.0, -1.0, -0.2094, -1.0]);
    assert_eq!(rb.rules[0].action, -1.0);
    assert_eq!(rb.rules[1].action, 1.0);
    assert_eq!(rb.rules[2].states[3], 1.0);
    assert_eq!(rb.rules[31].states, [1.0, 1.0, 0.2094, 1.0]);
}

#[test]
fn valid_fixtures_round_trip_through_the_canonical_form() {
    insta::glob!(
        concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures"),
        "valid/*.frb",
        |path| {
            let rb = load(path);
            let text = print(&rb);
            let again = parse_str("canonical", &text).unwrap_or_else(|d| panic!("{d:#}"));
            assert_eq!(print(&again), text);
            assert_eq!(again.rules.len(), rb.rules.len());
            for (a, b) in again.rules.iter().zip(&rb.rules) {
                assert!(a.same_position(b) && a.q.to_bits() == b.q.to_bits());
            }
        }
    );
}

#[test]
fn table_two_of_the_paper_parses() {
    let rb = load(&root().join("tests/fixtures/valid/table2.frb"));
    assert_eq!(rb.rules.len(), 5);
    let r = &rb.rules[4];
    assert_eq!((r.states[2], r.action, r.q), (0.2094, 0.6, -6446.9));
    assert_eq!(rb.quality_word(r.q), Some("very bad"));
    assert_eq!(rb.quality_word(rb.rules[0].q), Some("good"));
}

#[test]
fn numbers_any_and_quality_words_stand_in_rules() {
    let rb = load(&root().join("tests/fixtures/valid/variants.frb"));
    let [a, b, c, d] = &rb.rules[..] else {
        panic!("four rules")
    };
    assert!(a.states[1].is_nan() && a.states[2] == 0.05 && a.action == 0.35);
    assert!(b.states[0].is_nan() && b.states[1] == 0.5);
    assert_eq!(b.q, -1000.0, "a bare quality word takes its typical q");
    assert!(c.states.iter().all(|v| v.is_nan()));
    assert_eq!(d.q, -7.25e-3);
    let text = print(&rb);
    assert!(
        text.contains("if any then right10 is neutral (q = 0.5)"),
        "{text}"
    );
    assert!(
        text.contains("if shift is right and pole is 0.05 then 0.35 is good (q = 1200)"),
        "{text}"
    );
}

#[test]
fn comments_above_items_are_kept() {
    let text = "# top\nrulebase x\n\n# the only state\nstate s {\n    # grid\n    universe -1 .. 1 step 0.5\n    term a = -1\n    # b's comment\n    term b = 1\n}\n\naction a {\n    universe -1 .. 1 step 1\n    term l = -1\n    term r = 1\n}\n\n# rule one\nif s is a then l (q = 1)\n# the end\n";
    let rb = parse_str("c.frb", text).unwrap_or_else(|d| panic!("{d:#}"));
    assert_eq!(rb.comments, ["top"]);
    assert_eq!(rb.states[0].comments, ["the only state"]);
    assert_eq!(rb.states[0].item_comments.universe, ["grid"]);
    assert_eq!(rb.states[0].terms[1].comments, ["b's comment"]);
    assert_eq!(rb.rules[0].comments, ["rule one"]);
    assert_eq!(rb.trailing_comments, ["the end"]);
    let printed = print(&rb);
    let again = parse_str("c.frb", &printed).unwrap();
    assert_eq!(print(&again), printed);
}

#[test]
fn diagnostics_of_malformed_files() {
    insta::glob!(
        concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures"),
        "diagnostics/*.frb",
        |path| {
            let text = std::fs::read_to_string(path).unwrap();
            let name = path.file_name().unwrap().to_string_lossy();
            let err = parse_str(&name, &text).expect_err("a malformed fixture must not parse");
            insta::assert_snapshot!(format!("{err:#}"));
        }
    );
}

#[test]
fn every_error_of_a_file_is_reported() {
    let text =
        std::fs::read_to_string(root().join("tests/fixtures/diagnostics/many_errors.frb")).unwrap();
    let err = parse_str("many_errors.frb", &text).unwrap_err();
    // `alpha = 0`, the term outside its universe (which also breaks the order) and `fsat`.
    assert_eq!(err.errors().len(), 4, "{err:#}");
}

#[test]
fn set_assignments_are_checked() {
    use friq::workflow::parse_assignment;
    let (name, value) = parse_assignment("alpha=0.5").unwrap();
    assert_eq!(
        (name.as_str(), value.to_string()),
        ("alpha", "0.5".to_string())
    );
    assert_eq!(
        parse_assignment("alpha=1.5").unwrap_err().message(),
        "`alpha` must be in (0, 1], got 1.5"
    );
    assert_eq!(
        parse_assignment("alpah=1").unwrap_err().hint_text(),
        Some("did you mean `alpha`?")
    );
    assert!(parse_assignment("reduction_tolerance=inf").is_ok());
    assert!(parse_assignment("compat=clean").is_ok());
    assert!(parse_assignment("alpha").is_err());
}

mod never_panics {
    use proptest::prelude::*;

    fn seed_text() -> String {
        std::fs::read_to_string(crate::common::root().join("tests/fixtures/valid/variants.frb"))
            .unwrap()
    }

    #[derive(Debug, Clone)]
    enum Edit {
        Delete(usize, usize),
        Insert(usize, String),
        Swap(usize, usize),
    }

    fn edit() -> impl Strategy<Value = Edit> {
        prop_oneof![
            (any::<usize>(), 1usize..40).prop_map(|(a, n)| Edit::Delete(a, n)),
            (any::<usize>(), "[a-z0-9 .,=(){}\"#\\n\\-é∞]{1,8}")
                .prop_map(|(a, s)| Edit::Insert(a, s)),
            (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Edit::Swap(a, b)),
        ]
    }

    fn apply(text: &str, edits: &[Edit]) -> String {
        let mut chars: Vec<char> = text.chars().collect();
        for e in edits {
            let n = chars.len().max(1);
            match e {
                Edit::Delete(a, len) => {
                    let start = a % n;
                    let end = (start + len).min(chars.len());
                    chars.drain(start.min(end)..end);
                }
                Edit::Insert(a, s) => {
                    let at = a % (chars.len() + 1);
                    chars.splice(at..at, s.chars());
                }
                Edit::Swap(a, b) => {
                    let len = chars.len();
                    if len > 0 {
                        chars.swap(a % len, b % len);
                    }
                }
            }
        }
        chars.into_iter().collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

        /// Bad input never panics: it parses, or every error renders with its excerpt.
        #[test]
        fn mutated_files_parse_or_report(edits in proptest::collection::vec(edit(), 1..6)) {
            let text = apply(&seed_text(), &edits);
            match friq::parse_str("mutated.frb", &text) {
                Ok(rb) => {
                    let printed = friq::print(&rb);
                    let again = friq::parse_str("printed.frb", &printed);
                    prop_assert!(again.is_ok(), "canonical text of a parsed file must parse");
                }
                Err(d) => {
                    prop_assert!(!d.errors().is_empty());
                    let rendered = format!("{d:#}");
                    prop_assert!(rendered.contains("mutated.frb:"));
                }
            }
        }
    }
}

#[test]
fn duplicate_rules_are_warnings() {
    insta::glob!(
        concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures"),
        "warnings/*.frb",
        |path| {
            let text = std::fs::read_to_string(path).unwrap();
            let name = path.file_name().unwrap().to_string_lossy();
            let source = friq::Source::new(name.to_string(), text);
            let (rb, warnings) =
                friq::parse_with_warnings(&source).unwrap_or_else(|d| panic!("{d:#}"));
            assert!(!warnings.is_empty() && warnings.iter().all(|w| w.is_warning()));
            assert_eq!(rb.rules.len(), 3, "both duplicates are kept, in order");
            let rendered: Vec<String> = warnings.iter().map(|w| format!("{w:#}")).collect();
            insta::assert_snapshot!(rendered.join("\n\n"));
        }
    );
    let o = crate::cli::friq(&["check", "tests/fixtures/warnings/duplicate_rule.frb"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stdout).contains("ok (2 warnings)"));
    assert!(String::from_utf8_lossy(&o.stderr).contains("warning: duplicate rule"));
}

#[test]
fn the_readme_example_rule_file_checks() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let section = &readme[readme
        .find("## The rule file")
        .expect("a rule file section")..];
    let start = section.find("```text\n").unwrap() + 8;
    let example = &section[start..start + section[start..].find("```").unwrap()];
    let rb = parse_str("README.md", example).unwrap_or_else(|d| panic!("{d:#}"));
    assert_eq!(rb.rules.len(), 2);
}

#[test]
fn end_of_line_comments_survive_formatting() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let section = &readme[readme.find("## The rule file").unwrap()..];
    let start = section.find("```text\n").unwrap() + 8;
    let example = &section[start..start + section[start..].find("```").unwrap()];
    let printed = friq::print(&parse_str("README.md", example).unwrap());
    let comments = |text: &str| -> Vec<String> {
        text.lines()
            .filter_map(|l| l.split_once('#').map(|(_, c)| c.trim().to_string()))
            .collect()
    };
    assert_eq!(
        comments(example).len(),
        9,
        "the README example's comment lines"
    );
    assert_eq!(comments(&printed), comments(example), "{printed}");
    // The canonical form is a fixed point.
    assert_eq!(friq::print(&parse_str("p.frb", &printed).unwrap()), printed);
}

#[test]
fn units_round_trip_and_head_the_table_columns() {
    let text = std::fs::read_to_string(root().join("tests/fixtures/valid/tiny.frb")).unwrap();
    let with_unit = text.replace(
        "state velocity {\n",
        "state velocity {\n    # metres per second\n    unit \"m/s\"\n",
    );
    let rb = parse_str("u.frb", &with_unit).unwrap_or_else(|d| panic!("{d:#}"));
    let dim = rb.dimensions().find(|d| d.unit.is_some()).expect("a unit");
    assert_eq!(dim.unit.as_deref(), Some("m/s"));
    let printed = print(&rb);
    assert!(
        printed.contains("    # metres per second\n    unit \"m/s\"\n"),
        "{printed}"
    );
    assert_eq!(print(&parse_str("again.frb", &printed).unwrap()), printed);
    let table = friq::report::table(
        &rb,
        friq::report::TableStyle::Names,
        friq::report::TextFormat::Text,
        &friq::report::Templates::embedded(),
    )
    .unwrap();
    let header = table.lines().next().unwrap();
    assert!(header.contains(&format!("{} (m/s)", dim.name)), "{header}");

    // A unit twice is located at the second.
    let twice = with_unit.replace("    unit \"m/s\"\n", "    unit \"m/s\"\n    unit \"s\"\n");
    let err = format!("{:#}", parse_str("twice.frb", &twice).unwrap_err());
    assert!(err.contains("`unit` is given twice"), "{err}");
    assert!(err.contains("twice.frb:"), "{err}");
}

/// Issue 24 item 9: a rule position learning inserts between two grid values (3.7: `lo +
/// |hi - lo|/2` in f64, -0.4 and -0.2 give -0.30000000000000004) is written as the value it
/// stands for (`-0.3`) and read back as the very same double, for every midpoint learning can
/// insert in every dimension of the shipped seeds and the tank example; a number off the tree
/// reads as written, and a double near a midpoint but not it keeps its own bits.
#[test]
fn midpoint_positions_print_as_the_grid_value_and_read_back_bit_for_bit() {
    let mut rb = load(&root().join("examples/tank/tank.frb"));
    let noisy: f64 = -0.4 + (-0.2f64 - -0.4) / 2.0;
    assert_eq!(noisy.to_bits(), (-0.30000000000000004f64).to_bits());
    rb.rules = vec![friq::model::Rule::new(vec![noisy, 0.25], 0.5, 1.0)];
    let text = print(&rb);
    let line = "if error is -0.3 and valve is 0.25 then halve";
    assert!(text.contains(line), "{text}");
    let back = parse_str("tank.frb", &text).unwrap_or_else(|d| panic!("{d:#}"));
    assert_eq!(back.rules[0].states[0].to_bits(), noisy.to_bits());
    let off = text.replace(line, "if error is -0.31 and valve is 0.25 then halve");
    let back = parse_str("tank.frb", &off).unwrap_or_else(|d| panic!("{d:#}"));
    assert_eq!(back.rules[0].states[0], -0.31);
    // The double of `-0.3` itself (one ulp from the midpoint) keeps its bits too.
    rb.rules[0].states[0] = -0.3;
    let back = parse_str("tank.frb", &print(&rb)).unwrap_or_else(|d| panic!("{d:#}"));
    assert_eq!(back.rules[0].states[0].to_bits(), (-0.3f64).to_bits());
    let seeds = shipped_rulebases()
        .into_iter()
        .chain([root().join("examples/tank/tank.frb")]);
    let mut points = 0;
    for path in seeds {
        let rb = load(&path);
        for d in rb.states.iter().chain([&rb.action]) {
            for v in midpoints(&d.grid(), d.grid_step().unwrap_or(f64::NAN)) {
                let written = d.position_text(v);
                let read = d.read_position(&written).unwrap();
                assert_eq!(
                    read.to_bits(),
                    v.to_bits(),
                    "{}: `{}` {v} as {written}",
                    path.display(),
                    d.name
                );
                assert!(
                    written.len() <= friq::unstable::number::format(v).len(),
                    "{written}"
                );
                points += 1;
            }
        }
    }
    assert!(points > 20, "{points} midpoints");
}

/// Every midpoint docs/friq-spec.md 3.7 can insert into `grid` with step `step`.
fn midpoints(grid: &[f64], step: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mut gaps: Vec<(f64, f64)> = grid.windows(2).map(|w| (w[0], w[1])).collect();
    while let Some((lo, hi)) = gaps.pop() {
        let gap = (hi - lo).abs();
        if step <= gap / 2.0 {
            let mid = lo + gap / 2.0;
            out.push(mid);
            gaps.extend([(lo, mid), (mid, hi)]);
        }
    }
    out
}
