//! The presets as [`Session`]s (docs/gymnasium.md 1): what a rule file naming
//! `environment CartPole-v1` runs in.
//!
//! - `reset(seed)` is [`Gym::reset`]: Gymnasium's start state for `reset(seed=S)` bit for bit;
//!   `None` draws the next start from the generator as it is.
//! - `step(a)` takes the action *index* as a number: the rule-base's action terms are the
//!   indices 0, 1(, 2). Any other value (a fraction, a negative number, an index out of range)
//!   is [`EnvError::NotAnActionIndex`]. `MountainCarContinuous-v0` takes the force itself, a
//!   value in [−1, 1] rounded to float32; any other is [`EnvError::ActionOutOfRange`]. A step
//!   before the first reset is [`EnvError::ResetNeeded`].
//! - Observations are Gymnasium's float32 values widened to f64 (exactly); `terminated` is the
//!   task's end, `truncated` the registered `max_episode_steps`.
//! - A snapshot holds everything a later step or unseeded reset depends on, so reduction by
//!   replay can resume an episode anywhere: `[elapsed steps, bookkeeping, state…, generator]`
//!   with the generator's 128-bit state and increment as eight 32-bit words.

use super::seeding::{Generator, Pcg64};
use super::{Action, Dynamics, Gym};
use crate::env::{EnvError, Session, StepOutcome};

/// The number of snapshot entries besides the state: elapsed steps, bookkeeping, and the
/// generator as eight 32-bit words.
const SNAPSHOT_EXTRA: usize = 2 + GENERATOR_WORDS;
const GENERATOR_WORDS: usize = 8;

/// Writes float32 observation values into `out`, widened to f64 (exact).
///
/// # Panics
/// If `out` does not have one entry per observation value (the caller sizes it by
/// [`Session::observation_dims`]).
fn widen(obs: &[f32], out: &mut [f64]) {
    assert_eq!(
        obs.len(),
        out.len(),
        "observation buffer has the wrong length"
    );
    for (o, &v) in out.iter_mut().zip(obs) {
        *o = f64::from(v);
    }
}

/// A 128-bit number as four 32-bit words (least significant first), each exact in an f64.
fn words(v: u128) -> [f64; 4] {
    std::array::from_fn(|i| f64::from((v >> (32 * i)) as u32))
}

/// The 128-bit number of four [`words`]; `None` unless each is an integer in [0, 2^32).
fn from_words(w: &[f64]) -> Option<u128> {
    w.iter().rev().try_fold(0u128, |acc, &x| {
        let word = (x.fract() == 0.0 && (0.0..4_294_967_296.0).contains(&x)).then_some(x as u32)?;
        Some((acc << 32) | u128::from(word))
    })
}

impl<D: Dynamics> Session for Gym<D> {
    fn observation_dims(&self) -> usize {
        D::Obs::default().as_ref().len()
    }

    fn reward_threshold(&self) -> Option<f64> {
        crate::env::threshold(D::ID)
    }

    /// O(1).
    fn reset(&mut self, seed: Option<u64>, obs: &mut [f64]) -> Result<(), EnvError> {
        widen(Gym::reset(self, seed).as_ref(), obs);
        Ok(())
    }

    /// O(1), no allocation.
    fn step(&mut self, action: f64, obs: &mut [f64]) -> Result<StepOutcome, EnvError> {
        let Some(taken) = D::Action::from_value(action, D::SPACE) else {
            return Err(D::SPACE.refuse(D::ID, action));
        };
        let Some(state) = self.state else {
            return Err(EnvError::ResetNeeded { env: D::ID });
        };
        let t = self.advance(&state, taken);
        widen(t.obs.as_ref(), obs);
        Ok(StepOutcome {
            reward: t.reward,
            terminated: t.terminated,
            truncated: t.truncated,
        })
    }

    fn state(&self) -> Option<&[f64]> {
        Gym::state(self)
    }

    fn snapshot(&self, out: &mut Vec<f64>) -> bool {
        out.clear();
        let Some(state) = &self.state else {
            return false; // nothing to resume before the first reset
        };
        let (lcg, increment) = self.np_random.bit_generator().state();
        out.push(f64::from(self.elapsed_steps));
        out.push(self.dynamics.memory());
        out.extend_from_slice(state.as_ref());
        out.extend_from_slice(&words(lcg));
        out.extend_from_slice(&words(increment));
        true
    }

    fn restore(&mut self, snapshot: &[f64]) -> bool {
        let mut state = D::State::default();
        let dims = state.as_ref().len();
        if snapshot.len() != dims + SNAPSHOT_EXTRA {
            return false;
        }
        let (head, rest) = snapshot.split_at(2);
        let (values, generator) = rest.split_at(dims);
        let elapsed = head[0];
        let counter = elapsed.fract() == 0.0 && (0.0..=f64::from(u32::MAX)).contains(&elapsed);
        let bits = from_words(&generator[..4])
            .zip(from_words(&generator[4..]))
            .and_then(|(lcg, increment)| Pcg64::from_state(lcg, increment));
        let mut dynamics = self.dynamics.clone();
        let (true, Some(bits), true) = (counter, bits, dynamics.set_memory(head[1])) else {
            return false;
        };
        state.as_mut().copy_from_slice(values);
        self.dynamics = dynamics;
        self.state = Some(state);
        // Checked above: an integer in [0, u32::MAX].
        self.elapsed_steps = elapsed as u32;
        self.np_random = Generator::new(bits);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::super::{
        AcrobotV1, CartPoleV1, IDS, MountainCarContinuousV0, MountainCarV0, session,
    };
    use super::*;
    use crate::env::check_fit;

    #[test]
    fn session_actions_are_the_indices() {
        let mut env = MountainCarV0::new();
        let mut obs = [0.0; 2];
        assert_eq!(
            Session::step(&mut env, 1.0, &mut obs),
            Err(EnvError::ResetNeeded {
                env: "MountainCar-v0"
            })
        );
        Session::reset(&mut env, Some(5), &mut obs).unwrap();
        for bad in [0.5, -1.0, 3.0, f64::NAN, f64::INFINITY] {
            let err = Session::step(&mut env, bad, &mut obs).unwrap_err();
            assert!(
                matches!(
                    err,
                    EnvError::NotAnActionIndex {
                        index: None,
                        last: 2,
                        ..
                    }
                ),
                "{err:?}"
            );
        }
        assert_eq!(
            Session::step(&mut env, 0.5, &mut obs)
                .unwrap_err()
                .to_string(),
            "environment `MountainCar-v0` takes the action indices 0 to 2, got the action value 0.5"
        );
        assert_eq!(env.elapsed_steps(), 0);
        for a in [0.0, -0.0, 1.0, 2.0] {
            Session::step(&mut env, a, &mut obs).unwrap();
        }
        assert_eq!(env.elapsed_steps(), 4);
    }

    #[test]
    fn session_mountaincar_continuous_takes_the_force_itself() {
        let mut env = MountainCarContinuousV0::new();
        let mut obs = [0.0; 2];
        Session::reset(&mut env, Some(5), &mut obs).unwrap();
        for bad in [1.5, -1.01, f64::NAN, f64::INFINITY] {
            let err = Session::step(&mut env, bad, &mut obs).unwrap_err();
            assert!(
                matches!(err, EnvError::ActionOutOfRange { index: None, .. }),
                "{err:?}"
            );
        }
        assert_eq!(
            Session::step(&mut env, 1.5, &mut obs)
                .unwrap_err()
                .to_string(),
            "environment `MountainCarContinuous-v0` takes action values in [-1, 1], got the action value 1.5"
        );
        assert_eq!(env.elapsed_steps(), 0);
        // The value is rounded to float32, as Gymnasium's `Box` holds it.
        let mut typed = env.clone();
        let out = Session::step(&mut env, 0.3, &mut obs).unwrap();
        let t = typed.step(0.3_f32).unwrap();
        assert_eq!(out.reward, t.reward);
        assert_eq!(obs, t.obs.map(f64::from));
        assert_eq!(out.reward, -(f64::from(0.3_f32).powi(2) * 0.1));
        assert_eq!(
            check_fit("MountainCarContinuous-v0", 2, &[-1.0, 0.5, 1.0]),
            Ok(())
        );
        assert!(check_fit("MountainCarContinuous-v0", 2, &[2.0]).is_err());
    }

    #[test]
    fn session_observations_are_the_float32_values_widened() {
        let mut env = AcrobotV1::new();
        let mut obs = vec![0.0; env.observation_dims()];
        assert_eq!(obs.len(), 6);
        let want = env.clone().reset(Some(9));
        Session::reset(&mut env, Some(9), &mut obs).unwrap();
        assert_eq!(obs, want.map(f64::from));
        let want = env.clone().step(2).unwrap().obs;
        Session::step(&mut env, 2.0, &mut obs).unwrap();
        assert_eq!(obs, want.map(f64::from));
        assert_eq!(Session::state(&env), Gym::state(&env));
    }

    #[test]
    fn session_snapshot_resumes_steps_and_resets() {
        let mut env = CartPoleV1::new();
        let mut buf = Vec::new();
        assert!(!env.snapshot(&mut buf));
        let mut obs = [0.0; 4];
        Session::reset(&mut env, Some(4), &mut obs).unwrap();
        // Push right until the pole falls, so the bookkeeping (reward 0 after the end) is set.
        let mut t = 0;
        while !Session::step(&mut env, 1.0, &mut obs).unwrap().terminated {
            t += 1;
        }
        assert!(t < 100);
        assert!(env.snapshot(&mut buf));
        assert_eq!(buf.len(), 4 + SNAPSHOT_EXTRA);
        let mut copy = CartPoleV1::new();
        assert!(copy.restore(&buf));
        let mut other = [0.0; 4];
        for _ in 0..3 {
            let a = Session::step(&mut env, 0.0, &mut obs).unwrap();
            let b = Session::step(&mut copy, 0.0, &mut other).unwrap();
            assert_eq!((a, obs), (b, other));
            assert_eq!(a.reward, 0.0);
        }
        assert_eq!(copy.elapsed_steps(), env.elapsed_steps());
        Session::reset(&mut env, None, &mut obs).unwrap();
        Session::reset(&mut copy, None, &mut other).unwrap();
        assert_eq!(obs, other);
    }

    #[test]
    fn session_restore_refuses_what_no_snapshot_gives() {
        let mut env = MountainCarV0::new();
        let mut obs = [0.0; 2];
        Session::reset(&mut env, Some(1), &mut obs).unwrap();
        let mut good = Vec::new();
        assert!(env.snapshot(&mut good));
        let before = env.clone();
        let spoil = |i: usize, v: f64| {
            let mut s = good.clone();
            s[i] = v;
            s
        };
        for bad in [
            good[..good.len() - 1].to_vec(),
            spoil(0, 1.5),
            spoil(0, -1.0),
            spoil(1, 1.0),
            spoil(4, 4_294_967_296.0),
            spoil(8, 2.0), // an even increment
        ] {
            assert!(!env.restore(&bad), "{bad:?}");
            assert_eq!(format!("{env:?}"), format!("{before:?}"));
        }
        assert!(env.restore(&good));
    }

    #[test]
    fn session_registry_opens_each_preset() {
        for id in IDS {
            let s = session(id).expect("a preset");
            assert!(format!("{s:?}").contains("Gym"));
        }
        assert!(session("cartpole").is_none());
        assert!(session("Pendulum-v1").is_none());
        let dims: Vec<usize> = IDS
            .iter()
            .map(|id| session(id).unwrap().observation_dims())
            .collect();
        assert_eq!(dims, [4, 2, 6, 2]);
    }

    #[test]
    fn session_fit_check_wants_the_action_indices() {
        assert_eq!(check_fit("CartPole-v1", 4, &[0.0, 1.0]), Ok(()));
        assert_eq!(check_fit("MountainCar-v0", 2, &[0.0, 2.0]), Ok(()));
        assert_eq!(check_fit("Acrobot-v1", 6, &[0.0, 1.0, 2.0]), Ok(()));
        let err = check_fit("CartPole-v1", 4, &[-1.0, 1.0]).unwrap_err();
        assert_eq!(
            err.to_string(),
            "environment `CartPole-v1` takes the action indices 0 to 1, the rule-base has -1"
        );
        assert_eq!(
            err.hint().as_deref(),
            Some("the action terms of `CartPole-v1` are its action indices: 0, 1")
        );
        assert!(matches!(
            check_fit("MountainCar-v0", 2, &[0.0, 1.5]),
            Err(EnvError::NotAnActionIndex { index: Some(1), .. })
        ));
        let err = check_fit("Acrobot-v1", 4, &[0.0]).unwrap_err();
        assert_eq!(
            err.hint().as_deref(),
            Some(
                "`Acrobot-v1` reads 6 state dimensions, in this order: cos_theta1, sin_theta1, \
                 cos_theta2, sin_theta2, theta1_dot, theta2_dot (docs/gymnasium.md 3.3)"
            )
        );
    }
}
