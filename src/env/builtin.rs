//! The registry of built-in environments: one [`Builtin`] per name, saying everything the
//! name stands for. The paper's benchmarks (docs/friq-spec.md 4.1–4.3), Pong (docs/pong.md)
//! and the Gymnasium-exact presets (docs/gymnasium.md) each have one entry of [`BUILTINS`];
//! [`crate::env::NAMES`], the shapes, the fit check, the constructors, the reference quantisers and
//! the presets' sessions all read it, and every other module asks [`builtin`] or [`builtins`].

use std::fmt;

use super::gymnasium::{self, Dynamics, Space};
use super::{
    Acrobot, Actions, CartPole, EnvError, Environment, MountainCar, Pong, Session, Shape,
    StateGrid, acrobot, cartpole, mountaincar, pong,
};
use crate::model::Compat;

/// One built-in environment: its [`Shape`], how it is made, and the reference quantiser
/// `compat = reference` keeps for it.
///
/// ```
/// let cartpole = friq::env::builtin("cartpole").unwrap();
/// assert_eq!(cartpole.shape().states, ["x", "xd", "θ", "θd"]);
/// assert_eq!(
///     cartpole.reference_quantiser(),
///     Some(friq::env::ReferenceQuantiser::CartPole)
/// );
/// let preset = friq::env::builtin("CartPole-v1").unwrap();
/// assert!(preset.is_preset() && preset.threshold() == Some(475.0));
/// assert!(friq::env::builtin("pendulum").is_none());
/// ```
pub struct Builtin {
    shape: Shape,
    kind: Kind,
    reference: Option<ReferenceQuantiser>,
}

/// What makes a pure model for a rule-base's grids in its `compat`.
type MakeModel = fn(&[StateGrid], Compat) -> Result<Box<dyn Environment>, EnvError>;

/// How a built-in is made.
#[derive(Clone, Copy)]
enum Kind {
    /// A pure model (spec 4), built for a rule-base's grids in its `compat`.
    Model(MakeModel),
    /// A Gymnasium-exact preset: a session of its own, seeded as Gymnasium seeds it.
    Preset {
        /// A fresh session, not yet reset.
        session: fn() -> Box<dyn Session>,
        /// Gymnasium's action space.
        space: Space,
    },
}

/// The reference quantiser of one of the paper's benchmarks, which `compat = reference`
/// keeps instead of the file's grid (docs/friq-spec.md 4.1, 4.2, 9).
///
/// ```
/// use friq::env::{ReferenceQuantiser, builtin};
///
/// let cartpole = builtin("cartpole").unwrap();
/// assert_eq!(
///     cartpole.reference_quantiser(),
///     Some(ReferenceQuantiser::CartPole)
/// );
/// let mountaincar = builtin("mountaincar").unwrap();
/// assert_eq!(
///     mountaincar.reference_quantiser(),
///     Some(ReferenceQuantiser::Spec42)
/// );
/// assert_eq!(builtin("pong").unwrap().reference_quantiser(), None);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReferenceQuantiser {
    /// Cart-pole's fixed outputs (spec 4.1): signs, rounded speeds and π/60 steps of θ,
    /// whatever the file's terms.
    CartPole,
    /// The grid index rule of spec 4.2 (mountain car, acrobot): `resolution` steps counted
    /// from the first term's magnitude.
    Spec42,
}

/// Every built-in, in the order of [`crate::env::NAMES`]: the benchmarks in the order of spec
/// 4.1–4.3, Pong, then the Gymnasium-exact presets under their Gymnasium ids. Every model's
/// action is bounded to [-1, 1]: cart-pole's force is 10·a (Gymnasium's `force_mag` 10),
/// mountain car's and acrobot's push and torque are a itself (Gymnasium's actions -1, 0, 1),
/// Pong's paddle moves by 1.5·a. A preset's observation entries are named as Gymnasium's
/// documentation names them, its actions are its action indices (or the force's bounds).
pub(crate) const BUILTINS: &[Builtin] = &[
    Builtin {
        shape: Shape {
            name: cartpole::NAME,
            states: &["x", "xd", "θ", "θd"],
            actions: (-1.0, 1.0),
            section: "docs/friq-spec.md 4.1",
            start: "x = 1, xd = 0, θ = 0, θd = 0",
            reward: "-10000 - 50|x| - 100|θ| and terminated when |x| > 4 or |θ| > π/4; else 10 - 1000θ² - 5|x| - 10θd",
            threshold: None,
        },
        kind: Kind::Model(cartpole_model),
        reference: Some(ReferenceQuantiser::CartPole),
    },
    Builtin {
        shape: Shape {
            name: mountaincar::NAME,
            states: &["x", "v"],
            actions: (-1.0, 1.0),
            section: "docs/friq-spec.md 4.2",
            start: "x = -0.5, v = 0",
            reward: "+1000 and terminated when x ≥ 0.45; else -10",
            threshold: None,
        },
        kind: Kind::Model(mountaincar_model),
        reference: Some(ReferenceQuantiser::Spec42),
    },
    Builtin {
        shape: Shape {
            name: acrobot::NAME,
            states: &["t1", "t2", "w1", "w2"],
            actions: (-1.0, 1.0),
            section: "docs/friq-spec.md 4.3",
            start: "t1 = 0, t2 = 0, w1 = 0, w2 = 0",
            reward: "+1000 and terminated when -cos t1 - cos t2 ≥ 1 (compat = clean: the tip height, -cos t1 - cos(t1 + t2) > 1); else -10",
            threshold: None,
        },
        kind: Kind::Model(acrobot_model),
        reference: Some(ReferenceQuantiser::Spec42),
    },
    Builtin {
        shape: Shape {
            name: pong::NAME,
            states: &["height", "climb", "distance", "paddle"],
            actions: (-1.0, 1.0),
            section: "docs/pong.md",
            start: "a seeded serve from the back wall: height uniform in [-15, 15), climb uniform in [-1, 1), distance = 40, paddle = 0 (unseeded: height = 0, climb = 0.5)",
            reward: "10·(|height| − |height'|) each step; +100 on a return; −2000 and terminated on a miss",
            threshold: None,
        },
        kind: Kind::Model(pong_model),
        reference: None,
    },
    Builtin {
        shape: Shape {
            name: <gymnasium::CartPole as Dynamics>::ID,
            states: &["x", "x_dot", "theta", "theta_dot"],
            actions: (0.0, 1.0),
            section: "docs/gymnasium.md 3.1",
            start: "each of x, x_dot, theta, theta_dot uniform in [-0.05, 0.05] (seeded)",
            reward: "+1 per step; terminated when |x| > 2.4 or |theta| > 12°; truncated at 500 steps",
            threshold: Some(475.0),
        },
        kind: Kind::Preset {
            session: || Box::new(gymnasium::CartPoleV1::new()),
            space: <gymnasium::CartPole as Dynamics>::SPACE,
        },
        reference: None,
    },
    Builtin {
        shape: Shape {
            name: <gymnasium::MountainCar as Dynamics>::ID,
            states: &["position", "velocity"],
            actions: (0.0, 2.0),
            section: "docs/gymnasium.md 3.2",
            start: "position uniform in [-0.6, -0.4], velocity 0 (seeded)",
            reward: "-1 per step; terminated when position ≥ 0.5 (velocity ≥ 0); truncated at 200 steps",
            threshold: Some(-110.0),
        },
        kind: Kind::Preset {
            session: || Box::new(gymnasium::MountainCarV0::new()),
            space: <gymnasium::MountainCar as Dynamics>::SPACE,
        },
        reference: None,
    },
    Builtin {
        shape: Shape {
            name: <gymnasium::Acrobot as Dynamics>::ID,
            states: &[
                "cos_theta1",
                "sin_theta1",
                "cos_theta2",
                "sin_theta2",
                "theta1_dot",
                "theta2_dot",
            ],
            actions: (0.0, 2.0),
            section: "docs/gymnasium.md 3.3",
            start: "each of θ1, θ2, θ1_dot, θ2_dot uniform in [-0.1, 0.1] (seeded)",
            reward: "-1 per step, 0 on reaching the goal; terminated when -cos θ1 - cos(θ1 + θ2) > 1; truncated at 500 steps",
            threshold: Some(-100.0),
        },
        kind: Kind::Preset {
            session: || Box::new(gymnasium::AcrobotV1::new()),
            space: <gymnasium::Acrobot as Dynamics>::SPACE,
        },
        reference: None,
    },
    Builtin {
        shape: Shape {
            name: <gymnasium::MountainCarContinuous as Dynamics>::ID,
            states: &["position", "velocity"],
            actions: (-1.0, 1.0),
            section: "docs/gymnasium.md 3.4",
            start: "position uniform in [-0.6, -0.4], velocity 0 (seeded)",
            reward: "-0.1·force² per step, +100 on reaching the goal; terminated when position ≥ 0.45 (velocity ≥ 0); truncated at 999 steps",
            threshold: Some(90.0),
        },
        kind: Kind::Preset {
            session: || Box::new(gymnasium::MountainCarContinuousV0::new()),
            space: <gymnasium::MountainCarContinuous as Dynamics>::SPACE,
        },
        reference: None,
    },
];

fn cartpole_model(grids: &[StateGrid], _: Compat) -> Result<Box<dyn Environment>, EnvError> {
    Ok(Box::new(CartPole::new(grids)?))
}

fn mountaincar_model(grids: &[StateGrid], _: Compat) -> Result<Box<dyn Environment>, EnvError> {
    Ok(Box::new(MountainCar::new(grids)?))
}

/// In `compat = clean` acrobot's goal is the tip height ([`acrobot::Goal::TipHeight`],
/// spec 9).
fn acrobot_model(grids: &[StateGrid], compat: Compat) -> Result<Box<dyn Environment>, EnvError> {
    let goal = match compat {
        Compat::Reference => acrobot::Goal::Reference,
        Compat::Clean => acrobot::Goal::TipHeight,
    };
    Ok(Box::new(Acrobot::new(grids)?.with_goal(goal)))
}

fn pong_model(grids: &[StateGrid], _: Compat) -> Result<Box<dyn Environment>, EnvError> {
    Ok(Box::new(Pong::new(grids)?))
}

/// The names of [`BUILTINS`], in order (for [`crate::env::NAMES`]).
pub(crate) const fn names() -> [&'static str; BUILTINS.len()] {
    let mut out = [""; BUILTINS.len()];
    let mut i = 0;
    while i < out.len() {
        out[i] = BUILTINS[i].shape.name;
        i += 1;
    }
    out
}

/// How many of [`BUILTINS`] are Gymnasium presets.
const PRESETS: usize = {
    let mut n = 0;
    let mut i = 0;
    while i < BUILTINS.len() {
        n += matches!(BUILTINS[i].kind, Kind::Preset { .. }) as usize;
        i += 1;
    }
    n
};

/// The names of the Gymnasium presets of [`BUILTINS`], in order (for
/// [`gymnasium::IDS`]).
pub(crate) const fn preset_ids() -> [&'static str; PRESETS] {
    let mut out = [""; PRESETS];
    let (mut i, mut n) = (0, 0);
    while i < BUILTINS.len() {
        if matches!(BUILTINS[i].kind, Kind::Preset { .. }) {
            out[n] = BUILTINS[i].shape.name;
            n += 1;
        }
        i += 1;
    }
    out
}

/// The built-in called `name` (one of [`crate::env::NAMES`]), if there is one.
///
/// ```
/// let pong = friq::env::builtin("pong").expect("a built-in");
/// assert_eq!(pong.shape().states.len(), 4);
/// assert!(!pong.is_preset());
/// assert!(friq::env::builtin("cart-pole").is_none());
/// ```
pub fn builtin(name: &str) -> Option<&'static Builtin> {
    BUILTINS.iter().find(|b| b.shape.name == name)
}

/// Every built-in, in the order of [`crate::env::NAMES`].
///
/// ```
/// let presets: Vec<&str> = friq::env::builtins()
///     .filter(|b| b.is_preset())
///     .map(|b| b.name())
///     .collect();
/// assert_eq!(presets[0], "CartPole-v1");
/// ```
pub fn builtins() -> impl ExactSizeIterator<Item = &'static Builtin> {
    BUILTINS.iter()
}

impl Builtin {
    /// The registry name: `cartpole`, or a Gymnasium id such as `CartPole-v1`.
    pub fn name(&self) -> &'static str {
        self.shape.name
    }

    /// What a rule-base must fit to run in it.
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// The success threshold on the mean reward per episode it declares
    /// ([`Shape::threshold`]).
    pub fn threshold(&self) -> Option<f64> {
        self.shape.threshold
    }

    /// The reference quantiser `compat = reference` keeps for it (the paper's benchmarks),
    /// `None` when observations are quantised onto the file's grid in every mode.
    pub fn reference_quantiser(&self) -> Option<ReferenceQuantiser> {
        self.reference
    }

    /// Whether it is a Gymnasium-exact preset (a session of its own, [`Builtin::session`])
    /// rather than a pure model ([`Builtin::model`]).
    pub fn is_preset(&self) -> bool {
        matches!(self.kind, Kind::Preset { .. })
    }

    /// The pure model for a rule-base with the state grids `grids`, run in `compat` (in
    /// `compat = clean` acrobot's goal is the tip height, spec 9); `None` for a preset.
    ///
    /// # Errors
    /// As [`crate::env::by_name`]: the wrong number of grids, or a grid the model quantises
    /// onto that it cannot use.
    pub fn model(
        &self,
        grids: &[StateGrid],
        compat: Compat,
    ) -> Option<Result<Box<dyn Environment>, EnvError>> {
        match self.kind {
            Kind::Model(make) => Some(make(grids, compat)),
            Kind::Preset { .. } => None,
        }
    }

    /// A fresh session of a preset (not yet reset, docs/gymnasium.md 1); `None` for a pure
    /// model, whose sessions are [`ModelSession`](super::ModelSession)s of
    /// [`Builtin::model`].
    pub fn session(&self) -> Option<Box<dyn Session>> {
        match self.kind {
            Kind::Model(_) => None,
            Kind::Preset { session, .. } => Some(session()),
        }
    }

    /// Gymnasium's action space of a preset, `None` for a model.
    pub(crate) fn space(&self) -> Option<Space> {
        match self.kind {
            Kind::Model(_) => None,
            Kind::Preset { space, .. } => Some(space),
        }
    }

    /// The number of action indices of a discrete preset (`0..n`, docs/gymnasium.md 1),
    /// `None` for one whose action is a number in [`Shape::actions`].
    pub fn action_count(&self) -> Option<usize> {
        match self.space()? {
            Space::Discrete(n) => Some(n),
            Space::Box { .. } => None,
        }
    }

    /// The actions it takes, as a process environment's `spec` states them (`friq env
    /// serve`): the action indices of a discrete preset, else the range of
    /// [`Shape::actions`].
    pub fn actions(&self) -> Actions {
        match self.action_count() {
            Some(n) => Actions::Values((0..n).map(|i| i as f64).collect()),
            None => Actions::Range {
                low: self.shape.actions.0,
                high: self.shape.actions.1,
            },
        }
    }

    /// Checks that a rule-base with `state_dims` state dimensions and the action values
    /// `actions` fits it (see [`crate::env::check_fit`]).
    ///
    /// # Errors
    /// As [`crate::env::check_fit`], except that the name is known.
    pub fn check_fit(&self, state_dims: usize, actions: &[f64]) -> Result<(), EnvError> {
        let shape = &self.shape;
        if state_dims != shape.states.len() {
            return Err(EnvError::DimensionMismatch {
                env: shape.name,
                expected: shape.states.len(),
                found: state_dims,
            });
        }
        if let Some(count) = self.action_count() {
            return match actions
                .iter()
                .position(|&a| gymnasium::action_index(a, count).is_none())
            {
                Some(index) => Err(EnvError::NotAnActionIndex {
                    env: shape.name,
                    index: Some(index),
                    value: actions[index],
                    last: count - 1,
                }),
                None => Ok(()),
            };
        }
        let (min, max) = shape.actions;
        match actions.iter().position(|a| !(min..=max).contains(a)) {
            Some(index) => Err(EnvError::ActionOutOfRange {
                env: shape.name,
                index: Some(index),
                value: actions[index],
                min,
                max,
            }),
            None => Ok(()),
        }
    }
}

impl fmt::Debug for Builtin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Builtin")
            .field("name", &self.shape.name)
            .field("preset", &self.is_preset())
            .field("reference", &self.reference)
            .finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::tests::grids;

    #[test]
    fn every_entry_agrees_with_what_it_makes() {
        for b in builtins() {
            let dims = b.shape().states.len();
            match (b.model(&grids(dims), Compat::Reference), b.session()) {
                (Some(env), None) => {
                    let env = env.unwrap();
                    assert_eq!(env.name(), b.name());
                    assert_eq!(env.state_dims(), dims);
                    // The descriptor's reference quantiser is the one the model describes.
                    assert_eq!(
                        env.reference_quantisation().is_some(),
                        b.reference_quantiser().is_some(),
                        "{}",
                        b.name()
                    );
                }
                (None, Some(session)) => {
                    assert_eq!(session.observation_dims(), dims, "{}", b.name());
                    assert_eq!(session.reward_threshold(), b.threshold());
                    assert!(b.reference_quantiser().is_none());
                }
                _ => panic!("{} is neither a model nor a preset", b.name()),
            }
        }
        assert_eq!(names().len(), builtins().len());
        assert_eq!(
            preset_ids().len(),
            builtins().filter(|b| b.is_preset()).count()
        );
    }

    #[test]
    fn a_preset_takes_its_action_indices_a_model_its_range() {
        let preset = builtin("MountainCar-v0").unwrap();
        assert_eq!(preset.action_count(), Some(3));
        assert_eq!(preset.actions(), Actions::Values(vec![0.0, 1.0, 2.0]));
        let continuous = builtin("MountainCarContinuous-v0").unwrap();
        assert_eq!(continuous.action_count(), None);
        let model = builtin("pong").unwrap();
        assert_eq!(
            model.actions(),
            Actions::Range {
                low: -1.0,
                high: 1.0
            }
        );
        assert!(model.session().is_none());
    }
}
