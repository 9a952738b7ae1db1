//! Plots as SVG (plotters' SVG backend only): deterministic, the same input gives the same bytes.
//!
//! - [`partition`]: one dimension's terms, fuzzy sets, scaling function and rule positions;
//! - [`learning_curve`]: reward, steps and rules per construction episode (a training log);
//! - [`reduction_history`]: rules left and reward per reduction trial, accepted or rejected;
//! - [`spread`]: a sweep's runs, a panel per figure with its median;
//! - [`surface`]: a heat map of the greedy action or the best q over two state dimensions, the
//!   others fixed.
//!
//! Text is written as SVG `<text>` elements for the viewer to lay out; plotters only estimates
//! its size, so no font files or system libraries are involved.

mod curve;
mod partition;
mod spread;
mod surface;

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

pub use curve::{CurveMarks, learning_curve, reduction_history};
pub use partition::{file_names, partition};
pub use spread::{SpreadPanel, spread};
pub use surface::{SurfaceSpec, SurfaceValue, surface, surface_axis};

use crate::error::{Error, ErrorKind};
use crate::model::Dimension;
use crate::number::display_number;

/// The policy surface's file in a report folder.
pub const SURFACE_FILE: &str = "surface.svg";
/// The learning curve's file in a report folder.
pub const LEARNING_FILE: &str = "learning.svg";
/// The reduction history's file in a report folder.
pub const REDUCTION_FILE: &str = "reduction.svg";
/// The plots a report folder holds besides the partitions: no dimension's plot
/// ([`file_names`]) is given one of these names.
pub const REPORT_PLOTS: [&str; 3] = [SURFACE_FILE, LEARNING_FILE, REDUCTION_FILE];

/// The font family of every text.
const FONT: &str = "sans-serif";
/// Text sizes in pixels.
const CAPTION_SIZE: u32 = 18;
const LABEL_SIZE: u32 = 12;
/// Height of the legend strip under a plot.
const LEGEND_HEIGHT: u32 = 28;

/// Series colours.
const SCALING: RGBColor = RGBColor(31, 119, 180);
const SET: RGBColor = RGBColor(44, 160, 44);
const TERM: RGBColor = RGBColor(150, 150, 150);
const RULE: RGBColor = RGBColor(214, 39, 40);
const SERIES: RGBColor = RGBColor(31, 119, 180);
const ACCEPTED: RGBColor = RGBColor(44, 160, 44);
const REJECTED: RGBColor = RGBColor(214, 39, 40);

/// A drawing area of an SVG document.
type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;
/// A chart with f64 axes.
type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Xy>;
type Xy = Cartesian2d<RangedCoordf64, Ticked>;

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for Error {
    fn from(e: DrawingAreaErrorKind<E>) -> Error {
        Error::new(ErrorKind::Plot, format!("cannot draw the plot: {e}"))
    }
}

/// Draw on a white SVG canvas of `size` pixels and return the document.
fn svg(size: (u32, u32), draw: impl FnOnce(&Area) -> Result<(), Error>) -> Result<String, Error> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, size).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root)?;
        root.present()?;
    }
    Ok(out)
}

/// The largest magnitude on a plot axis: a quarter of the largest f64, so that every span
/// (`end - start`, padding included) stays finite. Plotters searches tick positions by steps
/// of the span; an infinite or zero span never ends that search (issue 8, 2.3).
const AXIS_LIMIT: f64 = f64::MAX / 4.0;

/// A value as drawn: within the axis limit (a value beyond is drawn at the edge).
fn on_axis(v: f64) -> f64 {
    v.clamp(-AXIS_LIMIT, AXIS_LIMIT)
}

/// [lo, hi] within the axis limit, a single value widened by 1 (or by a billionth of it when
/// 1 is below its rounding): never empty, its span finite.
fn axis_range(lo: f64, hi: f64) -> Range<f64> {
    let (lo, hi) = (on_axis(lo), on_axis(hi));
    if hi > lo {
        lo..hi
    } else {
        let pad = (lo.abs() * 1e-9).max(1.0);
        lo - pad..hi + pad
    }
}

/// The range [lo, hi] widened by 5% on each side (see [`axis_range`] for a single value).
fn padded(lo: f64, hi: f64) -> Range<f64> {
    if on_axis(hi) > on_axis(lo) {
        let r = axis_range(lo, hi);
        let pad = (r.end - r.start) * 0.05;
        r.start - pad..r.end + pad
    } else {
        axis_range(lo, hi)
    }
}

/// Where `v` lies between `lo` and `hi`, from 0 to 1 (0.5 when they are equal); halved
/// first, so that no difference overflows near the largest f64.
fn fraction(v: f64, lo: f64, hi: f64) -> f64 {
    let span = hi / 2.0 - lo / 2.0;
    if span > 0.0 {
        ((v / 2.0 - lo / 2.0) / span).clamp(0.0, 1.0)
    } else {
        0.5
    }
}

/// The range of some values, padded; `0..1` when there are none.
fn range_of(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if lo.is_finite() {
        padded(lo, hi)
    } else {
        0.0..1.0
    }
}

/// The axes of a chart.
struct Axes<'a> {
    x: Range<f64>,
    y: Range<f64>,
    x_desc: &'a str,
    y_desc: &'a str,
    /// The y ticks, each labelled, when they are not plotters' choice over the whole range: a
    /// range with room for annotations then has no unlabelled tick at its ends.
    y_ticks: Option<Vec<f64>>,
    /// Draw the light grid lines (not under a heat map).
    grid: bool,
    /// The x axis counts (episodes, trials, runs): ticks between whole numbers go unlabelled.
    whole_x: bool,
}

impl<'a> Axes<'a> {
    /// Axes labelled over their whole range, without a right axis.
    fn new(x: Range<f64>, y: Range<f64>, x_desc: &'a str, y_desc: &'a str) -> Axes<'a> {
        Axes {
            y_ticks: None,
            x,
            y,
            x_desc,
            y_desc,
            grid: true,
            whole_x: false,
        }
    }
}

/// A chart with a caption (if any) and room for the axes; [`draw_mesh`] draws them.
fn build_chart<'a, 'b>(
    area: &'a Area<'b>,
    caption: Option<&str>,
    axes: &Axes,
) -> Result<Chart<'a, 'b>, Error> {
    let mut builder = ChartBuilder::on(area);
    if let Some(c) = caption {
        builder.caption(c, (FONT, CAPTION_SIZE));
    }
    Ok(builder
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(axes.x.clone(), y_coord(axes))?)
}

/// The y coordinate: the given ticks, else plotters' own key points over the range (as many
/// as its default of eleven labels allows, as without given ticks).
fn y_coord(axes: &Axes) -> Ticked {
    let ticks = match &axes.y_ticks {
        Some(t) => t.clone(),
        None => key_points(&axes.y, 11),
    };
    Ticked {
        inner: axes.y.clone().into(),
        ticks,
    }
}

/// Plotters' round tick values over a range, at most `n` of them.
fn key_points(range: &Range<f64>, n: usize) -> Vec<f64> {
    RangedCoordf64::from(range.clone()).key_points(n)
}

/// An f64 axis with fixed ticks (plotters' `WithKeyPoints` has no default label format, so
/// the mesh could not label it).
#[derive(Clone)]
struct Ticked {
    inner: RangedCoordf64,
    ticks: Vec<f64>,
}

impl Ranged for Ticked {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        // Light points (between the ticks) are never drawn.
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> Range<f64> {
        self.inner.range()
    }
}

/// The axes, with numbers for reading, and a light mesh.
fn draw_mesh(chart: &mut Chart, axes: &Axes) -> Result<(), Error> {
    let x_span = axes.x.end - axes.x.start;
    let y_span = axes.y.end - axes.y.start;
    let mut mesh = chart.configure_mesh();
    if !axes.grid {
        mesh.disable_mesh();
    }
    mesh.max_light_lines(0)
        .bold_line_style(RGBColor(235, 235, 235))
        .label_style((FONT, LABEL_SIZE))
        .axis_desc_style((FONT, LABEL_SIZE))
        .x_label_formatter(&|x| match axes.whole_x && x.fract() != 0.0 {
            true => String::new(),
            false => tick_label(*x, x_span),
        })
        .y_label_formatter(&|y| tick_label(*y, y_span))
        .x_desc(axes.x_desc)
        .y_desc(axes.y_desc)
        .draw()?;
    Ok(())
}

/// A dimension's axis description: its label, with the name (when they differ) and the unit
/// in parentheses: `shift (m)`, `pole pos (pole, rad)`.
fn dimension_desc(dim: &Dimension) -> String {
    let mut notes: Vec<&str> = Vec::new();
    if dim.display_label() != dim.name {
        notes.push(&dim.name);
    }
    notes.extend(dim.unit.as_deref());
    if notes.is_empty() {
        dim.display_label().to_string()
    } else {
        format!("{} ({})", dim.display_label(), notes.join(", "))
    }
}

/// A tick label: the number for reading, with rounding noise around 0 (`-2.2e-16` on an axis
/// spanning 2) written as 0.
fn tick_label(v: f64, span: f64) -> String {
    if v.abs() < span.abs() * 1e-9 {
        "0".into()
    } else {
        display_number(v)
    }
}

/// A row of legend entries: a colour swatch and its label each.
fn legend(area: &Area, entries: &[(String, RGBColor)]) -> Result<(), Error> {
    let style =
        TextStyle::from((FONT, LABEL_SIZE).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    let y = (LEGEND_HEIGHT / 2) as i32;
    let mut x = 76;
    for (label, colour) in entries {
        area.draw(&Rectangle::new(
            [(x, y - 5), (x + 14, y + 5)],
            colour.filled(),
        ))?;
        area.draw(&Text::new(label.clone(), (x + 20, y), style.clone()))?;
        x += 20 + estimated_width(label) + 24;
    }
    Ok(())
}

/// A text's estimated width in pixels at the label size (plotters writes a font size of
/// size/1.24, and sans-serif averages about half an em per character).
fn estimated_width(text: &str) -> i32 {
    (text.chars().count() as f64 * LABEL_SIZE as f64 / 1.24 * 0.55).ceil() as i32
}

/// The plot area and the legend strip under it.
fn with_legend<'a>(root: &Area<'a>) -> (Area<'a>, Area<'a>) {
    let (_, height) = root.dim_in_pixel();
    root.split_vertically(height - LEGEND_HEIGHT)
}
