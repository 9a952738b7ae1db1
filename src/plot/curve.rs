//! Plots of a run over time: the learning curve (per episode) and the reduction history (per
//! trial). Each series gets its own panel, stacked over a shared x axis.

use plotters::prelude::*;

use super::{
    ACCEPTED, Area, Axes, CAPTION_SIZE, FONT, REJECTED, SERIES, build_chart, draw_mesh, legend,
    on_axis, range_of, with_legend,
};
use crate::error::Error;
use crate::logs::{EpisodeRecord, ReductionLog, TrainingLog, TrialRecord};
use crate::number::display_number;

/// Marker radius in pixels.
const MARKER: u32 = 4;
/// The success threshold's line (a panel's level) and the stop test's.
pub(super) const THRESHOLD: RGBColor = RGBColor(44, 160, 44);
const STOP: RGBColor = RGBColor(255, 127, 14);

/// What the learning curve marks besides the series.
///
/// ```
/// use friq::logs::TrainingLog;
/// use friq::plot::CurveMarks;
///
/// let text =
///     "episode,steps,reward,rules,max_dq,seconds\n1,12,-4,33,250.5,0.01\n2,1000,0,34,0,0.4\n";
/// let log = TrainingLog::parse(&friq::Source::new("train.log.csv", text))?;
/// let marks = CurveMarks {
///     success_above: Some(0.0),
///     stop_episode: Some(2),
/// };
/// assert_ne!(
///     friq::plot::learning_curve(&log, &marks)?,
///     friq::plot::learning_curve(&log, &CurveMarks::default())?
/// );
/// # Ok::<(), friq::Error>(())
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CurveMarks {
    /// `success_above`: a horizontal line on the reward panel.
    pub success_above: Option<f64>,
    /// The episode after which the stop test held: a vertical line on every panel.
    pub stop_episode: Option<u64>,
}

/// One panel: a line, marks (accepted or not) and a horizontal reference level.
pub(super) struct Panel<'a> {
    pub(super) name: &'a str,
    pub(super) line: Vec<(f64, f64)>,
    pub(super) marks: Vec<((f64, f64), bool)>,
    pub(super) level: Option<f64>,
}

impl<'a> Panel<'a> {
    /// A panel with a line only.
    fn line(name: &'a str, line: Vec<(f64, f64)>) -> Panel<'a> {
        Panel {
            name,
            line,
            marks: Vec::new(),
            level: None,
        }
    }

    /// Every y the panel must show.
    fn ys(&self) -> impl Iterator<Item = f64> + '_ {
        let marks = self.marks.iter().map(|((_, y), _)| *y);
        self.line
            .iter()
            .map(|(_, y)| *y)
            .chain(marks)
            .chain(self.level)
    }

    /// Every x the panel shows.
    fn xs(&self) -> impl Iterator<Item = f64> + '_ {
        let marks = self.marks.iter().map(|((x, _), _)| *x);
        self.line.iter().map(|(x, _)| *x).chain(marks)
    }
}

/// The learning curve of a training log: reward, steps and rules per episode, one panel each;
/// with `marks`, the success threshold on the reward panel and the episode where the stop
/// test held across all three, named in a legend.
///
/// ```
/// use friq::logs::TrainingLog;
/// use friq::plot::CurveMarks;
///
/// let text =
///     "episode,steps,reward,rules,max_dq,seconds\n1,12,-4,33,250.5,0.01\n2,1000,0,34,0,0.4\n";
/// let log = TrainingLog::parse(&friq::Source::new("train.log.csv", text))?;
/// let svg = friq::plot::learning_curve(&log, &CurveMarks::default())?;
/// assert!(svg.starts_with("<svg"));
/// assert_eq!(
///     svg,
///     friq::plot::learning_curve(&log, &CurveMarks::default())?
/// ); // the same bytes
/// # Ok::<(), friq::Error>(())
/// ```
pub fn learning_curve(log: &TrainingLog, marks: &CurveMarks) -> Result<String, Error> {
    let e = &log.episodes;
    let series = |f: fn(&EpisodeRecord) -> f64| -> Vec<(f64, f64)> {
        e.iter().map(|ep| (ep.episode as f64, f(ep))).collect()
    };
    let last = e.last().expect("a training log has episodes");
    // The last line's episode number: a log of parallel agents has a line per merge.
    let title = format!(
        "learning curve: {} episodes, the last {} steps, reward {}, {} rules",
        last.episode,
        last.steps,
        display_number(last.reward),
        last.rules
    );
    let mut reward = Panel::line("reward", series(|ep| ep.reward));
    reward.level = marks.success_above;
    let panels = [
        reward,
        Panel::line("steps", series(|ep| ep.steps as f64)),
        Panel::line("rules", series(|ep| ep.rules as f64)),
    ];
    let mut entries = Vec::new();
    if let Some(r) = marks.success_above {
        entries.push((
            format!("success: reward above {}", display_number(r)),
            THRESHOLD,
        ));
    }
    if let Some(n) = marks.stop_episode {
        entries.push((format!("stop test held after episode {n}"), STOP));
    }
    let stop = marks.stop_episode.map(|n| n as f64);
    super::svg((900, 720), |root| {
        let area = root.titled(&title, (FONT, CAPTION_SIZE))?;
        if entries.is_empty() {
            return draw_panels(&area, "episode", &panels, None);
        }
        let (area, strip) = with_legend(&area);
        draw_panels(&area, "episode", &panels, stop)?;
        legend(&strip, &entries)
    })
}

/// The reduction history of a reduction log: rules left and reward per trial. The reward line
/// follows the current rule-base (the baseline, then each accepted candidate); rejected
/// trials are red rings off the line, and trials that ran no episode have no reward point.
/// Accepted trials are filled green dots. The title's counts are
/// [`ReductionLog::verdict_counts`], as the report's.
///
/// ```
/// use friq::logs::ReductionLog;
///
/// let text = "trial,rules_removed,accepted,steps,reward,rules\n\
///     1,0,true,1000,0,5\n2,1,false,20,-1,5\n3,1,true,1000,0,4\n";
/// let log = ReductionLog::parse(&friq::Source::new("r.reduce.csv", text))?;
/// let svg = friq::plot::reduction_history(&log)?;
/// assert!(svg.starts_with("<svg") && svg.contains("</svg>"));
/// # Ok::<(), friq::Error>(())
/// ```
pub fn reduction_history(log: &ReductionLog) -> Result<String, Error> {
    let initial = log.initial_rules();
    let left = log.rules_left();
    let (accepted, rejected) = log.verdict_counts();
    let trial = |t: &TrialRecord| t.trial as f64;
    let title = format!(
        "reduction: from {initial} to {} rules in {} trials, {accepted} accepted, {rejected} rejected",
        left.last().copied().unwrap_or(initial),
        log.trials.len(),
    );
    let rules_left: Vec<((f64, f64), bool)> = log
        .trials
        .iter()
        .zip(&left)
        .map(|(t, l)| ((trial(t), *l as f64), t.accepted))
        .collect();
    let rewards: Vec<((f64, f64), bool)> = log
        .trials
        .iter()
        .filter_map(|t| Some(((trial(t), t.reward?), t.accepted)))
        .collect();
    let panels = [
        Panel {
            name: "rules left",
            line: rules_left.iter().map(|(p, _)| *p).collect(),
            marks: rules_left,
            level: None,
        },
        Panel {
            name: "reward",
            line: rewards
                .iter()
                .filter(|(_, a)| *a)
                .map(|(p, _)| *p)
                .collect(),
            marks: rewards,
            level: None,
        },
    ];
    super::svg((900, 600), |root| {
        let area = root.titled(&title, (FONT, CAPTION_SIZE))?;
        let (area, strip) = with_legend(&area);
        draw_panels(&area, "trial", &panels, None)?;
        legend(
            &strip,
            &[
                ("accepted".to_string(), ACCEPTED),
                ("rejected".to_string(), REJECTED),
            ],
        )
    })
}

/// The panels stacked in `area`, sharing the x range of all their points, with a vertical
/// line at `x_mark` on each.
pub(super) fn draw_panels(
    area: &Area,
    x_desc: &str,
    panels: &[Panel],
    x_mark: Option<f64>,
) -> Result<(), Error> {
    let x = range_of(panels.iter().flat_map(Panel::xs));
    for (panel, cell) in panels.iter().zip(area.split_evenly((panels.len(), 1))) {
        let y = range_of(panel.ys());
        let axes = Axes {
            whole_x: true,
            ..Axes::new(x.clone(), y.clone(), x_desc, panel.name)
        };
        let mut chart = build_chart(&cell, None, &axes)?;
        draw_mesh(&mut chart, &axes)?;
        let at = |(x, y): (f64, f64)| (on_axis(x), on_axis(y));
        if let Some(level) = panel.level {
            let ends = [(x.start, level), (x.end, level)].map(at);
            chart.draw_series(LineSeries::new(ends, THRESHOLD.stroke_width(2)))?;
        }
        if let Some(mark) = x_mark {
            let ends = [(mark, y.start), (mark, y.end)].map(at);
            chart.draw_series(LineSeries::new(ends, STOP.stroke_width(2)))?;
        }
        chart.draw_series(LineSeries::new(
            panel.line.iter().copied().map(at),
            SERIES.stroke_width(2),
        ))?;
        chart.draw_series(panel.marks.iter().map(|(p, a)| {
            if *a {
                Circle::new(at(*p), MARKER, ACCEPTED.filled())
            } else {
                Circle::new(at(*p), MARKER, REJECTED.stroke_width(2))
            }
        }))?;
    }
    Ok(())
}
