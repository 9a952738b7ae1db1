//! `cargo bench --bench codegen`: the generated controllers of the 182-rule reference cart-pole
//! rule-base against friq's library path (`friq infer`'s engine), in the same run.
//!
//! Generates the C and Rust controllers, compiles each with a small timing harness (`cc -O2
//! -ffp-contract=off`, `rustc -O`), and times best-action searches on the same seeded states
//! as the library. Prints the code sizes (source bytes; text and data of the C object from
//! `size`) and best actions per second, and how many actions agree with friq's. The same for
//! the single-precision controllers (`--f32`), whose actions are compared with friq's at the
//! states rounded to `f32`.

#![allow(clippy::disallowed_methods)] // benchmarks read fixtures and write scratch files

use std::fmt::Write as _;
use std::hint::black_box;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

use friq::codegen::{self, Lang, Names, Precision};
use friq::exchange::{Format, import};
use friq::inference::ExactHit;
use friq::inference::{EnginePath, Interpolator};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

const STATES: usize = 4096;

const C_HARNESS: &str = r#"#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <string.h>
#include <inttypes.h>
#include <time.h>
#include "PREFIX.h"
static REAL s[4096][4];
static double act[4096];
int main(int argc, char **argv) {
    FILE *in = fopen(argv[1], "r");
    uint64_t b;
    int n, i, k, rep;
    double best = 1e300;
    struct timespec t0, t1;
    if (argc != 2 || !in) return 2;
    for (n = 0; n < 4096; n++) {
        for (k = 0; k < 4; k++) { double x; if (fscanf(in, "%" SCNx64, &b) != 1) goto done; memcpy(&x, &b, 8); s[n][k] = (REAL)x; }
    }
done:
    for (rep = 0; rep < 6; rep++) {
        clock_gettime(CLOCK_MONOTONIC, &t0);
        for (i = 0; i < n; i++) act[i] = PREFIX_best_action(s[i], NULL);
        clock_gettime(CLOCK_MONOTONIC, &t1);
        if (rep > 0) { double t = (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec); if (t < best) best = t; }
    }
    printf("%.0f\n", n / best);
    for (i = 0; i < n; i++) { memcpy(&b, &act[i], 8); printf("%016" PRIx64 "\n", b); }
    return 0;
}
"#;

const RUST_HARNESS: &str = r#"mod PREFIX;
fn main() {
    let text = std::fs::read_to_string(std::env::args().nth(1).unwrap()).unwrap();
    let states: Vec<[REAL; 4]> = text
        .lines()
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|h| f64::from_bits(u64::from_str_radix(h, 16).unwrap())).collect();
            [v[0] as REAL, v[1] as REAL, v[2] as REAL, v[3] as REAL]
        })
        .collect();
    let mut act = vec![0.0; states.len()];
    let mut best = f64::INFINITY;
    for rep in 0..6 {
        let t = std::time::Instant::now();
        for (a, s) in act.iter_mut().zip(&states) {
            *a = f64::from(std::hint::black_box(PREFIX::best_action(std::hint::black_box(s))).0);
        }
        if rep > 0 { best = best.min(t.elapsed().as_secs_f64()); }
    }
    println!("{:.0}", states.len() as f64 / best);
    for a in act { println!("{:016x}", a.to_bits()); }
}
"#;

/// One generated controller: its precision, symbol prefix and the harnesses' number type
/// (C, Rust).
struct Variant {
    precision: Precision,
    prefix: &'static str,
    c_real: &'static str,
    rust_real: &'static str,
}

const VARIANTS: [Variant; 2] = [
    Variant {
        precision: Precision::Exact,
        prefix: "cp",
        c_real: "double",
        rust_real: "f64",
    },
    Variant {
        precision: Precision::Single,
        prefix: "cp32",
        c_real: "float",
        rust_real: "f32",
    },
];

/// What one variant measured.
struct Measured {
    sizes: String,
    object: String,
    c: (f64, Vec<u64>),
    rust: (f64, Vec<u64>),
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let table = std::fs::read_to_string(
        root.join("tests/fixtures/reference/frirl_example_cartpole.frirlrb.txt"),
    )
    .expect("the reference table is shipped");
    let seed = friq::load(&root.join("rulebases/cartpole.frb")).expect("seed parses");
    let rb = import("reference", &table, Format::Csv, Some(&seed)).expect("reference imports");
    let tmp = tempfile::tempdir().expect("a temp dir");
    let dir = tmp.path();
    let states = states();
    let input: String = states
        .iter()
        .map(|s| {
            let v: Vec<String> = s.iter().map(|x| format!("{:016x}", x.to_bits())).collect();
            v.join(" ") + "\n"
        })
        .collect();
    std::fs::write(dir.join("states.txt"), input).expect("writable temp dir");

    let fi = Interpolator::new(&rb, EnginePath::Auto).expect("engine builds");
    let mut ws = fi.workspace();
    let mut best_action = |s: &[f64]| {
        let (i, _) = fi
            .engine()
            .best_action(black_box(s), fi.actions(), ExactHit::First, &mut ws)
            .expect("a state of 4 dimensions");
        fi.actions().values()[i]
    };
    let mut lib_actions = vec![0.0; states.len()];
    // Timed as the harnesses time themselves: the best of five batches after a warm-up.
    let mut best = f64::INFINITY;
    for rep in 0..6 {
        let t = Instant::now();
        for (a, s) in lib_actions.iter_mut().zip(&states) {
            *a = best_action(s);
        }
        if rep > 0 {
            best = best.min(t.elapsed().as_secs_f64());
        }
    }
    let lib_rate = states.len() as f64 / best;
    let lib_bits: Vec<u64> = lib_actions.iter().map(|a| a.to_bits()).collect();
    // friq's actions at the states rounded to f32, what the single-precision code sees.
    let lib32_bits: Vec<u64> = states
        .iter()
        .map(|s| {
            let s: Vec<f64> = s.iter().map(|&x| f64::from(x as f32)).collect();
            f64::from(best_action(&s) as f32).to_bits()
        })
        .collect();
    let measured: Vec<Measured> = VARIANTS.iter().map(|v| measure(&rb, v, dir)).collect();

    println!(
        "generated controllers of the {}-rule cart-pole rule-base, {} states",
        rb.rules.len(),
        states.len()
    );
    println!(
        "{:>22}: {lib_rate:>10.0} best actions/s",
        "friq (library, fast)"
    );
    for (v, m) in VARIANTS.iter().zip(&measured) {
        let (label, want) = match v.precision {
            Precision::Exact => ("f64", &lib_bits),
            Precision::Single => ("f32", &lib32_bits),
        };
        println!("{label} source: {}C object (cc -O2): {}", m.sizes, m.object);
        for (lang, (rate, actions)) in [("C", &m.c), ("Rust", &m.rust)] {
            let same = actions.iter().zip(want).filter(|(a, b)| a == b).count();
            println!(
                "{:>22}: {rate:>10.0} best actions/s ({:.2}x); same best action as friq: {same} of {}",
                format!("generated {lang} {label}"),
                rate / lib_rate,
                want.len()
            );
        }
    }
}

/// Generates, compiles and times one variant.
fn measure(rb: &friq::RuleBase, v: &Variant, dir: &Path) -> Measured {
    let names = Names::new(Some(v.prefix)).expect("a valid name");
    let mut sizes = String::new();
    for lang in [Lang::C, Lang::Rust] {
        for f in codegen::generate(rb, lang, v.precision, &names).expect("code generates") {
            std::fs::write(dir.join(&f.name), &f.text).expect("writable temp dir");
            let _ = write!(sizes, "{} {} B, ", f.name, f.text.len());
        }
    }
    let p = v.prefix;
    let c_src = format!("harness_{p}.c");
    let rs_src = format!("main_{p}.rs");
    std::fs::write(
        dir.join(&c_src),
        C_HARNESS.replace("PREFIX", p).replace("REAL", v.c_real),
    )
    .expect("writable temp dir");
    std::fs::write(
        dir.join(&rs_src),
        RUST_HARNESS
            .replace("PREFIX", p)
            .replace("REAL", v.rust_real),
    )
    .expect("writable temp dir");
    let (obj, c_bin, rs_bin) = (
        format!("{p}.o"),
        format!("bench_c_{p}"),
        format!("bench_rs_{p}"),
    );
    let c_file = format!("{p}.c");
    run(
        Command::new("cc").args([
            "-std=c99",
            "-O2",
            "-ffp-contract=off",
            "-c",
            &c_file,
            "-o",
            &obj,
        ]),
        dir,
    );
    run(
        Command::new("cc").args([
            "-O2",
            "-ffp-contract=off",
            "-o",
            &c_bin,
            &c_src,
            &obj,
            "-lm",
        ]),
        dir,
    );
    run(
        Command::new("rustc").args(["--edition", "2021", "-O", "-o", &rs_bin, &rs_src]),
        dir,
    );
    Measured {
        sizes,
        object: object_size(dir, &obj),
        c: harness(&dir.join(&c_bin), dir),
        rust: harness(&dir.join(&rs_bin), dir),
    }
}

/// Seeded states over the cart-pole state box, with grid points now and then (exact hits).
fn states() -> Vec<Vec<f64>> {
    let mut rng = Pcg64::seed_from_u64(0x5eed);
    (0..STATES)
        .map(|i| {
            let mut s: Vec<f64> = [2.0, 1.5, 0.25, 2.0]
                .iter()
                .map(|&r| rng.random_range(-r..r))
                .collect();
            if i % 8 == 0 {
                s = vec![1.0, 0.0, 0.0, -1.0];
            }
            s
        })
        .collect()
}

fn run(cmd: &mut Command, dir: &Path) {
    let o = cmd
        .current_dir(dir)
        .output()
        .expect("the compiler runs (install cc and rustc)");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// `text + data` bytes of an object from `size`, or the file size when `size` is missing.
fn object_size(dir: &Path, obj: &str) -> String {
    match Command::new("size").arg(obj).current_dir(dir).output() {
        Ok(o) if o.status.success() => {
            let text = String::from_utf8_lossy(&o.stdout);
            let v: Vec<u64> = text
                .lines()
                .nth(1)
                .unwrap_or("")
                .split_whitespace()
                .take(2)
                .filter_map(|x| x.parse().ok())
                .collect();
            format!(
                "text {} B, data {} B",
                v.first().unwrap_or(&0),
                v.get(1).unwrap_or(&0)
            )
        }
        _ => format!(
            "{} B",
            std::fs::metadata(dir.join(obj)).map_or(0, |m| m.len())
        ),
    }
}

/// The rate a harness prints and the actions it chose.
fn harness(bin: &Path, dir: &Path) -> (f64, Vec<u64>) {
    let o = Command::new(bin)
        .arg("states.txt")
        .current_dir(dir)
        .output()
        .expect("harness runs");
    assert!(o.status.success(), "{}", bin.display());
    let text = String::from_utf8_lossy(&o.stdout);
    let mut lines = text.lines();
    let rate = lines.next().and_then(|l| l.parse().ok()).expect("a rate");
    let actions = lines
        .map(|l| u64::from_str_radix(l, 16).expect("hex"))
        .collect();
    (rate, actions)
}
