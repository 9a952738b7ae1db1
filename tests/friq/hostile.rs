//! Hostile text: every name, description, phrase, label, unit and quality word is data. It
//! never becomes code in a generated controller, never raw HTML in Markdown, and no text
//! makes a command panic.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

use crate::cli::{friq, friq_ok, stderr, stdout};

/// Text that breaks out of comments, strings, lines and Markdown: C and Rust comment ends and
/// starts, line comments, newlines (also `\r`, Unicode line separators and a backslash before
/// a newline, a C line splice), quotes, backslashes, trigraphs (`??/` is a backslash), bidi
/// overrides, HTML, Markdown links, code spans and table pipes.
pub const HOSTILE: &[&str] = &[
    "*/ int friq_injected(void) { return 42; } /*",
    "x\nint friq_nl(void) { return 1; }\n#define hostile_q 0\n",
    "// */ \r\n pub fn injected() -> i32 { 42 } /*",
    "\"quoted\" \\ back\\slash \\",
    "??/\nint friq_trigraph; ??= ??( ??) ??' ??< ??> ??! ??-",
    "line\u{2028}separator\u{2029}paragraph\u{85}next line",
    "\u{202e}override\u{2066}isolate\u{feff}bom",
    "<script>alert(1)</script><img src=x onerror=alert(1)> `code` [x](javascript:alert(1)) *em* _u_ |pipe|",
    "end\\\n#include </etc/passwd>",
    "*/\n}\nint friq_after(void) { return 7; }\n/*",
];

/// A string literal of the rule language.
pub fn quote(text: &str) -> String {
    format!("\"{}\"", text.replace('\\', "\\\\").replace('"', "\\\""))
}

/// A rule-base with every text field (26 slots: the name, description, and each dimension's
/// name, phrase, label, unit, term names, labels and phrases, and the quality words) taken
/// from `text(slot)`: two states, an action, quality words and three rules, no environment
/// (the controller quantises on the file's grid).
fn rulebase(text: &dyn Fn(usize) -> String) -> String {
    let q = |i: usize| quote(&text(i));
    // A dimension's phrase knows only the placeholder `{term}`; a unit has no controls.
    let phrase = |i: usize| quote(&format!("{} {{term}}", text(i).replace(['{', '}'], "")));
    let unit = |i: usize| {
        let u: String = text(i)
            .chars()
            .filter(|c| !c.is_control() && !matches!(c, '{' | '}'))
            .collect();
        quote(u.trim())
    };
    format!(
        "rulebase {}\ndescription {}\n\n\
state {} {} {{\n    label {}\n    unit {}\n    universe -1 .. 1 step 0.25\n    scaling 1\n\
    term {} = -1 label {} phrase {}\n    term {} = 1\n}}\n\n\
state {} {} {{\n    label {}\n    unit {}\n    universe points -1, -0.5, 0, 0.5, 1\n    scaling 2\n\
    term {} = -1\n    term {} = 1\n}}\n\n\
action {} {} {{\n    label {}\n    unit {}\n    universe -1 .. 1 step 0.5\n    scaling 1\n\
    term {} = -1 label {} phrase {}\n    term {} = 1\n}}\n\n\
quality {{\n    {} = -inf .. 0 typical -1\n    {} = 0 .. inf typical 1\n}}\n\n\
if {s1} is {t1a} and {s2} is {t2a} then {a2} is {good} (q = 3)\n\
if {s1} is {t1b} then {a1} (q = -2)\n\
if {s1} is 0.5 and {s2} is any then {a2} (q = 0.5)\n",
        q(0),
        q(1),
        q(2),
        phrase(3),
        q(4),
        unit(5),
        q(6),
        q(7),
        q(8),
        q(9),
        q(10),
        phrase(11),
        q(12),
        unit(13),
        q(14),
        q(15),
        q(16),
        phrase(17),
        q(18),
        unit(19),
        q(20),
        q(21),
        q(22),
        q(23),
        q(24),
        q(25),
        s1 = q(2),
        t1a = q(6),
        t1b = q(9),
        s2 = q(10),
        t2a = q(14),
        a1 = q(20),
        a2 = q(23),
        good = q(25),
    )
}

/// Slot `i`'s hostile text (unique per slot).
fn hostile(i: usize) -> String {
    format!("{} {i}", HOSTILE[i % HOSTILE.len()])
}

/// Slot `i`'s plain twin.
fn benign(i: usize) -> String {
    format!("n{i}")
}

/// The states the controllers are asked: on and between the grid points of both states.
fn states() -> Vec<[f64; 2]> {
    let xs = [-1.0, -0.6, -0.25, 0.0, 0.3, 0.5, 1.0, 1.7];
    let ys = [-1.0, -0.2, 0.0, 0.5, 1.0];
    xs.iter()
        .flat_map(|&x| ys.iter().map(move |&y| [x, y]))
        .collect()
}

fn run(cmd: &mut Command, what: &str) -> String {
    let o = cmd.output().unwrap_or_else(|e| {
        panic!("cannot run {what} ({e}): install gcc, g++, binutils and rustc")
    });
    assert!(
        o.status.success(),
        "{what} failed:\n{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// `nm` of an object: (type, name, size) of every defined symbol, Rust hashes removed.
fn symbols(object: &Path) -> BTreeSet<String> {
    let out = run(
        Command::new("nm")
            .args(["-S", "-C", "--defined-only"])
            .arg(object),
        "nm",
    );
    out.lines()
        .filter_map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            // `ADDRESS SIZE TYPE NAME...`; symbols without a size have three fields.
            let (kind, name) = match f.len() {
                0..=2 => return None,
                3 => (f[1], f[2..].join(" ")),
                _ => (f[2], f[3..].join(" ")),
            };
            let name = match name.rfind("::h") {
                Some(i) if name.len() - i == 19 => name[..i].to_string(),
                _ => name,
            };
            Some(format!("{kind} {name}"))
        })
        .collect()
}

/// The macros `cc -dM -E` sees after the file, with trigraphs on.
fn macros(dir: &Path, file: &str) -> BTreeSet<String> {
    run(
        Command::new("gcc")
            .args(["-std=c99", "-trigraphs", "-dM", "-E", file])
            .current_dir(dir),
        "gcc -dM -E",
    )
    .lines()
    .map(String::from)
    .collect()
}

const C_WARNINGS: &[&str] = &[
    "-Wall",
    "-Wextra",
    "-Wpedantic",
    "-Wconversion",
    "-Werror",
    "-trigraphs",
    "-Wtrigraphs",
];

/// The C controller in `dir` (`hostile.h`, `hostile.c`): compiled with every warning an
/// error and trigraphs on, the header also as C++; its symbols and macros, and its answers.
fn c_controller(dir: &Path, real: &str) -> (BTreeSet<String>, BTreeSet<String>, String) {
    run(
        Command::new("gcc")
            .args([
                "-std=c99",
                "-O1",
                "-ffp-contract=off",
                "-c",
                "hostile.c",
                "-o",
                "hostile.o",
            ])
            .args(C_WARNINGS)
            .current_dir(dir),
        "gcc (the generated C)",
    );
    run(
        Command::new("g++")
            .args(["-std=c++11", "-fsyntax-only", "-x", "c++", "hostile.h"])
            .args(C_WARNINGS)
            .current_dir(dir),
        "g++ (the generated header as C++)",
    );
    let mut main = format!(
        "#include <stdio.h>\n#include <string.h>\n#include <stdint.h>\n#include <inttypes.h>\n#include \"hostile.h\"\n\
static void put(double x) {{ uint64_t b; memcpy(&b, &x, 8); printf(\"%016\" PRIx64 \" \", b); }}\n\
int main(void) {{\n    {real} s[2], q[HOSTILE_ACTIONS], bq;\n"
    );
    for [x, y] in states() {
        let _ = writeln!(
            main,
            "    s[0] = ({real}){x:?}; s[1] = ({real}){y:?}; hostile_q_values(s, q); put(q[0]); put(q[1]); put(hostile_best_action(s, &bq)); put(bq); put(hostile_policy(s)); put(hostile_q(s, ({real})0.5)); printf(\"\\n\");"
        );
    }
    main.push_str("    return 0;\n}\n");
    std::fs::write(dir.join("main.c"), main).unwrap();
    run(
        Command::new("gcc")
            .args([
                "-std=c99",
                "-ffp-contract=off",
                "-o",
                "main",
                "main.c",
                "hostile.o",
                "-lm",
            ])
            .current_dir(dir),
        "gcc (the harness)",
    );
    let answers = run(&mut Command::new(dir.join("main")), "the C harness");
    (
        symbols(&dir.join("hostile.o")),
        macros(dir, "hostile.c"),
        answers,
    )
}

/// The Rust controller in `dir` (`hostile.rs`): compiled as a library with every function
/// kept (`-C link-dead-code`), its symbols, and its answers from a harness.
fn rust_controller(dir: &Path, real: &str) -> (BTreeSet<String>, String) {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    run(
        Command::new(&rustc)
            .args([
                "--edition",
                "2021",
                "--crate-type",
                "lib",
                "--crate-name",
                "hostile",
                "-C",
                "link-dead-code",
                "-C",
                "opt-level=0",
                "-D",
                "warnings",
                "--emit=obj",
                "-o",
                "hostile.o",
                "hostile.rs",
            ])
            .current_dir(dir),
        "rustc (the generated Rust)",
    );
    let mut main = String::from(
        "mod hostile;\nfn put(x: f64) { print!(\"{:016x} \", x.to_bits()); }\nfn main() {\n",
    );
    for [x, y] in states() {
        let _ = writeln!(
            main,
            "    {{ let s = [{x:?} as {real}, {y:?} as {real}]; let q = hostile::q_values(&s); put(q[0].into()); put(q[1].into()); let (b, bq) = hostile::best_action(&s); put(b.into()); put(bq.into()); put(hostile::policy(&s).into()); put(hostile::q(&s, 0.5).into()); println!(); }}"
        );
    }
    main.push_str("}\n");
    std::fs::write(dir.join("main.rs"), main).unwrap();
    run(
        Command::new(&rustc)
            .args([
                "--edition",
                "2021",
                "-D",
                "warnings",
                "-o",
                "main",
                "main.rs",
            ])
            .current_dir(dir),
        "rustc (the harness)",
    );
    let answers = run(&mut Command::new(dir.join("main")), "the Rust harness");
    (symbols(&dir.join("hostile.o")), answers)
}

/// q per action of `friq infer --csv` on the states, as bits.
fn infer(file: &Path, dir: &Path, names: [&str; 2]) -> Vec<[u64; 2]> {
    let csv = dir.join("states.csv");
    let mut text = format!("{},{}\n", names[0], names[1]);
    for [x, y] in states() {
        let _ = writeln!(text, "{x:?},{y:?}");
    }
    std::fs::write(&csv, text).unwrap();
    let o = friq_ok(&[
        "infer",
        file.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    stdout(&o)
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            [f[2], f[3]].map(|v| v.parse::<f64>().unwrap().to_bits())
        })
        .collect()
}

#[test]
fn generated_controllers_treat_every_name_as_data() {
    let tmp = tempfile::tempdir().unwrap();
    let hostile_file = tmp.path().join("hostile.frb");
    let benign_file = tmp.path().join("benign.frb");
    std::fs::write(&hostile_file, rulebase(&hostile)).unwrap();
    std::fs::write(&benign_file, rulebase(&benign)).unwrap();
    let want = infer(&benign_file, tmp.path(), ["n2", "n10"]);
    for (precision, real) in [(None, "double"), (Some("--f32"), "float")] {
        let mut c = Vec::new();
        let mut rust = Vec::new();
        for (twin, file) in [("hostile", &hostile_file), ("benign", &benign_file)] {
            let dir = tmp.path().join(format!("{twin}-{real}"));
            for lang in ["c", "rust"] {
                let mut args = vec![
                    "codegen",
                    file.to_str().unwrap(),
                    "--lang",
                    lang,
                    "--name",
                    "hostile",
                    "-o",
                    dir.to_str().unwrap(),
                ];
                args.extend(precision);
                friq_ok(&args);
            }
            let (text_c, text_rs) = (
                std::fs::read_to_string(dir.join("hostile.c")).unwrap(),
                std::fs::read_to_string(dir.join("hostile.rs")).unwrap(),
            );
            if twin == "hostile" {
                assert!(text_c.contains(r"*\/ int friq_injected"), "{text_c}");
                assert!(
                    text_rs.contains(r"// *\/ \r\n pub fn injected"),
                    "{text_rs}"
                );
            }
            c.push(c_controller(&dir, real));
            rust.push(rust_controller(
                &dir,
                if real == "double" { "f64" } else { "f32" },
            ));
        }
        // Hostile names change nothing but comments: the same symbols, macros and answers.
        assert_eq!(c[0], c[1], "C {real}: hostile and plain twins differ");
        assert_eq!(
            rust[0], rust[1],
            "Rust {real}: hostile and plain twins differ"
        );
        let exported: BTreeSet<&str> = c[0]
            .0
            .iter()
            .filter(|s| s.starts_with(|k: char| k.is_ascii_uppercase()))
            .map(|s| &s[2..])
            .collect();
        assert_eq!(
            exported,
            BTreeSet::from([
                "hostile_best_action",
                "hostile_policy",
                "hostile_q",
                "hostile_q_values"
            ]),
            "C {real}: the only external symbols"
        );
        assert!(
            !c[0].1.iter().any(|m| m.contains("hostile_q ")),
            "no macro hides a function"
        );
        assert_eq!(c[0].2, rust[0].1, "{real}: C and Rust answer alike");
        if real == "double" {
            let got: Vec<[u64; 2]> = c[0]
                .2
                .lines()
                .map(|l| {
                    let f: Vec<u64> = l
                        .split_whitespace()
                        .map(|h| u64::from_str_radix(h, 16).unwrap())
                        .collect();
                    [f[0], f[1]]
                })
                .collect();
            assert_eq!(got, want, "the controller answers as `friq infer`");
        }
    }
}

/// Names a fuzzer tries besides [`HOSTILE`]: empty and blank, very long (in ASCII and in
/// multi-byte characters), combining marks, joiners, right-to-left and CJK text, emoji, NUL,
/// keywords and numbers of the language, placeholders, the report's own file names and
/// paths.
fn odd_names() -> Vec<String> {
    // Blank and control text, combining marks, joiners, right-to-left and CJK text, emoji.
    let mut v: Vec<String> = [
        "",
        " ",
        "\t",
        "\u{0}",
        "a\u{301}\u{301}\u{301}",
        "\u{200d}\u{200d}",
    ]
    .into_iter()
    .chain(["مرحبا", "שלום עולם", "速度", "🚀💥"])
    // The language's keywords and numbers, placeholders of phrases and templates.
    .chain([
        "if", "then", "and", "is", "any", "inf", "-inf", "nan", "1e5", "-",
    ])
    .chain([
        "{term}",
        "{",
        "}",
        "{{ name }}",
        "{% if true %}x{% endif %}",
    ])
    // The report's own file names, paths, and the separators of `--at` and tables.
    .chain([
        "surface",
        "Surface",
        "learning",
        "reduction",
        "report",
        "REPORT",
        "report.md",
    ])
    .chain([
        "../../etc/passwd",
        "/",
        ".",
        "..",
        "CON",
        "a,b",
        "a=b",
        "x|y",
    ])
    .chain(["line\nbreak", "#not a comment"])
    .map(String::from)
    .collect();
    v.push("x".repeat(65_536));
    v.push("é".repeat(40_000));
    v.push("🚀".repeat(20_000));
    v.extend(HOSTILE.iter().map(|s| s.to_string()));
    v
}

/// A seeded mutation of `rb`'s text: each name, description, phrase, label, unit and quality
/// word replaced (or suffixed) with odd text, mostly kept unique by a number; units and
/// phrases within what the language allows of them most of the time.
fn mutate(rb: &friq::RuleBase, rng: &mut rand_pcg::Pcg64) -> friq::RuleBase {
    use rand::RngExt;
    let odd = odd_names();
    let mut n = 0;
    let mut word = |old: &str, rng: &mut rand_pcg::Pcg64| -> String {
        n += 1;
        let pick = &odd[rng.random_range(0..odd.len())];
        let base = match rng.random_range(0..4) {
            0 => return old.to_string(),
            1 => format!("{old}{pick}"),
            _ => pick.clone(),
        };
        if rng.random_bool(0.8) {
            format!("{base}{n}")
        } else {
            base
        }
    };
    let mut out = rb.clone();
    out.name = word(&rb.name, rng);
    out.description = Some(word(rb.description.as_deref().unwrap_or(""), rng));
    for d in out
        .states
        .iter_mut()
        .chain(std::iter::once(&mut out.action))
    {
        d.name = word(&d.name.clone(), rng);
        d.label = Some(word(d.label.as_deref().unwrap_or(""), rng));
        if rng.random_bool(0.3) {
            let unit = word(d.unit.as_deref().unwrap_or("m"), rng);
            d.unit = Some(match rng.random_bool(0.8) {
                true => format!(
                    "u{}u",
                    unit.replace(|c: char| c.is_control() || "{}".contains(c), "")
                ),
                false => unit,
            });
        }
        if rng.random_bool(0.5) {
            let phrase = word("", rng);
            d.phrase = Some(match rng.random_bool(0.8) {
                true => format!("{} {{term}}", phrase.replace(['{', '}'], "")),
                false => phrase,
            });
        }
        for t in &mut d.terms {
            t.name = word(&t.name.clone(), rng);
            t.label = Some(word(t.label.as_deref().unwrap_or(""), rng));
            t.phrase = Some(word(t.phrase.as_deref().unwrap_or(""), rng));
        }
    }
    for w in &mut out.quality {
        w.word = word(&w.word.clone(), rng);
    }
    out
}

/// The files a Markdown report shows: the destinations of its `![ALT](FILE)` lines.
fn image_files(report: &str) -> Vec<String> {
    report
        .lines()
        .filter(|l| l.starts_with("![") && l.ends_with(')'))
        .filter_map(|l| {
            l.rsplit_once("](")
                .map(|(_, f)| f.trim_end_matches(')').to_string())
        })
        .collect()
}

/// An `infer --at` query at each state's first term, when every state's name can be written
/// there (no `,`, `=`, NUL or surrounding space).
fn query(rb: &friq::RuleBase) -> Option<String> {
    let mut parts = Vec::new();
    for d in &rb.states {
        let plain =
            !d.name.contains([',', '=', '\0']) && d.name.trim() == d.name && !d.name.is_empty();
        let t = d.terms.first()?;
        plain.then(|| parts.push(format!("{}={}", d.name, t.value)))?;
    }
    // One argument holds at most 128 KiB on Linux.
    Some(parts.join(",")).filter(|q| q.len() < 60_000)
}

/// Run friq; a panic (exit 101) or a signal fails the test, every other exit is an answer.
fn survives(args: &[&str]) -> std::process::Output {
    let o = friq(args);
    let code = o.status.code();
    assert!(
        matches!(code, Some(0..=2)) && !stderr(&o).contains("panicked"),
        "friq {args:?} exited {code:?}:\n{}",
        stderr(&o).chars().take(4000).collect::<String>()
    );
    o
}

/// Every `<` of a Markdown text friq wrote starts a `<br>` it wrote itself, or is shown as
/// written inside a code span.
fn no_html(what: &str, markdown: &str) {
    for line in markdown.lines() {
        let text = without_code_spans(line);
        for (i, _) in text.match_indices('<') {
            assert!(
                text[i..].starts_with("<br>"),
                "{what}: raw HTML: {}",
                text[i..].chars().take(80).collect::<String>()
            );
        }
    }
}

/// A line of Markdown without its code spans (CommonMark: a run of backticks, not escaped,
/// up to the next run of as many), where `<` is text.
fn without_code_spans(line: &str) -> String {
    let b = line.as_bytes();
    let run_at = |i: usize| b[i..].iter().take_while(|&&c| c == b'`').count();
    let (mut out, mut pos, mut i) = (String::new(), 0, 0);
    while i < b.len() {
        match b[i] {
            b'\\' => i += 2,
            b'`' => {
                let n = run_at(i);
                // The closing run: the next run of exactly n backticks (no escapes inside).
                let mut j = i + n;
                let close = loop {
                    match b[j.min(b.len())..].iter().position(|&c| c == b'`') {
                        None => break None,
                        Some(k) => {
                            let at = j + k;
                            let m = run_at(at);
                            if m == n {
                                break Some(at);
                            }
                            j = at + m;
                        }
                    }
                };
                match close {
                    Some(at) => {
                        out.push_str(&line[pos..i]);
                        pos = at + n;
                        i = pos;
                    }
                    None => i += n,
                }
            }
            _ => i += 1,
        }
    }
    out.push_str(&line[pos.min(line.len())..]);
    out
}

/// The fuzz test of issue 19: seeded mutations of the shipped and fixture rule-bases, with
/// odd names in every text field, through every text-rendering command. No input panics; a
/// file `check` accepts renders, its Markdown has no raw HTML, its report's files are
/// distinct, and `fmt` is idempotent on it.
#[test]
fn text_commands_survive_mutated_names() {
    use rand::SeedableRng;
    let tmp = tempfile::tempdir().unwrap();
    let mut seeds = crate::common::shipped_rulebases();
    seeds.extend(["table2.frb", "fuzzy.frb", "variants.frb"].map(crate::common::valid_fixture));
    let mut rng = rand_pcg::Pcg64::seed_from_u64(19);
    let mut accepted = 0;
    for case in 0..48 {
        let seed = &seeds[case % seeds.len()];
        let rb = mutate(&crate::common::load(seed), &mut rng);
        let dir = tmp.path().join(format!("case{case}"));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("in.frb");
        std::fs::write(&file, friq::print(&rb)).unwrap();
        let f = file.to_str().unwrap();
        let out = |name: &str| dir.join(name).to_str().unwrap().to_string();
        let ok = survives(&["check", f]).status.code() == Some(0);
        for format in ["yaml", "json", "csv"] {
            survives(&["export", f, "--format", format]);
        }
        survives(&["diff", seed.to_str().unwrap(), f]);
        survives(&["fmt", f]);
        survives(&["sentences", f]);
        survives(&["sentences", f, "--words", "absolute"]);
        survives(&["table", f, "--labels"]);
        survives(&["table", f, "--format", "text"]);
        let md = survives(&["table", f, "--format", "md"]);
        if let Some(at) = query(&rb) {
            survives(&["infer", f, "--at", &at]);
        }
        survives(&["table", f, "--labels", "--format", "md"]);
        for lang in ["c", "rust"] {
            survives(&["codegen", f, "--lang", lang, "-o", &out("code")]);
        }
        survives(&["plot", "partitions", f, "-o", &out("plots")]);
        // Every sixth case runs the episodes of rule usage, the policy surface and success.
        let report = out("report");
        let mut args = vec!["report", f, "-o", &report];
        if case % 6 != 0 {
            args.push("--no-usage");
        }
        survives(&args);
        survives(&[
            "report",
            f,
            "-o",
            &out("report-txt"),
            "--format",
            "txt",
            "--no-usage",
        ]);
        if !ok {
            continue;
        }
        accepted += 1;
        no_html("table --format md", &stdout(&md));
        let text = std::fs::read_to_string(dir.join("report/report.md")).unwrap();
        no_html("report.md", &text);
        let images = image_files(&text);
        let distinct: BTreeSet<&String> = images.iter().collect();
        assert_eq!(distinct.len(), images.len(), "case {case}: {images:?}");
        for image in &images {
            assert!(
                dir.join("report").join(image).is_file(),
                "case {case}: {image}"
            );
        }
        let once = stdout(&survives(&["fmt", f]));
        let twice_file = dir.join("once.frb");
        std::fs::write(&twice_file, &once).unwrap();
        let twice = stdout(&survives(&["fmt", twice_file.to_str().unwrap()]));
        assert_eq!(once, twice, "case {case}: fmt is not idempotent");
    }
    // Most mutations keep the file valid, so the renderers really run.
    assert!(
        accepted >= 24,
        "only {accepted} of 48 mutated files were valid"
    );
}

/// `--name` is a prefix no C, C++ or Rust rule reserves: `_` gave `__pow` (glibc's), a
/// keyword is no module, `isx` gives `isx_q` (<ctype.h>'s), `engine` gives `ENGINE_ACTIONS`
/// (<errno.h>'s). The error points into the name and suggests one that works.
#[test]
fn controller_names_are_unreserved_identifiers() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().to_str().unwrap();
    let codegen = |name: &str| {
        friq(&[
            "codegen",
            "rulebases/mountaincar.frb",
            "--lang",
            "c",
            "-o",
            out,
            "--name",
            name,
        ])
    };
    for (name, says) in [
        ("_", "it must start with a letter"),
        ("type", "`mod type;` is not valid Rust"),
        ("isx", "`isx_q`"),
        ("engine", "`ENGINE_ACTIONS`"),
        ("a__b", "C++ reserves every name with `__`"),
        ("Cart", "`C` is not a lowercase letter"),
    ] {
        let o = codegen(name);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(
            err.contains(says) && err.contains("--> --name:1:"),
            "{name}: {err}"
        );
        let fix = err
            .split("e.g. `")
            .nth(1)
            .unwrap()
            .split('`')
            .next()
            .unwrap();
        assert_eq!(
            codegen(fix).status.code(),
            Some(0),
            "{name}: the suggestion {fix} works"
        );
    }
    assert!(std::fs::read_dir(tmp.path()).unwrap().all(|f| {
        let name = f.unwrap().file_name().to_string_lossy().into_owned();
        !name.starts_with('_') && !name.starts_with("type.")
    }));
}

/// A report's files never collide: a dimension named `surface` (or `Learning`, as some file
/// systems ignore case) gets its own partition plot beside the policy surface.
#[test]
fn report_files_never_collide() {
    let tmp = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(crate::common::root().join("rulebases/mountaincar.frb"))
        .unwrap()
        .replace("position", "surface")
        .replace("velocity", "Learning");
    let file = tmp.path().join("surface.frb");
    std::fs::write(&file, text).unwrap();
    let dir = tmp.path().join("report");
    friq_ok(&[
        "report",
        file.to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
    ]);
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    let images = image_files(&report);
    assert!(images.contains(&"surface.svg".to_string()), "{images:?}");
    let distinct: BTreeSet<String> = images.iter().map(|i| i.to_lowercase()).collect();
    assert_eq!(distinct.len(), images.len(), "{images:?}");
    assert_eq!(
        images.len(),
        4,
        "three partitions and the policy surface: {images:?}"
    );
}
