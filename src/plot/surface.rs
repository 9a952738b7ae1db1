//! The surface plot: a heat map over two state dimensions, every other state dimension fixed.
//! Each cell is coloured by the greedy action at its centre (categorical colours, fixed per
//! action, and a legend of the actions that occur) or by the best q there (viridis, with a labelled colour bar).
//!
//! Each axis spans the dimension's terms and rule positions, padded by one grid step (the
//! dimension's `resolution`, else its smallest term gap) on each side and kept within the
//! universe: the region the rules describe, with a margin to show how the answer extends past
//! the outermost terms. [`surface_axis`] gives that range.

use std::ops::Range;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{
    Area, Axes, CAPTION_SIZE, FONT, LABEL_SIZE, axis_range, build_chart, dimension_desc, draw_mesh,
    estimated_width, fraction, tick_label,
};
use crate::env::Quantiser;
use crate::error::{Diagnostics, Error, ErrorKind};
use crate::inference::{EnginePath, Interpolator};
use crate::model::{Dimension, RuleBase};
use crate::number::display_number;

/// The plot size in pixels.
const SIZE: (u32, u32) = (900, 720);
/// The width of the legend or colour bar column on the right.
const SIDE: u32 = 210;
/// The colour bar's width in pixels and the number of steps it is drawn in.
const BAR_WIDTH: u32 = 28;
const BAR_STEPS: usize = 128;
/// The height of one legend row in pixels (at most).
const ROW: u32 = 18;
/// The colour of cells without an answer (every q NaN).
const NO_ANSWER: RGBColor = RGBColor(127, 127, 127);

/// What colours a cell.
///
/// ```
/// use friq::plot::{SurfaceSpec, SurfaceValue};
///
/// let rb = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// let spec = |value| SurfaceSpec {
///     x: 0,
///     y: 1,
///     state: vec![0.0; 2],
///     value,
///     cells: 8,
///     quantise: false,
/// };
/// let action = friq::plot::surface(&rb, &spec(SurfaceValue::Action))?;
/// let q = friq::plot::surface(&rb, &spec(SurfaceValue::Q))?;
/// assert_ne!(action, q);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SurfaceValue {
    /// The greedy action: the first action with the largest q (docs/friq-spec.md 3.5).
    #[default]
    Action,
    /// The best q: the largest q over the actions.
    Q,
}

/// A surface plot: which state dimensions go on the axes, where the others are fixed, what
/// colours the cells and how many cells there are per axis.
///
/// ```
/// use friq::plot::{SurfaceSpec, SurfaceValue};
///
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// // `pole` across, `fall` up; the cart at rest in the centre.
/// let spec = SurfaceSpec {
///     x: 2,
///     y: 3,
///     state: vec![0.0, 0.0, f64::NAN, f64::NAN],
///     value: SurfaceValue::Action,
///     cells: 10,
///     quantise: true,
/// };
/// assert!(friq::plot::surface(&rb, &spec)?.starts_with("<svg"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceSpec {
    /// The state dimension on the x axis (an index into `rb.states`).
    pub x: usize,
    /// The state dimension on the y axis.
    pub y: usize,
    /// A value per state dimension: the fixed ones (NaN is "don't care"); the values at `x`
    /// and `y` are ignored.
    pub state: Vec<f64>,
    /// What colours a cell.
    pub value: SurfaceValue,
    /// Cells per axis: the plot has `cells × cells` of them.
    pub cells: usize,
    /// Query each cell as the controller sees it: the cell's state quantised as learning
    /// did ([`Quantiser::of`], the states `friq run` and `infer --policy` look rules up at),
    /// so the surface is the policy that runs, blocky where the grid is coarse. Without it the
    /// cells show the raw interpolation between the rules.
    pub quantise: bool,
}

/// The range state dimension `k` is plotted over: the smallest to the largest of its term
/// values and finite rule values, widened by one grid step (`resolution`, else the smallest
/// gap between two terms) on each side, within the universe. The whole universe when that
/// leaves nothing to plot (one value and no step).
///
/// ```
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let shift = friq::plot::surface_axis(&rb, 0);
/// assert_eq!(shift, -3.0..3.0); // the terms ±1, widened by the `resolution` 2
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn surface_axis(rb: &RuleBase, k: usize) -> Range<f64> {
    let dim = &rb.states[k];
    let (lo, hi) = dim
        .terms
        .iter()
        .map(|t| t.value)
        .chain(rb.rules.iter().map(|r| r.states[k]))
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    let (umin, umax) = dim.bounds();
    let step = dim.grid_step().unwrap_or(0.0);
    let (lo, hi) = ((lo - step).max(umin), (hi + step).min(umax));
    if hi > lo { lo..hi } else { umin..umax }
}

/// The cell edges of an axis: `cells + 1` values from `r.start` to exactly `r.end`.
fn edges(r: &Range<f64>, cells: usize) -> Vec<f64> {
    let width = r.end - r.start;
    (0..=cells)
        .map(|i| {
            if i == cells {
                r.end
            } else {
                r.start + i as f64 * width / cells as f64
            }
        })
        .collect()
}

/// The centre of cell `i` of `cells` over `r`: `start + (i + 0.5) · (end - start) / cells`.
fn centre(r: &Range<f64>, i: usize, cells: usize) -> f64 {
    r.start + (i as f64 + 0.5) * (r.end - r.start) / cells as f64
}

/// The answer in one cell: the greedy action and its q (`None` when every q is NaN).
type Cell = Option<(usize, f64)>;

/// The SVG surface plot. Cells are queried at their centres (see [`surface_axis`] for the
/// ranges) with [`Interpolator`] on the automatic path, as `friq infer --at` does, and drawn
/// row by row from the bottom, left to right.
///
/// ```
/// use friq::plot::{SurfaceSpec, SurfaceValue};
///
/// let rb = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// let spec = SurfaceSpec {
///     x: 0,
///     y: 1,
///     state: vec![0.0; 2],
///     value: SurfaceValue::Action,
///     cells: 6,
///     quantise: false,
/// };
/// let svg = friq::plot::surface(&rb, &spec)?;
/// assert!(svg.starts_with("<svg"));
/// let same_axes = SurfaceSpec { y: 0, ..spec };
/// assert!(friq::plot::surface(&rb, &same_axes).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn surface(rb: &RuleBase, spec: &SurfaceSpec) -> Result<String, Error> {
    check(rb, spec)?;
    let xr = surface_axis(rb, spec.x);
    let yr = surface_axis(rb, spec.y);
    let fi = Interpolator::new(rb, EnginePath::Auto)?;
    let mut ws = fi.workspace();
    let quantiser = if spec.quantise {
        Some(Quantiser::of(rb).map_err(first_error)?)
    } else {
        None
    };
    let mut state = spec.state.clone();
    let mut query = state.clone();
    let mut finite = state.clone();
    let mut cells: Vec<Cell> = Vec::with_capacity(spec.cells * spec.cells);
    for j in 0..spec.cells {
        state[spec.y] = centre(&yr, j, spec.cells);
        for i in 0..spec.cells {
            state[spec.x] = centre(&xr, i, spec.cells);
            controller_view(quantiser.as_ref(), &state, &mut finite, &mut query);
            let a = fi.at_state(&query, 0, &mut ws)?;
            let q = a.q[a.best];
            cells.push((!q.is_nan()).then_some((a.best, q)));
        }
    }
    let plot = Surface {
        rb,
        spec,
        xs: edges(&xr, spec.cells),
        ys: edges(&yr, spec.cells),
        x: xr,
        y: yr,
        cells,
    };
    super::svg(SIZE, |root| plot.draw(root))
}

/// The state a cell is looked up at: `state` itself, or quantised by `quantiser`, where a
/// don't-care (NaN) coordinate stays a don't-care.
/// `finite` is scratch space of the same length (the quantiser takes numbers only).
fn controller_view(
    quantiser: Option<&Quantiser>,
    state: &[f64],
    finite: &mut [f64],
    query: &mut [f64],
) {
    query.copy_from_slice(state);
    let Some(q) = quantiser else { return };
    for (f, v) in finite.iter_mut().zip(state) {
        *f = if v.is_nan() { 0.0 } else { *v };
    }
    q.quantise(finite, query);
    for (out, v) in query.iter_mut().zip(state) {
        if v.is_nan() {
            *out = f64::NAN;
        }
    }
}

/// The first of a rule-base's diagnostics (a plot reports one error).
fn first_error(d: Diagnostics) -> Error {
    d.0.into_iter()
        .next()
        .unwrap_or_else(|| Error::new(ErrorKind::InvalidValue, "the rule-base cannot be quantised"))
}

fn check(rb: &RuleBase, spec: &SurfaceSpec) -> Result<(), Error> {
    let n = rb.states.len();
    let bad = |m: String| Err(Error::new(ErrorKind::InvalidValue, m));
    if spec.x >= n || spec.y >= n {
        return bad(format!(
            "state dimension {} is out of range: the rule-base has {n}",
            spec.x.max(spec.y)
        ));
    }
    if spec.x == spec.y {
        return bad(format!(
            "both axes show `{}`: choose two different state dimensions",
            rb.states[spec.x].name
        ));
    }
    if spec.state.len() != n {
        return bad(format!(
            "{} state values for {n} state dimensions",
            spec.state.len()
        ));
    }
    if spec.cells == 0 {
        return bad("a surface needs at least one cell per axis".into());
    }
    Ok(())
}

/// What is drawn.
struct Surface<'a> {
    rb: &'a RuleBase,
    spec: &'a SurfaceSpec,
    x: Range<f64>,
    y: Range<f64>,
    /// Cell edges per axis.
    xs: Vec<f64>,
    ys: Vec<f64>,
    /// The cells, row by row from the bottom.
    cells: Vec<Cell>,
}

impl Surface<'_> {
    fn draw(&self, root: &Area) -> Result<(), Error> {
        let area = root.titled(&self.caption(), (FONT, CAPTION_SIZE))?;
        let (width, _) = area.dim_in_pixel();
        let (main, side) = area.split_horizontally(width - SIDE);
        let x_desc = dimension_desc(&self.rb.states[self.spec.x]);
        let y_desc = dimension_desc(&self.rb.states[self.spec.y]);
        let axes = Axes {
            grid: false,
            ..Axes::new(self.x.clone(), self.y.clone(), &x_desc, &y_desc)
        };
        let mut chart = build_chart(&main, None, &axes)?;
        let colour = self.colouring();
        let n = self.spec.cells;
        // Each cell reaches two pixels' worth into its right and upper neighbours (at least
        // one after rounding), which are drawn after it and cover the overlap: no background
        // shows between cells, at any zoom.
        let (w, h) = chart.plotting_area().dim_in_pixel();
        let dx = 2.0 * (self.x.end - self.x.start) / f64::from(w.max(1));
        let dy = 2.0 * (self.y.end - self.y.start) / f64::from(h.max(1));
        chart.draw_series(self.cells.iter().enumerate().map(|(k, cell)| {
            let (i, j) = (k % n, k / n);
            let right = self.xs[i + 1] + if i + 1 < n { dx } else { 0.0 };
            let top = self.ys[j + 1] + if j + 1 < n { dy } else { 0.0 };
            Rectangle::new(
                [(self.xs[i], self.ys[j]), (right, top)],
                colour(cell).filled(),
            )
        }))?;
        draw_mesh(&mut chart, &axes)?;
        match self.spec.value {
            SurfaceValue::Action => self.action_legend(&side),
            SurfaceValue::Q => self.colour_bar(&side),
        }
    }

    /// "greedy force at shift = right, speed = stands (60×60 cells)".
    fn caption(&self) -> String {
        let what = match self.spec.value {
            SurfaceValue::Action => format!("greedy {}", self.rb.action.name),
            SurfaceValue::Q => "best q".to_string(),
        };
        let fixed: Vec<String> = self
            .rb
            .states
            .iter()
            .enumerate()
            .filter(|(k, _)| *k != self.spec.x && *k != self.spec.y)
            .map(|(k, d)| format!("{} = {}", d.name, value_text(d, self.spec.state[k])))
            .collect();
        let at = if fixed.is_empty() {
            String::new()
        } else {
            format!(" at {}", fixed.join(", "))
        };
        let n = self.spec.cells;
        format!("{what}{at} ({n}×{n} cells)")
    }

    /// The colour of a cell.
    fn colouring(&self) -> Box<dyn Fn(&Cell) -> RGBColor + '_> {
        match self.spec.value {
            SurfaceValue::Action => {
                let count = self.rb.action.terms.len();
                Box::new(move |cell| match cell {
                    Some((a, _)) => action_colour(*a, count),
                    None => NO_ANSWER,
                })
            }
            SurfaceValue::Q => {
                let (lo, hi) = self.q_range();
                Box::new(move |cell| match cell {
                    Some((_, q)) => viridis(fraction(*q, lo, hi)),
                    None => NO_ANSWER,
                })
            }
        }
    }

    /// The greedy actions that occur, in the action dimension's term order.
    fn occurring(&self) -> Vec<usize> {
        let mut seen = vec![false; self.rb.action.terms.len()];
        for (a, _) in self.cells.iter().flatten() {
            seen[*a] = true;
        }
        (0..seen.len()).filter(|a| seen[*a]).collect()
    }

    /// The smallest and largest best q over the cells.
    fn q_range(&self) -> (f64, f64) {
        self.cells
            .iter()
            .flatten()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (_, q)| {
                (lo.min(*q), hi.max(*q))
            })
    }

    fn no_answer(&self) -> bool {
        self.cells.iter().any(Option::is_none)
    }

    /// One swatch per action that occurs: the term name, and its label when it differs.
    fn action_legend(&self, side: &Area) -> Result<(), Error> {
        let mut entries: Vec<(String, RGBColor)> = self
            .occurring()
            .into_iter()
            .map(|a| {
                let t = &self.rb.action.terms[a];
                let text = if t.display_label() == t.name {
                    t.name.clone()
                } else {
                    format!("{} ({})", t.name, t.display_label())
                };
                (text, action_colour(a, self.rb.action.terms.len()))
            })
            .collect();
        if self.no_answer() {
            entries.push(("no answer".into(), NO_ANSWER));
        }
        legend_column(side, &dimension_desc(&self.rb.action), &entries)
    }

    /// The viridis scale from the smallest to the largest best q, labelled on its right.
    fn colour_bar(&self, side: &Area) -> Result<(), Error> {
        let (lo, hi) = self.q_range();
        let Range { start: lo, end: hi } = if lo.is_finite() {
            axis_range(lo, hi)
        } else {
            0.0..1.0
        };
        let (width, _) = side.dim_in_pixel();
        let labels = 72;
        let left = 16;
        let mut chart = ChartBuilder::on(side)
            .margin(12)
            .margin_left(left)
            .margin_right(width - left - BAR_WIDTH - labels)
            .x_label_area_size(36)
            .right_y_label_area_size(labels)
            .build_cartesian_2d(0.0..1.0, lo..hi)?
            .set_secondary_coord(0.0..1.0, lo..hi);
        let step = (hi - lo) / BAR_STEPS as f64;
        chart.draw_series((0..BAR_STEPS).map(|i| {
            let (a, b) = (lo + i as f64 * step, lo + (i + 1) as f64 * step);
            let colour = viridis((i as f64 + 0.5) / BAR_STEPS as f64);
            Rectangle::new([(0.0, a), (1.0, b)], colour.filled())
        }))?;
        chart
            .configure_secondary_axes()
            .label_style((FONT, LABEL_SIZE))
            .axis_desc_style((FONT, LABEL_SIZE))
            .y_desc("best q")
            // Plotters sizes ticks by the plot area, 1 px on a bar this narrow; its labels
            // sit twice the tick size away, so a 5 px tick keeps them off the bar.
            .set_tick_mark_size(LabelAreaPosition::Right, 5)
            .x_labels(0)
            .y_label_formatter(&|q| tick_label(*q, hi - lo))
            .draw()?;
        if self.no_answer() {
            let (_, height) = side.dim_in_pixel();
            let y = height as i32 - 20;
            side.draw(&Rectangle::new(
                [(left as i32, y - 5), (left as i32 + 14, y + 5)],
                NO_ANSWER.filled(),
            ))?;
            let style = TextStyle::from((FONT, LABEL_SIZE).into_font())
                .pos(Pos::new(HPos::Left, VPos::Center));
            side.draw(&Text::new("no answer", (left as i32 + 20, y), style))?;
        }
        Ok(())
    }
}

/// A fixed value for the caption: the term's name when it sits on one, `any` for NaN, else
/// the number.
fn value_text(dim: &Dimension, v: f64) -> String {
    if v.is_nan() {
        return "any".into();
    }
    match dim.term_at(v) {
        Some(t) => t.name.clone(),
        None => display_number(v),
    }
}

/// A column of legend entries under a title: a colour swatch and its label each. Rows shrink
/// when there are too many to fit.
fn legend_column(area: &Area, title: &str, entries: &[(String, RGBColor)]) -> Result<(), Error> {
    let (width, height) = area.dim_in_pixel();
    let style =
        TextStyle::from((FONT, LABEL_SIZE).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    let x = 16;
    let top = 12 + ROW as i32 / 2;
    area.draw(&Text::new(title.to_string(), (x, top), style.clone()))?;
    let room = height.saturating_sub(12 + 2 * ROW) as usize;
    let row = (room / entries.len().max(1)).clamp(1, ROW as usize) as i32;
    for (k, (label, colour)) in entries.iter().enumerate() {
        let y = top + ROW as i32 + k as i32 * row;
        area.draw(&Rectangle::new(
            [(x, y - 5), (x + 14, y + 5)],
            colour.filled(),
        ))?;
        let fits = estimated_width(label) <= width as i32 - x - 24;
        let text = if fits {
            label.clone()
        } else {
            shorten(label, (width as i32 - x - 24) as usize)
        };
        area.draw(&Text::new(text, (x + 20, y), style.clone()))?;
    }
    Ok(())
}

/// A label cut to about `px` pixels, ending in `…`.
fn shorten(label: &str, px: usize) -> String {
    let keep = label
        .chars()
        .scan(0, |w, c| {
            *w += estimated_width(&c.to_string()) as usize;
            Some(*w)
        })
        .take_while(|w| *w + estimated_width("…") as usize <= px)
        .count();
    label
        .chars()
        .take(keep)
        .chain(std::iter::once('…'))
        .collect()
}

/// The colour of action `index` of `count`: the actions take the palette from both ends of
/// the action range inward (the first, the last, the second, the second to last, ...), so the
/// extreme actions get the strongest colours and an action keeps its colour in every plot of
/// the same rule-base.
fn action_colour(index: usize, count: usize) -> RGBColor {
    let d = index.min(count - 1 - index);
    categorical(2 * d + usize::from(index != d))
}

/// Distinct colours: the tab10 colours (without grey), their light variants, dark variants,
/// then hues a golden angle apart.
fn categorical(index: usize) -> RGBColor {
    const PALETTE: [RGBColor; 27] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
        RGBColor(174, 199, 232),
        RGBColor(255, 187, 120),
        RGBColor(152, 223, 138),
        RGBColor(255, 152, 150),
        RGBColor(197, 176, 213),
        RGBColor(196, 156, 148),
        RGBColor(247, 182, 210),
        RGBColor(219, 219, 141),
        RGBColor(158, 218, 229),
        RGBColor(11, 61, 102),
        RGBColor(139, 47, 107),
        RGBColor(107, 107, 15),
        RGBColor(122, 20, 22),
        RGBColor(20, 90, 20),
        RGBColor(138, 70, 0),
        RGBColor(75, 42, 110),
        RGBColor(11, 110, 122),
        RGBColor(74, 42, 34),
    ];
    match PALETTE.get(index) {
        Some(c) => *c,
        None => {
            let k = (index - PALETTE.len()) as f64;
            let (r, g, b) = HSLColor((k * 0.381_966_011_250_105).fract(), 0.65, 0.5).rgb();
            RGBColor(r, g, b)
        }
    }
}

/// The viridis colour map at `t` in [0, 1] (matplotlib's, linear between 11 samples).
fn viridis(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 11] = [
        (68, 1, 84),
        (72, 36, 117),
        (65, 68, 135),
        (53, 95, 141),
        (42, 120, 142),
        (33, 145, 140),
        (34, 168, 132),
        (68, 191, 112),
        (122, 209, 81),
        (189, 223, 38),
        (253, 231, 37),
    ];
    let t = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let i = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(0.5), RGBColor(33, 145, 140));
        let all: Vec<RGBColor> = (0..40).map(categorical).collect();
        for (i, a) in all.iter().enumerate() {
            assert!(!all[..i].contains(a), "colour {i} repeats");
        }
        // From both ends inward: 21 actions take the first 21 colours, each once.
        let mut slots: Vec<RGBColor> = (0..21).map(|i| action_colour(i, 21)).collect();
        assert_eq!(slots[0], categorical(0));
        assert_eq!(slots[20], categorical(1));
        assert_eq!(slots[10], categorical(20));
        slots.sort_by_key(|c| (c.0, c.1, c.2));
        slots.dedup();
        assert_eq!(slots.len(), 21);
        assert_eq!(action_colour(0, 1), categorical(0));
    }

    #[test]
    fn cells_tile_the_range() {
        let r = -0.3..0.7;
        let e = edges(&r, 3);
        assert_eq!(e.len(), 4);
        assert_eq!((e[0], e[3]), (-0.3, 0.7));
        assert!((centre(&r, 1, 3) - 0.2).abs() < 1e-15);
    }

    #[test]
    fn labels_are_shortened_to_fit() {
        let s = shorten("a very long action label indeed", 60);
        assert!(s.ends_with('…') && estimated_width(&s) <= 60, "{s}");
    }
}
