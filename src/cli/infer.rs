//! `friq infer FILE --at "dim=value,..." | --csv QUERIES`: ask a rule-base for q.

use std::fmt::Write as _;
use std::path::PathBuf;

use serde::Serialize;

use friq::RuleBase;
use friq::env::Quantiser;
use friq::inference::{EnginePath, Interpolator, PartialPoint, parse_point};
use friq::unstable::language;
use friq::unstable::number;
use friq::unstable::output;
use friq::{Error, ErrorKind};

/// Interpolate q with FIVE.
///
/// With a state (`--at "shift=1,speed=0,pole=0.05,fall=-1"`) it prints q for every action, the
/// best action and the rules that carry the answer, with their normalised weights. When `--at`
/// names the action too (`...,force=0.35`) it prints the one interpolated q at that point, by the
/// general path. Values are numbers or term names; `any` means "don't care". With `--csv` it
/// answers a batch: a header of dimension names and one query per row; the output has q per
/// action (or the one q) per row. With `--policy` the state is a raw observation: it is
/// quantised as `friq train` and `friq run` do (the file's grid, or the reference quantiser of
/// the paper's benchmarks in `compat = reference`) and the best action there is the one
/// `friq run` takes.
#[derive(clap::Args)]
pub struct Args {
    /// The `.frb` file.
    file: PathBuf,
    /// One query: `DIM=VALUE` pairs separated by commas.
    #[arg(long, conflicts_with = "csv", required_unless_present = "csv")]
    at: Option<String>,
    /// A csv file of queries (header: dimension names).
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Output file (default: standard output).
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    format: OutFormat,
    /// How many contributing rules to show.
    #[arg(long, default_value_t = 5)]
    top: usize,
    /// Also list rules whose normalised weight rounds to 0.0000 (by default only the rules
    /// that visibly contribute are listed).
    #[arg(long)]
    all_rules: bool,
    /// The FIVE path: the fast one needs fixed-step universes and constant scaling.
    #[arg(long, value_enum, default_value = "auto")]
    path: PathArg,
    /// Treat the state as a raw observation and quantise it as learning does first, so the
    /// best action is the one `friq run` takes there (without an `environment` line, the
    /// file's grid, as a caller's environment is learned on).
    #[arg(long)]
    policy: bool,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum OutFormat {
    /// Readable text (csv for `--csv` batches).
    Text,
    Json,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum PathArg {
    Auto,
    General,
    Fast,
}

impl From<PathArg> for EnginePath {
    fn from(p: PathArg) -> EnginePath {
        match p {
            PathArg::Auto => EnginePath::Auto,
            PathArg::General => EnginePath::General,
            PathArg::Fast => EnginePath::Fast,
        }
    }
}

/// A query: one value per state dimension, plus the action if given.
struct Query {
    states: Vec<f64>,
    action: Option<f64>,
}

impl Query {
    /// The query of `point`; with `policy`, its state quantised as learning does.
    fn new(
        rb: &RuleBase,
        point: &PartialPoint,
        policy: Option<&Quantiser>,
    ) -> Result<Query, Error> {
        let mut states = point.states(rb)?;
        let action = point.action();
        if let Some(quantiser) = policy {
            if action.is_some() {
                return Err(Error::new(
                    ErrorKind::InvalidValue,
                    "`--policy` answers for an observation: leave the action out",
                ));
            }
            if let Some(k) = states.iter().position(|v| v.is_nan()) {
                return Err(Error::new(
                    ErrorKind::InvalidValue,
                    format!(
                        "`--policy` needs a value for every state dimension, `{}` is `any`",
                        rb.states[k].name
                    ),
                ));
            }
            let raw = states.clone();
            quantiser.quantise(&raw, &mut states);
        }
        Ok(Query { states, action })
    }
}

pub fn run(args: Args) -> super::Outcome {
    let text = answer(&args)?;
    output::write_or_stdout(args.output.as_deref(), &text)?;
    Ok(super::SUCCESS)
}

/// Every answer is a finite number, or an error: FIVE's q of finite rules is one unless they
/// lie near the end of the range of numbers.
fn finite(answers: &[f64]) -> Result<(), Error> {
    match answers.iter().find(|q| !q.is_finite()) {
        None => Ok(()),
        Some(q) => Err(Error::new(
            ErrorKind::NonFinite,
            format!(
                "the rules give no finite answer here: FIVE combines their q to {}",
                number::format(*q)
            ),
        )
        .hint("keep every q well inside ±1.8e308 (a q that large comes from rewards too large for learning)")),
    }
}

fn answer(args: &Args) -> Result<String, friq::Diagnostics> {
    let rb = friq::load(&args.file)?;
    let quantiser = if args.policy {
        Some(Quantiser::of(&rb)?)
    } else {
        None
    };
    if rb.rules.is_empty() {
        return Err(Error::new(
            ErrorKind::Missing,
            format!(
                "{}: the rule-base has no rules to interpolate",
                args.file.display()
            ),
        )
        .hint("add a rule such as `if ... then ... (q = 0)`")
        .into());
    }
    match (&args.at, &args.csv) {
        (Some(at), _) => {
            let query = Query::new(&rb, &parse_point(&rb, at)?, quantiser.as_ref())?;
            Ok(single(&rb, &query, args)?)
        }
        (None, Some(path)) => Ok(batch(&rb, path, args, quantiser.as_ref())?),
        (None, None) => Err(Error::new(ErrorKind::Missing, "give `--at` or `--csv`").into()),
    }
}

#[derive(Serialize)]
struct ActionQ<'a> {
    action: &'a str,
    value: f64,
    q: f64,
}

#[derive(Serialize)]
struct RuleShare {
    rule: usize,
    weight: f64,
    text: String,
}

#[derive(Serialize)]
struct SingleAnswer<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    q: Option<f64>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    actions: Vec<ActionQ<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    best: Option<&'a str>,
    rules: Vec<RuleShare>,
}

fn single(rb: &RuleBase, query: &Query, args: &Args) -> Result<String, Error> {
    let answer = match query.action {
        // A full point: the one interpolated q, by the general path.
        Some(a) => {
            let fi = Interpolator::new(rb, EnginePath::General)?;
            let mut ws = fi.workspace();
            let mut point = query.states.clone();
            point.push(a);
            let q = fi.q_at(&point, &mut ws)?;
            finite(&[q])?;
            let rules = shares(rb, &fi.contributions(&point, args.top, &mut ws)?, args);
            SingleAnswer {
                q: Some(q),
                actions: Vec::new(),
                best: None,
                rules,
            }
        }
        None => {
            let fi = Interpolator::new(rb, args.path.into())?;
            let mut ws = fi.workspace();
            let ans = fi.at_state(&query.states, args.top, &mut ws)?;
            finite(&ans.q)?;
            let actions = rb
                .action
                .terms
                .iter()
                .zip(&ans.q)
                .map(|(t, q)| ActionQ {
                    action: &t.name,
                    value: t.value,
                    q: *q,
                })
                .collect();
            let best = Some(rb.action.terms[ans.best].name.as_str());
            SingleAnswer {
                q: None,
                actions,
                best,
                rules: shares(rb, &ans.contributions, args),
            }
        }
    };
    Ok(match args.format {
        OutFormat::Json => serde_json::to_string_pretty(&answer).expect("serializable") + "\n",
        OutFormat::Text => single_text(rb, &answer),
    })
}

/// The smallest normalised weight that shows as non-zero with four decimals.
const VISIBLE_WEIGHT: f64 = 0.00005;

/// The listed rules: those that visibly contribute, or all with `--all-rules`.
fn shares(rb: &RuleBase, list: &[friq::inference::Contribution], args: &Args) -> Vec<RuleShare> {
    list.iter()
        .filter(|c| args.all_rules || c.weight >= VISIBLE_WEIGHT)
        .map(|c| RuleShare {
            rule: c.rule + 1,
            weight: c.weight,
            text: language::print_rule(rb, &rb.rules[c.rule]),
        })
        .collect()
}

fn single_text(rb: &RuleBase, a: &SingleAnswer<'_>) -> String {
    let mut out = String::new();
    if let Some(q) = a.q {
        let _ = writeln!(out, "q = {}", number::format(q));
    }
    if !a.actions.is_empty() {
        let width = a
            .actions
            .iter()
            .map(|x| x.action.chars().count())
            .max()
            .unwrap_or(0);
        let _ = writeln!(out, "{}  q", padded(&rb.action.name, width));
        for x in &a.actions {
            let mark = if Some(x.action) == a.best {
                "  <- best"
            } else {
                ""
            };
            let _ = writeln!(
                out,
                "{}  {}{mark}",
                padded(x.action, width),
                number::format(x.q)
            );
        }
    }
    if let Some(best) = a.best {
        let _ = writeln!(out, "\nbest action: {best}");
    }
    let _ = writeln!(out, "\nrules carrying the answer (normalised weight):");
    for r in &a.rules {
        let _ = writeln!(out, "  R{:<4} {:>8.4}  {}", r.rule, r.weight, r.text);
    }
    out
}

/// Answer every row of a csv of queries.
/// `text` and spaces to `width` characters (`format!`'s width stops at 65,535).
fn padded(text: &str, width: usize) -> String {
    let fill = width.saturating_sub(text.chars().count());
    format!("{text}{}", " ".repeat(fill))
}

fn batch(
    rb: &RuleBase,
    path: &std::path::Path,
    args: &Args,
    policy: Option<&Quantiser>,
) -> Result<String, Error> {
    let text = friq::unstable::input::read_text(path, friq::unstable::input::Kind::Table)?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines
        .next()
        .ok_or_else(|| Error::new(ErrorKind::Missing, format!("{}: no header", path.display())))?;
    let record = |i: usize, line: &str| {
        super::csv::record(line).map_err(|m| {
            Error::new(
                ErrorKind::Import,
                format!("{}:{}: {m}", path.display(), i + 1),
            )
        })
    };
    let header = record(0, header)?;
    let names: Vec<&str> = header.iter().map(|n| n.trim()).collect();
    let fast = Interpolator::new(rb, args.path.into())?;
    let general = Interpolator::new(rb, EnginePath::General)?;
    let mut ws = fast.workspace();
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut queries: Vec<Vec<String>> = Vec::new();
    let mut full_points = None;
    for (i, line) in lines {
        let fields = record(i, line)?;
        if fields.len() != names.len() {
            return Err(Error::new(
                ErrorKind::Import,
                format!(
                    "{}:{}: expected {} fields, found {}",
                    path.display(),
                    i + 1,
                    names.len(),
                    fields.len()
                ),
            ));
        }
        let query = PartialPoint::from_pairs(
            rb,
            names.iter().copied().zip(fields.iter().map(String::as_str)),
        )
        .and_then(|p| Query::new(rb, &p, policy))
        .map_err(|e| {
            Error::new(
                e.kind(),
                format!("{}:{}: {}", path.display(), i + 1, e.message()),
            )
        })?;
        if *full_points.get_or_insert(query.action.is_some()) != query.action.is_some() {
            return Err(Error::new(
                ErrorKind::Import,
                format!(
                    "{}:{}: every row must give the action, or none",
                    path.display(),
                    i + 1
                ),
            ));
        }
        queries.push(fields);
        let answers = match query.action {
            Some(a) => {
                let mut point = query.states;
                point.push(a);
                vec![general.q_at(&point, &mut ws)?]
            }
            None => fast.at_state(&query.states, 0, &mut ws)?.q,
        };
        finite(&answers).map_err(|e| {
            Error::new(
                e.kind(),
                format!("{}:{}: {}", path.display(), i + 1, e.message()),
            )
            .hint(e.hint_text().unwrap_or_default())
        })?;
        rows.push(answers);
    }
    let state_rows = full_points != Some(true);
    // Each row repeats its query, then the answers: q per action and the best action for a
    // state, the one q for a full point.
    let mut columns: Vec<String> = names.iter().map(|n| n.to_string()).collect();
    if state_rows {
        columns.extend(rb.action.terms.iter().map(|t| t.name.clone()));
        columns.push("best".into());
    } else {
        columns.push("q".into());
    }
    let table: Vec<Vec<serde_json::Value>> = rows
        .iter()
        .zip(&queries)
        .map(|(r, query)| {
            let mut cells: Vec<serde_json::Value> = query.iter().map(|f| f.trim().into()).collect();
            cells.extend(r.iter().map(|q| serde_json::Value::from(*q)));
            if state_rows {
                let best = friq::unstable::five::first_max(r).0;
                cells.push(rb.action.terms[best].name.as_str().into());
            }
            cells
        })
        .collect();
    Ok(match args.format {
        OutFormat::Json => {
            let objects: Vec<indexmap::IndexMap<&str, serde_json::Value>> = table
                .into_iter()
                .map(|r| columns.iter().map(String::as_str).zip(r).collect())
                .collect();
            serde_json::to_string_pretty(&objects).expect("serializable") + "\n"
        }
        OutFormat::Text => {
            let header: Vec<String> = columns.iter().map(|c| super::csv::field(c)).collect();
            let mut out = header.join(",") + "\n";
            for r in table {
                let cells: Vec<String> = r
                    .iter()
                    .map(|v| match v {
                        serde_json::Value::Number(_) => {
                            number::format(v.as_f64().unwrap_or(f64::NAN))
                        }
                        serde_json::Value::String(s) => super::csv::field(s),
                        other => other.to_string(),
                    })
                    .collect();
                out.push_str(&cells.join(","));
                out.push('\n');
            }
            out
        }
    })
}
