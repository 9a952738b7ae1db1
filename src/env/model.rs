//! A pure [`Environment`] as a running [`Session`]: the state lives here, starts come from the
//! environment or from the rule file's `start` lines, and the session can be restored to any
//! snapshot (reduction by replay resumes episodes that way, [`crate::learn::replay`]).

use std::sync::Arc;

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

use super::{EnvError, Environment, Session, StepOutcome};
use crate::model::Start;

/// Mixes a 64-bit word (SplitMix64's finaliser: Steele, Lea and Flood, "Fast splittable
/// pseudorandom number generators", 2014). A bijection, so distinct inputs stay distinct.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of episode `episode` (0-based) of a run with seed `run_seed`: what every
/// environment's `reset` receives, built-in or process, so episode i of a run always starts
/// from the same state on any thread count. Below 2^53, so it survives JSON readers that
/// hold integers in doubles. Distinct runs' episodes get unrelated seeds: `friq evaluate
/// --seed 1` never replays the starts training with `seed = 0` saw, except by a 2^-53 chance.
///
/// ```
/// use friq::env::episode_seed;
///
/// let first = episode_seed(0, 0);
/// assert_eq!(first, episode_seed(0, 0)); // the same on every run and thread count
/// assert_ne!(first, episode_seed(0, 1));
/// assert_ne!(first, episode_seed(1, 0));
/// assert!(first < 1 << 53);
/// ```
pub fn episode_seed(run_seed: u64, episode: u64) -> u64 {
    mix(mix(run_seed) ^ episode) >> 11
}

/// The name of the start generator's stream: a file's `start` ranges draw from
/// `Pcg64::seed_from_u64(seed ^ STARTS_STREAM)`, apart from any generator the environment has.
const STARTS_STREAM: u64 = 0x7374_6172_7473; // "starts"

/// A pure environment with its state and the file's start overrides.
///
/// ```
/// use friq::env::{ModelSession, Session, StateGrid};
/// use std::sync::Arc;
///
/// let rb = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// # let grid = |d: &friq::model::Dimension| StateGrid {
/// #     values: d.grid(),
/// #     step: d.grid_step().unwrap(),
/// # };
/// let grids: Vec<StateGrid> = rb.states.iter().map(grid).collect();
/// let env = friq::env::by_name("mountaincar", &grids)?;
/// let mut session = ModelSession::new(Arc::from(env), Vec::new())?;
/// let mut obs = [0.0; 2];
/// session.reset(Some(1), &mut obs)?;
/// assert_eq!(obs, [-0.5, 0.0]); // mountain car's fixed start
/// let outcome = session.step(1.0, &mut obs)?;
/// assert_eq!(outcome.reward, -10.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct ModelSession {
    env: Arc<dyn Environment>,
    starts: Vec<Option<Start>>,
    state: Vec<f64>,
    next: Vec<f64>,
}

impl ModelSession {
    /// A session of `env` whose episodes start as `env` says, except in the dimensions with a
    /// `start` override.
    ///
    /// # Errors
    /// More overrides than the environment has state dimensions.
    pub fn new(
        env: Arc<dyn Environment>,
        starts: Vec<Option<Start>>,
    ) -> Result<ModelSession, EnvError> {
        let n = env.state_dims();
        if starts.len() > n {
            return Err(EnvError::InvalidGrid {
                env: env.name(),
                dim: n,
                reason: format!("{} start values for {n} state dimensions", starts.len()),
            });
        }
        Ok(ModelSession {
            state: env.start().to_vec(),
            next: vec![0.0; n],
            env,
            starts,
        })
    }

    /// Whether every episode starts in the same state: the environment's start is fixed and
    /// no override draws.
    pub fn fixed_start(&self) -> bool {
        starts_fixed(&*self.env, &self.starts)
    }

    /// The environment.
    pub fn env(&self) -> &dyn Environment {
        &*self.env
    }
}

/// Whether every episode of `env` with the start overrides `starts` begins in the same
/// state: the environment's start is fixed and no override draws from a real range.
pub fn starts_fixed(env: &dyn Environment, starts: &[Option<Start>]) -> bool {
    env.fixed_start()
        && starts
            .iter()
            .all(|s| !matches!(s, Some(Start::Uniform { low, high }) if low < high))
}

/// A uniform draw in `[low, high)` (`low` when they are equal). O(1).
fn uniform(rng: &mut Pcg64, low: f64, high: f64) -> f64 {
    let u: f64 = rng.random();
    let v = low + (high - low) * u;
    // Rounding may land on `high` itself; the range is half-open as documented.
    if v < high { v } else { low }
}

impl Session for ModelSession {
    fn observation_dims(&self) -> usize {
        self.env.state_dims()
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [f64]) -> Result<(), EnvError> {
        self.env.reset(seed, &mut self.state);
        if self.starts.iter().any(Option::is_some) {
            let mut rng = Pcg64::seed_from_u64(seed.unwrap_or(0) ^ STARTS_STREAM);
            for (v, start) in self.state.iter_mut().zip(&self.starts) {
                match *start {
                    Some(Start::Fixed(x)) => *v = x,
                    Some(Start::Uniform { low, high }) => *v = uniform(&mut rng, low, high),
                    None => {}
                }
            }
        }
        obs.copy_from_slice(&self.state);
        Ok(())
    }

    fn step(&mut self, action: f64, obs: &mut [f64]) -> Result<StepOutcome, EnvError> {
        let step = self.env.step(&self.state, action, &mut self.next);
        std::mem::swap(&mut self.state, &mut self.next);
        obs.copy_from_slice(&self.state);
        Ok(StepOutcome {
            reward: step.reward,
            terminated: step.terminated,
            truncated: false,
        })
    }

    fn state(&self) -> Option<&[f64]> {
        Some(&self.state)
    }

    fn snapshot(&self, out: &mut Vec<f64>) -> bool {
        out.clear();
        out.extend_from_slice(&self.state);
        true
    }

    fn restore(&mut self, snapshot: &[f64]) -> bool {
        if snapshot.len() != self.state.len() {
            return false;
        }
        self.state.copy_from_slice(snapshot);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::{CartPole, StateGrid};

    fn cartpole() -> Arc<dyn Environment> {
        let grids = vec![
            StateGrid {
                values: vec![-1.0, 1.0],
                step: 2.0
            };
            4
        ];
        Arc::new(CartPole::new(&grids).unwrap())
    }

    #[test]
    fn episode_seeds_are_stable_distinct_and_below_2_pow_53() {
        let seeds: Vec<u64> = (0..1000).map(|i| episode_seed(0, i)).collect();
        assert!(seeds.iter().all(|&s| s < 1 << 53));
        let mut sorted = seeds.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), 1000);
        assert_ne!(episode_seed(0, 1), episode_seed(1, 0));
        assert_eq!(episode_seed(7, 3), episode_seed(7, 3));
    }

    #[test]
    fn starts_are_drawn_per_seed_and_fixed_values_kept() {
        let starts = vec![
            Some(Start::Uniform {
                low: -1.5,
                high: 1.5,
            }),
            Some(Start::Fixed(0.25)),
            None,
            Some(Start::Uniform {
                low: 2.0,
                high: 2.0,
            }),
        ];
        let mut m = ModelSession::new(cartpole(), starts).unwrap();
        assert!(!m.fixed_start());
        let (mut a, mut b) = (vec![0.0; 4], vec![0.0; 4]);
        m.reset(Some(5), &mut a).unwrap();
        m.reset(Some(6), &mut b).unwrap();
        assert_ne!(a[0], b[0]);
        assert!((-1.5..1.5).contains(&a[0]));
        assert_eq!((a[1], a[2], a[3]), (0.25, 0.0, 2.0));
        m.reset(Some(5), &mut b).unwrap();
        assert_eq!(a, b);
        let plain = ModelSession::new(cartpole(), vec![]).unwrap();
        assert!(plain.fixed_start());
    }

    #[test]
    fn a_restored_session_continues_as_the_original() {
        let mut m = ModelSession::new(cartpole(), vec![]).unwrap();
        let mut obs = vec![0.0; 4];
        m.reset(None, &mut obs).unwrap();
        m.step(1.0, &mut obs).unwrap();
        let mut snap = Vec::new();
        assert!(m.snapshot(&mut snap));
        let first = m.step(-1.0, &mut obs).unwrap();
        let after = obs.clone();
        assert!(m.restore(&snap));
        assert_eq!(m.step(-1.0, &mut obs).unwrap(), first);
        assert_eq!(obs, after);
        assert!(!m.restore(&[0.0]));
    }
}
