//! `cargo bench --bench lsp`: `friq lsp` on a 20,000-rule file, against `friq check` of the
//! same file in the same run.
//!
//! The file is the cart-pole seed with 20,000 more rules at seeded random positions (every
//! rule distinct; about 2 MB). Measured, each the best of three:
//!
//! - the baseline: `friq check FILE` as a process;
//! - opening: from `textDocument/didOpen` to its `publishDiagnostics` (goal: within 2 s);
//! - typing a rule at the end of the file, one character an edit, each followed by a
//!   completion request: the completions' latency (median and largest), and from the last
//!   keystroke to its diagnostics (which wait for a pause of the server's 150 ms);
//! - a hover in the middle of the file right after an edit: one analysis of the new text;
//! - the document symbols (the outline, every rule in it) of the analysed text.
//!
//! It drives the real server over stdio with the tests' JSON-RPC client. The figures depend
//! on the machine's load, which the table prints.

#![allow(clippy::disallowed_methods)] // benchmarks read fixtures and write scratch files

#[path = "../tests/friq/lsp/client.rs"]
mod client;

use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use client::Client;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use serde_json::json;

const RULES: usize = 20_000;
const REPEAT: usize = 3;
/// The rule typed at the end of the file.
const TYPED: &str =
    "if shift is left and pole is \"far left\" and fall is right then right5 (q = 12)";

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let friq = Path::new(env!("CARGO_BIN_EXE_friq"));
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("big.frb");
    let text = big_file(&root.join("rulebases/cartpole.frb"));
    std::fs::write(&path, &text).expect("the file is written");
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "friq lsp on a {}-rule cart-pole file ({:.1} MB); load average {}",
        RULES + 32,
        text.len() as f64 / 1e6,
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    let check = best(|| {
        let started = Instant::now();
        let out = Command::new(friq)
            .arg("check")
            .arg(&path)
            .output()
            .expect("friq check runs");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        started.elapsed()
    });
    let mut server = Client::initialized(friq);
    let mut n = 0;
    let open = best(|| {
        n += 1;
        let uri = format!("file://{}#{n}", path.display());
        let started = Instant::now();
        server.open(&uri, &text);
        let published = server.diagnostics(&uri);
        let took = started.elapsed();
        assert_eq!(published["diagnostics"], json!([]), "the file checks clean");
        took
    });
    let uri = format!("file://{}#1", path.display());
    let typing = typing(&mut server, &uri, &text);
    let hover = best(|| hover_after_edit(&mut server, &uri, &text));
    let symbols = best(|| {
        let started = Instant::now();
        let reply = server.request(
            "textDocument/documentSymbol",
            json!({"textDocument": {"uri": uri}}),
        );
        let took = started.elapsed();
        assert!(
            reply["result"].as_array().is_some_and(|s| s.len() > RULES),
            "{reply}"
        );
        took
    });
    assert!(server.shutdown().success());
    let mut table = String::new();
    let row = |t: &mut String, what: &str, d: Duration| {
        let ratio = d.as_secs_f64() / check.as_secs_f64();
        let _ = writeln!(t, "{what:<52} {:>9.4} {ratio:>8.3}", d.as_secs_f64());
    };
    let _ = writeln!(table, "{:<52} {:>9} {:>8}", "best of 3", "s", "/ check");
    row(
        &mut table,
        "friq check FILE (the baseline, a process)",
        check,
    );
    row(&mut table, "didOpen to its diagnostics", open);
    let keys = TYPED.chars().count();
    row(
        &mut table,
        &format!("completion while typing {keys} keys, median"),
        typing.median,
    );
    row(
        &mut table,
        "completion while typing, largest",
        typing.largest,
    );
    row(
        &mut table,
        "last keystroke to its diagnostics (after 150 ms quiet)",
        typing.settled,
    );
    row(&mut table, "hover in the middle right after an edit", hover);
    row(
        &mut table,
        "document symbols (every rule), analysed",
        symbols,
    );
    print!("{table}");
}

/// The seed with [`RULES`] more rules at seeded random positions, all distinct.
fn big_file(seed: &Path) -> String {
    let mut text = std::fs::read_to_string(seed).expect("the cart-pole seed reads");
    let mut rng = Pcg64::seed_from_u64(20_000);
    let actions = ["left10", "left5", "stop", "right5", "right10"];
    for _ in 0..RULES {
        let _ = writeln!(
            text,
            "if shift is {:.3} and speed is {:.3} and pole is {:.4} and fall is {:.3} then {} (q = {:.2})",
            rng.random_range(-8.0..8.0),
            rng.random_range(-16.0..16.0),
            rng.random_range(-1.5..1.5),
            rng.random_range(-8.0..8.0),
            actions[rng.random_range(0..actions.len())],
            rng.random_range(-5000.0..500.0),
        );
    }
    text
}

/// The fastest of [`REPEAT`] runs.
fn best(mut run: impl FnMut() -> Duration) -> Duration {
    (0..REPEAT).map(|_| run()).min().expect("at least one run")
}

struct Typing {
    median: Duration,
    largest: Duration,
    settled: Duration,
}

/// Type [`TYPED`] at the end of the document one character an edit, asking for completions
/// after each; then wait for the diagnostics of the last edit. The rule is then deleted.
/// The best of [`REPEAT`] rounds for each figure.
fn typing(server: &mut Client, uri: &str, text: &str) -> Typing {
    let last = text.lines().count() as u32;
    let mut version = 1;
    let mut rounds = Vec::new();
    for _ in 0..REPEAT {
        let mut latencies = Vec::new();
        let mut stroke = Instant::now();
        for (i, c) in TYPED.chars().enumerate() {
            version += 1;
            let at = i as u32;
            stroke = Instant::now();
            server.change(uri, version, (last, at), (last, at), &c.to_string());
            let started = Instant::now();
            let reply = server.request("textDocument/completion", Client::at(uri, last, at + 1));
            latencies.push(started.elapsed());
            assert!(reply["result"].is_array(), "{reply}");
        }
        let settled = loop {
            let d = server.diagnostics(uri);
            if d["version"] == version {
                break stroke.elapsed();
            }
        };
        version += 1;
        let end = TYPED.encode_utf16().count() as u32;
        server.change(uri, version, (last, 0), (last, end), "");
        latencies.sort();
        rounds.push(Typing {
            median: latencies[latencies.len() / 2],
            largest: *latencies.last().expect("keys were typed"),
            settled,
        });
    }
    Typing {
        median: rounds.iter().map(|r| r.median).min().expect("rounds"),
        largest: rounds.iter().map(|r| r.largest).min().expect("rounds"),
        settled: rounds.iter().map(|r| r.settled).min().expect("rounds"),
    }
}

/// Insert a comment line in the middle, then hover on the rule below it: the hover waits
/// for the analysis of the edited text. The comment is removed again.
fn hover_after_edit(server: &mut Client, uri: &str, text: &str) -> Duration {
    let middle = (text.lines().count() / 2) as u32;
    server.change(uri, 0, (middle, 0), (middle, 0), "# a note\n");
    let started = Instant::now();
    let reply = server.request("textDocument/hover", Client::at(uri, middle + 1, 1));
    let took = started.elapsed();
    assert!(
        reply["result"]["contents"]["value"]
            .as_str()
            .is_some_and(|v| v.contains("rule")),
        "{reply}"
    );
    server.change(uri, 0, (middle, 0), (middle + 1, 0), "");
    took
}
