//! How a forward selection's validation reads (docs/friq-spec.md 9): the starts it was
//! selected on and the held-out ones side by side, each with its 95% Wilson interval and the
//! seed that draws them, and the verdict.

use crate::evaluation::wilson_interval;
use crate::reduce::{Judged, Report, Starts, Validation};
use crate::report::{ValidationContext, ValidationRow};

/// The table and verdict of a validation, e.g.
///
/// ```text
///              starts  seed              steps  success  95% interval
/// selection       100  11                 1000  100/100  96.3% .. 100.0%
/// held out        100  6251802226311563   1000  100/100  96.3% .. 100.0%
/// held out        100  6251802226311563  10000   99/100  94.6% .. 99.8%
/// validation holds: at least 99% on the held-out starts at both horizons
/// ```
///
/// ```
/// use friq::workflow::reduction::{Judged, Starts, Validation};
///
/// let judged = |seed, horizon, successes| Judged {
///     starts: Starts {
///         seed,
///         episodes: 100,
///         horizon,
///     },
///     successes,
///     reward: 0.0,
/// };
/// let v = Validation {
///     selection: judged(11, 1000, 100),
///     short: judged(62, 1000, 100),
///     long: judged(62, 10000, 99),
///     target: 0.99,
///     lower_bound: false,
///     held: true,
/// };
/// let table = friq::workflow::validation_table(&v);
/// assert!(table.lines().nth(3).unwrap().starts_with("held out"));
/// assert!(table.contains(" 99/100"));
/// ```
pub fn validation_table(v: &Validation) -> String {
    let rows = [
        ("selection", &v.selection),
        ("held out", &v.short),
        ("held out", &v.long),
    ];
    let cells: Vec<[String; 6]> = rows.iter().map(|(name, j)| row(name, j)).collect();
    let header = ["", "starts", "seed", "steps", "success", "95% interval"].map(String::from);
    let mut widths = [0; 6];
    for r in std::iter::once(&header).chain(&cells) {
        for (w, c) in widths.iter_mut().zip(r) {
            *w = (*w).max(c.chars().count());
        }
    }
    let mut out = String::new();
    for r in std::iter::once(&header).chain(&cells) {
        let line = format!(
            "{:<w0$}  {:>w1$}  {:<w2$}  {:>w3$}  {:>w4$}  {}",
            r[0],
            r[1],
            r[2],
            r[3],
            r[4],
            r[5],
            w0 = widths[0],
            w1 = widths[1],
            w2 = widths[2],
            w3 = widths[3],
            w4 = widths[4],
        );
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out.push_str(&verdict(v));
    out.push('\n');
    out
}

/// The report's view of `v`: its rows (the intervals in percent) and verdict.
pub(super) fn context(v: &Validation) -> ValidationContext {
    let row = |name: &str, j: &Judged| ValidationRow {
        name: name.into(),
        starts: j.starts.episodes,
        seed: j.starts.seed,
        steps: j.starts.horizon,
        successes: j.successes,
        interval: wilson_interval(j.successes, j.starts.episodes).map(|p| 100.0 * p),
    };
    ValidationContext {
        held: v.held,
        verdict: verdict(v),
        rows: vec![
            row("selection", &v.selection),
            row("held out", &v.short),
            row("held out", &v.long),
        ],
    }
}

/// One row: name, starts, seed, steps, successes, interval.
fn row(name: &str, j: &Judged) -> [String; 6] {
    let [lo, hi] = wilson_interval(j.successes, j.starts.episodes);
    [
        name.into(),
        j.starts.episodes.to_string(),
        j.starts.seed.to_string(),
        j.starts.horizon.to_string(),
        format!("{}/{}", j.successes, j.starts.episodes),
        format!("{} .. {}", percent(lo), percent(hi)),
    ]
}

fn percent(p: f64) -> String {
    format!("{:.1}%", 100.0 * p)
}

/// "validation holds: …" or "not validated: …".
///
/// ```
/// use friq::workflow::reduction::{Judged, Starts, Validation};
///
/// let judged = |successes| Judged {
///     starts: Starts {
///         seed: 1,
///         episodes: 100,
///         horizon: 1000,
///     },
///     successes,
///     reward: 0.0,
/// };
/// let v = Validation {
///     selection: judged(100),
///     short: judged(100),
///     long: judged(99),
///     target: 0.99,
///     lower_bound: false,
///     held: true,
/// };
/// assert_eq!(
///     friq::workflow::verdict(&v),
///     "validation holds: at least 99% on the held-out starts at both horizons"
/// );
/// ```
pub fn verdict(v: &Validation) -> String {
    let what = if v.lower_bound {
        "the 95% interval's lower end at least"
    } else {
        "at least"
    };
    let need = format!(
        "{what} {} on the held-out starts at both horizons",
        crate::number::format(100.0 * v.target) + "%"
    );
    if v.held {
        format!("validation holds: {need}")
    } else {
        format!(
            "not validated: no rule-base the search built reached {need} (and the selection's target); the result is the best it found"
        )
    }
}

/// One sentence for the provenance of a reduced rule file.
pub(super) fn provenance_sentence(report: &Report) -> String {
    report.validation.as_ref().map_or(String::new(), sentence)
}

/// The validation that the provenance of `rb`'s last reduction records ([`sentence`]), for
/// its report (of `extract`'s result in memory, or of the file alone). The rewards are not
/// recorded (0), and the selection's horizon is the held-out starts' shorter one.
pub(super) fn recorded(rb: &crate::model::RuleBase) -> Option<Validation> {
    let rest = super::provenance::recorded_reduction(rb)?
        .split_once(" Validation on ")?
        .1;
    let (_, rest) = rest.split_once(" held-out starts (seed ")?;
    let (held_seed, rest) = rest.split_once("): success ")?;
    let (short, rest) = fraction(rest, " steps and ")?;
    let (long, rest) = fraction(rest, " steps, against ")?;
    let (successes, rest) = rest.split_once('/')?;
    let (episodes, rest) = rest.split_once(" on the selection's starts (seed ")?;
    let (seed, rest) = rest.split_once("); it ")?;
    let held = rest.starts_with("holds");
    let (_, rest) = rest.split_once("`validation_success_rate` ")?;
    let end = rest.find([',', ')'])?;
    let starts = |seed: &str, (episodes, horizon): (usize, usize)| -> Option<Starts> {
        Some(Starts {
            seed: seed.parse().ok()?,
            episodes,
            horizon,
        })
    };
    let judged = |starts, successes| Judged {
        starts,
        successes,
        reward: 0.0,
    };
    Some(Validation {
        selection: judged(
            starts(seed, (episodes.parse().ok()?, short.2))?,
            successes.parse().ok()?,
        ),
        short: judged(starts(held_seed, (short.1, short.2))?, short.0),
        long: judged(starts(held_seed, (long.1, long.2))?, long.0),
        target: rest[..end].parse().ok()?,
        lower_bound: rest[end..].starts_with(", judged by the lower end"),
        held,
    })
}

/// "A/N over H" up to `end`: (A, N, H) and what follows.
fn fraction<'a>(text: &'a str, end: &str) -> Option<((usize, usize, usize), &'a str)> {
    let (part, rest) = text.split_once(end)?;
    let (a, part) = part.split_once('/')?;
    let (n, h) = part.split_once(" over ")?;
    Some(((a.parse().ok()?, n.parse().ok()?, h.parse().ok()?), rest))
}

/// The provenance sentence of `v`, which [`recorded`] reads back.
fn sentence(v: &Validation) -> String {
    let held = if v.held { "holds" } else { "does not hold" };
    let bound = if v.lower_bound {
        ", judged by the lower end of the 95% Wilson interval"
    } else {
        ""
    };
    format!(
        " Validation on {} held-out starts (seed {}): success {}/{} over {} steps and {}/{} over {} steps, against {}/{} on the selection's starts (seed {}); it {held} (`validation_success_rate` {}{bound}).",
        v.long.starts.episodes,
        v.long.starts.seed,
        v.short.successes,
        v.short.starts.episodes,
        v.short.starts.horizon,
        v.long.successes,
        v.long.starts.episodes,
        v.long.starts.horizon,
        v.selection.successes,
        v.selection.starts.episodes,
        v.selection.starts.seed,
        crate::number::format(v.target),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn judged(seed: u64, horizon: usize, successes: usize) -> Judged {
        Judged {
            starts: Starts {
                seed,
                episodes: 100,
                horizon,
            },
            successes,
            reward: 0.0,
        }
    }

    fn table2() -> crate::model::RuleBase {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        crate::load(&dir.join("tests/fixtures/valid/table2.frb")).unwrap()
    }

    #[test]
    fn a_recorded_validation_reads_back_as_written() {
        for (held, lower_bound) in [(true, false), (false, true)] {
            let v = Validation {
                selection: judged(79, 1000, 200),
                short: judged(5197848171493249, 1000, 97),
                long: judged(5197848171493249, 10000, 93),
                target: 0.97,
                lower_bound,
                held,
            };
            let mut rb = table2();
            rb.comments.push(format!(
                "Reduced by `friq reduce --strategy forward-selection` (docs/friq-spec.md 5, strategy 23): 469 -> 4 rules.{}",
                sentence(&v)
            ));
            assert_eq!(recorded(&rb), Some(v));
        }
    }

    #[test]
    fn a_file_without_a_recorded_validation_has_none() {
        let mut rb = table2();
        assert_eq!(recorded(&rb), None);
        rb.comments.push("Reduced by `friq reduce --strategy min-q` (docs/friq-spec.md 5, strategy 1): 9 -> 4 rules.".into());
        assert_eq!(recorded(&rb), None);
    }

    #[test]
    fn a_validation_reads_as_a_table_with_intervals_and_seeds() {
        let v = Validation {
            selection: judged(11, 1000, 100),
            short: judged(62518, 1000, 100),
            long: judged(62518, 10000, 99),
            target: 0.99,
            lower_bound: false,
            held: true,
        };
        insta::assert_snapshot!(validation_table(&v), @r"
                   starts  seed   steps  success  95% interval
        selection     100  11      1000  100/100  96.3% .. 100.0%
        held out      100  62518   1000  100/100  96.3% .. 100.0%
        held out      100  62518  10000   99/100  94.6% .. 99.8%
        validation holds: at least 99% on the held-out starts at both horizons
        ");
    }
}
