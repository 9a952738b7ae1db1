//! Diffs of rule-bases: matching by position, tolerance, output formats and exit codes.

use crate::cli::friq;
use crate::common::{load, valid_fixture};
use friq::diff::{self, DimensionChange, RuleChange, TermChange};
use friq::language::parse_str;
use friq::model::Rule;

fn table2_text() -> String {
    std::fs::read_to_string(valid_fixture("table2.frb")).unwrap()
}

/// table2.frb with rule 4 removed, rule 3's q changed and the unused term `far left` moved.
fn modified_text() -> String {
    let text = table2_text();
    let lines: Vec<&str> = text
        .lines()
        .filter(|l| !l.contains("(q = -3100.5)"))
        .collect();
    let text = lines.join("\n") + "\n";
    let edited = text
        .replace("(q = 1322)", "(q = 1300)")
        .replace("term \"far left\" = -0.1571", "term \"far left\" = -0.15");
    assert_ne!(edited, text, "the edits apply");
    edited
}

#[test]
fn a_rulebase_equals_itself() {
    let rb = load(&valid_fixture("table2.frb"));
    let d = diff::compare(&rb, &rb, diff::DEFAULT_TOLERANCE);
    assert!(d.is_equal());
    assert_eq!(d.unchanged_rules, 5);
    assert_eq!(d.summary(), "no differences; 5 rules equal");
}

#[test]
fn exactly_the_edits_are_reported() {
    let a = load(&valid_fixture("table2.frb"));
    let b = parse_str("b.frb", &modified_text()).unwrap();
    let d = diff::compare(&a, &b, diff::DEFAULT_TOLERANCE);
    assert!(d.settings.is_empty());
    assert_eq!(
        d.dimensions,
        [DimensionChange::Changed {
            name: "pole".into(),
            properties: vec![],
            terms: vec![TermChange::Moved {
                name: "far left".into(),
                before: -0.1571,
                after: -0.15
            }],
        }]
    );
    assert_eq!(d.rules.len(), 2, "{:#?}", d.rules);
    let RuleChange::Changed {
        a: 3,
        b: 3,
        before,
        after,
    } = &d.rules[0]
    else {
        panic!("rule 3 changed: {:?}", d.rules[0])
    };
    assert_eq!((before.q, after.q), (1322.0, 1300.0));
    assert_eq!(
        (before.quality.as_deref(), after.quality.as_deref()),
        (Some("good"), Some("good"))
    );
    let RuleChange::Removed { a: 4, rule } = &d.rules[1] else {
        panic!("rule 4 removed: {:?}", d.rules[1])
    };
    assert_eq!(rule.quality.as_deref(), Some("bad"));
    assert!(
        rule.position.ends_with("fall is left then left8"),
        "{}",
        rule.position
    );
    assert_eq!(d.unchanged_rules, 3);
    assert_eq!(
        d.summary(),
        "1 term moved; 1 rule changed, 1 removed; 3 rules unchanged"
    );
}

#[test]
fn rules_are_matched_by_position_not_by_line() {
    let a = load(&valid_fixture("table2.frb"));
    let mut b = a.clone();
    b.rules.reverse();
    let d = diff::compare(&a, &b, diff::DEFAULT_TOLERANCE);
    assert!(d.is_equal(), "{:#?}", d.rules);
}

#[test]
fn repeated_positions_are_matched_in_order() {
    let base = load(&valid_fixture("table2.frb"));
    let r = &base.rules[0];
    let at = |q: f64| Rule::new(r.states.clone(), r.action, q);
    let mut a = base.clone();
    a.rules = vec![at(1.0), at(2.0)];
    let mut b = base.clone();
    b.rules = vec![at(1.0), at(3.0), at(2.0)];
    let d = diff::compare(&a, &b, diff::DEFAULT_TOLERANCE);
    assert_eq!(d.unchanged_rules, 1);
    assert!(
        matches!(d.rules[0], RuleChange::Changed { a: 2, b: 2, .. }),
        "{:?}",
        d.rules
    );
    assert!(
        matches!(d.rules[1], RuleChange::Added { b: 3, .. }),
        "{:?}",
        d.rules
    );
}

#[test]
fn q_is_compared_with_a_relative_tolerance() {
    let a = load(&valid_fixture("table2.frb"));
    let mut b = a.clone();
    b.rules[0].q *= 1.0 + 1e-12;
    assert!(diff::compare(&a, &b, 1e-9).is_equal());
    assert!(!diff::compare(&a, &b, 0.0).is_equal());
    b.rules[0].q *= 1.0 + 1e-6;
    assert!(!diff::compare(&a, &b, 1e-9).is_equal());
}

#[test]
fn dimensions_added_removed_and_changed() {
    let a = load(&valid_fixture("table2.frb"));
    let mut b = a.clone();
    let fall = b.states.remove(3);
    for r in &mut b.rules {
        r.states.remove(3);
    }
    b.states[0].name = "cart".into();
    b.states[1].universe = friq::model::UniverseSpec::Range {
        min: -8.0,
        max: 8.0,
        step: 0.016,
    };
    let d = diff::compare(&a, &b, diff::DEFAULT_TOLERANCE);
    assert!(d.dimensions.contains(&DimensionChange::Removed {
        name: fall.name.clone()
    }));
    assert!(d.dimensions.contains(&DimensionChange::Removed {
        name: "shift".into()
    }));
    assert!(d.dimensions.contains(&DimensionChange::Added {
        name: "cart".into()
    }));
    let speed = d
        .dimensions
        .iter()
        .find(|c| matches!(c, DimensionChange::Changed { name, .. } if name == "speed"));
    let Some(DimensionChange::Changed { properties, .. }) = speed else {
        panic!("{:?}", d.dimensions)
    };
    assert_eq!(properties[0].property, "universe");
    assert_eq!(properties[0].after, "-8 .. 8 step 0.016");
    // Without `fall` (don't care) and under a new name for `shift`, no rule keeps its position.
    assert_eq!(d.unchanged_rules, 0);
}

#[test]
fn text_markdown_and_json() {
    let a = load(&valid_fixture("table2.frb"));
    let b = parse_str("b.frb", &modified_text()).unwrap();
    let d = diff::compare(&a, &b, diff::DEFAULT_TOLERANCE);
    let text = diff::text(&d, false);
    insta::assert_snapshot!("diff_text", text);
    assert!(!text.contains('\x1b'));
    assert!(diff::text(&d, true).contains("\x1b[31m- R4: "));
    insta::assert_snapshot!("diff_markdown", diff::markdown(&d));
    let json: serde_json::Value = serde_json::to_value(&d).unwrap();
    assert_eq!(json["rules"][0]["change"], "changed");
    assert_eq!(json["rules"][0]["after"]["q"], 1300.0);
    assert_eq!(json["rules"][1]["change"], "removed");
    assert_eq!(json["dimensions"][0]["terms"][0]["change"], "moved");
}

#[test]
fn exit_codes() {
    let table2 = "tests/fixtures/valid/table2.frb";
    let dir = tempfile::tempdir().unwrap();
    let b = dir.path().join("b.frb");
    std::fs::write(&b, modified_text()).unwrap();
    let b = b.to_str().unwrap();

    let same = friq(&["diff", table2, table2]);
    assert_eq!(same.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&same.stdout).contains("no differences"));

    let different = friq(&["diff", table2, b]);
    assert_eq!(different.status.code(), Some(1));
    let out = String::from_utf8_lossy(&different.stdout);
    assert!(out.contains("- R4: if shift is right"), "{out}");
    assert!(!out.contains('\x1b'), "no colour when not on a terminal");

    let json = friq(&["diff", table2, b, "--format", "json"]);
    assert_eq!(json.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(v["unchanged_rules"], 3);

    let missing = friq(&["diff", table2, "tests/fixtures/valid/none.frb"]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("cannot read"));

    let bad = friq(&["diff", table2, table2, "--tolerance", "-1"]);
    assert_eq!(bad.status.code(), Some(2));
}
