//! The behaviour comparison ([`Behaviour`]) as a verdict line, text lines and a Markdown table.

use std::fmt::Write;

use crate::diff::{Behaviour, BehaviourVerdict, Diff, Side};
use crate::evaluation::Evaluation;
use crate::report::code_span as code;

/// How many episode numbers a line lists before "...".
const LISTED: usize = 10;

/// The side's name: the diff's `a` or `b`.
fn name(diff: &Diff, side: Side) -> &str {
    match side {
        Side::A => &diff.a,
        Side::B => &diff.b,
    }
}

/// "behaviour on 20 starts: `B` is better, 8 successes against 4 (exact McNemar p = 0.388,
/// not significant at the 5% level)", with notes when the environments or starts differ.
pub(super) fn summary_line(diff: &Diff, b: &Behaviour) -> String {
    let (sa, sb) = (b.a.successes, b.b.successes);
    let verdict = match b.verdict {
        BehaviourVerdict::MoreSuccesses(side) => {
            let (win, lose) = if side == Side::A { (sa, sb) } else { (sb, sa) };
            let significance = if b.p_value < 0.05 {
                ""
            } else {
                ", not significant at the 5% level"
            };
            format!(
                "{} is better, {win} successes against {lose} (exact McNemar {}{significance})",
                code(name(diff, side)),
                p_text(b.p_value)
            )
        }
        BehaviourVerdict::HigherReward(side) => {
            let (win, lose) = if side == Side::A {
                (&b.a, &b.b)
            } else {
                (&b.b, &b.a)
            };
            format!(
                "{} is better, as many successes ({sa}) and a higher mean reward ({:.6} against {:.6})",
                code(name(diff, side)),
                win.reward.mean,
                lose.reward.mean
            )
        }
        BehaviourVerdict::Tie if b.identical => {
            format!("the same steps and reward from every start ({sa} successes each)")
        }
        BehaviourVerdict::Tie => {
            format!("neither is better ({sa} successes each, the same mean reward)")
        }
        BehaviourVerdict::Incomparable => format!(
            "neither is better ({sa} successes each; rewards of different environments are not compared)"
        ),
    };
    let mut line = if b.a.fixed_start && b.b.fixed_start {
        let runs = if b.episodes == 1 {
            "1 episode".to_owned()
        } else {
            format!("{} episodes, every one the same", b.episodes)
        };
        format!("behaviour from a fixed start ({runs}): {verdict}")
    } else {
        format!("behaviour on {} starts: {verdict}", b.episodes)
    };
    if !b.same_environment {
        line.push_str("; the environments differ, each ran in its own");
    }
    if !b.same_starts {
        line.push_str("; the episodes began in different states");
    }
    line
}

/// "p = 0.388", or "p < 0.001".
fn p_text(p: f64) -> String {
    if p < 0.001 {
        "p < 0.001".into()
    } else {
        format!("p = {p:.3}")
    }
}

/// "40.0%".
fn percent(rate: f64) -> String {
    format!("{:.1}%", rate * 100.0)
}

/// "8 of 20 (40.0%), 95% interval 21.9% .. 61.3%"; with a fixed start the interval says
/// nothing (every episode is the same one).
fn success(e: &Evaluation) -> String {
    let [lo, hi] = e.success_interval;
    if e.fixed_start {
        return format!(
            "{} of {} ({}), from a fixed start (every episode the same)",
            e.successes,
            e.episodes,
            percent(e.success_rate)
        );
    }
    format!(
        "{} of {} ({}), 95% interval {} .. {}",
        e.successes,
        e.episodes,
        percent(e.success_rate),
        percent(lo),
        percent(hi)
    )
}

fn steps(e: &Evaluation) -> String {
    format!(
        "mean {:.1}, min {}, max {}",
        e.steps.mean, e.steps.min, e.steps.max
    )
}

fn reward(e: &Evaluation) -> String {
    format!(
        "mean {:.6}, min {:.6}, max {:.6}",
        e.reward.mean, e.reward.min, e.reward.max
    )
}

/// Success, steps and reward of one side, named.
fn measures(e: &Evaluation) -> [(&'static str, String); 3] {
    [
        ("success", success(e)),
        ("steps", steps(e)),
        ("reward", reward(e)),
    ]
}

/// "5 only `A` (episodes 2, 5, 9, 11, 17)".
fn only(diff: &Diff, side: Side, episodes: &[usize]) -> String {
    let mut listed: Vec<String> = episodes.iter().take(LISTED).map(usize::to_string).collect();
    if episodes.len() > LISTED {
        listed.push("...".into());
    }
    let noun = if episodes.len() == 1 {
        "episode"
    } else {
        "episodes"
    };
    let list = if listed.is_empty() {
        String::new()
    } else {
        format!(" ({noun} {})", listed.join(", "))
    };
    format!("{} only {}{list}", episodes.len(), code(name(diff, side)))
}

/// "20 greedy episodes each from seed 0, at most 1000 steps".
fn setup(b: &Behaviour) -> String {
    format!(
        "{} greedy episodes each from seed {}, at most {} steps",
        b.episodes, b.seed, b.max_steps
    )
}

/// "in `cartpole`", or both environments when they differ.
fn environments(diff: &Diff, b: &Behaviour) -> String {
    if b.same_environment {
        format!("in {}", code(&b.a.environment))
    } else {
        format!(
            "{} in {}, {} in {}",
            code(&diff.a),
            code(&b.a.environment),
            code(&diff.b),
            code(&b.b.environment)
        )
    }
}

fn per_start(diff: &Diff, b: &Behaviour) -> String {
    let p = &b.paired;
    format!(
        "{} both succeed, {}, {}, {} neither",
        p.both,
        only(diff, Side::A, &p.only_a),
        only(diff, Side::B, &p.only_b),
        p.neither
    )
}

/// The behaviour lines after the differences: `-` lines for `a`, `+` lines for `b`.
pub(super) fn text(diff: &Diff, b: &Behaviour) -> String {
    let mut out = format!("behaviour: {}, {}\n", setup(b), environments(diff, b));
    for (sign, e) in [('-', &b.a), ('+', &b.b)] {
        for (what, value) in measures(e) {
            let _ = writeln!(out, "{sign} {what:<7} {value}");
        }
    }
    let _ = writeln!(out, "  per start: {}", per_start(diff, b));
    if !b.same_starts {
        out.push_str("  the episodes began in different states (other `start` lines or environments): the starts share their seeds, not their states\n");
    }
    out
}

/// The `## Behaviour` section.
pub(super) fn markdown(diff: &Diff, b: &Behaviour) -> String {
    let mut out = format!(
        "\n## Behaviour\n\n{}, {}.\n\n| | {} | {} |\n|:--|:--|:--|\n",
        setup(b),
        environments(diff, b),
        code(&diff.a),
        code(&diff.b)
    );
    for ((what, x), (_, y)) in measures(&b.a).into_iter().zip(measures(&b.b)) {
        let _ = writeln!(out, "| {what} | {x} | {y} |");
    }
    let _ = writeln!(out, "\nPer start: {}.", per_start(diff, b));
    if !b.same_starts {
        out.push_str("\nThe episodes began in different states (other `start` lines or environments): the starts share their seeds, not their states.\n");
    }
    out
}
