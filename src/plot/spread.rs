//! The spread of a sweep's runs (`friq sweep`'s `summary.svg`): one panel per figure, a point
//! per run and the median as a line.

use super::curve::{Panel, THRESHOLD, draw_panels};
use super::{ACCEPTED, CAPTION_SIZE, FONT, REJECTED, legend, with_legend};
use crate::error::Error;

/// One figure of a sweep's runs.
///
/// ```
/// use friq::plot::SpreadPanel;
///
/// let steps = [120.0, 500.0, 500.0];
/// let panel = SpreadPanel {
///     name: "steps",
///     points: steps
///         .iter()
///         .enumerate()
///         .map(|(i, &s)| (i as f64 + 1.0, s, s >= 475.0))
///         .collect(),
///     median: 500.0,
/// };
/// let svg = friq::plot::spread("3 runs", &[panel])?;
/// assert!(svg.contains("steps"));
/// # Ok::<(), friq::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SpreadPanel<'a> {
    /// The figure's name, the panel's y axis.
    pub name: &'a str,
    /// `(run number, value, meets the threshold)` per run that has the figure.
    pub points: Vec<(f64, f64, bool)>,
    /// The median over the runs, drawn as a line.
    pub median: f64,
}

/// The panels stacked over the run number: a run that meets the task's threshold is a
/// filled dot, one that misses it a ring.
///
/// ```
/// let panels = [friq::plot::SpreadPanel {
///     name: "rules",
///     points: vec![(1.0, 3.0, true), (2.0, 5.0, false)],
///     median: 4.0,
/// }];
/// let svg = friq::plot::spread("sweep of cart-pole: 2 runs", &panels)?;
/// assert!(svg.starts_with("<svg"));
/// // Runs are counted: no tick between two of them is labelled.
/// assert!(svg.contains("\n2\n</text>") && !svg.contains("\n1.2\n</text>"));
/// # Ok::<(), friq::Error>(())
/// ```
///
/// # Errors
/// Plotters failed to draw.
pub fn spread(title: &str, panels: &[SpreadPanel<'_>]) -> Result<String, Error> {
    let panels: Vec<Panel<'_>> = panels
        .iter()
        .map(|p| Panel {
            name: p.name,
            line: Vec::new(),
            marks: p.points.iter().map(|&(x, y, ok)| ((x, y), ok)).collect(),
            level: Some(p.median),
        })
        .collect();
    let height = 80 + 150 * panels.len().max(1) as u32;
    super::svg((900, height), |root| {
        let area = root.titled(title, (FONT, CAPTION_SIZE))?;
        let (area, strip) = with_legend(&area);
        draw_panels(&area, "run", &panels, None)?;
        legend(
            &strip,
            &[
                ("meets the task's threshold".to_string(), ACCEPTED),
                ("misses it".to_string(), REJECTED),
                ("median".to_string(), THRESHOLD),
            ],
        )
    })
}
