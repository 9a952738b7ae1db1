//! The partition plot of one dimension: its terms (grey lines, labelled by name), their fuzzy
//! sets (green triangles and trapezoids, when given) and where the rules sit (one red dot per
//! distinct rule value, with the number of rules there when more than one) over membership,
//! and under them, on an axis of its own, the scaling function (a blue line), so that a
//! constant steepness never hides the tops of the terms. Both panels share the x axis, which
//! spans the terms, their sets and the rule positions exactly; every tick is labelled.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{
    Area, Axes, Chart, FONT, LABEL_SIZE, RULE, SCALING, SET, TERM, build_chart, dimension_desc,
    draw_mesh, estimated_width, key_points, legend, with_legend,
};
use crate::error::{Error, ErrorKind};
use crate::inference::vague_env;
use crate::model::{Dimension, FuzzySet, RuleBase, Scaling, Term};
use crate::number::display_number;

/// The plot size in pixels.
const SIZE: (u32, u32) = (900, 560);
/// The height of the scaling panel under the membership panel, in pixels.
const SCALING_PANEL: u32 = 150;
/// Pixels between the y axis and the first term's name (and the last's and the edge).
const AXIS_GAP: i32 = 3;

/// The labelled (and only) membership ticks.
const MEMBERSHIP_TICKS: [f64; 6] = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0];
/// The bottom of the membership axis: room for the rule counts under the markers.
const BOTTOM: f64 = -0.22;
/// Rule markers' radius in pixels.
const MARKER: u32 = 5;

/// What is drawn for one dimension.
struct Partition<'a> {
    dim: &'a Dimension,
    /// The distinct rule values (NaN left out), ascending, with their rule counts.
    positions: Vec<(f64, usize)>,
    /// Rules that do not care about this dimension.
    dont_care: usize,
    /// The sampled scaling function over the plotted range, as (u, s).
    scaling: Vec<(f64, f64)>,
    x: std::ops::Range<f64>,
}

/// The SVG partition plot of dimension `index` (the states, then the action at index n).
///
/// # Errors
/// An `index` past the action, or a dimension whose scaling FIVE cannot sample.
///
/// ```
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let pole = friq::plot::partition(&rb, 2)?; // the third state dimension, `pole`
/// assert!(pole.starts_with("<svg") && pole.contains("upright"));
/// assert!(friq::plot::partition(&rb, 5).is_err()); // 4 states and the action
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn partition(rb: &RuleBase, index: usize) -> Result<String, Error> {
    let p = Partition::new(rb, index)?;
    super::svg(SIZE, |root| p.draw(root))
}

/// The longest file stem a dimension's plot gets (in characters, all ASCII).
const MAX_STEM: usize = 100;

/// A file name per dimension, in dimension order: the name with every character outside
/// `A-Za-z0-9_-` replaced by `_` (`dimension` when empty, at most 100 characters), made unique
/// with `-2`, `-3`, ... (ignoring case, as some file systems do, and keeping clear of the
/// report's own [`super::REPORT_PLOTS`]), then `.svg`.
///
/// ```
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let names = friq::plot::file_names(&rb);
/// assert_eq!(
///     names[..4],
///     ["shift.svg", "speed.svg", "pole.svg", "fall.svg"]
/// );
/// assert_eq!(names.len(), 5); // and the action's
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn file_names(rb: &RuleBase) -> Vec<String> {
    let mut taken: Vec<String> = super::REPORT_PLOTS.iter().map(|n| n.to_string()).collect();
    let mut names: Vec<String> = Vec::new();
    for d in rb.dimensions() {
        let mut base: String = d
            .name
            .chars()
            .take(MAX_STEM)
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        if base.is_empty() {
            base = "dimension".into();
        }
        let mut name = format!("{base}.svg");
        let mut n = 2;
        while taken.contains(&name.to_ascii_lowercase()) {
            name = format!("{base}-{n}.svg");
            n += 1;
        }
        taken.push(name.to_ascii_lowercase());
        names.push(name);
    }
    names
}

impl<'a> Partition<'a> {
    fn new(rb: &'a RuleBase, index: usize) -> Result<Partition<'a>, Error> {
        let dim = rb.dimensions().nth(index).ok_or_else(|| {
            let count = rb.dimensions().count();
            Error::new(
                ErrorKind::InvalidValue,
                format!(
                    "`{}` has no dimension {index}: its {count} dimensions are numbered 0 to {}",
                    rb.name,
                    count - 1
                ),
            )
            .hint("the states come first, in order, then the action")
        })?;
        let values: Vec<f64> = rb
            .rules
            .iter()
            .map(|r| r.states.get(index).copied().unwrap_or(r.action))
            .collect();
        let mut cared: Vec<f64> = values.iter().copied().filter(|v| !v.is_nan()).collect();
        cared.sort_by(f64::total_cmp);
        let mut positions: Vec<(f64, usize)> = Vec::new();
        for v in &cared {
            match positions.last_mut() {
                Some((last, n)) if last == v => *n += 1,
                _ => positions.push((*v, 1)),
            }
        }
        let x = x_range(dim, &positions);
        let env = vague_env(dim)?;
        let scaling = env
            .universe()
            .points()
            .iter()
            .zip(env.samples())
            .filter(|(u, _)| (x.start..=x.end).contains(*u))
            .map(|(u, s)| (*u, *s))
            .collect();
        Ok(Partition {
            dim,
            dont_care: values.len() - cared.len(),
            positions,
            scaling,
            x,
        })
    }

    fn draw(&self, root: &Area) -> Result<(), Error> {
        let (area, strip) = with_legend(root);
        let (_, height) = area.dim_in_pixel();
        let (upper, lower) = area.split_vertically(height - SCALING_PANEL);
        let rotate = self.labels_crowded();
        let top = if rotate { 1.55 } else { 1.2 };
        let caption = format!(
            "{}: {} terms, {} rules at {} positions",
            self.dim.display_label(),
            self.dim.terms.len(),
            self.positions.iter().map(|(_, n)| n).sum::<usize>() + self.dont_care,
            self.positions.len()
        );
        let axes = Axes {
            y_ticks: Some(MEMBERSHIP_TICKS.to_vec()),
            ..Axes::new(self.x.clone(), BOTTOM..top, "", "membership")
        };
        let mut chart = build_chart(&upper, Some(&caption), &axes)?;
        draw_mesh(&mut chart, &axes)?;
        self.draw_terms(&mut chart, rotate)?;
        self.draw_sets(&mut chart)?;
        self.draw_rules(&mut chart)?;
        self.draw_scaling(&lower)?;
        legend(&strip, &self.legend())
    }

    /// Pixels per unit of the x axis (about: the plot area's width is estimated).
    fn px(&self) -> f64 {
        (SIZE.0 as f64 - 100.0) / (self.x.end - self.x.start)
    }

    /// Where a term's horizontal name is anchored: centred over the term, unless that would
    /// cross an end of the axis, where it starts (or ends) at the term instead.
    fn anchor(&self, t: &Term) -> HPos {
        let half = estimated_width(&t.name) as f64 / 2.0;
        if (t.value - self.x.start) * self.px() < half {
            HPos::Left
        } else if (self.x.end - t.value) * self.px() < half {
            HPos::Right
        } else {
            HPos::Center
        }
    }

    /// How far a term's horizontal name reaches left and right of the term, in pixels.
    fn reach(&self, t: &Term) -> (f64, f64) {
        let w = estimated_width(&t.name) as f64;
        match self.anchor(t) {
            HPos::Left => (0.0, w),
            HPos::Right => (w, 0.0),
            HPos::Center => (w / 2.0, w / 2.0),
        }
    }

    /// Whether the term names would overlap if written horizontally.
    fn labels_crowded(&self) -> bool {
        self.dim.terms.windows(2).any(|w| {
            let room = (w[1].value - w[0].value) * self.px();
            room < self.reach(&w[0]).1 + self.reach(&w[1]).0 + 6.0
        })
    }

    fn draw_terms(&self, chart: &mut Chart, rotate: bool) -> Result<(), Error> {
        chart.draw_series(
            self.dim
                .terms
                .iter()
                .map(|t| PathElement::new(vec![(t.value, 0.0), (t.value, 1.0)], TERM)),
        )?;
        let font = (FONT, LABEL_SIZE).into_font();
        let style = |t: &Term| {
            if rotate {
                TextStyle::from(font.clone().transform(FontTransform::Rotate270))
                    .pos(Pos::new(HPos::Left, VPos::Center))
            } else {
                TextStyle::from(font.clone()).pos(Pos::new(self.anchor(t), VPos::Bottom))
            }
        };
        chart.draw_series(self.dim.terms.iter().map(|t| {
            EmptyElement::at((t.value, 1.04))
                + Text::new(t.name.clone(), (self.nudge(t, rotate), 0), style(t))
        }))?;
        Ok(())
    }

    /// Pixels a term's name moves right (left, negative) off the y axis at the start of the x
    /// axis (off the plot's edge at its end), so that the first and last names do not cross
    /// them: a horizontal name starts (ends) [`AXIS_GAP`] pixels off, a rotated one (as wide
    /// as the font is high) keeps half its height and the gap clear.
    fn nudge(&self, t: &Term, rotate: bool) -> i32 {
        if !rotate {
            return match self.anchor(t) {
                HPos::Left => AXIS_GAP,
                HPos::Right => -AXIS_GAP,
                HPos::Center => 0,
            };
        }
        let clear = f64::from(LABEL_SIZE) / 2.0 + f64::from(AXIS_GAP);
        let left = (t.value - self.x.start) * self.px();
        let right = (self.x.end - t.value) * self.px();
        if left < clear {
            (clear - left).ceil() as i32
        } else if right < clear {
            -((clear - right).ceil() as i32)
        } else {
            0
        }
    }

    fn draw_sets(&self, chart: &mut Chart) -> Result<(), Error> {
        let sets = self.dim.terms.iter().filter_map(|t| t.set.as_ref());
        chart.draw_series(sets.map(|s| {
            let points = match *s {
                FuzzySet::Triangle([a, b, c]) => vec![(a, 0.0), (b, 1.0), (c, 0.0)],
                FuzzySet::Trapezoid([a, b, c, d]) => {
                    vec![(a, 0.0), (b, 1.0), (c, 1.0), (d, 0.0)]
                }
            };
            PathElement::new(points, SET.stroke_width(2))
        }))?;
        Ok(())
    }

    fn draw_rules(&self, chart: &mut Chart) -> Result<(), Error> {
        chart.draw_series(
            self.positions
                .iter()
                .map(|(v, _)| Circle::new((*v, 0.0), MARKER, RULE.filled())),
        )?;
        let style = TextStyle::from((FONT, LABEL_SIZE - 2).into_font())
            .color(&RULE)
            .pos(Pos::new(HPos::Center, VPos::Top));
        chart.draw_series(
            self.positions
                .iter()
                .filter(|(_, n)| *n > 1)
                .map(|(v, n)| Text::new(format!("×{n}"), (*v, -0.05), style.clone())),
        )?;
        Ok(())
    }

    /// The scaling function on its own panel, from 0 to above its largest finite steepness;
    /// an infinite steepness is drawn at the top.
    fn draw_scaling(&self, area: &Area) -> Result<(), Error> {
        let max = self
            .scaling
            .iter()
            .map(|(_, s)| *s)
            .filter(|s| s.is_finite())
            .fold(0.0, f64::max);
        let top = if max > 0.0 { max * 1.25 } else { 1.0 };
        let x_desc = dimension_desc(self.dim);
        let axes = Axes {
            // A low panel: few ticks, so that their labels do not touch.
            y_ticks: Some(key_points(&(0.0..top), 5)),
            ..Axes::new(self.x.clone(), 0.0..top, &x_desc, "scaling")
        };
        let mut chart = build_chart(area, None, &axes)?;
        draw_mesh(&mut chart, &axes)?;
        let line = self.scaling.iter().map(|(u, s)| (*u, s.min(top * 0.98)));
        chart.draw_series(LineSeries::new(line, SCALING.stroke_width(2)))?;
        Ok(())
    }

    fn legend(&self) -> Vec<(String, RGBColor)> {
        let mut entries = Vec::new();
        if self.dim.terms.iter().any(|t| t.set.is_some()) {
            entries.push(("fuzzy sets".to_string(), SET));
        }
        let scaling = match self.dim.scaling {
            Scaling::Constant(s) => format!("scaling {} (lower panel)", display_number(s)),
            Scaling::Terms => "scaling from the sets (lower panel)".to_string(),
        };
        entries.push((scaling, SCALING));
        entries.push(("terms".to_string(), TERM));
        let mut rules = "rule positions".to_string();
        if self.dont_care > 0 {
            rules = format!("{rules} ({} rules don't care)", self.dont_care);
        }
        entries.push((rules, RULE));
        entries
    }
}

/// The plotted range: from the smallest to the largest of the term values, their fuzzy sets'
/// points and the rule positions, within the universe. A single value is widened by the grid
/// step on each side (the whole universe without one).
fn x_range(dim: &Dimension, positions: &[(f64, usize)]) -> std::ops::Range<f64> {
    let set_points = dim.terms.iter().flat_map(|t| match &t.set {
        Some(FuzzySet::Triangle(p)) => p.to_vec(),
        Some(FuzzySet::Trapezoid(p)) => p.to_vec(),
        None => Vec::new(),
    });
    let (lo, hi) = dim
        .terms
        .iter()
        .map(|t| t.value)
        .chain(set_points)
        .chain(positions.iter().map(|(v, _)| *v))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    let (umin, umax) = dim.bounds();
    let step = if hi > lo {
        0.0
    } else {
        dim.grid_step().unwrap_or(f64::INFINITY)
    };
    let (lo, hi) = ((lo - step).max(umin), (hi + step).min(umax));
    if hi > lo { lo..hi } else { umin..umax }
}
