//! The learning problem a rule-base describes (docs/friq-spec.md 3.1): its environment, the state
//! grids G_k with their steps ε_k, the action values A with ε_a, the start overrides, and the
//! checked settings.
//!
//! The environment comes from the file's `environment` line: a built-in model
//! ([`env::by_name`]), a process speaking the JSON Lines protocol, a Gymnasium task through the
//! bridge, or sessions a caller supplies ([`Problem::with_sessions`], the Python package). A
//! [`Problem`] opens [`Session`]s of it ([`Problem::open`]), one per thread that runs episodes.
//!
//! Observations are quantised onto the file's grid ([`FileGrid`], docs/friq-spec.md 9) except
//! for the paper's benchmarks in `compat = reference`, which keep their reference quantisers
//! (4.1, 4.2). A dimension without a `resolution` line takes the smallest gap between
//! consecutive term values as its step ε ([`resolution`]).

use std::fmt;
use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

use crate::env::{
    self, Builtin, Environment, FileGrid, ModelSession, Quantiser, Session, SessionFactory,
    StateGrid,
};
use crate::error::{Diagnostics, Error, ErrorKind};
use crate::model::{Compat, Dimension, EnvironmentDecl, RuleBase, Start};

use super::config::{LearnConfig, check_dimensions};

/// Where sessions come from.
#[derive(Clone)]
enum Source {
    /// A pure built-in, wrapped in [`ModelSession`]s.
    Model(Arc<dyn Environment>),
    /// A Gymnasium-exact preset (docs/gymnasium.md 7), which keeps its own seeded
    /// generator.
    Preset(&'static Builtin),
    /// A program speaking the protocol, started in `dir`.
    Process { argv: Vec<String>, dir: PathBuf },
    /// The caller's sessions.
    External(SessionFactory),
}

impl fmt::Debug for Source {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Source::Model(env) => f.debug_tuple("Model").field(&env.name()).finish(),
            Source::Preset(b) => f.debug_tuple("Preset").field(&b.name()).finish(),
            Source::Process { argv, dir } => f
                .debug_struct("Process")
                .field("argv", argv)
                .field("dir", dir)
                .finish(),
            Source::External(_) => f.write_str("External"),
        }
    }
}

/// How learning quantises a rule file: the one rule behind [`Quantiser`] (defined with the
/// environments, which know the quantisers), since only learning knows which one a run uses.
impl Quantiser {
    /// The quantiser learning uses for `rb`: its [`Problem`]'s when the file names an
    /// environment (the reference quantiser of the paper's benchmarks in
    /// `compat = reference`, else the file's grid); the file's grid when it names none,
    /// since such a file is learned on sessions a caller supplies
    /// ([`ProblemBuilder::sessions`], e.g. a Python object), which quantise onto the grid.
    ///
    /// # Errors
    /// What [`Problem::new`] refuses for a file with an environment; grids that cannot be
    /// used (fewer than two terms, a bad `resolution`) for one without.
    pub fn of(rb: &RuleBase) -> Result<Quantiser, Diagnostics> {
        if rb.environment.is_some() {
            return Ok(Problem::new(rb)?.quantiser);
        }
        check_dimensions(rb)?;
        Ok(Quantiser::Grid(
            FileGrid::new("file", &state_grids(rb)).map_err(Error::from)?,
        ))
    }
}

/// A [`Problem`] to build ([`Problem::builder`]): a rule-base, and where its episodes run.
#[derive(Clone)]
pub struct ProblemBuilder<'a> {
    rb: &'a RuleBase,
    sessions: Option<SessionFactory>,
}

impl<'a> ProblemBuilder<'a> {
    /// Run in the sessions `sessions` opens (an environment outside friq's registry, e.g. a
    /// Python object with Gymnasium's interface) instead of the file's `environment` line;
    /// `None` keeps the file's.
    pub fn sessions(mut self, sessions: impl Into<Option<SessionFactory>>) -> ProblemBuilder<'a> {
        self.sessions = sessions.into();
        self
    }

    /// The rule-base.
    pub fn rulebase(&self) -> &'a RuleBase {
        self.rb
    }

    /// The same environment for another rule-base (reduction judges a copy of its input).
    pub fn with_rulebase<'b>(&self, rb: &'b RuleBase) -> ProblemBuilder<'b> {
        ProblemBuilder {
            rb,
            sessions: self.sessions.clone(),
        }
    }

    /// The problem.
    ///
    /// # Errors
    /// In the file's environment: bad settings ([`LearnConfig::from_settings`]), fewer than
    /// two terms in a dimension, no or an unknown environment, state grids the environment
    /// cannot use, or `start` lines for an environment that draws its own starts. In
    /// sessions: bad settings, fewer than two terms in a dimension, or `start` lines.
    pub fn build(&self) -> Result<Problem, Diagnostics> {
        match &self.sessions {
            None => Problem::in_file_environment(self.rb),
            Some(sessions) => Problem::in_sessions(self.rb, sessions.clone()),
        }
    }
}

/// A rule-base's learning problem: what is fixed for the whole run.
#[derive(Debug, Clone)]
pub struct Problem {
    source: Source,
    quantiser: Quantiser,
    name: String,
    config: LearnConfig,
    grids: Vec<StateGrid>,
    actions: Vec<f64>,
    action_step: f64,
    starts: Vec<Option<Start>>,
    /// The threshold the first opened session declared ([`Session::reward_threshold`]),
    /// shared by the clones.
    threshold: Arc<OnceLock<Option<f64>>>,
}

/// The grid step ε of a dimension (docs/friq-spec.md 3.1, 3.7): its `resolution`, or else the
/// smallest gap between consecutive term values (NaN with fewer than two terms).
pub fn resolution(d: &Dimension) -> f64 {
    d.grid_step().unwrap_or(f64::NAN)
}

impl Problem {
    /// The problem of a rule-base with its own settings.
    ///
    /// # Errors
    /// Bad settings ([`LearnConfig::from_settings`]), fewer than two terms in a dimension, no
    /// or an unknown environment, or state grids the environment cannot use.
    pub fn new(rb: &RuleBase) -> Result<Problem, Diagnostics> {
        Problem::builder(rb).build()
    }

    /// A problem of `rb` to build: in the file's environment unless
    /// [`ProblemBuilder::sessions`] gives sessions of another.
    pub fn builder(rb: &RuleBase) -> ProblemBuilder<'_> {
        ProblemBuilder { rb, sessions: None }
    }

    /// The problem of a rule-base in its own environment.
    fn in_file_environment(rb: &RuleBase) -> Result<Problem, Diagnostics> {
        // Without an environment the settings do not matter: say that first.
        environment_decl(rb)?;
        let config = LearnConfig::from_settings(&rb.settings);
        let dims = check_dimensions(rb);
        match (config, dims) {
            (Ok(config), Ok(())) => Problem::with_config(rb, config),
            (Err(a), Err(b)) => Err(Diagnostics([a.0, b.0].concat())),
            (Err(e), _) | (_, Err(e)) => Err(e),
        }
    }

    /// The problem of a rule-base with a configuration checked elsewhere.
    fn with_config(rb: &RuleBase, config: LearnConfig) -> Result<Problem, Diagnostics> {
        let source = match environment_decl(rb)? {
            EnvironmentDecl::Builtin(name) => builtin(name, rb)?,
            EnvironmentDecl::Process { command, dir, .. } => Source::Process {
                argv: env::command::split(command)
                    .filter(|argv| !argv.is_empty())
                    .ok_or_else(|| {
                        Error::new(
                            ErrorKind::InvalidValue,
                            format!("the process environment's command line `{command}` is empty or has an unclosed quote"),
                        )
                    })?,
                dir: dir.clone().unwrap_or_else(|| PathBuf::from(".")),
            },
            // Gymnasium itself through the bridge (docs/gymnasium.md 8); the bridge is built
            // in, so the working directory does not matter.
            EnvironmentDecl::Gymnasium(id) => Source::Process {
                argv: env::gymnasium::bridge_argv(id),
                dir: PathBuf::from("."),
            },
        };
        Problem::assemble(rb, config, source)
    }

    /// The problem of a rule-base whose sessions `sessions` opens.
    fn in_sessions(rb: &RuleBase, sessions: SessionFactory) -> Result<Problem, Diagnostics> {
        let config = LearnConfig::from_settings(&rb.settings)?;
        check_dimensions(rb)?;
        Problem::assemble(rb, config, Source::External(sessions))
    }

    fn assemble(
        rb: &RuleBase,
        config: LearnConfig,
        source: Source,
    ) -> Result<Problem, Diagnostics> {
        let grids = state_grids(rb);
        let starts: Vec<Option<Start>> = rb.states.iter().map(|d| d.start).collect();
        let name = match &source {
            Source::Model(env) => env.name().to_owned(),
            _ => rb
                .environment
                .as_ref()
                .map_or_else(|| "external".to_owned(), ToString::to_string),
        };
        if !matches!(source, Source::Model(_)) {
            if let Some(d) = rb.states.iter().find(|d| d.start.is_some()) {
                return Err(Error::new(
                    ErrorKind::InvalidValue,
                    format!("dimension `{}` gives a `start`, but environment `{name}` draws its own starts", d.name),
                )
                .hint("remove the `start` line: process and Gymnasium environments start where their `reset` puts them, seeded by the run's seed")
                .into());
            }
        }
        let quantiser = match &source {
            Source::Model(env)
                if config.compat() == Compat::Reference
                    && env::has_reference_quantiser(env.name()) =>
            {
                Quantiser::Reference(Arc::clone(env))
            }
            _ => Quantiser::Grid(FileGrid::new("file", &grids).map_err(Error::from)?),
        };
        Ok(Problem {
            source,
            quantiser,
            name,
            config,
            grids,
            actions: rb.action.grid(),
            action_step: resolution(&rb.action),
            starts,
            threshold: Arc::new(OnceLock::new()),
        })
    }

    /// Opens a session of the environment: a fresh [`ModelSession`], a started process, or the
    /// caller's session. Callers running episodes at the same time open one each.
    ///
    /// # Errors
    /// A process that cannot start or whose `spec` does not fit the rule-base.
    pub fn open(&self) -> Result<Box<dyn Session>, Error> {
        let session: Box<dyn Session> = match &self.source {
            Source::Model(env) => {
                Box::new(ModelSession::new(Arc::clone(env), self.starts.clone())?)
            }
            Source::Preset(b) => b.session().expect("a preset"),
            Source::Process { argv, dir } => self.spawn(argv, dir)?,
            Source::External(open) => open()?,
        };
        self.threshold.get_or_init(|| session.reward_threshold());
        Ok(session)
    }

    /// The success threshold on the mean reward per episode the environment declares
    /// ([`Session::reward_threshold`]: the Gymnasium presets' `reward_threshold`, or what a
    /// process environment's `spec` sent), if any. A built-in's is known at once; another
    /// environment's once a session was opened ([`Problem::open`], which every episode run
    /// does), `None` before.
    pub fn reward_threshold(&self) -> Option<f64> {
        match &self.source {
            Source::Model(env) => env::threshold(env.name()),
            Source::Preset(b) => b.threshold(),
            _ => self.threshold.get().copied().flatten(),
        }
    }

    /// Starts a process environment.
    fn spawn(&self, argv: &[String], dir: &std::path::Path) -> Result<Box<dyn Session>, Error> {
        let process = env::process::Process::spawn(argv, dir, self.config.reply_timeout())?;
        process.check_fit(self.state_dims(), self.actions())?;
        Ok(Box::new(process))
    }

    /// The environment's name as the file gives it (`cartpole`, `process "python3 env.py"`).
    pub fn env_name(&self) -> &str {
        &self.name
    }

    /// The pure built-in, if the environment is one.
    pub fn model(&self) -> Option<&dyn Environment> {
        match &self.source {
            Source::Model(env) => Some(&**env),
            _ => None,
        }
    }

    /// Whether every episode starts in the same state, so the stop test of spec 3.9 can
    /// hold (random starts use the window test, spec 9).
    pub fn fixed_start(&self) -> bool {
        match &self.source {
            Source::Model(env) => env::model::starts_fixed(&**env, &self.starts),
            _ => false,
        }
    }

    /// Whether sessions can be restored to a snapshot (reduction by replay).
    pub fn restorable(&self) -> bool {
        matches!(self.source, Source::Model(_) | Source::Preset(_))
    }

    /// The name of the benchmark whose reference quantiser is used (spec 4.1, 4.2), or `None`
    /// when observations are quantised onto the file's grid.
    pub fn reference_quantiser(&self) -> Option<&'static str> {
        self.quantiser.reference()
    }

    /// How observations are quantised ([`Quantiser::of`] the rule-base).
    pub fn quantiser(&self) -> &Quantiser {
        &self.quantiser
    }

    /// Whether the reference's first-step quirk applies: the first action is chosen on the
    /// unquantised start (spec 3.4, Q6). Only the paper's benchmarks in reference mode.
    pub fn unquantised_first_step(&self) -> bool {
        matches!(self.quantiser, Quantiser::Reference(_))
    }

    /// Quantises an observation onto the states rules are looked up at: the reference
    /// quantiser of the paper's benchmarks in `compat = reference`, else the file's grid.
    ///
    /// # Panics
    /// If `obs` or `out` does not have one value per state dimension.
    pub fn quantise(&self, obs: &[f64], out: &mut [f64]) {
        self.quantiser.quantise(obs, out);
    }

    /// The seed of episode `episode` (0-based) of this run: [`env::episode_seed`] of the
    /// `seed` setting.
    pub fn episode_seed(&self, episode: usize) -> Option<u64> {
        Some(env::episode_seed(self.config.seed(), episode as u64))
    }

    /// The same problem with episodes of at most `max_steps` steps from the starts of run
    /// seed `seed` (a reduction's held-out validation starts, docs/friq-spec.md 9).
    pub(crate) fn with_episodes(&self, max_steps: usize, seed: u64) -> Problem {
        let mut p = self.clone();
        p.config = p.config.with_episodes(max_steps, seed);
        p
    }

    /// The checked settings.
    pub fn config(&self) -> &LearnConfig {
        &self.config
    }

    /// The state grids G_k with their steps ε_k, in state order.
    pub fn grids(&self) -> &[StateGrid] {
        &self.grids
    }

    /// The action values A, ascending.
    pub fn actions(&self) -> &[f64] {
        &self.actions
    }

    /// The action step ε_a.
    pub fn action_step(&self) -> f64 {
        self.action_step
    }

    /// Number of state dimensions n.
    pub fn state_dims(&self) -> usize {
        self.grids.len()
    }
}

/// The state grids of a rule-base: term values and steps.
fn state_grids(rb: &RuleBase) -> Vec<StateGrid> {
    rb.states
        .iter()
        .map(|d| StateGrid {
            values: d.grid(),
            step: resolution(d),
        })
        .collect()
}

/// A built-in by name, checked against the rule-base as `friq check` checks it.
fn builtin(name: &str, rb: &RuleBase) -> Result<Source, Error> {
    let grids = state_grids(rb);
    let actions = rb.action.grid();
    let b = env::builtin(name).ok_or_else(|| env::EnvError::unknown(name))?;
    // The same check `friq check` makes with a location (`check`).
    b.check_fit(grids.len(), &actions)?;
    match b.model(&grids, rb.settings.compat()) {
        Some(env) => Ok(Source::Model(Arc::from(env?))),
        None => Ok(Source::Preset(b)),
    }
}

/// The environment a rule-base names.
fn environment_decl(rb: &RuleBase) -> Result<&EnvironmentDecl, Error> {
    rb.environment.as_ref().ok_or_else(|| {
        Error::new(
            ErrorKind::Missing,
            format!("rule-base `{}` names no environment to run in", rb.name),
        )
        .hint(format!(
            "add a line such as `environment {}`",
            env::NAMES[0]
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seed(name: &str) -> RuleBase {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("rulebases")
            .join(name);
        crate::check::load(&path).unwrap()
    }

    #[test]
    fn the_cartpole_seed_gives_the_spec_configuration() {
        let p = Problem::new(&seed("cartpole.frb")).unwrap();
        assert_eq!(p.env_name(), "cartpole");
        assert_eq!(p.grids(), env::cartpole::reference_grids());
        assert_eq!(p.actions().len(), 21);
        assert_eq!(p.actions()[6], -0.3999999999999999);
        assert_eq!(p.action_step(), 0.1);
        let c = p.config();
        assert_eq!(
            (c.alpha(), c.insert_above(), c.insert_below()),
            (0.3, 1.0, -200.0)
        );
        assert_eq!((c.stop_tolerance(), c.success_above()), (250.0, 0.0));
    }

    #[test]
    fn a_missing_resolution_defaults_to_the_smallest_term_gap() {
        let mut rb = seed("mountaincar.frb");
        rb.states[1].resolution = None;
        rb.states[1].terms[1].value = -0.06;
        // gaps 0.01, 0.046, 0.028, 0.028, 0.028 (in f64): the smallest is -0.06 - -0.07.
        assert_eq!(resolution(&rb.states[1]), -0.06 - -0.07);
        assert_eq!(resolution(&rb.states[0]), 0.205);
    }

    #[test]
    fn problems_are_reported_together() {
        let mut rb = seed("mountaincar.frb");
        rb.environment = None;
        let err = Problem::new(&rb).unwrap_err();
        assert!(err.to_string().contains("names no environment"), "{err}");
        rb.environment = Some(crate::model::EnvironmentDecl::Builtin("mountaincar".into()));
        rb.states[0].terms.truncate(1);
        rb.settings.set(
            crate::model::SettingName::Alpha,
            crate::model::SettingValue::Number(0.0),
        );
        let err = Problem::new(&rb).unwrap_err().to_string();
        assert!(err.contains("`alpha` must be in (0, 1], got 0"), "{err}");
        assert!(
            err.contains("dimension `position` needs at least 2 terms to learn on, has 1"),
            "{err}"
        );
    }
}
