//! `cargo bench --bench gymnasium`: steps per second of the Gymnasium-exact presets
//! (`friq::unstable::env::gymnasium`, docs/gymnasium.md).
//!
//! Each preset steps through the same fixed action pattern as `dev/time_gymnasium.py` uses
//! for Gymnasium's own Python environments, resetting with seeds 0, 1, 2, ... whenever an
//! episode ends (resets are part of the cost, as in an episode loop). This bench times the
//! typed `Gym::step` of the discrete presets with action indices; `friq bench gymnasium` times the presets as the
//! learner drives them (boxed sessions with action values) side by side with Gymnasium's own
//! Python in the same run, which gives the README's ratios.
//!
//! Output: one line per preset, `ID<TAB>steps/s`.

#![allow(clippy::disallowed_methods)] // benchmarks read fixtures and write scratch files

use std::hint::black_box;
use std::time::{Duration, Instant};

use friq::unstable::env::gymnasium::{AcrobotV1, CartPoleV1, Dynamics, Gym, MountainCarV0, Space};

/// Steps per timed batch.
const STEPS: u64 = 1_000_000;

/// The action at global step `i`: the same pattern as `dev/time_gymnasium.py`.
fn action(i: u64, actions: usize) -> usize {
    ((i / 4 + i / 11) % actions as u64) as usize
}

/// The number of actions of a discrete preset.
fn actions<D: Dynamics>() -> usize {
    match D::SPACE {
        Space::Discrete(n) => n,
        Space::Box { .. } => unreachable!("this bench times the discrete presets"),
    }
}

/// `STEPS` steps of `env`, resetting with the next seed at every episode end.
fn run<D: Dynamics<Action = usize>>(env: &mut Gym<D>) {
    let mut seed = 0;
    black_box(env.reset(Some(seed)));
    for i in 0..STEPS {
        let t = env
            .step(action(i, actions::<D>()))
            .expect("valid action after reset");
        black_box(t.obs);
        if t.terminated || t.truncated {
            seed += 1;
            black_box(env.reset(Some(seed)));
        }
    }
}

/// Steps per second of `D`: the best of several timed batches.
fn rate<D: Dynamics<Action = usize>>() -> f64 {
    let mut env = Gym::<D>::new();
    run(&mut env);
    let mut best = Duration::MAX;
    for _ in 0..5 {
        let t = Instant::now();
        run(&mut env);
        best = best.min(t.elapsed());
    }
    STEPS as f64 / best.as_secs_f64()
}

fn main() {
    let rates = [
        (
            CartPoleV1::new().id(),
            rate::<friq::unstable::env::gymnasium::CartPole>(),
        ),
        (
            MountainCarV0::new().id(),
            rate::<friq::unstable::env::gymnasium::MountainCar>(),
        ),
        (
            AcrobotV1::new().id(),
            rate::<friq::unstable::env::gymnasium::Acrobot>(),
        ),
    ];
    for (id, steps_per_s) in rates {
        println!("{id}\t{steps_per_s:.0}");
    }
}
