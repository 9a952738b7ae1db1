//! The Gymnasium-exact presets and numpy's seeding against values recorded from Gymnasium
//! 1.4.0 and numpy (`tests/fixtures/gymnasium/`, written by `dev/record_gymnasium.py`;
//! docs/gymnasium.md). Every float is compared by its bits.

use friq::unstable::env::gymnasium::seeding::{Generator, Pcg64, SeedSequence};
use friq::unstable::env::gymnasium::{
    Acrobot, Action, CartPole, Dynamics, Gym, MountainCar, MountainCarContinuous, PlatformLibm,
};
use serde_json::Value;

use crate::common::root;

/// The records of one fixture file after checking its header names the recorded versions.
fn records(name: &str) -> Vec<Value> {
    let path = root().join("tests/fixtures/gymnasium").join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    let mut lines: Vec<Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON object per line"))
        .collect();
    let header = lines.remove(0);
    assert_eq!(header["kind"], "header");
    assert_eq!(header["gymnasium"], "1.4.0");
    assert!(
        header["numpy"]
            .as_str()
            .is_some_and(|v| v.starts_with("2."))
    );
    lines
}

fn str_of(v: &Value) -> &str {
    v.as_str().expect("a string")
}

fn f64_bits(v: &Value) -> u64 {
    u64::from_str_radix(str_of(v), 16).expect("16 hex digits")
}

fn f32_bits(v: &Value) -> u32 {
    u32::from_str_radix(str_of(v), 16).expect("8 hex digits")
}

fn bits64(v: &Value) -> Vec<u64> {
    v.as_array().expect("a list").iter().map(f64_bits).collect()
}

fn bits32(v: &Value) -> Vec<u32> {
    v.as_array().expect("a list").iter().map(f32_bits).collect()
}

fn u32s(v: &Value) -> Vec<u32> {
    let list = v.as_array().expect("a list");
    list.iter()
        .map(|w| u32::try_from(w.as_u64().expect("an integer")).expect("a u32"))
        .collect()
}

fn parsed<T: std::str::FromStr>(v: &Value) -> T
where
    T::Err: std::fmt::Debug,
{
    str_of(v).parse().expect("a decimal integer")
}

/// A decimal integer of any size split into 32-bit words, least significant first, as
/// numpy splits an integer seed.
fn decimal_words(decimal: &str) -> Vec<u32> {
    let mut digits: Vec<u64> = decimal.bytes().map(|b| u64::from(b - b'0')).collect();
    let mut words = Vec::new();
    while digits.iter().any(|&d| d != 0) || words.is_empty() {
        // Long division by 2^32.
        let mut rem = 0u64;
        for d in &mut digits {
            let cur = rem * 10 + *d;
            *d = cur >> 32;
            rem = cur & 0xffff_ffff;
        }
        words.push(rem as u32);
    }
    words
}

#[test]
fn gymnasium_numpy_seeding_bit_for_bit() {
    let recs = records("numpy_rng.jsonl");
    assert!(recs.len() >= 10);
    for r in &recs {
        let seed = str_of(&r["seed"]);
        let ss = SeedSequence::from_words(&decimal_words(seed));
        if let Ok(small) = seed.parse::<u128>() {
            assert_eq!(SeedSequence::from_u128(small), ss, "seed {seed}");
        }
        assert_eq!(ss.pool().to_vec(), u32s(&r["pool"]), "pool, seed {seed}");
        let mut w32 = [0u32; 8];
        ss.generate_state_u32(&mut w32);
        assert_eq!(w32.to_vec(), u32s(&r["generate_state_u32"]), "seed {seed}");
        let mut w64 = [0u64; 4];
        ss.generate_state_u64(&mut w64);
        let want: Vec<u64> = r["generate_state_u64"]
            .as_array()
            .unwrap()
            .iter()
            .map(parsed)
            .collect();
        assert_eq!(w64.to_vec(), want, "seed {seed}");

        let mut pcg = Pcg64::new(&ss);
        let (state, inc) = pcg.state();
        assert_eq!(state, parsed::<u128>(&r["pcg_state"]), "seed {seed}");
        assert_eq!(inc, parsed::<u128>(&r["pcg_inc"]), "seed {seed}");
        let raw: Vec<u64> = (0..8).map(|_| pcg.next_u64()).collect();
        let want: Vec<u64> = r["random_raw"]
            .as_array()
            .unwrap()
            .iter()
            .map(parsed)
            .collect();
        assert_eq!(raw, want, "random_raw, seed {seed}");

        let generator = || Generator::new(Pcg64::new(&ss));
        let mut g = generator();
        let random: Vec<u64> = (0..8).map(|_| g.random().to_bits()).collect();
        assert_eq!(random, bits64(&r["random"]), "random, seed {seed}");
        let u = &r["uniform"];
        let (low, high) = (
            f64::from_bits(f64_bits(&u["low"])),
            f64::from_bits(f64_bits(&u["high"])),
        );
        let values: [f64; 4] = generator().uniform_array(low, high);
        assert_eq!(
            values.map(f64::to_bits).to_vec(),
            bits64(&u["values"]),
            "seed {seed}"
        );
        let u = &r["uniform_scalar"];
        let (low, high) = (
            f64::from_bits(f64_bits(&u["low"])),
            f64::from_bits(f64_bits(&u["high"])),
        );
        assert_eq!(
            generator().uniform(low, high).to_bits(),
            f64_bits(&u["value"])
        );
    }
}

/// The distance in float32 units in the last place between two finite floats of one sign.
fn ulps(a: u32, b: u32) -> u32 {
    (a as i32).abs_diff(b as i32)
}

/// How an observation may differ from Gymnasium's (docs/gymnasium.md 4).
#[derive(Debug, Clone, Copy)]
enum ObsRule {
    /// Bit for bit.
    Exact,
    /// Acrobot's reset observation: its cos/sin entries (0..4) are numpy's float32 `cos`/`sin`
    /// of the float32 start angles, which differ from correctly rounded ones by up to 1 ulp.
    StartTrigWithinOneUlp,
}

fn check_obs(got: &[f32], want: &[u32], rule: ObsRule, what: &str) -> usize {
    assert_eq!(got.len(), want.len(), "{what}");
    let mut inexact = 0;
    for (i, (&g, &w)) in got.iter().zip(want).enumerate() {
        let exact = g.to_bits() == w;
        match rule {
            ObsRule::StartTrigWithinOneUlp if i < 4 => {
                assert!(
                    ulps(g.to_bits(), w) <= 1,
                    "{what}: obs[{i}] {g} vs {}",
                    f32::from_bits(w)
                );
                inexact += usize::from(!exact);
            }
            _ => assert!(exact, "{what}: obs[{i}] {g} vs {}", f32::from_bits(w)),
        }
    }
    inexact
}

fn check_state<D: Dynamics>(env: &Gym<D>, want: &Value, what: &str) {
    let got: Vec<u64> = env
        .state()
        .expect("reset")
        .iter()
        .map(|v| v.to_bits())
        .collect();
    assert_eq!(got, bits64(want), "{what}: state");
}

/// How far friq's free-running trajectories are from Gymnasium's.
#[derive(Debug, Default)]
struct Drift {
    /// Episodes whose states all matched bit for bit.
    exact_episodes: usize,
    /// Steps replayed.
    steps: usize,
    /// Steps whose state or observation differed in any bit.
    inexact_steps: usize,
    /// The earliest step (1-based) at which an episode first differed.
    first_difference: Option<usize>,
    /// The largest |friq − Gymnasium| of any state number.
    max_state_diff: f64,
    /// Steps from Gymnasium's own previous state that were not bit-exact, and their worst
    /// distance in f64 ulps.
    resync_inexact: usize,
    resync_max_ulps: u64,
}

/// The distance in units in the last place between two finite f64 of one sign.
fn ulps64(a: f64, b: f64) -> u64 {
    (a.to_bits() as i64).abs_diff(b.to_bits() as i64)
}

/// Replays one recorded episode: free-running (friq's own states) and re-synchronised (each
/// step from Gymnasium's recorded previous state).
fn replay<D: Dynamics>(env: &mut Gym<D>, r: &Value, start_rule: ObsRule, drift: &mut Drift) -> usize
where
    D::State: for<'a> TryFrom<&'a [f64]>,
{
    let seed: u64 = parsed(&r["seed"]);
    let what = format!("{} episode seed {seed} ({})", D::ID, str_of(&r["policy"]));
    let obs = env.reset(Some(seed));
    check_state(env, &r["reset_state"], &what);
    let inexact = check_obs(obs.as_ref(), &bits32(&r["reset_obs"]), start_rule, &what);
    let mut previous = bits64(&r["reset_state"]);
    let mut dynamics = D::default();
    let list = r["steps"].as_array().unwrap();
    let last = list.last().expect("an episode has steps");
    assert!(
        last["terminated"] == true || last["truncated"] == true,
        "{what}: no end"
    );
    // Steps past the end, which Gymnasium allows: CartPole pays 0, `truncated` stays.
    let after_end = r["after_end"].as_array().unwrap();
    assert!(!after_end.is_empty(), "{what}: no steps after the end");
    let mut exact = true;
    for (t, s) in list.iter().chain(after_end).enumerate() {
        let what = format!("{what} step {}", t + 1);
        // An index, or a float32 force as a JSON number (exact).
        let value = s["action"].as_f64().expect("a number");
        let action = D::Action::from_value(value, D::SPACE).expect("an action of the space");
        let tr = env.step(action).unwrap();
        let want = bits64(&s["state"]);
        assert_eq!(tr.reward, s["reward"].as_f64().unwrap(), "{what}: reward");
        assert_eq!(tr.terminated, s["terminated"], "{what}: terminated");
        assert_eq!(tr.truncated, s["truncated"], "{what}: truncated");
        let got: Vec<u64> = env.state().unwrap().iter().map(|v| v.to_bits()).collect();
        let obs_exact = tr
            .obs
            .as_ref()
            .iter()
            .map(|v| v.to_bits())
            .eq(bits32(&s["obs"]));
        if got != want || !obs_exact {
            drift.inexact_steps += 1;
            if exact {
                exact = false;
                let first = drift.first_difference.get_or_insert(t + 1);
                *first = (*first).min(t + 1);
            }
        }
        for (&g, &w) in got.iter().zip(&want) {
            let d = (f64::from_bits(g) - f64::from_bits(w)).abs();
            drift.max_state_diff = drift.max_state_diff.max(d);
        }
        // One step from Gymnasium's previous state.
        let prev: Vec<f64> = previous.iter().map(|&b| f64::from_bits(b)).collect();
        let Ok(prev) = D::State::try_from(&prev[..]) else {
            panic!("{what}: state length")
        };
        let (next, _, _) = dynamics.step(&prev, action);
        let worst = next
            .as_ref()
            .iter()
            .zip(&want)
            .map(|(&g, &w)| ulps64(g, f64::from_bits(w)))
            .max()
            .unwrap();
        drift.resync_inexact += usize::from(worst > 0);
        drift.resync_max_ulps = drift.resync_max_ulps.max(worst);
        previous = want;
    }
    drift.exact_episodes += usize::from(exact);
    drift.steps += list.len() + after_end.len();
    inexact
}

/// Checks resets and episodes of one preset: starts bit for bit (observations by
/// `start_rule`), every reward, `terminated` and `truncated` equal; returns how far the
/// states drifted and the number of start observation entries that were not bit-exact.
fn check_preset<D: Dynamics>(start_rule: ObsRule) -> (Drift, usize)
where
    D::State: for<'a> TryFrom<&'a [f64]>,
{
    let recs = records(&format!("{}.jsonl", D::ID));
    let mut env = Gym::<D>::new();
    let (mut resets, mut episodes, mut inexact) = (0, 0, 0);
    let mut drift = Drift::default();
    for r in &recs {
        match str_of(&r["kind"]) {
            "reset" => {
                let seed: u64 = parsed(&r["seed"]);
                let what = format!("{} reset(seed={seed})", D::ID);
                let obs = env.reset(Some(seed));
                check_state(&env, &r["state"], &what);
                inexact += check_obs(obs.as_ref(), &bits32(&r["obs"]), start_rule, &what);
                resets += 1;
            }
            "reset_chain" => {
                env.reset(Some(parsed(&r["seed"])));
                for (i, want) in r["resets"].as_array().unwrap().iter().enumerate() {
                    let what = format!("{} unseeded reset {i}", D::ID);
                    let obs = env.reset(None);
                    check_state(&env, &want["state"], &what);
                    inexact += check_obs(obs.as_ref(), &bits32(&want["obs"]), start_rule, &what);
                }
            }
            "episode" => {
                inexact += replay(&mut env, r, start_rule, &mut drift);
                episodes += 1;
            }
            other => panic!("unknown record kind `{other}`"),
        }
    }
    assert!(
        resets >= 10 && episodes >= 3 && drift.steps >= 300,
        "{} fixture too small",
        D::ID
    );
    eprintln!(
        "{}: {drift:?}, {inexact} inexact start observation entries",
        D::ID
    );
    (drift, inexact)
}

/// With correctly rounded `sin`/`cos` (the default), a step from Gymnasium's own state is
/// bit-exact except where the platform's libm misrounds (docs/gymnasium.md 4): at most 1% of
/// the steps, by at most 2 ulps. Free-running, such a difference stays below `max_drift`,
/// with every reward, `terminated` and `truncated` equal (checked in `replay`).
fn assert_within_bound(drift: &Drift, max_drift: f64) {
    assert!(drift.resync_inexact * 100 <= drift.steps, "{drift:?}");
    assert!(drift.resync_max_ulps <= 2, "{drift:?}");
    assert!(drift.max_state_diff <= max_drift, "{drift:?}");
}

#[test]
fn gymnasium_cartpole_v1_matches_gymnasium() {
    let (drift, inexact) = check_preset::<CartPole>(ObsRule::Exact);
    assert_eq!(
        (drift.inexact_steps, drift.resync_inexact, inexact),
        (0, 0, 0)
    );
}

#[test]
fn gymnasium_mountaincar_v0_matches_gymnasium_within_bound() {
    let (drift, inexact) = check_preset::<MountainCar>(ObsRule::Exact);
    assert_eq!(inexact, 0);
    assert_within_bound(&drift, 1e-15);
}

/// MountainCarContinuous-v0 computes in float32 after the first step (module docs of
/// `mountaincar_continuous`), so a platform's 1-ulp `cos` difference is mostly rounded away;
/// where it survives, a free-running state may move by a float32 ulp.
#[test]
fn gymnasium_mountaincar_continuous_v0_matches_gymnasium_within_bound() {
    let (drift, inexact) = check_preset::<MountainCarContinuous>(ObsRule::Exact);
    assert_eq!(inexact, 0);
    assert!(drift.steps >= 1000, "{drift:?}");
    assert_within_bound(&drift, 1e-12);
}

#[test]
fn gymnasium_acrobot_v1_matches_gymnasium_within_bound() {
    let (drift, inexact) = check_preset::<Acrobot>(ObsRule::StartTrigWithinOneUlp);
    // Seeds 835 and 1506 are recorded because numpy's float32 trig is 1 ulp off there.
    assert!(inexact >= 2, "{inexact}");
    assert_within_bound(&drift, 1e-12);
}

/// With glibc's `sin`/`cos`/`pow`, the ones Gymnasium called when the fixtures were recorded,
/// every step of every recorded episode is bit-exact.
#[test]
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn gymnasium_presets_with_glibc_libm_are_bit_exact() {
    let (cart, _) = check_preset::<CartPole<PlatformLibm>>(ObsRule::Exact);
    let (car, _) = check_preset::<MountainCar<PlatformLibm>>(ObsRule::Exact);
    let (bot, _) = check_preset::<Acrobot<PlatformLibm>>(ObsRule::StartTrigWithinOneUlp);
    let (continuous, _) = check_preset::<MountainCarContinuous<PlatformLibm>>(ObsRule::Exact);
    for drift in [cart, car, bot, continuous] {
        assert_eq!(
            (drift.inexact_steps, drift.resync_inexact),
            (0, 0),
            "{drift:?}"
        );
    }
}

/// Each preset declares the threshold Gymnasium registered for it (the fixtures' headers
/// record `env.spec.reward_threshold`), and its sessions declare it too.
#[test]
fn gymnasium_presets_declare_gymnasium_s_reward_threshold() {
    for id in friq::unstable::env::gymnasium::IDS {
        let path = root().join(format!("tests/fixtures/gymnasium/{id}.jsonl"));
        let text = std::fs::read_to_string(&path).unwrap();
        let header: Value = serde_json::from_str(text.lines().next().unwrap()).unwrap();
        let recorded = header["reward_threshold"].as_f64();
        assert!(recorded.is_some(), "{id}");
        assert_eq!(friq::env::threshold(id), recorded, "{id}");
        let session = friq::unstable::env::gymnasium::session(id).unwrap();
        assert_eq!(session.reward_threshold(), recorded, "{id}");
    }
}

#[test]
fn gymnasium_decimal_words_split_like_numpy() {
    assert_eq!(decimal_words("0"), vec![0]);
    assert_eq!(decimal_words("4294967296"), vec![0, 1]);
    assert_eq!(
        decimal_words("18446744073709551615"),
        vec![u32::MAX, u32::MAX]
    );
}

/// The presets as sessions (`environment CartPole-v1`): every recorded seeded reset gives the
/// recorded start, observations widened from float32 (Acrobot's cos/sin entries within the
/// documented ulp), and the registered time limit truncates.
#[test]
fn gymnasium_presets_as_sessions_reset_like_the_fixtures_and_truncate() {
    use friq::unstable::env::gymnasium::{IDS, session};
    for (id, limit, action) in [
        ("CartPole-v1", 500, None),
        ("MountainCar-v0", 200, Some(1.0)),
        ("Acrobot-v1", 500, Some(1.0)),
        ("MountainCarContinuous-v0", 999, Some(0.0)),
    ] {
        let mut env = session(id).expect("a preset");
        let mut obs = vec![0.0; env.observation_dims()];
        let rule = if id == "Acrobot-v1" {
            ObsRule::StartTrigWithinOneUlp
        } else {
            ObsRule::Exact
        };
        let mut resets = 0;
        for r in records(&format!("{id}.jsonl")) {
            if r["kind"] != "reset" {
                continue;
            }
            let seed: u64 = parsed(&r["seed"]);
            env.reset(Some(seed), &mut obs).unwrap();
            let narrowed: Vec<f32> = obs.iter().map(|&v| v as f32).collect();
            assert!(obs.iter().zip(&narrowed).all(|(&w, &n)| w == f64::from(n)));
            check_obs(
                &narrowed,
                &bits32(&r["obs"]),
                rule,
                &format!("{id} reset {seed}"),
            );
            let state: Vec<u64> = env.state().unwrap().iter().map(|v| v.to_bits()).collect();
            assert_eq!(state, bits64(&r["state"]), "{id} reset {seed}");
            resets += 1;
        }
        assert!(resets >= 10, "{id}");
        // An episode that does not end by itself: CartPole balanced by pushing against the
        // pole's fall, MountainCar and Acrobot without force.
        env.reset(Some(2), &mut obs).unwrap();
        for t in 1..=limit {
            let a = action.unwrap_or_else(|| f64::from(u8::from(obs[2] + 0.5 * obs[3] > 0.0)));
            let out = env.step(a, &mut obs).unwrap();
            assert!(!out.terminated, "{id} step {t}");
            assert_eq!(out.truncated, t == limit, "{id} step {t}");
        }
    }
    assert_eq!(IDS.len(), 4);
}

/// The shipped `CartPole-v1` seed learns Gymnasium's task: from Gymnasium's seeded random
/// starts, the learned rule-base's greedy policy averages at least 475 (Gymnasium's reward
/// threshold) over 100 episodes from starts training never saw.
#[test]
fn gymnasium_cartpole_v1_seed_reaches_the_threshold() {
    use friq::unstable::learn::{self, Backend, Evaluator, Problem};
    let seed = crate::common::load(&root().join("rulebases/CartPole-v1.frb"));
    let (learned, summary) =
        learn::train(&seed, Backend::Cached).unwrap_or_else(|d| panic!("{d:#}"));
    assert!(summary.stop_met, "{summary:?}");
    let problem = Problem::new(&learned).unwrap_or_else(|d| panic!("{d:#}"));
    let mut evaluator = Evaluator::new(&problem, &learned, Backend::Cached).unwrap();
    // Training drew its starts from `episode_seed(0, i)`; these come from another run seed.
    let total: f64 = (0..100)
        .map(|i| {
            let start = Some(friq::env::episode_seed(12345, i));
            evaluator
                .run_traced(&problem, None, start, None)
                .unwrap()
                .reward
        })
        .sum();
    let mean = total / 100.0;
    eprintln!(
        "CartPole-v1: {} rules, mean reward {mean}",
        learned.rules.len()
    );
    assert!(mean >= 475.0, "mean reward {mean} over 100 fresh episodes");
}

/// Issue 21, item 5: each preset's shipped seed with its own settings (`friq extract
/// rulebases/ID.frb`: learning, then forward selection on 100 seeded starts until the mean
/// reward meets the threshold) gives few rules that meet Gymnasium's threshold over 100
/// episodes from starts neither training nor selection saw (seed 12345), and every input
/// those rules name matters (the resampling test of minimal antecedents).
#[test]
fn gymnasium_presets_meet_their_thresholds_with_few_rules() {
    use crate::antecedents::{assert_named_inputs_matter, extract};
    for (id, most) in [
        ("CartPole-v1", 3),
        ("Acrobot-v1", 4),
        ("MountainCar-v0", 4),
        ("MountainCarContinuous-v0", 4),
    ] {
        let tmp = tempfile::tempdir().unwrap();
        let reduced = extract(&format!("{id}.frb"), tmp.path(), &[]);
        assert!(
            reduced.rules.len() <= most,
            "{id}: {} rules",
            reduced.rules.len()
        );
        let options = friq::workflow::EvaluateOptions::new(100)
            .unwrap()
            .seed(12345);
        let e = friq::workflow::evaluate(&reduced, &options).unwrap();
        let threshold = friq::env::threshold(id).unwrap();
        eprintln!(
            "{id}: {} rules, mean reward {} over 100 fresh episodes (threshold {threshold})",
            reduced.rules.len(),
            e.reward.mean
        );
        assert_eq!(e.reward_threshold, Some(threshold));
        assert_eq!(e.solved, Some(true), "{id}: {}", e.reward.mean);
        assert_named_inputs_matter(id, &reduced);
    }
}
