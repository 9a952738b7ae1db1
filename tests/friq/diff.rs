//! Diffs of rule-bases: environment, settings, matching by position, tolerance, the summary,
//! the behaviour on seeded starts, output formats and exit codes.

use std::path::{Path, PathBuf};

use crate::cli::{friq, friq_ok, reference_cartpole, stderr, stdout};
use crate::common::{load, valid_fixture};
use friq::diff::{
    self, BehaviourVerdict, DimensionChange, EnvironmentChange, RuleChange, SettingKind,
    TermChange, View,
};
use friq::model::Rule;
use friq::parse_str;
use friq::workflow::EvaluateOptions;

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
        "1 term moved; 1 rule removed, 1 changed; 3 rules unchanged"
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
    let text = diff::text(&d, View::Full, false);
    insta::assert_snapshot!("diff_text", text);
    assert!(!text.contains('\x1b'));
    assert!(diff::text(&d, View::Full, true).contains("\x1b[31m- R4: "));
    insta::assert_snapshot!("diff_markdown", diff::markdown(&d, View::Full));
    let json: serde_json::Value = serde_json::from_str(&diff::json(&d, View::Full)).unwrap();
    assert_eq!(json["summary"], d.summary());
    assert_eq!(json["counts"]["terms"]["changed"], 1);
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

    // `-o` writes atomically, but never over an input.
    let before = std::fs::read(b).unwrap();
    let onto_input = friq(&["diff", table2, b, "-o", b]);
    assert_eq!(onto_input.status.code(), Some(2));
    assert!(
        stderr(&onto_input).contains("is the input"),
        "{}",
        stderr(&onto_input)
    );
    assert_eq!(std::fs::read(b).unwrap(), before);
    let out = dir.path().join("diff.txt");
    let written = friq(&["diff", table2, b, "-o", out.to_str().unwrap()]);
    assert_eq!(written.status.code(), Some(1));
    assert_eq!(std::fs::read(&out).unwrap(), different.stdout);
}

/// `text` with each `(from, to)` replaced once, checking that `from` is there.
fn edit(text: &str, edits: &[(&str, &str)]) -> String {
    edits.iter().fold(text.to_string(), |t, (from, to)| {
        assert!(t.contains(from), "`{from}` is in the text");
        t.replacen(from, to, 1)
    })
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_changed_environment_line_is_a_difference() {
    let a_text = table2_text();
    let a = parse_str("a.frb", &a_text).unwrap();
    let line = "environment cartpole\n";
    let process = edit(
        &a_text,
        &[(line, "environment process \"python3 env.py\" in \"envs\"\n")],
    );
    let gymnasium = edit(
        &a_text,
        &[(line, "environment gymnasium \"CartPole-v1\"\n")],
    );
    let none = edit(&a_text, &[(line, "")]);
    // Another built-in (the model, as loading checks the dimensions against it).
    let mut builtin = a.clone();
    builtin.environment = Some(friq::model::EnvironmentDecl::Builtin("acrobot".into()));
    let mut shown = String::new();
    for (name, b) in [
        ("process.frb", parse_str("process.frb", &process).unwrap()),
        (
            "gymnasium.frb",
            parse_str("gymnasium.frb", &gymnasium).unwrap(),
        ),
        ("builtin.frb", builtin),
        ("none.frb", parse_str("none.frb", &none).unwrap()),
    ] {
        let d = diff::compare(&a, &b, diff::DEFAULT_TOLERANCE);
        assert!(!d.is_equal(), "{name}");
        assert_eq!(d.unchanged_rules, 5, "only the line differs");
        shown.push_str(&diff::text(&d, View::Full, false));
    }
    let b = parse_str("none.frb", &none).unwrap();
    let back = diff::compare(&b, &a, diff::DEFAULT_TOLERANCE);
    assert_eq!(
        back.environment,
        Some(EnvironmentChange::Added {
            after: "cartpole".into()
        })
    );
    assert_eq!(
        back.summary(),
        "environment added; 5 rules unchanged",
        "the summary names it"
    );
    let json: serde_json::Value = serde_json::from_str(&diff::json(&back, View::Full)).unwrap();
    assert_eq!(json["environment"]["change"], "added");
    assert_eq!(json["counts"]["environment"]["added"], 1);
    insta::assert_snapshot!("diff_environment", shown);
}

/// table2.frb with a setting changed, one removed, one added, two defaults left out and one
/// written out, and `shift` starting from a range.
fn settings_text() -> String {
    edit(
        &table2_text(),
        &[
            ("    alpha = 0.3\n", "    alpha = 0.5\n"),
            ("    gamma = 1\n", ""),
            ("    epsilon = 0.001\n", ""),
            ("    shepard_power = 5\n", ""),
            (
                "    reduction_tolerance = 0\n",
                "    reduction_tolerance = inf\n    stop_window = 20\n    cache_limit = 512\n",
            ),
            (
                "    resolution 2\n",
                "    resolution 2\n    start -1.5 .. 1.5\n",
            ),
        ],
    )
}

#[test]
fn every_setting_is_reported_and_written_out_defaults_are_no_difference() {
    let a = load(&valid_fixture("table2.frb"));
    let b = parse_str("b.frb", &settings_text()).unwrap();
    let d = diff::compare(&a, &b, diff::DEFAULT_TOLERANCE);
    let kinds: Vec<(&str, SettingKind)> = d.settings.iter().map(|s| (s.name, s.change)).collect();
    assert_eq!(
        kinds,
        [
            ("alpha", SettingKind::Changed),
            ("gamma", SettingKind::Implicit),
            ("epsilon", SettingKind::Removed),
            ("shepard_power", SettingKind::Implicit),
            ("reduction_tolerance", SettingKind::Changed),
            ("stop_window", SettingKind::Added),
            ("cache_limit", SettingKind::Explicit),
        ]
    );
    // `shepard_power` left out takes m = 5 antecedent dimensions: the same in effect.
    let shepard = &d.settings[3];
    assert_eq!(
        (shepard.before.as_deref(), shepard.after.as_deref()),
        (Some("5"), Some("5"))
    );
    let [
        DimensionChange::Changed {
            name, properties, ..
        },
    ] = &d.dimensions[..]
    else {
        panic!("{:?}", d.dimensions)
    };
    assert_eq!(name, "shift");
    assert_eq!(
        (
            properties[0].property,
            properties[0].before.as_str(),
            properties[0].after.as_str()
        ),
        ("start", "the environment's", "-1.5 .. 1.5")
    );
    assert_eq!(
        d.summary(),
        "1 setting removed, 1 added, 2 changed; 1 dimension property changed; 5 rules unchanged; \
         1 default made explicit, 2 made implicit"
    );
    insta::assert_snapshot!("diff_settings", diff::text(&d, View::Full, false));

    // Defaults written out and left out alone: listed, but the files are equal (exit 0).
    let only_defaults = edit(
        &table2_text(),
        &[
            ("    gamma = 1\n", ""),
            ("    seed = 0\n", "    seed = 0\n    stop_window = 10\n"),
        ],
    );
    let b = parse_str("b.frb", &only_defaults).unwrap();
    let d = diff::compare(&a, &b, diff::DEFAULT_TOLERANCE);
    assert!(d.is_equal());
    assert_eq!(
        d.summary(),
        "no differences; 5 rules equal; 1 default made explicit, 1 made implicit"
    );
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "defaults.frb", &only_defaults);
    let o = friq(&[
        "diff",
        "tests/fixtures/valid/table2.frb",
        path.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).contains("= setting `stop_window` = 10: the default, now written out"));
}

#[test]
fn the_summary_comes_first_and_alone_with_summary() {
    let table2 = "tests/fixtures/valid/table2.frb";
    let dir = tempfile::tempdir().unwrap();
    let b = write(dir.path(), "b.frb", &modified_text());
    let b = b.to_str().unwrap();
    let line = "1 term moved; 1 rule removed, 1 changed; 3 rules unchanged\n";
    let full = stdout(&friq(&["diff", table2, b]));
    assert_eq!(full.lines().nth(2), Some(line.trim_end()), "{full}");
    let summary = friq(&["diff", table2, b, "--summary"]);
    assert_eq!(summary.status.code(), Some(1), "the exit code is the same");
    assert_eq!(stdout(&summary), line);
    let md = stdout(&friq(&["diff", table2, b, "--summary", "--format", "md"]));
    assert!(md.ends_with(&format!("\n\n{}.\n", line.trim_end())), "{md}");
    assert!(!md.contains("## Rules"), "{md}");
    let json: serde_json::Value =
        serde_json::from_slice(&friq(&["diff", table2, b, "--summary", "--format", "json"]).stdout)
            .unwrap();
    assert_eq!(json["summary"], line.trim_end());
    assert_eq!(json["counts"]["rules"]["removed"], 1);
    assert_eq!(json["counts"]["rules_unchanged"], 3);
    assert!(json.get("rules").is_none(), "{json}");
    let same = friq(&["diff", table2, table2, "--summary"]);
    assert_eq!(same.status.code(), Some(0));
    assert_eq!(stdout(&same), "no differences; 5 rules equal\n");
}

/// Starts near the reference's (1, 0, 0, 0), where the learned 182 rules and their MIN_Q
/// reduction behave differently.
const NEAR: &str = "shift=0.5..1.5,speed=-0.1..0.1,pole=-0.05..0.05,fall=-0.1..0.1";

/// The starts of [`NEAR`], set as `start` lines in the file would set them.
fn near_starts(rb: &mut friq::RuleBase) {
    let near = [
        ("shift", 0.5, 1.5),
        ("speed", -0.1, 0.1),
        ("pole", -0.05, 0.05),
        ("fall", -0.1, 0.1),
    ];
    for (name, low, high) in near {
        let d = rb.states.iter_mut().find(|d| d.name == name).expect(name);
        d.start = Some(friq::model::Start::Uniform { low, high });
    }
}

/// The reference's learned cart-pole rule-base and its MIN_Q reduction, in `dir`.
fn learned_and_min_q(dir: &Path) -> (String, String) {
    let learned = reference_cartpole(dir);
    let reduced = dir.join("min_q.frb");
    friq_ok(&[
        "reduce",
        learned.to_str().unwrap(),
        "--strategy",
        "min-q",
        "--quiet",
        "-o",
        reduced.to_str().unwrap(),
    ]);
    (
        learned.to_str().unwrap().to_string(),
        reduced.to_str().unwrap().to_string(),
    )
}

#[test]
fn evaluate_compares_the_behaviour_on_the_same_starts() {
    let dir = tempfile::tempdir().unwrap();
    let (learned, reduced) = learned_and_min_q(dir.path());
    let args = ["--evaluate", "20", "--start", NEAR];
    let o = friq(&[&["diff", learned.as_str(), reduced.as_str()][..], &args].concat());
    assert_eq!(o.status.code(), Some(1), "the text differs: {}", stderr(&o));
    let text = stdout(&o).replace(&dir.path().display().to_string(), "DIR");
    let (head, behaviour) = text.split_at(text.find("\nbehaviour: ").expect("the section") + 1);
    insta::assert_snapshot!(
        "diff_evaluate_summary",
        head.lines().take(4).collect::<Vec<_>>().join("\n")
    );
    insta::assert_snapshot!("diff_evaluate", behaviour);

    let b = behaviour_checked_against_evaluate(&learned, &reduced, NEAR);
    let (sa, sb) = (
        b["a"]["successes"].as_u64().unwrap(),
        b["b"]["successes"].as_u64().unwrap(),
    );
    assert_ne!(sa, sb, "they behave differently");
    let winner = if sa > sb { "a" } else { "b" };
    assert_eq!(b["verdict"]["more_successes"], winner);
    // On the wider task starts both succeed as often; the mean reward decides.
    let b = behaviour_checked_against_evaluate(&learned, &reduced, TASK);
    assert_eq!(b["a"]["successes"], b["b"]["successes"]);
    let (ra, rb) = (
        b["a"]["reward"]["mean"].as_f64().unwrap(),
        b["b"]["reward"]["mean"].as_f64().unwrap(),
    );
    assert_ne!(ra, rb);
    let winner = if ra > rb { "a" } else { "b" };
    assert_eq!(b["verdict"]["higher_reward"], winner, "{b}");

    let md = stdout(&friq(
        &[
            &["diff", learned.as_str(), reduced.as_str(), "--format", "md"][..],
            &args,
        ]
        .concat(),
    ));
    assert!(md.contains("\n## Behaviour\n"), "{md}");
    assert!(md.contains("| success | "), "{md}");
}

/// The task region for cart-pole (issue 11, section 2).
const TASK: &str = "shift=-1.5..1.5,speed=-0.5..0.5,pole=-0.1..0.1,fall=-0.5..0.5";

/// `diff --evaluate 20 --format json`'s behaviour, after checking that each side's figures
/// are `friq evaluate`'s on the same starts and that the paired counts add up.
fn behaviour_checked_against_evaluate(a: &str, b: &str, start: &str) -> serde_json::Value {
    let json = friq_ok_or_1(&[
        "diff",
        a,
        b,
        "--format",
        "json",
        "--evaluate",
        "20",
        "--start",
        start,
    ]);
    let mut d: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    let behaviour = d["behaviour"].take();
    for (side, file) in [("a", a), ("b", b)] {
        let e = friq_ok(&[
            "evaluate", file, "-n", "20", "--start", start, "--format", "json",
        ]);
        let e: serde_json::Value = serde_json::from_slice(&e.stdout).unwrap();
        for field in [
            "successes",
            "success_interval",
            "steps",
            "reward",
            "seed",
            "max_steps",
            "worst",
        ] {
            assert_eq!(behaviour[side][field], e[field], "{side} {field}");
        }
    }
    let p = &behaviour["paired"];
    let count = |k: &str| p[k].as_u64().unwrap();
    let only = |k: &str| p[k].as_array().unwrap().len() as u64;
    assert_eq!(count("both") + only("only_a"), behaviour["a"]["successes"]);
    assert_eq!(count("both") + only("only_b"), behaviour["b"]["successes"]);
    assert_eq!(
        count("both") + only("only_a") + only("only_b") + count("neither"),
        20
    );
    assert_eq!(behaviour["same_starts"], true);
    assert_eq!(behaviour["same_environment"], true);
    behaviour
}

/// Run friq, requiring exit 0 or 1 (a diff that found differences).
fn friq_ok_or_1(args: &[&str]) -> std::process::Output {
    let o = friq(args);
    assert!(
        matches!(o.status.code(), Some(0 | 1)),
        "friq {args:?}: {}",
        stderr(&o)
    );
    o
}

#[test]
fn behaviour_of_a_rulebase_against_itself_is_a_tie_from_every_start() {
    let mut rb = load(&valid_fixture("table2.frb"));
    near_starts(&mut rb);
    let options = EvaluateOptions::new(6).unwrap().seed(3);
    let b = diff::compare_behaviour(&rb, &rb, &options).unwrap();
    assert!(b.identical && b.same_starts && b.same_environment);
    assert_eq!(b.verdict, BehaviourVerdict::Tie);
    assert_eq!(b.p_value, 1.0);
    assert_eq!((b.episodes, b.seed, b.max_steps), (6, 3, 1000));
    assert!(b.paired.only_a.is_empty() && b.paired.only_b.is_empty());
    assert_eq!(b.paired.both + b.paired.neither, 6);
    assert_eq!(b.a.worst.len(), 5, "each side keeps its 5 worst starts");
    // Another horizon for `b` in its file: both still run `a`'s.
    let mut short = rb.clone();
    short.settings.set(
        friq::model::SettingName::MaxSteps,
        friq::model::SettingValue::Number(10.0),
    );
    let b = diff::compare_behaviour(&rb, &short, &EvaluateOptions::new(2).unwrap()).unwrap();
    assert_eq!((b.a.max_steps, b.b.max_steps), (1000, 1000));
}

/// `diff --evaluate --summary` on a fixed start (table2's cart-pole from the reference's
/// s0) says that every episode is the same one, and does not speak of starts.
#[test]
fn the_summary_on_a_fixed_start_says_so() {
    let table2 = valid_fixture("table2.frb");
    let dir = tempfile::tempdir().unwrap();
    let b = write(dir.path(), "b.frb", &modified_text());
    let args = [table2.to_str().unwrap(), b.to_str().unwrap()];
    let o = friq_ok_or_1(&[&["diff"][..], &args, &["--evaluate", "4", "--summary"]].concat());
    let text = stdout(&o);
    let line = text
        .lines()
        .find(|l| l.starts_with("behaviour"))
        .expect(&text);
    assert!(
        line.starts_with("behaviour from a fixed start (4 episodes, every one the same): "),
        "{text}"
    );
    let rb = load(&table2);
    let b = diff::compare_behaviour(&rb, &rb, &EvaluateOptions::new(4).unwrap()).unwrap();
    assert!(b.a.fixed_start && b.b.fixed_start);
}

#[test]
fn starts_that_differ_are_said_to() {
    let plain = load(&valid_fixture("table2.frb"));
    let mut ranged = plain.clone();
    near_starts(&mut ranged);
    let mut d = diff::compare(&plain, &ranged, diff::DEFAULT_TOLERANCE);
    let b = diff::compare_behaviour(&plain, &ranged, &EvaluateOptions::new(3).unwrap()).unwrap();
    assert!(!b.same_starts && b.same_environment);
    d.behaviour = Some(b);
    let text = diff::text(&d, View::Full, false);
    assert!(
        text.contains("; the episodes began in different states\n"),
        "{text}"
    );
    assert!(
        text.contains("\n  the episodes began in different states (other `start` lines"),
        "{text}"
    );
}

#[test]
fn environments_that_differ_are_said_to_and_still_compared() {
    let dir = tempfile::tempdir().unwrap();
    let learned = reference_cartpole(dir.path());
    let friq_bin = env!("CARGO_BIN_EXE_friq");
    let text = edit(
        &std::fs::read_to_string(&learned).unwrap(),
        &[(
            "environment cartpole\n",
            &format!("environment process \"{friq_bin} env serve cartpole\"\n"),
        )],
    );
    let served = write(dir.path(), "served.frb", &text);
    let (a, b) = (learned.to_str().unwrap(), served.to_str().unwrap());
    let o = friq(&["diff", a, b, "--evaluate", "3", "--summary"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let out = stdout(&o)
        .replace(&dir.path().display().to_string(), "DIR")
        .replace(friq_bin, "FRIQ");
    insta::assert_snapshot!("diff_evaluate_environments", out);
}

#[test]
fn evaluate_errors_exit_2() {
    let table2 = "tests/fixtures/valid/table2.frb";
    for (args, expected) in [
        (vec!["--evaluate", "0"], "--evaluate"),
        (vec!["--seed", "3"], "--evaluate"),
        (vec!["--evaluate", "5", "--max-steps", "0"], "--max-steps"),
        (vec!["--evaluate", "5", "--start", "nowhere=1"], "nowhere"),
    ] {
        let o = friq(&[&["diff", table2, table2][..], &args].concat());
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(expected), "{args:?}: {}", stderr(&o));
        assert!(o.stdout.is_empty(), "{args:?}: nothing half-written");
    }
    let missing = friq(&[
        "diff",
        table2,
        "tests/fixtures/valid/none.frb",
        "--evaluate",
        "5",
    ]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(
        stderr(&missing).contains("cannot read"),
        "{}",
        stderr(&missing)
    );
    // A rule-base that cannot run in its environment names the file.
    let dir = tempfile::tempdir().unwrap();
    let process = write(
        dir.path(),
        "process.frb",
        &edit(
            &table2_text(),
            &[("environment cartpole\n", "environment process \"true\"\n")],
        ),
    );
    let o = friq(&[
        "diff",
        table2,
        process.to_str().unwrap(),
        "--evaluate",
        "2",
        "--start",
        "shift=1",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains(&format!("while evaluating `{}`", process.display())),
        "{}",
        stderr(&o)
    );
}
