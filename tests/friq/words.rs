//! The words rules are read with: each rule's action against the other actions at its own
//! position (docs/friq-spec.md 9 "Words for rules"), the absolute quality words on request,
//! and values between terms named by the nearest term with a hedge.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::cli::{friq_ok, stdout};
use crate::common::{load, reference_dir, valid_fixture};
use friq::report::{Rank, RuleBaseContext};

/// The reference's 110 mountain-car rules reduced by MIN_Q: the 28 rules of the issue.
fn mountain_car_28(dir: &Path) -> PathBuf {
    let learned = dir.join("mc110.frb");
    let table = reference_dir().join("frirl_example_mountaincar.frirlrb.txt");
    friq_ok(&[
        "import",
        table.to_str().unwrap(),
        "--like",
        "rulebases/mountaincar.frb",
        "-o",
        learned.to_str().unwrap(),
    ]);
    reduce(&learned, "min-q", &dir.join("mc28.frb"))
}

/// `friq reduce INPUT --strategy STRATEGY -o OUT`; returns OUT.
fn reduce(input: &Path, strategy: &str, out: &Path) -> PathBuf {
    friq_ok(&[
        "reduce",
        input.to_str().unwrap(),
        "--strategy",
        strategy,
        "-o",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    out.to_path_buf()
}

/// The action the greedy episode took at each quantised state it visited, from `run --trace`.
fn greedy_actions(rb: &Path, dir: &Path) -> HashMap<(u64, u64), f64> {
    let trace = dir.join("trace.csv");
    friq_ok(&[
        "run",
        rb.to_str().unwrap(),
        "--trace",
        trace.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(trace).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (p, v, a) = (
        col("position_quantized"),
        col("velocity_quantized"),
        col("push"),
    );
    let mut taken = HashMap::new();
    for line in lines {
        let cells: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        let previous = taken.insert((cells[p].to_bits(), cells[v].to_bits()), cells[a]);
        // A greedy policy takes one action per state.
        assert!(previous.is_none_or(|x| x == cells[a]), "{line}");
    }
    taken
}

#[test]
fn mountain_car_rules_read_against_the_greedy_action_at_their_position() {
    let dir = tempfile::tempdir().unwrap();
    let reduced = mountain_car_28(dir.path());
    let rb = load(&reduced);
    assert_eq!(rb.rules.len(), 28);
    let ctx = RuleBaseContext::new(&rb);
    let taken = greedy_actions(&reduced, dir.path());
    let mut checked = 0;
    for (rule, words) in rb.rules.iter().zip(&ctx.rules) {
        let standing = words
            .standing
            .as_ref()
            .expect("every position has an answer");
        let key = (rule.states[0].to_bits(), rule.states[1].to_bits());
        let Some(&action) = taken.get(&key) else {
            continue;
        };
        checked += 1;
        let term = rb.action.term_at(action).unwrap();
        match standing.rank {
            Rank::Best => assert_eq!(action, rule.action, "rule {}", words.number),
            Rank::Worse => {
                assert_ne!(action, rule.action, "rule {}", words.number);
                assert_eq!(standing.rivals, [term.display_label()]);
                assert_eq!(
                    standing.label,
                    format!("worse than {}", term.display_label())
                );
            }
            Rank::Tied => panic!("rule {} ties, no q does here", words.number),
        }
    }
    assert!(checked >= 10, "only {checked} rule positions were visited");

    // Every rule the greedy run follows read "bad" with the absolute words.
    let path = reduced.to_str().unwrap();
    let relative = stdout(&friq_ok(&["sentences", path]));
    insta::assert_snapshot!("mountain_car_28_sentences", relative);
    let absolute = stdout(&friq_ok(&["sentences", "--words", "absolute", path]));
    assert_eq!(
        absolute
            .matches("is a bad idea: do something else.")
            .count(),
        22
    );
    assert!(!absolute.contains("best action here"), "{absolute}");
    assert_eq!(relative.matches("is the best action here.").count(), 12);
    let labels = stdout(&friq_ok(&["table", "--labels", path]));
    insta::assert_snapshot!("mountain_car_28_labels", labels);
    let old = stdout(&friq_ok(&[
        "table", "--labels", "--words", "absolute", path,
    ]));
    assert!(
        old.contains("slightly bad") && !old.contains("best here"),
        "{old}"
    );
}

#[test]
fn values_between_terms_read_as_the_nearest_term_with_a_hedge() {
    // The example: 0.75 and 0.0625 are no terms of cart-pole's shift and speed.
    let text = std::fs::read_to_string(valid_fixture("table2.frb")).unwrap();
    let rules = text.find("\nif ").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("between.frb");
    let body = format!(
        "{}\n{}\n{}\n",
        &text[..rules],
        "if shift is 0.75 and speed is 0.0625 then right10 (q = 1)",
        "if shift is 0 and speed is 0.5 and pole is 0.13 then 0.35 (q = -1)",
    );
    std::fs::write(&file, body).unwrap();
    let out = stdout(&friq_ok(&["sentences", file.to_str().unwrap()]));
    assert!(
        out.contains(
            "1. If the cart is about to the right of the center and it is about not moving then"
        ),
        "{out}"
    );
    assert!(
        out.contains(
            "2. If the cart is between to the left and to the right of the center and it is between \
             not moving and moving to the right and the pole is between to the right and well to the \
             right then something like go to the right slowly is"
        ),
        "{out}"
    );
}

#[test]
fn k_means_centroids_read_without_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let cp182 = crate::cli::reference_cartpole(dir.path());
    let out = reduce(
        &cp182,
        "kmeans-build-centroid",
        &dir.path().join("centroids.frb"),
    );
    let rb = load(&out);
    let off_grid = rb
        .rules
        .iter()
        .filter(|r| {
            let values = r.states.iter().zip(&rb.states);
            values
                .into_iter()
                .any(|(v, d)| !v.is_nan() && d.term_at(*v).is_none())
        })
        .count();
    assert!(off_grid > 10, "{off_grid} rules off the grid");
    let text = stdout(&friq_ok(&["sentences", out.to_str().unwrap()]));
    for line in text.lines() {
        let (_, sentence) = line.split_once(". ").unwrap();
        assert!(!sentence.contains(char::is_numeric), "{line}");
    }
    insta::assert_snapshot!("kmeans_centroid_sentences", text);
}

/// Issue 24 item 10: two distinct rules that would read alike ("about right" for 0.3 and
/// 0.35 of the tiny fixture's position) get the numbers in brackets, and the number is as
/// precise as it must be for them to differ; a rule read alike by nothing keeps its hedge.
#[test]
fn distinct_rules_never_read_as_the_same_sentence() {
    let text = std::fs::read_to_string(valid_fixture("tiny.frb")).unwrap()
        + "if position is 0.3 and velocity is slow then left (q = -1)\n\
           if position is 0.35 and velocity is slow then left (q = 2)\n\
           if position is 0.3000001 and velocity is fast then left (q = 3)\n\
           if position is 0.3000002 and velocity is fast then left (q = 4)\n\
           if position is 0.3 and velocity is fast then right (q = 5)\n";
    let rb = friq::parse_str("alike.frb", &text).unwrap_or_else(|d| panic!("{d:#}"));
    let ctx = RuleBaseContext::new(&rb);
    let reads: Vec<String> = ctx
        .rules
        .iter()
        .map(|r| format!("{} then {:?}", r.conditions.join(" and "), r.action.clause))
        .collect();
    for (i, a) in reads.iter().enumerate() {
        for b in &reads[i + 1..] {
            assert_ne!(a, b, "two rules read alike: {reads:#?}");
        }
    }
    let position = |i: usize| ctx.rules[i].conditions[0].clone();
    assert_eq!(position(2), "position is about right (0.3)");
    assert_eq!(position(3), "position is about right (0.35)");
    assert_eq!(position(4), "position is about right (0.3000001)");
    assert_eq!(position(5), "position is about right (0.3000002)");
    assert_eq!(
        position(6),
        "position is about right",
        "nothing else reads like it"
    );
}
