//! Nothing lost, nothing damaged (issue 8 section 2): device outputs, file-size limits, empty
//! and extreme rule-bases reach no panic, no hang and no NaN.

use std::os::unix::fs::FileTypeExt;
use std::process::Command;

use crate::cli::{friq, stderr};
use crate::common::root;

#[test]
fn export_to_a_device_writes_through() {
    let o = friq(&[
        "export",
        "rulebases/cartpole.frb",
        "--format",
        "csv",
        "-o",
        "/dev/null",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let m = std::fs::metadata("/dev/null").unwrap();
    assert!(
        m.file_type().is_char_device(),
        "/dev/null is still a device"
    );
}

#[test]
fn a_file_size_limit_is_exit_2_and_leaves_no_temp_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("big.csv");
    let script = format!(
        "ulimit -f 1; exec '{}' export rulebases/cartpole.frb --format csv -o '{}'",
        env!("CARGO_BIN_EXE_friq"),
        out.display()
    );
    let o = Command::new("sh")
        .args(["-c", &script])
        .current_dir(root())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("file too large"), "{}", stderr(&o));
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert!(left.is_empty(), "nothing left beside the output: {left:?}");
}

/// Run friq, killing it after a minute: a hang is a failure, not a stuck test run.
fn friq_bounded(args: &[&str]) -> std::process::ExitStatus {
    let mut child = Command::new(env!("CARGO_BIN_EXE_friq"))
        .args(args)
        .current_dir(root())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if std::time::Instant::now() > deadline {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("friq {args:?} did not finish within a minute");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// A two-state rule-base with one rule at the given q.
fn two_state_rulebase(q: &str) -> String {
    let dim = |kind: &str, name: &str, terms: [&str; 2]| {
        format!(
            "{kind} {name} {{\n    universe 0 .. 1 step 0.5\n    scaling 1\n    term {} = 0\n    term {} = 1\n}}\n\n",
            terms[0], terms[1]
        )
    };
    format!(
        "rulebase \"big\"\n\n{}{}{}if x is lo and y is lo then go (q = {q})\n",
        dim("state", "x", ["lo", "hi"]),
        dim("state", "y", ["lo", "hi"]),
        dim("action", "a", ["go", "stop"]),
    )
}

#[test]
fn plots_finish_near_the_largest_f64() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    std::fs::write(path("big.frb"), two_state_rulebase("1e308")).unwrap();
    let status = friq_bounded(&[
        "plot",
        "surface",
        &path("big.frb"),
        "--x",
        "x",
        "--y",
        "y",
        "--value",
        "q",
        "-o",
        &path("s.svg"),
    ]);
    assert!(status.success());
    std::fs::write(
        path("t.log.csv"),
        "episode,steps,reward,rules,max_dq,seconds\n1,10,1.7e308,3,0,0\n2,10,-1.7e308,3,0,0\n",
    )
    .unwrap();
    let status = friq_bounded(&["plot", "curve", &path("t.log.csv"), "-o", &path("c.svg")]);
    assert!(status.success());
    std::fs::write(
        path("r.log.csv"),
        format!(
            "{}\n1,1,true,10,1.7e308,2\n2,1,false,10,-1.7e308,2\n",
            friq::logs::REDUCTION_HEADER
        ),
    )
    .unwrap();
    let status = friq_bounded(&[
        "plot",
        "reduction",
        &path("r.log.csv"),
        "-o",
        &path("r.svg"),
    ]);
    assert!(status.success());
}

#[test]
fn a_rulebase_without_rules_gets_a_report_a_table_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join("rulebases/cartpole.frb")).unwrap();
    let rules_removed: String = text
        .lines()
        .filter(|l| !l.starts_with("if "))
        .map(|l| format!("{l}\n"))
        .collect();
    let z = dir.path().join("z.frb");
    std::fs::write(&z, rules_removed).unwrap();
    let z = z.to_str().unwrap();
    let out = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    for args in [
        vec!["report", z, "-o", &out("R")],
        vec!["table", z],
        vec!["plot", "partitions", z, "-o", &out("P")],
        vec![
            "plot",
            "surface",
            z,
            "--x",
            "shift",
            "--y",
            "pole",
            "--fix",
            "speed=0,fall=0",
            "--value",
            "q",
            "-o",
            &out("s.svg"),
        ],
        vec!["export", z, "--format", "json"],
        vec!["sentences", z],
    ] {
        let o = friq(&args);
        assert_eq!(o.status.code(), Some(0), "friq {args:?}: {}", stderr(&o));
    }
}

/// A cart-pole seed with `shepard_power = 1e5`: refused with a location by `check`, and by
/// `train` before any training (so nothing is learnt and then lost).
#[test]
fn a_shepard_power_that_overflows_the_weights_is_refused_before_work() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join("rulebases/cartpole.frb")).unwrap();
    let huge = dir.path().join("huge.frb");
    std::fs::write(
        &huge,
        text.replace("shepard_power = 5", "shepard_power = 1e5"),
    )
    .unwrap();
    let o = friq(&["check", huge.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("huge.frb:"), "located: {}", stderr(&o));
    assert!(
        stderr(&o).contains("`shepard_power` 100000 is too large"),
        "{}",
        stderr(&o)
    );
    let out = dir.path().join("out.frb");
    let o = friq(&[
        "train",
        "rulebases/cartpole.frb",
        "--set",
        "shepard_power=1e5",
        "--quiet",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("too large"), "{}", stderr(&o));
    assert!(!out.exists());
}

/// Every q at 1e308: the weighted sum overflows, the answer must not (it is 1e308).
#[test]
fn q_near_the_largest_f64_gives_a_finite_answer() {
    let dir = tempfile::tempdir().unwrap();
    let text = two_state_rulebase("1e308").replace(
        "if x is lo and y is lo then go (q = 1e308)\n",
        "if x is lo and y is lo then go (q = 1e308)\nif x is hi and y is hi then go (q = 1e308)\n",
    );
    let path = dir.path().join("big.frb");
    std::fs::write(&path, text).unwrap();
    let o = friq(&[
        "infer",
        path.to_str().unwrap(),
        "--at",
        "x=0.5,y=0.5",
        "--format",
        "json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let answer: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(answer["actions"][0]["q"].as_f64(), Some(1e308), "{answer}");
}

/// docs/friq-spec.md 2.9 Q9: two rules at one position, q = 10 and q = 20. At that point
/// `compat = reference` answers with the first (10), `compat = clean` with the mean (15);
/// the duplicate warning says so.
#[test]
fn an_exact_hit_of_duplicates_is_the_first_or_the_mean_by_compat() {
    use friq::inference::{EnginePath, Interpolator};
    let rules =
        "if x is lo and y is lo then go (q = 10)\nif x is lo and y is lo then go (q = 20)\n";
    for (compat, expected, share) in [("reference", 10.0, 1.0), ("clean", 15.0, 0.5)] {
        let text = two_state_rulebase("10")
            .replace("if x is lo and y is lo then go (q = 10)\n", rules)
            .replace(
                "rulebase \"big\"\n",
                &format!("rulebase \"big\"\n\nsettings {{\n    compat = {compat}\n}}\n"),
            );
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("dup.frb");
        std::fs::write(&path, text).unwrap();
        let (rb, warnings) = friq::load_with_warnings(&path).unwrap();
        let warning = format!("{:#}", warnings[0]);
        assert!(warning.contains("`compat = clean` the mean"), "{warning}");
        let fi = Interpolator::new(&rb, EnginePath::Auto).unwrap();
        let mut ws = fi.workspace();
        let answer = fi.at_state(&[0.0, 0.0], 5, &mut ws).unwrap();
        assert_eq!(answer.q[0], expected, "{compat}");
        let hit = fi.contributions(&[0.0, 0.0, 0.0], 5, &mut ws).unwrap();
        let shares: Vec<f64> = hit.iter().map(|c| c.weight).collect();
        assert_eq!(shares[0], share, "{compat}: {shares:?}");
        // Off the rules' position both rules count in either mode: w = 1/d^2 each, equal.
        let q = fi.q_at(&[0.5, 0.5, 0.0], &mut ws).unwrap();
        assert_eq!(q, 15.0, "{compat}");
    }
}

#[test]
fn a_trace_into_a_folder_is_refused_before_the_episode_runs() {
    let dir = tempfile::tempdir().unwrap();
    let o = friq(&[
        "run",
        "rulebases/cartpole.frb",
        "--trace",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("it is a folder"), "{}", stderr(&o));
    assert!(
        o.stdout.is_empty(),
        "no episode ran: {}",
        String::from_utf8_lossy(&o.stdout)
    );
}

#[test]
fn a_set_value_out_of_range_points_at_the_value() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.frb");
    let o = friq(&[
        "train",
        "rulebases/cartpole.frb",
        "-o",
        out.to_str().unwrap(),
        "--set",
        "alpha=3",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("`alpha` must be in (0, 1], got 3"), "{err}");
    assert!(err.contains("--> --set:1:7"), "{err}");
    assert!(!out.exists(), "nothing written");
}

/// Two rules at one position with q = 1e308 in `compat = clean`: their mean is 1e308 (their
/// sum is not a number), and every answer of a batch of queries is finite or an error.
#[test]
fn infer_answers_are_finite_numbers_or_errors() {
    let dir = tempfile::tempdir().unwrap();
    let twice = "if x is hi and y is hi then go (q = 1e308)\n";
    let text = two_state_rulebase("1.7976931348623157e308").replace(
        "rulebase \"big\"\n",
        "rulebase \"big\"\n\nsettings {\n    compat = clean\n}\n",
    ) + twice
        + twice;
    let path = dir.path().join("dups.frb");
    std::fs::write(&path, text).unwrap();
    let o = friq(&[
        "infer",
        path.to_str().unwrap(),
        "--at",
        "x=hi,y=hi,a=go",
        "--format",
        "json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let answer: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(answer["q"].as_f64(), Some(1e308), "{answer}");
    let mut queries = String::from("x,y\n");
    for i in 0..=10 {
        for j in 0..=10 {
            queries.push_str(&format!("{},{}\n", i as f64 / 10.0, j as f64 / 10.0));
        }
    }
    let csv = dir.path().join("q.csv");
    std::fs::write(&csv, queries).unwrap();
    let batch = friq(&[
        "infer",
        path.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    let printed = String::from_utf8_lossy(&batch.stdout);
    assert!(
        !printed.contains("inf") && !printed.contains("nan"),
        "{printed}"
    );
    assert!(
        batch.status.code() == Some(0) || stderr(&batch).contains("no finite answer"),
        "{}",
        stderr(&batch)
    );
}

/// `n` copies of one rule after the mountain-car seed: `n - 1` duplicate warnings.
fn duplicated(n: usize) -> String {
    let seed = std::fs::read_to_string(root().join("rulebases/mountaincar.frb")).unwrap();
    let rule = "if position is -1.2 and velocity is 0 then left (q = 1)\n";
    seed + &rule.repeat(n)
}

#[test]
fn repeated_warnings_are_counted_not_all_shown() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("dups.frb");
    std::fs::write(&path, duplicated(1001)).unwrap();
    let o = friq(&["check", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let shown = stderr(&o);
    assert_eq!(
        shown.matches("warning: duplicate rule:").count(),
        10,
        "{shown}"
    );
    assert!(
        shown.ends_with("warning: and 990 more duplicate rules\n\n"),
        "{shown}"
    );
    assert!(
        String::from_utf8_lossy(&o.stdout).contains(": ok (1,000 warnings): "),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
}

#[test]
fn inputs_above_the_documented_size_are_refused() {
    // Sparse: 65 MiB of nothing costs no disk. Only the limit and a byte are read.
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("big.yaml");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(65 << 20)
        .unwrap();
    for args in [
        vec!["import", big.to_str().unwrap()],
        vec!["check", big.to_str().unwrap()],
    ] {
        let o = friq(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let message = format!(
            "error: cannot read `{}`: it is larger than 64 MiB, the limit for a rule file or document",
            big.display()
        );
        assert!(stderr(&o).starts_with(&message), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn check_and_fmt_step_over_the_temp_files_of_a_killed_write() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::copy(root().join("rulebases/mountaincar.frb"), d.join("a.frb")).unwrap();
    std::fs::copy(root().join("rulebases/acrobot.frb"), d.join("b.frb")).unwrap();
    // What `kill -9` in the middle of a write of `a.frb` leaves: half a rule file.
    let half = &std::fs::read_to_string(d.join("a.frb")).unwrap()[..300];
    let leftover = d.join(".a.frb.friq-tmp-Xy12Zq");
    std::fs::write(&leftover, half).unwrap();
    let folder = d.to_str().unwrap();
    let check = friq(&["check", folder]);
    assert_eq!(check.status.code(), Some(0), "{}", stderr(&check));
    let out = String::from_utf8_lossy(&check.stdout);
    assert_eq!(out.lines().count(), 2, "{out}");
    let named = friq(&[
        "check",
        leftover.to_str().unwrap(),
        &format!("{folder}/b.frb"),
    ]);
    assert_eq!(named.status.code(), Some(0), "{}", stderr(&named));
    assert!(
        stderr(&named).starts_with("note: skipping `"),
        "{}",
        stderr(&named)
    );
    let fmt = friq(&["fmt", "--check", folder]);
    assert_eq!(fmt.status.code(), Some(0), "{}", stderr(&fmt));
    let write = friq(&["fmt", "--write", folder]);
    assert_eq!(write.status.code(), Some(0), "{}", stderr(&write));
}

/// README "Limits": a universe of 1,000,001 points (`0 .. 1 step 1e-6`) is taken, one of ten
/// million (`0 .. 1 step 1e-7`, which an earlier limit of 2^26 took) is refused by `check` as
/// by every command that uses it, before any work.
#[test]
fn the_universe_limit_is_the_documented_one_for_every_command() {
    let dir = tempfile::tempdir().unwrap();
    let file = |step: &str| {
        let text = two_state_rulebase("1").replace(
            "state x {\n    universe 0 .. 1 step 0.5",
            &format!("state x {{\n    universe 0 .. 1 step {step}"),
        );
        let path = dir.path().join(format!("x{step}.frb"));
        std::fs::write(&path, text).unwrap();
        path.to_str().unwrap().to_string()
    };
    let (limit, beyond) = (file("1e-6"), file("1e-7"));
    let check = friq(&["check", &limit]);
    assert_eq!(check.status.code(), Some(0), "{}", stderr(&check));
    let out = dir.path().join("gen");
    let out = out.to_str().unwrap();
    let commands: [&[&str]; 3] = [
        &["check", &beyond],
        &["infer", &beyond, "--at", "x=0.5,y=0.5"],
        &["codegen", &beyond, "--lang", "c", "-o", out],
    ];
    for args in commands {
        let o = friq(args);
        assert_ne!(o.status.code(), Some(0), "{args:?}");
        assert!(
            stderr(&o)
                .contains("the universe would have 10,000,001 points, more than the 1,000,001"),
            "{args:?}: {}",
            stderr(&o)
        );
        assert!(o.stdout.is_empty(), "{args:?}");
    }
    assert!(!dir.path().join("gen").exists(), "no controller written");
}
