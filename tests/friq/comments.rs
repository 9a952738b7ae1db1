//! Every comment survives every command that writes a rule file (issue 19, item 7): `fmt
//! --write`, `import` of the YAML, JSON and csv twins, `train` and `reduce` (whose removed
//! rules take their own comments with them).

use std::path::Path;

use crate::cli::{friq, friq_ok, stderr};
use crate::common::root;

/// `rulebases/mountaincar.frb` with a numbered comment above every line and at the end of
/// every line (its strings are on one line each), and one after the last.
fn commented(dir: &Path) -> (std::path::PathBuf, Vec<String>) {
    let text = std::fs::read_to_string(root().join("rulebases/mountaincar.frb")).unwrap();
    let mut out = String::new();
    let mut notes = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let (above, after) = (format!("note {i} above"), format!("note {i} after"));
        out.push_str(&format!("# {above}\n"));
        notes.push(above);
        if line.trim().is_empty() || line.trim_start().starts_with('#') {
            out.push_str(&format!("{line}\n"));
        } else {
            out.push_str(&format!("{line}  # {after}\n"));
            notes.push(after);
        }
    }
    out.push_str("# note at the end\n");
    notes.push("note at the end".into());
    let file = dir.join("commented.frb");
    std::fs::write(&file, out).unwrap();
    (file, notes)
}

/// The notes missing from a written file.
fn missing(file: &Path, notes: &[String]) -> Vec<String> {
    let text = std::fs::read_to_string(file).unwrap();
    notes
        .iter()
        .filter(|n| !text.lines().any(|l| l.trim_start() == format!("# {n}")))
        .cloned()
        .collect()
}

#[test]
fn comments_survive_every_rule_file_writer() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let (seed, notes) = commented(dir);
    let s = seed.to_str().unwrap();
    let path = |name: &str| dir.join(name).to_str().unwrap().to_string();

    let formatted = dir.join("formatted.frb");
    std::fs::copy(&seed, &formatted).unwrap();
    friq_ok(&["fmt", "--write", formatted.to_str().unwrap()]);
    assert_eq!(
        missing(&formatted, &notes),
        Vec::<String>::new(),
        "fmt --write"
    );
    let again = friq_ok(&["fmt", "--check", formatted.to_str().unwrap()]);
    assert!(
        again.status.success(),
        "fmt --write writes the canonical form"
    );

    for format in ["yaml", "json", "csv"] {
        let twin = path(&format!("twin.{format}"));
        friq_ok(&["export", s, "--format", format, "-o", &twin]);
        let back = path(&format!("from-{format}.frb"));
        let mut args = vec!["import", twin.as_str(), "-o", back.as_str()];
        if format == "csv" {
            args.extend(["--like", s]);
        }
        friq_ok(&args);
        assert_eq!(
            missing(Path::new(&back), &notes),
            Vec::<String>::new(),
            "import {format}"
        );
    }

    let learned = path("learned.frb");
    let o = friq(&["train", s, "-o", &learned, "--max-episodes", "1", "--quiet"]);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", stderr(&o));
    assert_eq!(
        missing(Path::new(&learned), &notes),
        Vec::<String>::new(),
        "train"
    );

    // A reduction removes rules, and each takes its comments along; the others stay.
    let reduced = path("reduced.frb");
    let o = friq(&[
        "reduce",
        &learned,
        "--strategy",
        "min-q",
        "-o",
        &reduced,
        "--quiet",
    ]);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", stderr(&o));
    let seed_text = std::fs::read_to_string(&seed).unwrap();
    let rule_notes: Vec<String> = seed_text
        .lines()
        .filter(|l| l.starts_with("if "))
        .flat_map(|l| {
            let n = l
                .split("# note ")
                .nth(1)
                .unwrap()
                .split(' ')
                .next()
                .unwrap();
            [format!("note {n} above"), format!("note {n} after")]
        })
        .collect();
    let lost = missing(Path::new(&reduced), &notes);
    assert!(
        lost.iter().all(|n| rule_notes.contains(n)),
        "reduce lost comments of no rule: {lost:?}"
    );
}

/// A line of a multi-line string that starts with `#` is text: `fmt --write` keeps the file
/// as it is (it used to read the line as a comment of the next term too, and grow by one line
/// per run).
#[test]
fn fmt_keeps_a_hash_line_inside_a_string() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("string.frb");
    let text = std::fs::read_to_string(root().join("rulebases/mountaincar.frb")).unwrap();
    let text = text.replace(
        "phrase \"at the far left wall\"",
        "phrase \"at the far\n# left wall\"",
    );
    assert!(text.contains("\n# left wall\""));
    std::fs::write(&file, &text).unwrap();
    friq_ok(&["fmt", "--write", file.to_str().unwrap()]);
    let once = std::fs::read_to_string(&file).unwrap();
    friq_ok(&["fmt", "--write", file.to_str().unwrap()]);
    let twice = std::fs::read_to_string(&file).unwrap();
    assert_eq!(once.matches("# left wall").count(), 1, "{once}");
    assert_eq!(once, twice, "fmt --write is idempotent");
    let json = friq_ok(&["export", file.to_str().unwrap(), "--format", "json"]);
    let json = crate::cli::stdout(&json);
    assert!(
        json.contains(r#""phrase": "at the far\n# left wall""#),
        "{json}"
    );
}
