//! The C99 emitter of `--f32`: `PREFIX.h` and `PREFIX.c` over `float`.

use std::fmt::Write as _;

use super::{Single, Steps};
use crate::codegen::c::{Real, conclude_fn, delta_fn, header_text};
use crate::codegen::literal::{self, list};
use crate::codegen::power::Power;
use crate::codegen::{File, Names};
use crate::five::VeMode;

/// The header and the source of `c`.
pub fn emit(c: &Single, about: &[String], names: &Names) -> Vec<File> {
    let mut comment = String::from("/*\n");
    for line in about.iter().chain(&c.about()) {
        let _ = writeln!(comment, " * {line}");
    }
    comment.push_str(" */\n");
    vec![
        File {
            name: format!("{}.h", names.stem),
            text: header(c, &comment, names),
        },
        File {
            name: format!("{}.c", names.stem),
            text: source(c, &comment, names),
        },
    ]
}

fn header(c: &Single, comment: &str, names: &Names) -> String {
    header_text(comment, names, c.state_dims(), c.actions.len(), Real::FLOAT)
}

fn source(c: &Single, comment: &str, names: &Names) -> String {
    let p = &names.prefix;
    let m = p.to_uppercase();
    let int = if c.fits_i16() { "int16_t" } else { "int32_t" };
    let mut s = comment.to_string();
    let _ = write!(
        s,
        "#include <math.h>\n#include <stdint.h>\n#include <stddef.h>\n#include \"{stem}.h\"\n\n#define {m}_RULES_ {nr}\n\n",
        stem = names.stem,
        nr = c.rules()
    );
    for (k, d) in c.dims.iter().enumerate() {
        let _ = writeln!(
            s,
            "/* dimension {k} `{}`: vague environment times 2^{}, snapping bounds and indices, rule indices (-1: any) */",
            d.name, c.scale
        );
        let _ = writeln!(
            s,
            "static const float {p}_ve{k}[{}] = {{\n{}\n}};",
            d.ve.len(),
            list(&d.ve, 4, |x| literal::c32(*x))
        );
        steps(&mut s, &format!("{p}_s{k}"), &d.snap, int);
        let _ = writeln!(
            s,
            "static const {int} {p}_r{k}[{m}_RULES_] = {{\n{}\n}};\n",
            list(&d.rule_index, 16, |i| i
                .map_or_else(|| "-1".into(), |i| i.to_string()))
        );
    }
    for (k, o) in c.observe.iter().enumerate() {
        let _ = writeln!(
            s,
            "/* state dimension {k}: an observation's index after learning's quantiser */"
        );
        steps(&mut s, &format!("{p}_o{k}"), o, int);
        s.push('\n');
    }
    let _ = writeln!(
        s,
        "/* consequents, action values and their universe indices */\n\
static const float {p}_rq[{m}_RULES_] = {{\n{}\n}};\n\
static const float {p}_a[{m}_ACTIONS] = {{\n{}\n}};\n\
static const {int} {p}_ai[{m}_ACTIONS] = {{\n{}\n}};\n",
        list(&c.q, 4, |x| literal::c32(*x)),
        list(&c.actions, 4, |x| literal::c32(*x)),
        list(&c.action_index, 16, |i| i.to_string())
    );
    functions(&mut s, c, p, &m, int);
    s
}

/// A [`Steps`] table: `NAME_b` (at least one entry: C has no empty arrays) and `NAME_i`
/// unless the indices count up from 0.
fn steps(s: &mut String, name: &str, t: &Steps, int: &str) {
    let bounds = if t.bounds.is_empty() {
        "    INFINITY,".to_string()
    } else {
        list(&t.bounds, 4, |x| literal::c32(*x))
    };
    let _ = writeln!(
        s,
        "static const float {name}_b[{}] = {{\n{bounds}\n}};",
        t.bounds.len().max(1),
    );
    if !t.is_identity() {
        let _ = writeln!(
            s,
            "static const {int} {name}_i[{}] = {{\n{}\n}};",
            t.index.len(),
            list(&t.index, 16, |i| i.to_string())
        );
    }
}

fn lookup(name: &str, t: &Steps, p: &str, x: &str) -> String {
    let index = if t.is_identity() {
        "NULL".to_string()
    } else {
        format!("{name}_i")
    };
    let found = format!("{p}_step({name}_b, {index}, {}, {x})", t.bounds.len());
    match t.nan {
        None => format!("({x} == {x} ? {found} : -1)"),
        Some(i) => format!("({x} == {x} ? {found} : {i})"),
    }
}

fn functions(s: &mut String, c: &Single, p: &str, m: &str, int: &str) {
    let _ = write!(
        s,
        "/* the index of x by a bounds table (x not NaN): the number of bounds at or below x, through ix unless NULL */
static int32_t {p}_step(const float *b, const {int} *ix, int32_t len, float x) {{
    int32_t lo = 0, hi = len, mid;
    while (lo < hi) {{
        mid = lo + (hi - lo) / 2;
        if (b[mid] <= x) lo = mid + 1; else hi = mid;
    }}
    return ix != NULL ? ix[lo] : lo;
}}

"
    );
    if c.dims.iter().any(|d| d.mode == VeMode::PerInterval) {
        delta_fn(s, Real::FLOAT, p);
    }
    let body = match c.power {
        Power::Exact(1) => "    return x;".to_string(),
        Power::Exact(e) => format!(
            "    float r = x;\n    int32_t k;\n    for (k = 1; k < {e}; k++) r = r * x;\n    return r;"
        ),
        Power::General(e) => format!("    return powf(x, {});", literal::c32(e as f32)),
    };
    let _ = write!(
        s,
        "/* x^P for x >= 0 */\nstatic float {p}_pow(float x) {{\n{body}\n}}\n\n"
    );
    let term = |k: usize, i: &str, sq: &str, neg: &str| match c.dims[k].mode {
        VeMode::Cumulative => {
            format!("{{ float t = {p}_ve{k}[{p}_r{k}[r]] - {p}_ve{k}[{i}]; {sq} += t * t; }}")
        }
        VeMode::PerInterval => format!(
            "{{ float t = {p}_delta({p}_ve{k}, {p}_r{k}[r], {i}); if (t < 0.0f) {neg} += t * t; else {sq} += t * t; }}"
        ),
    };
    let _ = write!(
        s,
        "/* per rule the squared state terms at the state's indices (-1: any), dimensions in order (docs/friq-spec.md 2.8) */
static void {p}_state_sums(const int32_t qi[{m}_STATE_DIMS], float sq[{m}_RULES_], float neg[{m}_RULES_]) {{
    int32_t r;
    for (r = 0; r < {m}_RULES_; r++) {{ sq[r] = 0.0f; neg[r] = 0.0f; }}
"
    );
    for k in 0..c.state_dims() {
        let _ = writeln!(
            s,
            "    if (qi[{k}] >= 0) for (r = 0; r < {m}_RULES_; r++) if ({p}_r{k}[r] >= 0) {}",
            term(k, &format!("qi[{k}]"), "sq[r]", "neg[r]")
        );
    }
    s.push_str("}\n\n");
    let a = c.state_dims();
    conclude_fn(
        s,
        Real::FLOAT,
        c.exact_hit,
        &format!("{p}_r{a}"),
        &term(a, "qi", "sq", "neg"),
        p,
        m,
    );
    let _ = write!(
        s,
        "static void {p}_values_at(const int32_t qi[{m}_STATE_DIMS], float q[{m}_ACTIONS]) {{
    float sq[{m}_RULES_], neg[{m}_RULES_];
    int32_t i;
    {p}_state_sums(qi, sq, neg);
    for (i = 0; i < {m}_ACTIONS; i++) q[i] = {p}_conclude(sq, neg, {p}_ai[i]);
}}

static float {p}_best_at(const int32_t qi[{m}_STATE_DIMS], float *q) {{
    float values[{m}_ACTIONS], best_q = -INFINITY;
    int32_t i, best = 0;
    {p}_values_at(qi, values);
    for (i = 0; i < {m}_ACTIONS; i++) if (values[i] > best_q) {{ best = i; best_q = values[i]; }}
    if (q != NULL) *q = values[best];
    return {p}_a[best];
}}

"
    );
    let snap: String = (0..a)
        .map(|k| {
            format!(
                "    qi[{k}] = {};\n",
                lookup(
                    &format!("{p}_s{k}"),
                    &c.dims[k].snap,
                    p,
                    &format!("state[{k}]")
                )
            )
        })
        .collect();
    let observe: String = c
        .observe
        .iter()
        .enumerate()
        .map(|(k, o)| {
            format!(
                "    qi[{k}] = {};\n",
                lookup(&format!("{p}_o{k}"), o, p, &format!("observation[{k}]"))
            )
        })
        .collect();
    let _ = write!(
        s,
        "float {p}_q(const float state[{m}_STATE_DIMS], float action) {{
    int32_t qi[{m}_STATE_DIMS];
    float sq[{m}_RULES_], neg[{m}_RULES_];
{snap}    {p}_state_sums(qi, sq, neg);
    return {p}_conclude(sq, neg, {act});
}}

void {p}_q_values(const float state[{m}_STATE_DIMS], float q[{m}_ACTIONS]) {{
    int32_t qi[{m}_STATE_DIMS];
{snap}    {p}_values_at(qi, q);
}}

float {p}_best_action(const float state[{m}_STATE_DIMS], float *q) {{
    int32_t qi[{m}_STATE_DIMS];
{snap}    return {p}_best_at(qi, q);
}}

float {p}_policy(const float observation[{m}_STATE_DIMS]) {{
    int32_t qi[{m}_STATE_DIMS];
{observe}    return {p}_best_at(qi, NULL);
}}
",
        act = lookup(&format!("{p}_s{a}"), &c.dims[a].snap, p, "action"),
    );
}
