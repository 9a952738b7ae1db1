//! A rule-base as a FIVE engine, and the questions a user asks it.
//!
//! [`Interpolator`] builds the per-dimension vague environments from the model (universe,
//! scaling, docs/friq-spec.md 2.1-2.5), loads the rules in rule-base order and answers: q for every
//! action at a state with the best action and the rules that carry the answer, or the one
//! interpolated q at a full state-action point. [`parse_point`] reads the values a user gives
//! by name (`shift=1,pole=upright`), as `friq infer --at` and `friq plot surface --fix` do.

use serde::Serialize;

use crate::error::{Error, ErrorKind, did_you_mean, list_words};
pub use crate::five::ExactHit;
use crate::five::{self, ActionSet, Engine, Hit, SnapPath, VagueEnv, Workspace};
use crate::model::{Dimension, FuzzySet, RuleBase, Scaling, UniverseSpec};
use crate::number;

/// Which FIVE path answers queries (docs/friq-spec.md 2.6).
///
/// ```
/// use friq::inference::{EnginePath, Interpolator};
///
/// let rb = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// let state = [-0.5, 0.0];
/// let fast = Interpolator::new(&rb, EnginePath::Fast)?;
/// let general = Interpolator::new(&rb, EnginePath::General)?;
/// let q = |i: &Interpolator| i.at_state(&state, 0, &mut i.workspace()).map(|a| a.q);
/// assert_eq!(q(&fast)?, q(&general)?); // the same bits by either path
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EnginePath {
    /// The fast path when every dimension allows it (fixed-step universe, constant
    /// steepness), else the general one.
    #[default]
    Auto,
    /// \[M\] general snapping: any universe and scaling.
    General,
    /// \[C\] fixres snapping, as the reference implementation.
    Fast,
}

/// The vague environment of one dimension.
pub(crate) fn vague_env(d: &Dimension) -> Result<VagueEnv, Error> {
    let err = |e: five::FiveError| Error::from(e).within(format_args!("dimension `{}`", d.name));
    let universe = match &d.universe {
        UniverseSpec::Range { min, max, step } => five::Universe::fixed_step(*min, *max, *step),
        UniverseSpec::Points(p) => five::Universe::from_points(p.clone()),
    }
    .map_err(err)?;
    match d.scaling {
        Scaling::Constant(s) => VagueEnv::constant(universe, s),
        Scaling::Terms => {
            let sets: Vec<five::Breakpoints> = d
                .terms
                .iter()
                .filter_map(|t| t.set.as_ref())
                .map(|s| match *s {
                    FuzzySet::Triangle([a, b, c]) => five::Breakpoints::Triangle(a, b, c),
                    FuzzySet::Trapezoid([a, b, c, e]) => five::Breakpoints::Trapezoid(a, b, c, e),
                })
                .collect();
            five::ScalingFunction::from_sets(&sets)
                .and_then(|f| VagueEnv::new(universe, &f, five::Sampling::Linear))
        }
    }
    .map_err(err)
}

/// A rule-base loaded into FIVE.
///
/// ```
/// use friq::inference::{EnginePath, Interpolator};
///
/// let rb = friq::parse_str(
///     "line.frb",
///     "rulebase line\n\
/// state x { universe 0 .. 1 step 0.01 term low = 0 term high = 1 }\n\
/// action push { universe -1 .. 1 step 1 term back = -1 term on = 1 }\n\
/// if x is low then on (q = 10)\n\
/// if x is high then back (q = 5)\n",
/// )?;
/// let five = Interpolator::new(&rb, EnginePath::Auto)?;
/// let mut ws = five.workspace();
/// assert_eq!(five.q_at(&[0.0, 1.0], &mut ws)?, 10.0); // an exact hit of rule 1
/// let answer = five.at_state(&[0.3], 2, &mut ws)?;
/// assert_eq!(rb.action.terms[answer.best].name, "on");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Interpolator {
    engine: Engine,
    actions: ActionSet,
    policy: ExactHit,
}

/// The answer at a state: q per action, the best action and the rules behind it.
///
/// ```
/// use friq::inference::{EnginePath, Interpolator};
///
/// let rb = friq::parse_str(
///     "line.frb",
///     "rulebase line\n\
/// state x { universe 0 .. 1 step 0.01 term low = 0 term high = 1 }\n\
/// action push { universe -1 .. 1 step 1 term back = -1 term on = 1 }\n\
/// if x is low then on (q = 10)\n\
/// if x is high then back (q = 5)\n",
/// )?;
/// let five = Interpolator::new(&rb, EnginePath::Auto)?;
/// let answer = five.at_state(&[0.9], 2, &mut five.workspace())?;
/// assert_eq!(answer.q.len(), 2); // one q per action term
/// assert!(answer.q[0] < answer.q[1]);
/// assert_eq!(answer.best, 1); // `on`: rule 1 carries it even near `high`
/// assert_eq!(answer.contributions[0].rule, 0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Serialize)]
pub struct StateAnswer {
    /// q of every action term, in the action dimension's order.
    pub q: Vec<f64>,
    /// Index of the best action: the first maximum (docs/friq-spec.md 3.5).
    pub best: usize,
    /// The rules with the largest normalised weight at (state, best action), largest first.
    pub contributions: Vec<Contribution>,
}

/// One rule's share of an interpolated answer.
///
/// ```
/// use friq::inference::{EnginePath, Interpolator};
///
/// let rb = friq::parse_str(
///     "line.frb",
///     "rulebase line\n\
/// state x { universe 0 .. 1 step 0.01 term low = 0 term high = 1 }\n\
/// action push { universe -1 .. 1 step 1 term back = -1 term on = 1 }\n\
/// if x is low then on (q = 10)\n\
/// if x is high then back (q = 5)\n",
/// )?;
/// let five = Interpolator::new(&rb, EnginePath::Auto)?;
/// let shares = five.contributions(&[0.3, 1.0], 2, &mut five.workspace())?;
/// assert_eq!(shares[0].rule, 0);
/// assert!((shares.iter().map(|c| c.weight).sum::<f64>() - 1.0).abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Contribution {
    /// 0-based rule index in rule-base order.
    pub rule: usize,
    /// Normalised weight w_r / Σw (1 for an exact hit, docs/friq-spec.md 2.10).
    pub weight: f64,
}

impl Interpolator {
    /// Load a rule-base. Shepard power from the settings (default m); exact hits answered as
    /// [`Interpolator::exact_hit`] says for the file's `compat` (docs/friq-spec.md 2.9, Q9).
    pub fn new(rb: &RuleBase, path: EnginePath) -> Result<Interpolator, Error> {
        let envs = rb
            .dimensions()
            .map(vague_env)
            .collect::<Result<Vec<_>, _>>()?;
        let err =
            |e: five::FiveError| Error::from(e).within(format_args!("rule-base `{}`", rb.name));
        let mut engine = Engine::new(envs)
            .and_then(|e| e.with_power(rb.shepard_power()))
            .map_err(err)?;
        let snap = match path {
            EnginePath::General => SnapPath::General,
            EnginePath::Fast => SnapPath::Fast,
            EnginePath::Auto if engine.supports_fast_path() => SnapPath::Fast,
            EnginePath::Auto => SnapPath::General,
        };
        engine = engine.with_snap_path(snap).map_err(err)?;
        engine.reserve(rb.rules.len());
        let mut point = Vec::with_capacity(rb.antecedent_dims());
        for r in &rb.rules {
            point.clear();
            point.extend(r.antecedents());
            engine.push_rule(&point, r.q).map_err(err)?;
        }
        let actions = engine.action_set(&rb.action.grid()).map_err(err)?;
        Ok(Interpolator {
            engine,
            actions,
            policy: exact_hit_policy(rb.settings.compat()),
        })
    }

    /// How this rule-base answers a point where several rules hit exactly: the first hitting
    /// rule in `compat = reference`, the mean of them in `compat = clean` (docs/friq-spec.md
    /// 2.9, Q9).
    pub fn exact_hit(&self) -> ExactHit {
        self.policy
    }

    /// The FIVE engine.
    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    /// The engine and the snapped action grid, for callers that change the rules (learning).
    pub fn into_parts(self) -> (Engine, ActionSet) {
        (self.engine, self.actions)
    }

    /// The snapped action grid.
    pub fn actions(&self) -> &ActionSet {
        &self.actions
    }

    /// A workspace sized for this rule-base.
    pub fn workspace(&self) -> Workspace {
        self.engine.workspace()
    }

    /// The one interpolated q at a state-action point, by the engine's path.
    pub fn q_at(&self, point: &[f64], ws: &mut Workspace) -> Result<f64, Error> {
        self.engine
            .infer(point, self.policy, ws)
            .map_err(query_error)
    }

    /// q of every action at a state, the best action, and the `top` rules with the largest
    /// weight at (state, best action).
    pub fn at_state(
        &self,
        state: &[f64],
        top: usize,
        ws: &mut Workspace,
    ) -> Result<StateAnswer, Error> {
        let q = self
            .engine
            .action_values(state, &self.actions, self.policy, ws)
            .map_err(query_error)?
            .to_vec();
        let (best, _) = five::first_max(&q);
        let mut point = state.to_vec();
        point.push(self.actions.values()[best]);
        let contributions = self.contributions(&point, top, ws)?;
        Ok(StateAnswer {
            q,
            best,
            contributions,
        })
    }

    /// The `top` rules by normalised weight at a point, largest first (ties by rule order).
    pub fn contributions(
        &self,
        point: &[f64],
        top: usize,
        ws: &mut Workspace,
    ) -> Result<Vec<Contribution>, Error> {
        let mut w = Vec::new();
        let hit = self
            .engine
            .normalized_weights(point, ws, &mut w)
            .map_err(query_error)?;
        let mut list: Vec<Contribution> = match hit {
            // The reference answers an exact hit with the first hitting rule alone.
            Hit::Exact { first, .. } if self.policy == ExactHit::First => vec![Contribution {
                rule: first,
                weight: 1.0,
            }],
            // The mean of the hitting rules: an equal share each (the hits have weight 1).
            Hit::Exact { count, .. } => w
                .iter()
                .enumerate()
                .filter(|(_, w)| **w > 0.0)
                .map(|(rule, _)| Contribution {
                    rule,
                    weight: 1.0 / count as f64,
                })
                .collect(),
            Hit::Interpolated { .. } => w
                .iter()
                .enumerate()
                .filter(|(_, w)| **w > 0.0)
                .map(|(rule, weight)| Contribution {
                    rule,
                    weight: *weight,
                })
                .collect(),
        };
        list.sort_by(|a, b| b.weight.total_cmp(&a.weight).then(a.rule.cmp(&b.rule)));
        list.truncate(top);
        Ok(list)
    }
}

/// How FIVE answers a point where several rules hit exactly (docs/friq-spec.md 2.9, Q9):
/// `compat = reference` takes the first hitting rule, as the reference's fast build does and
/// reproduction needs; `compat = clean` the mean of all hitting rules, as the spec's FIVE.
/// The one mapping from `compat` to the policy: an [`Interpolator`] (which answers queries
/// without a learning run) reads it here, and a run's [`LearnConfig::exact_hit`] wraps it;
/// learning, its evaluator and cache, and reduction's judges ask the configuration.
///
/// [`LearnConfig::exact_hit`]: crate::LearnConfig::exact_hit
pub(crate) fn exact_hit_policy(compat: crate::model::Compat) -> ExactHit {
    match compat {
        crate::model::Compat::Reference => ExactHit::First,
        crate::model::Compat::Clean => ExactHit::Mean,
    }
}

fn query_error(e: five::FiveError) -> Error {
    Error::from(e).within("query")
}

/// Values given by name for some of a rule-base's dimensions (`shift=1,pole=upright`).
///
/// ```
/// use friq::inference::PartialPoint;
///
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let point = PartialPoint::from_pairs(&rb, [("shift", "left"), ("pole", "0.1")])?;
/// assert_eq!(point.values[..3], [Some(-1.0), None, Some(0.1)]);
/// assert!(point.states(&rb).is_err()); // `speed` and `fall` are missing
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PartialPoint {
    /// One entry per dimension, the states then the action: the value (NaN for `any`), or
    /// `None` where none was given.
    pub values: Vec<Option<f64>>,
}

impl PartialPoint {
    /// Resolve `(name, value)` pairs against the rule-base's dimensions: a value is a number,
    /// a term name of that dimension, or `any` (don't care, states only). Names and values are
    /// trimmed; a dimension given twice is an error.
    pub fn from_pairs<'a>(
        rb: &RuleBase,
        pairs: impl IntoIterator<Item = (&'a str, &'a str)>,
    ) -> Result<PartialPoint, Error> {
        let n = rb.states.len();
        let mut values: Vec<Option<f64>> = vec![None; n + 1];
        for (name, text) in pairs {
            let (name, text) = (name.trim(), text.trim());
            let Some((k, dim)) = rb.dimension_named(name) else {
                let names: Vec<&str> = rb.dimensions().map(|d| d.name.as_str()).collect();
                let e = Error::new(
                    ErrorKind::UnknownName,
                    format!("unknown dimension `{name}`"),
                );
                return Err(match did_you_mean(name, names.iter().copied()) {
                    Some(s) => e.hint(format!("did you mean `{s}`?")),
                    None => e.hint(format!("the dimensions are {}", list_words(&names))),
                });
            };
            if values[k].is_some() {
                return Err(
                    Error::new(ErrorKind::Duplicate, format!("`{name}` is given twice"))
                        .hint("give each dimension one value"),
                );
            }
            values[k] = Some(dimension_value(dim, text, k < n)?);
        }
        Ok(PartialPoint { values })
    }

    /// The value of every state dimension; a state without one is an error that asks for it.
    pub fn states(&self, rb: &RuleBase) -> Result<Vec<f64>, Error> {
        rb.states
            .iter()
            .zip(&self.values)
            .map(|(d, v)| {
                v.ok_or_else(|| {
                    Error::new(
                        ErrorKind::Missing,
                        format!("the query gives no value for `{}`", d.name),
                    )
                    .hint(format!(
                        "add `{}=VALUE` (a number, a term or `any`)",
                        d.name
                    ))
                })
            })
            .collect()
    }

    /// The action's value, if given.
    pub fn action(&self) -> Option<f64> {
        self.values.last().copied().flatten()
    }
}

/// Read `NAME=VALUE` pairs separated by commas (`shift=1,speed=0,pole=upright`) against the
/// rule-base's dimensions; see [`PartialPoint::from_pairs`].
///
/// ```
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let point = friq::inference::parse_point(&rb, "shift=1,speed=any,pole=upright,fall=right")?;
/// let states = point.states(&rb)?;
/// assert_eq!((states[0], states[2], states[3]), (1.0, 0.0, 1.0));
/// assert!(states[1].is_nan()); // `any`: don't care
/// assert_eq!(point.action(), None);
/// let e = friq::inference::parse_point(&rb, "shft=1").unwrap_err();
/// assert_eq!(e.message(), "unknown dimension `shft`");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn parse_point(rb: &RuleBase, text: &str) -> Result<PartialPoint, Error> {
    let pairs = text
        .split(',')
        .map(|p| {
            p.split_once('=').ok_or_else(|| {
                let example: Vec<String> = rb
                    .states
                    .iter()
                    .take(2)
                    .map(|d| match d.terms.first() {
                        Some(t) => format!("{}={}", d.name, t.name),
                        None => format!("{}=0", d.name),
                    })
                    .collect();
                Error::new(
                    ErrorKind::Syntax,
                    format!("expected `DIM=VALUE`, got `{}`", p.trim()),
                )
                .hint(format!(
                    "write `DIM=VALUE` pairs separated by commas, e.g. `{}`",
                    example.join(",")
                ))
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    PartialPoint::from_pairs(rb, pairs)
}

/// One dimension's value from text: a term name, a finite number, or `any` (NaN, "don't
/// care") when `any_allowed`.
fn dimension_value(dim: &Dimension, text: &str, any_allowed: bool) -> Result<f64, Error> {
    match (text, number::parse(text), dim.term_named(text)) {
        ("any", _, _) if any_allowed => Ok(f64::NAN),
        (_, _, Some(t)) => Ok(t.value),
        (_, Some(v), _) if v.is_finite() => Ok(v),
        (_, Some(v), _) => {
            let what = if v.is_nan() {
                "NaN"
            } else {
                "an infinite value"
            };
            let hint = if any_allowed {
                "give a finite number or a term; `any` means \"don't care\""
            } else {
                "give a finite number or a term"
            };
            Err(Error::new(
                ErrorKind::NonFinite,
                format!("`{}`: {what} is not allowed (`{text}`)", dim.name),
            )
            .hint(hint))
        }
        _ => {
            let names: Vec<&str> = dim.terms.iter().map(|t| t.name.as_str()).collect();
            let e = Error::new(
                ErrorKind::UnknownName,
                format!("`{text}` is neither a number nor a term of `{}`", dim.name),
            );
            Err(match did_you_mean(text, names.iter().copied()) {
                Some(s) => e.hint(format!("did you mean `{s}`?")),
                None => e.hint(format!(
                    "the terms of `{}` are {}",
                    dim.name,
                    list_words(&names)
                )),
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const RB: &str = "rulebase t\n\
        state shift {\n universe -2 .. 2 step 0.5\n scaling 1\n term left = -1\n term right = 1\n}\n\
        state speed {\n universe -2 .. 2 step 0.5\n scaling 1\n term slow = 0\n}\n\
        action force {\n universe -1 .. 1 step 0.5\n scaling 1\n term push = 1\n}\n\
        if shift is right then push (q = 1)\n";

    #[test]
    fn points_are_read_by_name() {
        let rb = crate::check::parse_str("t.frb", RB).unwrap();
        let p = parse_point(&rb, " shift = right , speed=any,force=0.5").unwrap();
        assert_eq!(p.values[0], Some(1.0));
        assert!(p.values[1].unwrap().is_nan());
        assert_eq!(p.action(), Some(0.5));
        assert_eq!(p.states(&rb).unwrap()[0], 1.0);
        let p = parse_point(&rb, "speed=-0.25").unwrap();
        assert_eq!(
            (p.values[0], p.values[1], p.action()),
            (None, Some(-0.25), None)
        );
        let e = p.states(&rb).unwrap_err();
        assert_eq!(e.message(), "the query gives no value for `shift`");
        let e = |text: &str| parse_point(&rb, text).unwrap_err();
        assert_eq!(e("shift=1,shift=2").message(), "`shift` is given twice");
        assert_eq!(e("shfit=1").hint_text(), Some("did you mean `shift`?"));
        assert_eq!(e("shift=rigth").hint_text(), Some("did you mean `right`?"));
        assert_eq!(e("shift").message(), "expected `DIM=VALUE`, got `shift`");
        assert!(
            e("force=any")
                .message()
                .contains("neither a number nor a term")
        );
        assert_eq!(
            e("shift=nan").message(),
            "`shift`: NaN is not allowed (`nan`)"
        );
        assert!(
            e("speed=inf")
                .message()
                .contains("an infinite value is not allowed")
        );
    }
}
