//! The `friq` binary: exit codes, outputs, and that inputs are never overwritten unasked.

use std::path::Path;
use std::process::{Command, Output};

use crate::common::{reference_dir, root};

pub fn friq(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_friq"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("the friq binary runs")
}

/// Run friq and require success, showing its stderr otherwise.
pub fn friq_ok(args: &[&str]) -> Output {
    let o = friq(args);
    assert_eq!(o.status.code(), Some(0), "friq {args:?}: {}", stderr(&o));
    o
}

/// Run a `friq train` whose stop test cannot hold (too few episodes): it writes its files and
/// exits 1, saying so.
pub fn friq_unsolved(args: &[&str]) -> Output {
    let o = friq(args);
    assert_eq!(o.status.code(), Some(1), "friq {args:?}: {}", stderr(&o));
    assert!(stderr(&o).contains("not solved: "), "{}", stderr(&o));
    o
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn check_exit_codes() {
    let ok = friq(&[
        "check",
        "rulebases/cartpole.frb",
        "rulebases/mountaincar.frb",
        "rulebases/acrobot.frb",
    ]);
    assert_eq!(ok.status.code(), Some(0), "{}", stderr(&ok));
    assert!(
        stdout(&ok).contains("rulebases/cartpole.frb: ok: 4 state dimensions"),
        "{}",
        stdout(&ok)
    );
    assert!(
        stdout(&ok).contains("32 rules, grid of 2268 points"),
        "{}",
        stdout(&ok)
    );
    let bad = friq(&["check", "tests/fixtures/diagnostics/unknown_term.frb"]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(
        stderr(&bad).contains("unknown_term.frb:41:38"),
        "{}",
        stderr(&bad)
    );
    assert!(stderr(&bad).contains("did you mean `fast`?"));
    let missing = friq(&["check", "no/such/file.frb"]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(
        stderr(&missing).contains("cannot read `no/such/file.frb`"),
        "{}",
        stderr(&missing)
    );
    assert_eq!(friq(&["check", "--no-such-flag"]).status.code(), Some(2));
}

#[test]
fn fmt_check_write_and_stdout() {
    let dir = tempfile::tempdir().unwrap();
    let messy = dir.path().join("messy.frb");
    let canonical =
        std::fs::read_to_string(root().join("tests/fixtures/valid/variants.frb")).unwrap();
    std::fs::write(&messy, canonical.replace("    universe", "  universe")).unwrap();
    let p = messy.to_str().unwrap();
    assert_eq!(
        friq(&["fmt", "--check", "rulebases/cartpole.frb"])
            .status
            .code(),
        Some(0)
    );
    let check = friq(&["fmt", "--check", p]);
    assert_eq!(check.status.code(), Some(1));
    assert!(stdout(&check).contains("not in canonical form"));
    let before = std::fs::read(&messy).unwrap();
    let printed = friq(&["fmt", p]);
    assert_eq!(printed.status.code(), Some(0));
    assert_eq!(
        std::fs::read(&messy).unwrap(),
        before,
        "fmt without --write leaves the file alone"
    );
    assert_eq!(friq(&["fmt", "--write", p]).status.code(), Some(0));
    assert_eq!(std::fs::read_to_string(&messy).unwrap(), stdout(&printed));
    assert_eq!(friq(&["fmt", "--check", p]).status.code(), Some(0));
    assert_eq!(
        friq(&["fmt", "tests/fixtures/diagnostics/nan_number.frb"])
            .status
            .code(),
        Some(2)
    );
}

#[test]
fn export_and_import_commands() {
    let dir = tempfile::tempdir().unwrap();
    let yaml = dir.path().join("cp.yaml");
    let back = dir.path().join("cp.frb");
    assert_eq!(
        friq(&[
            "export",
            "rulebases/cartpole.frb",
            "--format",
            "yaml",
            "-o",
            yaml.to_str().unwrap()
        ])
        .status
        .code(),
        Some(0)
    );
    assert_eq!(
        friq(&[
            "import",
            yaml.to_str().unwrap(),
            "-o",
            back.to_str().unwrap()
        ])
        .status
        .code(),
        Some(0)
    );
    assert_eq!(
        std::fs::read(&back).unwrap(),
        std::fs::read(root().join("rulebases/cartpole.frb")).unwrap()
    );
    let no_seed = friq(&["import", "tests/fixtures/valid/tiny.frb"]);
    assert_eq!(no_seed.status.code(), Some(2));
    assert!(stderr(&no_seed).contains("--like"), "{}", stderr(&no_seed));
}

pub fn reference_cartpole(dir: &Path) -> std::path::PathBuf {
    let reference = reference_dir();
    let out = dir.join("cp182.frb");
    let table = reference.join("frirl_example_cartpole.frirlrb.txt");
    let o = friq(&[
        "import",
        table.to_str().unwrap(),
        "--like",
        "rulebases/cartpole.frb",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    out
}

#[test]
fn infer_answers_a_state_a_point_and_a_batch() {
    let dir = tempfile::tempdir().unwrap();
    let rb = reference_cartpole(dir.path());
    let rb = rb.to_str().unwrap();
    let at = friq(&["infer", rb, "--at", "shift=1,speed=0,pole=0.05,fall=-1"]);
    assert_eq!(at.status.code(), Some(0), "{}", stderr(&at));
    let text = stdout(&at);
    assert!(text.contains("best action: right10"), "{text}");
    assert!(text.contains("rules carrying the answer"), "{text}");
    // Only rules that visibly contribute are listed, unless asked for all.
    assert!(!text.contains(" 0.0000  "), "{text}");
    let all = friq(&[
        "infer",
        rb,
        "--at",
        "shift=1,speed=0,pole=0.05,fall=-1",
        "--all-rules",
        "--top",
        "100",
    ]);
    assert!(stdout(&all).contains(" 0.0000  "), "{}", stdout(&all));
    // A rule position is an exact hit: the answer is that rule's own q (docs/friq-spec.md 2.9).
    let parsed = friq::load(Path::new(rb)).unwrap();
    let r = &parsed.rules[40];
    let at_rule = format!(
        "shift={},speed={},pole={},fall={},force={}",
        r.states[0], r.states[1], r.states[2], r.states[3], r.action
    );
    let json = friq(&["infer", rb, "--at", &at_rule, "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(v["q"].as_f64().unwrap().to_bits(), r.q.to_bits());
    assert_eq!(v["rules"][0]["rule"], 41);
    assert_eq!(v["rules"][0]["weight"], 1.0);
    let queries = dir.path().join("q.csv");
    std::fs::write(
        &queries,
        "shift,speed,pole,fall\n1,0,0.05,-1\nleft,stands,upright,right\n",
    )
    .unwrap();
    let batch = friq(&["infer", rb, "--csv", queries.to_str().unwrap()]);
    assert_eq!(batch.status.code(), Some(0), "{}", stderr(&batch));
    let lines: Vec<String> = stdout(&batch).lines().map(str::to_string).collect();
    assert_eq!(lines.len(), 3);
    // The query, q per action, and the best action (the same as `--at` gave).
    assert!(
        lines[0].starts_with("shift,speed,pole,fall,left10,left9,"),
        "{}",
        lines[0]
    );
    assert!(lines[0].ends_with(",right10,best"), "{}", lines[0]);
    assert!(lines[1].starts_with("1,0,0.05,-1,"), "{}", lines[1]);
    assert!(lines[1].ends_with(",right10"), "{}", lines[1]);
    assert_eq!(lines[1].split(',').count(), 4 + 21 + 1);
    let bad = friq(&["infer", rb, "--at", "shift=1,sped=0,pole=0,fall=1"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        stderr(&bad).contains("did you mean `speed`?"),
        "{}",
        stderr(&bad)
    );
    let missing = friq(&["infer", rb, "--at", "shift=1"]);
    assert!(
        stderr(&missing).contains("no value for `speed`"),
        "{}",
        stderr(&missing)
    );
}

#[test]
fn general_and_fast_paths_agree_on_the_reference_rulebase() {
    let dir = tempfile::tempdir().unwrap();
    let rb = reference_cartpole(dir.path());
    let rb = rb.to_str().unwrap();
    let queries = dir.path().join("q.csv");
    let mut text = String::from("shift,speed,pole,fall\n");
    for i in 0..50 {
        let f = i as f64;
        text.push_str(&format!(
            "{},{},{},{}\n",
            (f * 0.37).sin() * 2.0,
            (f * 0.11).cos(),
            (f * 0.05).sin() * 0.3,
            f * 0.1 - 2.5
        ));
    }
    std::fs::write(&queries, text).unwrap();
    let general = friq(&[
        "infer",
        rb,
        "--csv",
        queries.to_str().unwrap(),
        "--path",
        "general",
    ]);
    let fast = friq(&[
        "infer",
        rb,
        "--csv",
        queries.to_str().unwrap(),
        "--path",
        "fast",
    ]);
    assert_eq!(general.status.code(), Some(0));
    assert_eq!(stdout(&general), stdout(&fast));
}

#[test]
fn completions_are_generated() {
    let o = friq(&["completions", "bash"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stdout(&o).contains("friq"));
}

#[test]
fn outputs_never_overwrite_inputs_and_write_through_links() {
    let dir = tempfile::tempdir().unwrap();
    let seed = dir.path().join("seed.frb");
    std::fs::copy(root().join("rulebases/mountaincar.frb"), &seed).unwrap();
    let before = std::fs::read(&seed).unwrap();
    let s = seed.to_str().unwrap();
    for args in [
        vec!["train", s, "-o", s, "--quiet"],
        vec!["reduce", s, "-o", s, "--quiet"],
        vec!["export", s, "--format", "yaml", "-o", s],
        vec!["table", s, "-o", s],
    ] {
        let o = friq(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(
            stderr(&o).contains("is the input"),
            "{args:?}: {}",
            stderr(&o)
        );
        assert_eq!(
            std::fs::read(&seed).unwrap(),
            before,
            "{args:?} changed its input"
        );
    }
    // `fmt --write` through a symbolic link rewrites the file it points to.
    #[cfg(unix)]
    {
        let messy = dir.path().join("messy.frb");
        std::fs::write(
            &messy,
            String::from_utf8(before.clone())
                .unwrap()
                .replace("    universe", "  universe"),
        )
        .unwrap();
        let link = dir.path().join("link.frb");
        std::os::unix::fs::symlink(&messy, &link).unwrap();
        assert_eq!(
            friq(&["fmt", "--write", link.to_str().unwrap()])
                .status
                .code(),
            Some(0)
        );
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read(&messy).unwrap(), before);
    }
}

#[test]
fn a_rulebase_without_rules_is_refused_where_it_cannot_work() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join("rulebases/mountaincar.frb")).unwrap();
    let empty = dir.path().join("empty.frb");
    std::fs::write(&empty, &text[..text.find("\nif ").unwrap() + 1]).unwrap();
    let e = empty.to_str().unwrap();
    assert_eq!(friq(&["check", e]).status.code(), Some(0));
    let infer = friq(&["infer", e, "--at", "position=0,velocity=0"]);
    assert_eq!(infer.status.code(), Some(2));
    assert!(stderr(&infer).contains("no rules"), "{}", stderr(&infer));
    let train = friq(&[
        "train",
        e,
        "-o",
        dir.path().join("o.frb").to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(train.status.code(), Some(2));
    assert!(
        stderr(&train).contains("no rules to start learning from"),
        "{}",
        stderr(&train)
    );
    assert_eq!(
        friq(&["reduce", e, "--strategy", "all"]).status.code(),
        Some(2)
    );
    let no_env = dir.path().join("noenv.frb");
    std::fs::write(&no_env, text.replace("environment mountaincar\n", "")).unwrap();
    let run = friq(&["run", no_env.to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(2));
    assert!(
        stderr(&run).contains("names no environment"),
        "{}",
        stderr(&run)
    );
}

#[cfg(target_os = "linux")]
#[test]
fn a_full_disk_is_an_error_not_a_panic() {
    // `completions` once panicked inside clap_complete; no command has a panic hook now.
    for args in [
        &["check", "rulebases/cartpole.frb"][..],
        &["completions", "bash"],
        &["list", "strategies"],
    ] {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_friq"))
            .args(args)
            .current_dir(root())
            .stdout(full)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(
            stderr(&o).contains("cannot write the output"),
            "{args:?}: {}",
            stderr(&o)
        );
        assert!(!stderr(&o).contains("panicked"));
    }
}

/// One CSV dialect: a name with a comma or a quote is quoted in `run --trace` and read back
/// by `infer --csv`, which quotes it in its answer too.
#[test]
fn names_with_commas_survive_trace_and_batch_csv() {
    let dir = tempfile::tempdir().unwrap();
    let mut rb = crate::common::load(&root().join("rulebases/mountaincar.frb"));
    rb.states[0].name = "position, m".into();
    rb.action.terms[0].name = "push \"left\"".into();
    let file = dir.path().join("named.frb");
    std::fs::write(&file, friq::print(&rb)).unwrap();
    let file = file.to_str().unwrap();
    let trace = dir.path().join("trace.csv");
    friq(&["run", file, "--trace", trace.to_str().unwrap()]);
    let text = std::fs::read_to_string(&trace).unwrap();
    assert!(
        text.starts_with("episode,step,\"position, m\",velocity,\"position, m_quantized\","),
        "{text}"
    );
    let queries = dir.path().join("q.csv");
    std::fs::write(&queries, "\"position, m\",velocity\n-0.5,0\n").unwrap();
    let batch = friq_ok(&["infer", file, "--csv", queries.to_str().unwrap()]);
    let out = stdout(&batch);
    let header = "\"position, m\",velocity,\"push \"\"left\"\"\",";
    assert!(out.starts_with(header), "{out}");
    assert_eq!(out.lines().count(), 2, "{out}");
}
