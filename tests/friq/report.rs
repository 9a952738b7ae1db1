//! Reports: tables, labels and sentences through the shipped templates, the Markdown report,
//! and templates replaced from a folder.

use crate::cli::friq;
use crate::common::{load, root, shipped_rulebases, stem, valid_fixture};
use friq::Source;
use friq::logs::{ReductionLog, TrainingLog};
use friq::report::{
    self, GreedyRun, LearningContext, OutcomeContext, ReductionContext, ReportContext,
    RuleBaseContext, Stage, StopTest, SuccessRate, TableStyle, Template, Templates, TextFormat,
    UsageContext, Words,
};

/// table2.frb and every shipped seed.
fn snapshot_files() -> Vec<std::path::PathBuf> {
    let mut files = vec![valid_fixture("table2.frb")];
    files.extend(shipped_rulebases());
    files
}

#[test]
fn tables_labels_and_sentences_snapshots() {
    let templates = Templates::embedded();
    for path in snapshot_files() {
        let rb = load(&path);
        let name = stem(&path);
        for (style, format, what) in [
            (TableStyle::Names, TextFormat::Text, "table_text"),
            (TableStyle::Names, TextFormat::Markdown, "table_md"),
            (TableStyle::Labels, TextFormat::Text, "labels_text"),
            (TableStyle::Labels, TextFormat::Markdown, "labels_md"),
        ] {
            let text = report::table(&rb, style, format, &templates).unwrap();
            insta::assert_snapshot!(format!("{what}@{name}"), text);
        }
        let text = report::sentences(&rb, &templates).unwrap();
        insta::assert_snapshot!(format!("sentences@{name}"), text);
        let text = report::report(
            &ReportContext::new(&rb),
            report::TextFormat::Markdown,
            &templates,
        )
        .unwrap();
        insta::assert_snapshot!(format!("report@{name}"), text);
    }
}

/// The paper's words: quality words of q alone (`--words absolute`).
fn absolute(rb: &friq::RuleBase, template: Template) -> String {
    let ctx = RuleBaseContext::with_words(rb, Words::Absolute);
    Templates::embedded().render(template, &ctx).unwrap()
}

#[test]
fn table_two_reads_like_the_paper() {
    let rb = load(&valid_fixture("table2.frb"));
    let text = absolute(&rb, Template::Sentences);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 5);
    assert_eq!(
        lines[0],
        "1. If the cart is to the right of the center and it is not moving and the pole is \
         standing and falling to the right then full throttle to the right."
    );
    assert!(
        lines[3].starts_with(
            "4. If the cart is to the right of the center and it is moving to the right"
        )
    );
    assert!(
        lines[3].ends_with("then go to the left with high speed is a bad idea: do something else.")
    );
    assert!(lines[4].ends_with(
        "then go to the right with medium speed is a very bad idea: do something else."
    ));
    assert!(!lines[2].contains("bad idea"));

    // Table II: labels, and the quality word in place of q.
    let labels = absolute(&rb, Template::Labels);
    let row: Vec<&str> = labels
        .lines()
        .nth(6)
        .unwrap()
        .split("  ")
        .map(str::trim)
        .filter(|c| !c.is_empty())
        .collect();
    assert_eq!(
        row,
        [
            "5",
            "right",
            "stands",
            "fall right",
            "right",
            "mid right",
            "very bad"
        ]
    );
}

#[test]
fn numbers_and_dont_cares_in_tables_and_sentences() {
    let rb = load(&valid_fixture("variants.frb"));
    let ctx = RuleBaseContext::new(&rb);
    let first = &ctx.rules[0];
    assert_eq!(first.states[1].name, "*");
    assert!(first.states[1].clause.is_none());
    assert_eq!(first.states[2].name, "0.05");
    assert_eq!(
        first.conditions,
        [
            "the cart is to the right of the center",
            "the pole is about a little bit to the right"
        ]
    );
    let text = absolute(&rb, Template::Sentences);
    assert!(
        text.contains(
            "1. If the cart is to the right of the center and the pole is about a little bit to \
             the right then something like go to the right slowly.\n"
        ),
        "{text}"
    );
    assert!(
        text.contains("3. In any state, full throttle to the right.\n"),
        "{text}"
    );
}

#[test]
fn humanized_quality_without_quality_words() {
    // fuzzy.frb has no quality block: the reference's humanize labels, and q < 0 reads bad.
    let rb = load(&valid_fixture("fuzzy.frb"));
    let ctx = RuleBaseContext::new(&rb);
    let words: Vec<Option<&str>> = ctx.rules.iter().map(|r| r.quality.as_deref()).collect();
    assert_eq!(
        words,
        [
            Some("very good"),
            Some("very good"),
            Some("slightly good"),
            Some("bad"),
            Some("very bad")
        ]
    );
    let text = absolute(&rb, Template::Sentences);
    assert!(
        text.contains(
            "4. If the level is between middle and high and it is rising then close the valve is a \
             bad idea"
        ),
        "{text}"
    );
    insta::assert_snapshot!("sentences@fuzzy", text);
}

#[test]
fn every_shipped_template_is_loaded_and_renders() {
    let mut on_disk: Vec<String> = std::fs::read_dir(root().join("templates"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    on_disk.sort();
    let mut embedded: Vec<&str> = report::embedded_names().collect();
    embedded.sort();
    assert_eq!(on_disk, embedded, "every file in templates/ is embedded");
    let rb = load(&valid_fixture("table2.frb"));
    let templates = Templates::embedded();
    for &t in Template::ALL {
        assert!(embedded.contains(&t.file_name()));
        let text = match t {
            Template::Report | Template::ReportText => {
                templates.render(t, &ReportContext::new(&rb))
            }
            _ => templates.render(t, &RuleBaseContext::new(&rb)),
        }
        .unwrap_or_else(|e| panic!("{}: {e:#}", t.file_name()));
        assert!(
            text.ends_with('\n') && !text.ends_with("\n\n"),
            "{}: {text:?}",
            t.file_name()
        );
    }
}

#[test]
fn a_full_report_has_its_optional_sections() {
    let rb = load(&valid_fixture("table2.frb"));
    let mut ctx = ReportContext::new(&rb);
    ctx.summary.stages = vec![
        Stage {
            name: "seed".into(),
            rules: 32,
        },
        Stage {
            name: "constructed".into(),
            rules: 182,
        },
        Stage {
            name: "reduced".into(),
            rules: 5,
        },
    ];
    let paths: Vec<String> = friq::plot::file_names(&rb)
        .iter()
        .map(|f| format!("plots/{f}"))
        .collect();
    ctx.set_partition_plots(&paths);
    ctx.usage = Some(UsageContext::new(&friq::unstable::usage::Usage {
        weight: vec![120.0, 3.5, 40.0, 0.0, 1.0],
        decisive: vec![30, 0, 12, 0, 1],
        selections: 43,
        outcome: friq::workflow::EpisodeOutcome {
            steps: 42,
            reward: 1234.5,
            success: true,
        },
    }));
    let training = TrainingLog::parse(&Source::new(
        "t.csv",
        "episode,steps,reward,rules,max_dq,seconds\n1,32,-14310.823782,33,200,0.01\n2,1000,5010.575158,42,3,0.5\n",
    ))
    .unwrap();
    ctx.learning = Some(LearningContext::new(&training, Some("learning.svg".into())));
    let reduction = ReductionLog::parse(&Source::new(
        "r.csv",
        "trial,rules_removed,accepted,steps,reward,rules\n1,0,true,1000,5010,6\n2,1,false,12,-10050,6\n3,1,true,1000,5010,5\n",
    ))
    .unwrap();
    ctx.reduction = Some(ReductionContext::new(&reduction, Some("reduction.svg".into())).unwrap());
    ctx.summary.stop_test = Some(StopTest {
        held: true,
        episodes: 2,
        max_episodes: 1000,
    });
    ctx.summary.strategy = Some("min-q".into());
    ctx.outcome = Some(OutcomeContext::new(
        GreedyRun {
            steps: 1000,
            reward: 5010.5,
            success: true,
        },
        SuccessRate {
            episodes: 100,
            successes: 97,
            percent: 97.0,
            interval: friq::workflow::wilson_interval(97, 100).map(|p| 100.0 * p),
            seed: 7,
            max_steps: 1000,
            fixed_start: false,
            mean_reward: 5010.5,
            threshold: None,
        },
    ));
    let text = report::report(&ctx, report::TextFormat::Markdown, &Templates::embedded()).unwrap();
    for needle in [
        "**Partly solved**: 97 of 100 seeded starts succeed.",
        "- Success rate: 97% (97 of 100 greedy episodes of at most 1000 steps from the starts of \
         seed 7; 95% Wilson interval 91.5% .. 99%).",
        "- Greedy run from the first start: 1000 steps, reward 5010.5, success.",
        "- Stop test: held after 2 of at most 1000 construction episodes.",
        "- Strategy: min-q (docs/friq-spec.md 5).",
        "| rules | seed 32 → constructed 182 → reduced 5 |",
        "![partition of pole pos](plots/pole.svg)",
        "## Rule usage",
        // Shares to two decimals, the same for every row (issue 24 item 11).
        "| 1 | 120 | 72.95 % | very high |",
        "The result of a run: the seed's 32 rules, 182 after construction, 5 after reduction.",
        "The seed's description (it describes the seed this run began from, not the result):",
        "## Learning",
        "![learning curve](learning.svg)",
        "## Reduction",
        "3 trials, the input and 2 candidates: 1 accepted and 1 rejected; from 6 to 5 rules.",
    ] {
        assert!(text.contains(needle), "`{needle}` not in\n{text}");
    }
    assert_in_order(&text, &SECTIONS);
    insta::assert_snapshot!("report_full@table2", text);
    // With a threshold on the mean reward (a Gymnasium preset's), solved means the mean
    // meets it, and the summary states both figures either way.
    let judged = |mean_reward: f64, format| {
        let mut ctx = ctx.clone();
        let outcome = ctx.outcome.as_mut().unwrap();
        let mut success = outcome.success;
        success.mean_reward = mean_reward;
        success.threshold = Some(5000.0);
        *outcome = OutcomeContext::new(outcome.greedy, success);
        report::report(&ctx, format, &Templates::embedded()).unwrap()
    };
    let md = report::TextFormat::Markdown;
    assert!(judged(5010.5, md).contains(
        "**Solved**: 97 of 100 seeded starts succeed, and the mean reward 5010.5 meets the threshold 5000.\n"
    ));
    assert!(judged(4900.25, md).contains(
        "**Partly solved**: 97 of 100 seeded starts succeed, but the mean reward 4900.25 misses the threshold 5000.\n"
    ));
    assert!(judged(4900.25, report::TextFormat::Text).contains(
        "PARTLY SOLVED: 97 of 100 seeded starts succeed, but the mean reward 4900.25 misses the threshold 5000\n"
    ));
}

/// The report's sections in the order it must have them: what was learned first.
const SECTIONS: [&str; 8] = [
    "## Summary",
    "## Rules",
    "In words:",
    "As a table:",
    "## Rule usage",
    "## Learning",
    "## Reduction",
    "## Settings",
];

/// Every needle occurs in `text`, each after the one before; `## Dimensions` comes last.
fn assert_in_order(text: &str, needles: &[&str]) {
    let mut at = 0;
    for needle in needles.iter().chain(&["## Dimensions"]) {
        let found = text[at..]
            .find(needle)
            .unwrap_or_else(|| panic!("`{needle}` not after byte {at} of\n{text}"));
        at += found + needle.len();
    }
}

#[test]
fn a_minimal_report_leaves_the_optional_sections_out() {
    let rb = load(&valid_fixture("tiny.frb"));
    let text = report::report(
        &ReportContext::new(&rb),
        report::TextFormat::Markdown,
        &Templates::embedded(),
    )
    .unwrap();
    for absent in [
        "## Rule usage",
        "## Learning",
        "## Reduction",
        "![partition",
    ] {
        assert!(!text.contains(absent), "{absent}");
    }
    assert!(text.contains("| rules | 2 |"), "{text}");
    assert!(text.contains("**Not judged**"), "{text}");
    for absent in ["Stop test:", "Strategy:", "## Policy surface"] {
        assert!(!text.contains(absent), "{absent}");
    }
}

/// A folder with one template file.
fn folder_with(name: &str, text: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(name), text).unwrap();
    dir
}

#[test]
fn a_folder_replaces_templates_by_name() {
    let dir = folder_with("table.txt.j2", "{{ rules|length }} rules in {{ name }}\n");
    let templates = Templates::with_overrides(dir.path()).unwrap();
    let rb = load(&valid_fixture("table2.frb"));
    let text = report::table(&rb, TableStyle::Names, TextFormat::Text, &templates).unwrap();
    assert_eq!(text, "5 rules in cart-pole, Table II\n");
    // The others are still the shipped ones.
    let labels = report::table(&rb, TableStyle::Labels, TextFormat::Text, &templates).unwrap();
    assert!(labels.starts_with("R#  shift"));
}

#[test]
fn an_unknown_variable_is_reported_with_template_and_line() {
    let dir = folder_with(
        "sentences.txt.j2",
        "{% for rule in rules %}\n{{ rule.number }}\n{{ rule.sentense }}\n{% endfor %}\n",
    );
    let templates = Templates::with_overrides(dir.path()).unwrap();
    let rb = load(&valid_fixture("table2.frb"));
    let err = report::sentences(&rb, &templates).unwrap_err();
    assert_eq!(err.kind(), friq::ErrorKind::Template);
    let file = dir.path().join("sentences.txt.j2");
    let text = err.to_string();
    assert!(
        text.starts_with(&format!(
            "{}:3:4: template `sentences.txt.j2`: undefined value",
            file.display()
        )),
        "{text}"
    );
    // The alternate form quotes the line.
    assert!(
        format!("{err:#}").contains("3 | {{ rule.sentense }}"),
        "{err:#}"
    );
}

#[test]
fn bad_syntax_is_reported_when_the_folder_is_loaded() {
    let dir = folder_with(
        "labels.md.j2",
        "# labels\n\n{% for rule in rules %}\n{{ rule.number }\n",
    );
    let err = Templates::with_overrides(dir.path())
        .err()
        .expect("a syntax error");
    let text = err.to_string();
    let file = dir.path().join("labels.md.j2");
    assert!(
        text.starts_with(&format!("{}:4:", file.display())),
        "{text}"
    );
    assert!(
        text.contains("template `labels.md.j2`: syntax error"),
        "{text}"
    );
}

#[test]
fn the_cli_prints_tables_and_sentences_and_reports_template_errors() {
    let table2 = "tests/fixtures/valid/table2.frb";
    let out = friq(&["table", "--labels", "--format", "md", table2]);
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.starts_with("| R# | shift | speed  | pole pos"),
        "{text}"
    );
    let out = friq(&["sentences", table2]);
    assert_eq!(out.status.code(), Some(0));
    assert_eq!(String::from_utf8_lossy(&out.stdout).lines().count(), 5);

    let dir = folder_with("table.txt.j2", "{{ nope }}\n");
    let out = friq(&["table", table2, "--templates", dir.path().to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("error: template `table.txt.j2`: undefined value"),
        "{err}"
    );
    assert!(err.contains("table.txt.j2:1:4"), "{err}");
}

mod folder {
    use std::path::{Path, PathBuf};

    use super::assert_in_order;
    use crate::cli::{friq, friq_ok, stderr};
    use crate::common::{images, root};
    use friq::report::{Templates, TextFormat};
    use friq::workflow::{ReportInputs as Inputs, write_report as write};

    /// `friq extract rulebases/pong.frb`: random serves, so the success rate is over 100
    /// different starts.
    fn extract_pong(dir: &Path) -> PathBuf {
        crate::pong::extract_folder(dir)
    }

    /// The number just before `word` in `text`.
    fn count_before(text: &str, word: &str) -> usize {
        let head = &text[..text
            .find(word)
            .unwrap_or_else(|| panic!("no `{word}` in {text}"))];
        head.trim_end().rsplit(' ').next().unwrap().parse().unwrap()
    }

    #[test]
    fn the_summary_states_what_the_evaluator_measures_and_the_surface_is_shown() {
        let dir = tempfile::tempdir().unwrap();
        let out = extract_pong(dir.path());
        let text = std::fs::read_to_string(out.join("report.md")).unwrap();
        assert_in_order(
            &text,
            &[
                "## Summary",
                "**Solved**: 100 of 100 seeded starts succeed.",
                "- Success rate: 100% (100 of 100 greedy episodes",
                "- Greedy run from the first start: ",
                "- Stop test: held after ",
                "- Strategy: min-q",
                "## Rules",
                "In words:",
                "As a table:",
                "## Policy surface",
                "## Rule usage",
                "## Learning",
                "## Reduction",
                "## Settings",
            ],
        );
        // The rate and interval are `friq evaluate`'s on the same starts (the file's seed).
        let reduced = out.join("reduced.frb");
        let json = friq_ok(&[
            "evaluate",
            reduced.to_str().unwrap(),
            "--episodes",
            "100",
            "--format",
            "json",
        ]);
        let e: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
        let low = 100.0 * e["success_interval"][0].as_f64().unwrap();
        let line = format!(
            "{} of 100 greedy episodes of at most {} steps from the starts of seed {}; 95% Wilson interval {low:.1}% .. 100%)",
            e["successes"], e["max_steps"], e["seed"]
        );
        assert!(text.contains(&line), "`{line}` not in\n{text}");
        // The surface is drawn and referenced.
        let pictures = images(&text);
        assert!(
            pictures.contains(&"surface.svg".to_string()),
            "{pictures:?}"
        );
        let svg = std::fs::read_to_string(out.join("surface.svg")).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("greedy move at "),
            "{svg:.200}"
        );
        // One count of accepted and rejected candidates in the report, the plot and the log.
        let accepted = count_before(&text, "accepted and");
        let rejected = count_before(&text, "rejected;");
        let plot = std::fs::read_to_string(out.join("reduction.svg")).unwrap();
        let title = format!("{accepted} accepted, {rejected} rejected");
        assert!(plot.contains(&title), "`{title}` not in the plot");
        let log = friq::logs::ReductionLog::read(&out.join("reduced.reduce.csv")).unwrap();
        assert_eq!(
            log.trials.len(),
            accepted + rejected + 1,
            "the input is trial 1"
        );
        let accepted_lines = log.trials.iter().filter(|t| t.accepted).count();
        assert_eq!(
            accepted_lines,
            accepted + 1,
            "the input's line says accepted too"
        );

        // `report_episodes` sets how many starts the rate is over.
        let text = std::fs::read_to_string(&reduced).unwrap();
        let twenty = dir.path().join("twenty.frb");
        std::fs::write(
            &twenty,
            text.replacen("settings {\n", "settings {\n    report_episodes = 20\n", 1),
        )
        .unwrap();
        let rep = dir.path().join("rep20");
        friq_ok(&[
            "report",
            twenty.to_str().unwrap(),
            "-o",
            rep.to_str().unwrap(),
        ]);
        let text = std::fs::read_to_string(rep.join("report.md")).unwrap();
        assert!(
            text.contains("(20 of 20 greedy episodes of at most 760 steps"),
            "{text}"
        );
    }

    #[test]
    fn the_report_is_the_same_on_any_thread_count() {
        let dir = tempfile::tempdir().unwrap();
        let out = extract_pong(dir.path());
        let reduced = out.join("reduced.frb");
        let folders: Vec<PathBuf> = ["1", "3"]
            .iter()
            .map(|n| {
                let rep = dir.path().join(format!("rep{n}"));
                let o = std::process::Command::new(env!("CARGO_BIN_EXE_friq"))
                    .args(["report", reduced.to_str().unwrap(), "-o"])
                    .arg(&rep)
                    .env("RAYON_NUM_THREADS", n)
                    .output()
                    .unwrap();
                assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
                rep
            })
            .collect();
        let mut names: Vec<String> = std::fs::read_dir(&folders[0])
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert!(names.contains(&"surface.svg".to_string()), "{names:?}");
        for name in names {
            assert_eq!(
                std::fs::read(folders[0].join(&name)).unwrap(),
                std::fs::read(folders[1].join(&name)).unwrap(),
                "{name} differs"
            );
        }
    }

    #[test]
    fn a_train_whose_stop_test_cannot_hold_exits_1_keeps_its_output_and_reports_not_solved() {
        let dir = tempfile::tempdir().unwrap();
        let learned = dir.path().join("short.frb");
        let l = learned.to_str().unwrap();
        let o = friq(&[
            "train",
            "rulebases/cartpole.frb",
            "-o",
            l,
            "--max-episodes",
            "3",
            "--quiet",
        ]);
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        let err = stderr(&o);
        assert!(
            err.contains("not solved: the stop test never held in 3 episodes (`max_episodes` = 3)"),
            "{err}"
        );
        assert!(err.contains("the greedy run fails"), "{err}");
        // Written all the same: the rules and the log, which report reads.
        assert_eq!(crate::common::load(&learned).rules.len(), 53);
        let rep = dir.path().join("rep");
        friq_ok(&["report", l, "-o", rep.to_str().unwrap()]);
        let text = std::fs::read_to_string(rep.join("report.md")).unwrap();
        for needle in [
            "**Not solved** from the fixed start.",
            "- Success rate: 0%. The start is fixed",
            "- Greedy run from the first start: 32 steps, reward -16206.9, no success.",
            "- Stop test: did not hold in 3 of at most 3 construction episodes.",
        ] {
            assert!(text.contains(needle), "`{needle}` not in\n{text}");
        }
        assert!(!text.contains("- Strategy:"), "not reduced: {text}");

        // Reducing it warns first; a passing input does not.
        let o = friq(&[
            "reduce",
            l,
            "-o",
            dir.path().join("r.frb").to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let err = stderr(&o);
        assert!(
            err.starts_with(&format!(
                "warning: `{l}` already fails: its greedy run ends after 32 steps with reward -16206.9, not above `success_above` = 0"
            )),
            "{err}"
        );
        let o = friq_ok(&[
            "reduce",
            "tests/fixtures/valid/table2.frb",
            "-o",
            dir.path().join("t.frb").to_str().unwrap(),
        ]);
        assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    }

    #[test]
    fn a_trained_rulebase_reports_usage_learning_and_every_plot() {
        let seed = friq::load(&root().join("rulebases/mountaincar.frb")).unwrap();
        let (learned, _) =
            friq::unstable::learn::train(&seed, friq::unstable::learn::Backend::Cached).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let rb_path = dir.path().join("mc.frb");
        std::fs::write(&rb_path, friq::print(&learned)).unwrap();
        let usage = friq::unstable::usage::measure(&learned, None).unwrap();
        // Every normalised weight vector sums to 1, and every choice has one decisive rule.
        let total: f64 = usage.weight.iter().sum();
        let actions = learned.action.terms.len() as f64;
        approx::assert_relative_eq!(
            total,
            usage.selections as f64 * actions,
            max_relative = 1e-9
        );
        assert_eq!(usage.decisive.iter().sum::<usize>(), usage.selections);
        assert_eq!(usage.selections, usage.outcome.steps + 1);

        let out = dir.path().join("report");
        let inputs = Inputs {
            usage: true,
            ..Inputs::default()
        };
        let path = write(
            &learned,
            &out,
            TextFormat::Markdown,
            &Templates::embedded(),
            &inputs,
        )
        .unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("## Rule usage"), "{text}");
        let pictures = images(&text);
        assert_eq!(
            pictures.len(),
            4,
            "one partition plot per dimension and the surface: {pictures:?}"
        );
        for p in pictures {
            assert!(out.join(&p).is_file(), "{p} is referenced but missing");
        }
        let txt = write(
            &learned,
            &out,
            TextFormat::Text,
            &Templates::embedded(),
            &inputs,
        )
        .unwrap();
        assert!(std::fs::read_to_string(txt).unwrap().contains("Rule usage"));
    }

    #[test]
    fn report_command_finds_the_training_log() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("mc.frb");
        crate::cli::friq_ok(&[
            "train",
            "rulebases/mountaincar.frb",
            "-o",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        let rep = dir.path().join("rep");
        crate::cli::friq_ok(&["report", out.to_str().unwrap(), "-o", rep.to_str().unwrap()]);
        let text = std::fs::read_to_string(rep.join("report.md")).unwrap();
        assert!(text.contains("## Learning"), "{text}");
        assert!(text.contains("![learning curve](learning.svg)"));
        assert!(rep.join("learning.svg").is_file());
    }
}

#[test]
fn a_team_s_learning_counts_its_episodes_not_its_log_lines() {
    // Parallel agents log a line per round (docs/friq-spec.md 9): 200 episodes in 2 lines,
    // each a round's mean.
    let rb = load(&valid_fixture("table2.frb"));
    let mut ctx = ReportContext::new(&rb);
    let text = "episode,steps,reward,rules,max_dq,seconds\n100,40,-120,60,30,0.2\n200,114,-40.5,775,12,0.4\n";
    let log = TrainingLog::parse(&Source::new("team.log.csv", text)).unwrap();
    ctx.learning = Some(LearningContext::new(&log, None));
    let md = report::report(&ctx, report::TextFormat::Markdown, &Templates::embedded()).unwrap();
    assert!(md.contains(
        "200 episodes of parallel agents in 2 rounds; the last round's episodes ran 114 steps on \
         average for a mean reward of -40.5 and left 775 rules.\n"
    ), "{md}");
    let txt = report::report(&ctx, report::TextFormat::Text, &Templates::embedded()).unwrap();
    assert!(txt.contains(
        "Learning: 200 episodes of parallel agents in 2 rounds; the last round's episodes ran 114 \
         steps on average for a mean reward of -40.5 with 775 rules.\n"
    ), "{txt}");
}
