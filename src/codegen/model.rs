//! What a generated controller contains: every table and choice, taken from the FIVE engine
//! friq itself builds for the rule-base, so the emitters only print.

use crate::error::{Diagnostics, Error, ErrorKind};
use crate::five::{DONT_CARE, ExactHit, SnapPath, VeMode};
use crate::inference::{EnginePath, Interpolator};
use crate::model::RuleBase;

use super::comment::CommentText;
use super::power::Power;
use super::quantiser::Quantisation;

/// How a query coordinate is snapped to a universe index (docs/friq-spec.md 2.6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Snap {
    /// \[M\] the nearest point, ties low (binary search over the points).
    Nearest,
    /// \[C\] fixres: `trunc((p - U[0])/h)` and the neighbour test, with this `h`.
    Fixed {
        /// The mean spacing `h = D/(L-1)`.
        h: f64,
    },
}

/// One dimension's tables.
#[derive(Debug, Clone, PartialEq)]
pub struct Dim {
    /// The dimension's name, escaped for comments.
    pub name: CommentText,
    /// The universe points `U`.
    pub points: Vec<f64>,
    /// The vague environment `VE` (docs/friq-spec.md 2.5).
    pub ve: Vec<f64>,
    /// Cumulative (a squared difference of VE values) or per interval (a sum of VE entries).
    pub mode: VeMode,
    /// The snapping rule.
    pub snap: Snap,
    /// Every rule's universe index in this dimension, `None` for `any`.
    pub rule_index: Vec<Option<usize>>,
}

/// A rule-base ready to be emitted.
#[derive(Debug, Clone, PartialEq)]
pub struct Controller {
    /// The rule-base's name, escaped for comments.
    pub name: CommentText,
    /// The state dimensions, then the action dimension.
    pub dims: Vec<Dim>,
    /// The consequents, in rule-base order.
    pub q: Vec<f64>,
    /// The action values `A`, in order.
    pub actions: Vec<f64>,
    /// Each action's universe index on the action dimension.
    pub action_index: Vec<usize>,
    /// The Shepard power.
    pub power: Power,
    /// The exact-hit rule ([`ExactHit::First`] or [`ExactHit::Mean`]).
    pub exact_hit: ExactHit,
    /// How `policy` quantises an observation.
    pub quantiser: Quantisation,
}

impl Controller {
    /// The tables of `rb`, read from the engine `friq infer` builds (`--path auto`).
    ///
    /// # Errors
    /// A rule-base FIVE cannot load, one without rules or state dimensions, or an environment
    /// without a known quantiser (or whose learning settings are incomplete).
    pub fn new(rb: &RuleBase) -> Result<Controller, Diagnostics> {
        if rb.rules.is_empty() {
            return Err(Error::new(
                ErrorKind::InvalidValue,
                format!("rule-base `{}` has no rules to generate code from", rb.name),
            )
            .hint("add rules, or train the rule-base first (`friq train`)")
            .into());
        }
        if rb.states.is_empty() {
            return Err(Error::new(
                ErrorKind::InvalidValue,
                format!(
                    "rule-base `{}` has no state dimensions to generate code for",
                    rb.name
                ),
            )
            .hint("add a `state` block")
            .into());
        }
        let fi = Interpolator::new(rb, EnginePath::Auto)?;
        let engine = fi.engine();
        let names = rb.dimensions().map(|d| CommentText::new(&d.name));
        let dims = engine
            .envs()
            .iter()
            .zip(names)
            .enumerate()
            .map(|(k, (env, name))| {
                let snap = match engine.snap_path() {
                    SnapPath::Fast => Snap::Fixed {
                        h: env.universe().h(),
                    },
                    SnapPath::General => Snap::Nearest,
                };
                let rule_index = engine
                    .snapped_column(k)
                    .into_iter()
                    .flatten()
                    .map(|&i| (i != DONT_CARE).then_some(i))
                    .collect();
                Dim {
                    name,
                    points: env.universe().points().to_vec(),
                    ve: env.values().to_vec(),
                    mode: env.mode(),
                    snap,
                    rule_index,
                }
            })
            .collect();
        Ok(Controller {
            name: CommentText::new(&rb.name),
            dims,
            q: engine.qs().to_vec(),
            actions: fi.actions().values().to_vec(),
            action_index: fi.actions().indices().to_vec(),
            power: Power::of(engine.power()),
            exact_hit: fi.exact_hit(),
            quantiser: Quantisation::of(rb)?,
        })
    }

    /// Number of state dimensions `n`.
    pub fn state_dims(&self) -> usize {
        self.dims.len() - 1
    }

    /// Number of rules.
    pub fn rules(&self) -> usize {
        self.q.len()
    }

    /// The state dimensions.
    pub fn states(&self) -> &[Dim] {
        &self.dims[..self.state_dims()]
    }

    /// The action dimension.
    pub fn action(&self) -> &Dim {
        &self.dims[self.state_dims()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codegen::quantiser::Rule;

    fn load(path: &str) -> RuleBase {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
        crate::check::load(&path).unwrap()
    }

    #[test]
    fn tables_and_choices_follow_the_rule_base() {
        let c = Controller::new(&load("tests/fixtures/valid/fuzzy.frb")).unwrap();
        assert_eq!((c.state_dims(), c.rules(), c.actions.len()), (2, 5, 3));
        // `scaling terms` rules out the fast path: every dimension snaps to the nearest point.
        assert!(c.dims.iter().all(|d| d.snap == Snap::Nearest));
        assert_eq!(c.power, Power::Exact(3));
        assert_eq!(c.exact_hit, ExactHit::First);
        // No environment: `policy` snaps onto the file's grid, as a caller's environment is
        // learned on (docs/friq-spec.md 9).
        assert!(matches!(&c.quantiser.0[..], [Rule::Snap(_), Rule::Snap(_)]));
        // `if level is high then close`: trend is `any`.
        assert_eq!(c.dims[1].rule_index[1], None);

        let mut rb = load("rulebases/mountaincar.frb");
        let c = Controller::new(&rb).unwrap();
        assert!(matches!(c.dims[0].snap, Snap::Fixed { .. }));
        assert!(matches!(&c.quantiser.0[0], Rule::Grid(g) if g.step == 0.205));
        rb.settings.set(
            crate::model::SettingName::CompatMode,
            crate::model::SettingValue::Word("clean".into()),
        );
        assert_eq!(Controller::new(&rb).unwrap().exact_hit, ExactHit::Mean);
        rb.rules.clear();
        let e = Controller::new(&rb).unwrap_err();
        assert!(e.to_string().contains("has no rules"), "{e}");
    }
}
