//! The Rust emitter of `--f32`: one module `PREFIX.rs` over `[f32; STATE_DIMS]`.

use std::fmt::Write as _;

use super::{Single, Steps};
use crate::codegen::literal::{self, list};
use crate::codegen::power::Power;
use crate::codegen::rust::{conclude_fn, delta_fn, prelude};
use crate::codegen::{File, Names};
use crate::five::VeMode;

/// The module of `c`.
pub fn emit(c: &Single, about: &[String], names: &Names) -> Vec<File> {
    let mut s = String::new();
    for line in about.iter().chain(&c.about()) {
        let _ = writeln!(s, "//! {line}");
    }
    let int = if c.fits_i16() { "i16" } else { "i32" };
    prelude(
        &mut s,
        &names.stem,
        c.state_dims(),
        c.actions.len(),
        c.rules(),
    );
    for (k, d) in c.dims.iter().enumerate() {
        let _ = writeln!(
            s,
            "// dimension {k} `{}`: vague environment times 2^{}, snapping bounds and indices, rule indices (-1: any)",
            d.name, c.scale
        );
        let _ = writeln!(
            s,
            "static VE{k}: [f32; {}] = [\n{}\n];",
            d.ve.len(),
            list(&d.ve, 4, |x| literal::rust32(*x))
        );
        steps(&mut s, &format!("S{k}"), &d.snap, int);
        let _ = writeln!(
            s,
            "static R{k}: [{int}; RULES] = [\n{}\n];\n",
            list(&d.rule_index, 16, |i| i
                .map_or_else(|| "-1".into(), |i| i.to_string()))
        );
    }
    for (k, o) in c.observe.iter().enumerate() {
        let _ = writeln!(
            s,
            "// state dimension {k}: an observation's index after learning's quantiser"
        );
        steps(&mut s, &format!("O{k}"), o, int);
        s.push('\n');
    }
    let _ = writeln!(
        s,
        "// consequents, action values and their universe indices\n\
static RQ: [f32; RULES] = [\n{}\n];\n\
static A: [f32; ACTIONS] = [\n{}\n];\n\
static AI: [{int}; ACTIONS] = [\n{}\n];\n",
        list(&c.q, 4, |x| literal::rust32(*x)),
        list(&c.actions, 4, |x| literal::rust32(*x)),
        list(&c.action_index, 16, |i| i.to_string())
    );
    functions(&mut s, c, int);
    vec![File {
        name: format!("{}.rs", names.stem),
        text: s,
    }]
}

/// A [`Steps`] table: `NAME_B` and `NAME_I` unless the indices count up from 0.
fn steps(s: &mut String, name: &str, t: &Steps, int: &str) {
    let _ = writeln!(
        s,
        "static {name}_B: [f32; {}] = [\n{}\n];",
        t.bounds.len(),
        list(&t.bounds, 4, |x| literal::rust32(*x)),
    );
    if !t.is_identity() {
        let _ = writeln!(
            s,
            "static {name}_I: [{int}; {}] = [\n{}\n];",
            t.index.len(),
            list(&t.index, 16, |i| i.to_string())
        );
    }
}

fn lookup(name: &str, t: &Steps, x: &str) -> String {
    let nan = t.nan.map_or(-1, |i| i as i64);
    let found = if t.is_identity() {
        format!("{name}_B.partition_point(|&b| b <= {x}) as i32")
    } else {
        format!("step(&{name}_B, &{name}_I, {x})")
    };
    format!("if {x}.is_nan() {{ {nan} }} else {{ {found} }}")
}

fn functions(s: &mut String, c: &Single, int: &str) {
    let _ = write!(
        s,
        "/// The index of `x` by a bounds table (`x` not NaN): the number of bounds at or below `x`.
fn step(b: &[f32], ix: &[{int}], x: f32) -> i32 {{
    ix[b.partition_point(|&v| v <= x)] as i32
}}

"
    );
    if c.dims.iter().any(|d| d.mode == VeMode::PerInterval) {
        delta_fn(s, "f32");
    }
    let body = match c.power {
        Power::Exact(1) => "    x".to_string(),
        Power::Exact(e) => {
            format!("    let mut r = x;\n    for _ in 1..{e} {{\n        r *= x;\n    }}\n    r")
        }
        Power::General(e) => format!("    x.powf({})", literal::rust32(e as f32)),
    };
    let _ = write!(
        s,
        "/// x^P for x >= 0.\nfn pow(x: f32) -> f32 {{\n{body}\n}}\n\n"
    );
    let term = |k: usize, i: &str, sq: &str, neg: &str| match c.dims[k].mode {
        VeMode::Cumulative => {
            format!("{{ let t = VE{k}[R{k}[r] as usize] - VE{k}[{i} as usize]; {sq} += t * t; }}")
        }
        VeMode::PerInterval => format!(
            "{{ let t = delta(&VE{k}, R{k}[r] as i32, {i}); if t < 0.0 {{ {neg} += t * t; }} else {{ {sq} += t * t; }} }}"
        ),
    };
    s.push_str(
        "/// Per rule the squared state terms at the state's indices (-1: any), dimensions in order
/// (docs/friq-spec.md 2.8).
fn state_sums(qi: &[i32; STATE_DIMS]) -> ([f32; RULES], [f32; RULES]) {
    let (mut sq, mut neg) = ([0.0f32; RULES], [0.0f32; RULES]);
",
    );
    for k in 0..c.state_dims() {
        let _ = writeln!(
            s,
            "    if qi[{k}] >= 0 {{\n        for r in 0..RULES {{\n            if R{k}[r] >= 0 {}\n        }}\n    }}",
            term(k, &format!("qi[{k}]"), "sq[r]", "neg[r]")
        );
    }
    s.push_str("    (sq, neg)\n}\n\n");
    let a = c.state_dims();
    conclude_fn(
        s,
        "f32",
        c.exact_hit,
        &format!("R{a}"),
        &term(a, "qi", "sq", "neg"),
    );
    let _ = write!(
        s,
        "fn values_at(qi: &[i32; STATE_DIMS]) -> [f32; ACTIONS] {{
    let (sq, neg) = state_sums(qi);
    let mut q = [0.0f32; ACTIONS];
    for (i, q) in q.iter_mut().enumerate() {{
        *q = conclude(&sq, &neg, AI[i] as i32);
    }}
    q
}}

fn best_at(qi: &[i32; STATE_DIMS]) -> (f32, f32) {{
    let values = values_at(qi);
    let (mut best, mut best_q) = (0, f32::NEG_INFINITY);
    for (i, &q) in values.iter().enumerate() {{
        if q > best_q {{
            best = i;
            best_q = q;
        }}
    }}
    (A[best], values[best])
}}

fn snap(state: &[f32; STATE_DIMS]) -> [i32; STATE_DIMS] {{
    let mut qi = [0i32; STATE_DIMS];
{snap}    qi
}}

/// The interpolated q at (state, action), by the general path (the action is snapped).
pub fn q(state: &[f32; STATE_DIMS], action: f32) -> f32 {{
    let (sq, neg) = state_sums(&snap(state));
    conclude(&sq, &neg, {act})
}}

/// q of every action term, in order.
pub fn q_values(state: &[f32; STATE_DIMS]) -> [f32; ACTIONS] {{
    values_at(&snap(state))
}}

/// The best action's value and its q: the first maximum (docs/friq-spec.md 3.5).
pub fn best_action(state: &[f32; STATE_DIMS]) -> (f32, f32) {{
    best_at(&snap(state))
}}

/// Quantise the observation as learning did, then the best action.
pub fn policy(observation: &[f32; STATE_DIMS]) -> f32 {{
    let mut qi = [0i32; STATE_DIMS];
{observe}    best_at(&qi).0
}}
",
        snap = (0..a)
            .map(|k| format!(
                "    qi[{k}] = {};\n",
                lookup(&format!("S{k}"), &c.dims[k].snap, &format!("state[{k}]"))
            ))
            .collect::<String>(),
        observe = c
            .observe
            .iter()
            .enumerate()
            .map(|(k, o)| format!(
                "    qi[{k}] = {};\n",
                lookup(&format!("O{k}"), o, &format!("observation[{k}]"))
            ))
            .collect::<String>(),
        act = lookup(&format!("S{a}"), &c.dims[a].snap, "action"),
    );
}
