//! `friq extract`: the whole job on every shipped seed, and what a user compares afterwards.

use crate::cli::{friq, friq_ok};
use crate::common::{images, load, shipped_rulebases};
use friq::diff::{RuleChange, compare};

#[test]
fn extract_runs_the_whole_job_on_every_seed() {
    for seed in shipped_rulebases() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("run");
        let o = friq(&[
            "extract",
            seed.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        // Exit 1 is the verdict that the reduced rules fail everywhere; the folder is whole.
        let err = String::from_utf8_lossy(&o.stderr);
        match o.status.code() {
            Some(0) => {}
            Some(1) => assert!(err.contains("not solved: "), "{}: {err}", seed.display()),
            c => panic!("{}: exit {c:?}: {err}", seed.display()),
        }
        let reduced = load(&out.join("reduced.frb"));
        let learned = load(&out.join("learned.frb"));
        assert!(reduced.rules.len() < learned.rules.len());
        let report = std::fs::read_to_string(out.join("report.md")).unwrap();
        // The reduced rules, as both tables and sentences.
        let rows = report
            .lines()
            .filter(|l| l.starts_with("| ") && l.contains(" | "))
            .count();
        assert!(
            rows >= 2 * reduced.rules.len(),
            "{}: tables of {} rules",
            seed.display(),
            reduced.rules.len()
        );
        let sentences = report
            .lines()
            .filter(|l| l.contains(". If ") || l.contains(". In any state"))
            .count();
        assert_eq!(sentences, reduced.rules.len(), "{}", seed.display());
        for section in [
            "## Rule usage",
            "## Learning",
            "## Reduction",
            "constructed",
        ] {
            assert!(report.contains(section), "{}: no {section}", seed.display());
        }
        let pictures = images(&report);
        // A partition per dimension, the learning curve, the reduction history and the surface.
        assert_eq!(
            pictures.len(),
            reduced.antecedent_dims() + 3,
            "{pictures:?}"
        );
        for p in pictures {
            assert!(
                out.join(&p).is_file(),
                "{}: {p} is referenced but missing",
                seed.display()
            );
        }
        for f in ["learned.log.csv", "reduced.reduce.csv"] {
            assert!(out.join(f).is_file(), "{f}");
        }
    }
}

#[test]
fn diff_of_learned_and_reduced_lists_exactly_the_removed_rules() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cp");
    friq_ok(&[
        "extract",
        "rulebases/cartpole.frb",
        "-o",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let learned = load(&out.join("learned.frb"));
    let reduced = load(&out.join("reduced.frb"));
    let d = compare(&learned, &reduced, 1e-9);
    let removed: Vec<usize> = d
        .rules
        .iter()
        .map(|c| match c {
            RuleChange::Removed { a, .. } => *a,
            other => panic!("only removals expected, got {other:?}"),
        })
        .collect();
    let kept: Vec<usize> = (1..=learned.rules.len())
        .filter(|i| !removed.contains(i))
        .collect();
    assert_eq!(kept.len(), reduced.rules.len());
    for (i, r) in kept.iter().zip(&reduced.rules) {
        assert!(learned.rules[i - 1].same_position(r) && learned.rules[i - 1].q == r.q);
    }
    assert!(d.settings.is_empty() && d.dimensions.is_empty(), "{d:?}");
    let cli = friq(&[
        "diff",
        out.join("learned.frb").to_str().unwrap(),
        out.join("reduced.frb").to_str().unwrap(),
    ]);
    assert_eq!(cli.status.code(), Some(1));
    let same = friq(&[
        "diff",
        out.join("reduced.frb").to_str().unwrap(),
        out.join("reduced.frb").to_str().unwrap(),
    ]);
    assert_eq!(same.status.code(), Some(0));
}

#[test]
fn paper_rules_with_tolerance_inf() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cp");
    friq_ok(&[
        "extract",
        "rulebases/cartpole.frb",
        "-o",
        out.to_str().unwrap(),
        "--set",
        "reduction_tolerance=inf",
        "--quiet",
    ]);
    let table = friq(&[
        "table",
        out.join("reduced.frb").to_str().unwrap(),
        "--labels",
    ]);
    insta::assert_snapshot!(String::from_utf8_lossy(&table.stdout));
    let sentences = friq(&["sentences", out.join("reduced.frb").to_str().unwrap()]);
    insta::assert_snapshot!(String::from_utf8_lossy(&sentences.stdout));
}

#[test]
fn the_same_seed_gives_the_same_folder() {
    let dir = tempfile::tempdir().unwrap();
    let runs: Vec<std::path::PathBuf> =
        (0..2).map(|i| dir.path().join(format!("run{i}"))).collect();
    for out in &runs {
        friq_ok(&[
            "extract",
            "rulebases/mountaincar.frb",
            "-o",
            out.to_str().unwrap(),
            "--quiet",
        ]);
    }
    for f in [
        "learned.frb",
        "reduced.frb",
        "reduced.reduce.csv",
        "report.md",
        "position.svg",
        "learning.svg",
        "reduction.svg",
    ] {
        assert_eq!(
            std::fs::read(runs[0].join(f)).unwrap(),
            std::fs::read(runs[1].join(f)).unwrap(),
            "{f} differs"
        );
    }
}

#[test]
fn snapshots_of_what_users_read_for_the_benchmarks() {
    for bench in ["cartpole", "mountaincar"] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join(bench);
        let seed = format!("rulebases/{bench}.frb");
        friq_ok(&["extract", &seed, "-o", out.to_str().unwrap(), "--quiet"]);
        let reduced = out.join("reduced.frb");
        let learned = out.join("learned.frb");
        let r = reduced.to_str().unwrap();
        for (what, args) in [
            ("table", vec!["table", r]),
            ("labels", vec!["table", r, "--labels"]),
            ("sentences", vec!["sentences", r]),
        ] {
            let o = friq_ok(&args);
            insta::assert_snapshot!(
                format!("{what}@{bench}"),
                String::from_utf8_lossy(&o.stdout)
            );
        }
        let diff = friq(&["diff", learned.to_str().unwrap(), r]);
        assert_eq!(diff.status.code(), Some(1));
        // The file names are temporary; the rest is what a user reads.
        let text =
            String::from_utf8_lossy(&diff.stdout).replace(&dir.path().display().to_string(), "DIR");
        insta::assert_snapshot!(format!("diff@{bench}"), text);
        let report = std::fs::read_to_string(out.join("report.md")).unwrap();
        insta::assert_snapshot!(format!("report@{bench}"), report);
    }
}
