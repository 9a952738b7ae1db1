//! Pong: one paddle against a wall (docs/pong.md).
//!
//! friq's own design (the paper's Pong clone was never published): a 40 × 30 field, the paddle
//! on the left edge, walls on the other three sides. The ball moves one unit to the left or
//! right per step, so it reaches the paddle line every 80 steps; where it hits the paddle sets
//! its return angle, and a miss ends the episode. The state is what the rules talk about: the
//! ball's height relative to the paddle, its vertical velocity, the steps until it reaches the
//! paddle line, and the paddle's height above the middle of the field (docs/pong.md 1).

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// Registry name (docs/pong.md).
pub const NAME: &str = "pong";

/// Number of state dimensions: height, climb, distance, paddle (docs/pong.md 1).
pub const STATE_DIMS: usize = 4;

/// The field's height: the floor is y = 0, the ceiling y = 30 (docs/pong.md 1).
pub const HEIGHT: f64 = 30.0;

/// The steps between two visits of the paddle line: 40 to the back wall and 40 back
/// (docs/pong.md 1).
pub const ROUND_TRIP: f64 = 80.0;

/// Half the paddle's length: the paddle covers its centre ± 3 (docs/pong.md 1).
pub const PADDLE_HALF: f64 = 3.0;

/// The paddle's reach: its centre stays within the middle of the field ± 12, so the paddle
/// stays inside the field (docs/pong.md 1).
pub const PADDLE_REACH: f64 = 12.0;

/// The middle of the field, where the paddle's dimension counts from (docs/pong.md 1).
pub const MIDDLE: f64 = 15.0;

/// The paddle's speed per step at action ±1: it moves by 1.5·a (docs/pong.md 2).
pub const PADDLE_SPEED: f64 = 1.5;

/// The vertical speed of a return off the paddle's very edge: vy = 1·o/3 for the offset o
/// (docs/pong.md 2).
pub const RETURN_SPEED: f64 = 1.0;

/// The reward of a return, on top of the step's tracking term (docs/pong.md 4).
pub const RETURN_REWARD: f64 = 100.0;

/// The reward of a miss, which ends the episode, on top of the tracking term (docs/pong.md 4).
pub const MISS_REWARD: f64 = -2000.0;

/// The tracking term's gain: a step earns 10·(|h| − |h'|), what it brought the paddle closer
/// to the ball's height (docs/pong.md 4).
pub const TRACKING_GAIN: f64 = 10.0;

/// The steps of a rally of ten returns: 40 to the first, 80 to each next (docs/pong.md 4).
pub const RALLY_STEPS: usize = 760;

/// The default serve (`reset(None)`): from the middle of the back wall, rising 0.5 per step,
/// the paddle centred: height 0, climb 0.5, distance 40, paddle 0 (docs/pong.md 5).
pub const START: [f64; STATE_DIMS] = [0.0, 0.5, 40.0, 0.0];

/// The Pong environment (docs/pong.md). Immutable: the whole game is in the state.
///
/// ```
/// use friq::env::{Environment, Pong, StateGrid};
///
/// let rb = friq::load("rulebases/pong.frb".as_ref())?;
/// # let grid = |d: &friq::model::Dimension| StateGrid {
/// #     values: d.grid(),
/// #     step: d.grid_step().unwrap(),
/// # };
/// let grids: Vec<StateGrid> = rb.states.iter().map(grid).collect();
/// let pong = Pong::new(&grids)?;
/// assert!(!pong.fixed_start()); // every serve is drawn
/// let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
/// pong.reset(Some(3), &mut a);
/// pong.reset(Some(3), &mut b);
/// assert_eq!(a, b); // from the seed alone
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Pong {
    grid: super::FileGrid,
}

/// A uniform number in [low, high) from the top 53 bits of one draw, so it does not depend on
/// `rand`'s float code (docs/pong.md 5).
fn uniform(rng: &mut Pcg64, low: f64, high: f64) -> f64 {
    let unit = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    low + (high - low) * unit
}

/// The ball's height y* after a step reflected by the floor (0) and the ceiling (30), with its
/// vertical velocity (docs/pong.md 2). One reflection is enough: |vy| ≤ 1.
fn reflect(y: f64, vy: f64) -> (f64, f64) {
    if y < 0.0 {
        (-y, -vy)
    } else if y > HEIGHT {
        (2.0 * HEIGHT - y, -vy)
    } else {
        (y, vy)
    }
}

impl Pong {
    /// Pong for a rule-base with the given state grids, which it quantises onto as every
    /// environment without a reference quantiser does: the file's grid (docs/friq-spec.md 9).
    ///
    /// # Errors
    /// [`EnvError`](super::EnvError) unless there are exactly 4 usable grids.
    pub fn new(grids: &[super::StateGrid]) -> Result<Self, super::EnvError> {
        super::check_dims(NAME, STATE_DIMS, grids)?;
        Ok(Self {
            grid: super::FileGrid::new(NAME, grids)?,
        })
    }
}

impl super::Environment for Pong {
    fn name(&self) -> &'static str {
        NAME
    }

    fn state_dims(&self) -> usize {
        STATE_DIMS
    }

    fn start(&self) -> &[f64] {
        &START
    }

    /// docs/pong.md 5: `None` the default [`START`]; a seed draws the ball's height y uniformly
    /// in [0, 30) and then its vertical velocity in [-1, 1) from
    /// `rand_pcg::Pcg64::seed_from_u64(seed)`; the ball leaves the back wall towards the
    /// centred paddle.
    fn reset(&self, seed: Option<u64>, state: &mut [f64]) {
        let state = <&mut [f64; STATE_DIMS]>::try_from(state).expect("pong state");
        *state = START;
        if let Some(seed) = seed {
            let mut rng = Pcg64::seed_from_u64(seed);
            let y = uniform(&mut rng, 0.0, HEIGHT);
            state[0] = y - MIDDLE;
            state[1] = uniform(&mut rng, -RETURN_SPEED, RETURN_SPEED);
        }
    }

    /// Every seed serves differently (docs/pong.md 5).
    fn fixed_start(&self) -> bool {
        false
    }

    /// docs/pong.md 2 and 4: the paddle moves, then the ball; the floor and the ceiling reflect
    /// it, the paddle line returns or loses it. O(1), no allocation.
    fn step(&self, state: &[f64], action: f64, next: &mut [f64]) -> super::Step {
        let &[h, vy, d, q] = <&[f64; STATE_DIMS]>::try_from(state).expect("pong state");
        let next = <&mut [f64; STATE_DIMS]>::try_from(next).expect("pong next state");

        // The paddle first, kept inside the field; then the ball, from its height in the field
        // y = h + (q + 15).
        let q2 = (q + PADDLE_SPEED * action).clamp(-PADDLE_REACH, PADDLE_REACH);
        let (y2, vy2) = reflect((h + (q + MIDDLE)) + vy, vy);
        let h2 = y2 - (q2 + MIDDLE);
        // docs/pong.md 4: a potential-based term; an episode's terms sum to 10·(|h0| − |hT|).
        let tracking = TRACKING_GAIN * (h.abs() - h2.abs());
        let d2 = d - 1.0;
        if d2 > 0.0 {
            *next = [h2, vy2, d2, q2];
            return super::Step {
                reward: tracking,
                terminated: false,
            };
        }
        // The ball is on the paddle line: d2 = 0 exactly after a serve or a return (d moves by
        // whole units from 40 or 80); a file's `start` override may land it below 0.
        if h2.abs() <= PADDLE_HALF {
            // docs/pong.md 2: the hit position sets the return angle, 45° at the edges.
            *next = [h2, RETURN_SPEED * h2 / PADDLE_HALF, ROUND_TRIP, q2];
            super::Step {
                reward: tracking + RETURN_REWARD,
                terminated: false,
            }
        } else {
            *next = [h2, vy2, 0.0, q2];
            super::Step {
                reward: tracking + MISS_REWARD,
                terminated: true,
            }
        }
    }

    fn quantise(&self, state: &[f64], out: &mut [f64]) {
        self.grid.quantise(state, out);
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Environment, StateGrid, Step};
    use super::*;

    /// The seed's grids (rulebases/pong.frb): terms one `resolution` apart.
    fn grids() -> Vec<StateGrid> {
        let lattice = |first: f64, step: f64, n: usize| StateGrid {
            values: (0..n).map(|k| first + k as f64 * step).collect(),
            step,
        };
        vec![
            lattice(-16.0, 2.0, 17),
            lattice(-1.0, 0.5, 5),
            lattice(0.0, 20.0, 5),
            lattice(-12.0, 12.0, 3),
        ]
    }

    fn pong() -> Pong {
        Pong::new(&grids()).unwrap()
    }

    /// The state from the ball's height y in the field, its climb, its distance and the
    /// paddle's centre p in the field.
    fn at(y: f64, vy: f64, d: f64, p: f64) -> [f64; STATE_DIMS] {
        [y - p, vy, d, p - MIDDLE]
    }

    /// The ball's height in the field.
    fn ball(s: [f64; STATE_DIMS]) -> f64 {
        s[0] + (s[3] + MIDDLE)
    }

    fn step(s: [f64; STATE_DIMS], a: f64) -> ([f64; STATE_DIMS], Step) {
        let mut next = [f64::NAN; STATE_DIMS];
        let r = pong().step(&s, a, &mut next);
        (next, r)
    }

    fn serve(seed: Option<u64>) -> [f64; STATE_DIMS] {
        let mut s = [f64::NAN; STATE_DIMS];
        pong().reset(seed, &mut s);
        s
    }

    #[test]
    fn env_pong_default_serve_is_the_fixed_start() {
        assert_eq!(serve(None), START);
        assert_eq!(pong().start(), START);
        assert_eq!(START, at(15.0, 0.5, 40.0, 15.0));
    }

    #[test]
    fn env_pong_seeded_serves_are_deterministic_and_in_range() {
        for seed in [0, 1, 2, 41, 1 << 40, u64::MAX] {
            let s = serve(Some(seed));
            assert_eq!(s.map(f64::to_bits), serve(Some(seed)).map(f64::to_bits));
            assert_eq!([s[2], s[3]], [40.0, 0.0], "{s:?}");
            assert!((-15.0..15.0).contains(&s[0]), "{s:?}");
            assert!((-1.0..1.0).contains(&s[1]), "{s:?}");
        }
        assert_ne!(serve(Some(0)), serve(Some(1)));
        // The stream is `Pcg64::seed_from_u64`'s: y first, then vy, from the top 53 bits.
        let mut rng = Pcg64::seed_from_u64(7);
        let unit = |rng: &mut Pcg64| (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let y = 30.0 * unit(&mut rng);
        let vy = -1.0 + 2.0 * unit(&mut rng);
        assert_eq!(serve(Some(7)), [y - 15.0, vy, 40.0, 0.0]);
    }

    #[test]
    fn env_pong_paddle_moves_by_its_speed_and_stays_in_the_field() {
        let paddle = |p: f64, a: f64| step(at(15.0, 0.0, 20.0, p), a).0[3] + MIDDLE;
        assert_eq!(paddle(15.0, 1.0), 16.5);
        assert_eq!(paddle(15.0, -0.5), 14.25);
        assert_eq!(paddle(15.0, 0.0), 15.0);
        assert_eq!(paddle(26.0, 1.0), 27.0);
        assert_eq!(paddle(3.5, -1.0), 3.0);
        // The height is relative to where the paddle ends up: 15 − 16.5.
        assert_eq!(step(at(15.0, 0.0, 20.0, 15.0), 1.0).0[0], -1.5);
    }

    #[test]
    fn env_pong_floor_and_ceiling_reflect_the_ball() {
        // 0.5 − 0.75 = −0.25 → 0.25, falling turns into rising.
        let (n, r) = step(at(0.5, -0.75, 20.0, 15.0), 0.0);
        assert_eq!([ball(n), n[1]], [0.25, 0.75]);
        assert!(!r.terminated);
        // 29.5 + 0.75 = 30.25 → 29.75.
        let (n, _) = step(at(29.5, 0.75, 20.0, 15.0), 0.0);
        assert_eq!([ball(n), n[1]], [29.75, -0.75]);
        // Touching a wall is no bounce yet.
        let (n, _) = step(at(1.0, -1.0, 20.0, 15.0), 0.0);
        assert_eq!([ball(n), n[1]], [0.0, -1.0]);
    }

    #[test]
    fn env_pong_distance_runs_down_through_the_back_wall() {
        let mut s = at(15.0, 0.0, 80.0, 15.0);
        for want in (1..80).rev() {
            let (n, r) = step(s, 0.0);
            assert_eq!(n[2], f64::from(want));
            assert_eq!(r.reward, 0.0);
            s = n;
        }
    }

    #[test]
    fn env_pong_the_hit_position_sets_the_return_angle() {
        // The ball at y = 15 reaches the paddle line; the paddle does not move.
        for (p, vy) in [
            (15.0, 0.0),
            (12.0, 1.0),
            (18.0, -1.0),
            (13.5, 0.5),
            (16.0, -1.0 / 3.0),
        ] {
            let (n, r) = step(at(15.0, 0.0, 1.0, p), 0.0);
            assert_eq!(n, [15.0 - p, vy, 80.0, p - MIDDLE], "paddle at {p}");
            assert_eq!(r.reward, RETURN_REWARD);
            assert!(!r.terminated);
        }
        // The offset is taken where the paddle stands after its move: 15 − (13.5 + 1.5) = 0.
        let (n, _) = step(at(15.0, 0.0, 1.0, 13.5), 1.0);
        assert_eq!(n[1], 0.0);
        // And where the ball is after its own move: 15 + 0.6 − 15 above the centre.
        let (n, _) = step(at(15.0, 0.6, 1.0, 15.0), 0.0);
        assert_eq!(n[1], (15.0 + 0.6 - 15.0) / 3.0);
    }

    #[test]
    fn env_pong_a_miss_ends_the_episode() {
        // 3.25 above the centre: past the edge.
        let (n, r) = step(at(18.25, 0.0, 1.0, 15.0), 0.0);
        assert!(r.terminated);
        assert_eq!(r.reward, MISS_REWARD);
        assert_eq!(n, [3.25, 0.0, 0.0, 0.0]);
        let (_, r) = step(at(11.75, 0.0, 1.0, 15.0), 0.0);
        assert!(r.terminated);
        // Exactly on the edge is still a return.
        let (_, r) = step(at(18.0, 0.0, 1.0, 15.0), 0.0);
        assert!(!r.terminated);
        assert_eq!(r.reward, RETURN_REWARD);
    }

    #[test]
    fn env_pong_tracking_rewards_what_the_paddle_gained() {
        // |15 − 10| = 5 before, |15 − 11.5| = 3.5 after: 10·1.5.
        assert_eq!(step(at(15.0, 0.0, 20.0, 10.0), 1.0).1.reward, 15.0);
        assert_eq!(step(at(15.0, 0.0, 20.0, 10.0), -1.0).1.reward, -15.0);
        // The ball's own move counts too: it rises 0.5 away from the still paddle.
        assert_eq!(step(at(20.0, 0.5, 20.0, 15.0), 0.0).1.reward, -5.0);
    }

    /// A paddle that follows the ball returns every serve: 10 returns in 760 steps, and the
    /// rewards sum to 10 returns plus the tracking terms' telescoped sum (docs/pong.md 4).
    #[test]
    fn env_pong_a_following_paddle_wins_every_rally() {
        for seed in 0..50 {
            let mut s = serve(Some(seed));
            let first_gap = s[0].abs();
            let (mut total, mut returns) = (0.0, 0);
            for _ in 0..RALLY_STEPS {
                let a = (s[0] / PADDLE_SPEED).clamp(-1.0, 1.0);
                let (n, r) = step(s, a);
                assert!(!r.terminated, "seed {seed}");
                returns += usize::from(n[2] == ROUND_TRIP);
                total += r.reward;
                s = n;
            }
            assert_eq!((returns, s[2]), (10, ROUND_TRIP), "seed {seed}");
            let telescoped = 10.0 * RETURN_REWARD + TRACKING_GAIN * (first_gap - s[0].abs());
            assert!(
                (total - telescoped).abs() < 1e-9,
                "seed {seed}: {total} vs {telescoped}"
            );
        }
    }

    #[test]
    fn env_pong_a_still_paddle_misses_the_default_serve() {
        // The default serve rises 0.5 per step, touches the ceiling after 30 steps and arrives
        // at y = 25, 10 above the still paddle; its last step brought it 0.5 closer.
        let mut s = START;
        for _ in 0..39 {
            let (n, r) = step(s, 0.0);
            assert!(!r.terminated);
            s = n;
        }
        let (n, r) = step(s, 0.0);
        assert_eq!(n, [10.0, -0.5, 0.0, 0.0]);
        assert!(r.terminated);
        assert_eq!(r.reward, MISS_REWARD + 5.0);
    }

    #[test]
    fn env_pong_quantises_onto_the_lattice_of_its_terms() {
        let mut out = [f64::NAN; STATE_DIMS];
        pong().quantise(&[2.9, 0.3, 37.0, 5.9], &mut out);
        assert_eq!(out, [2.0, 0.5, 40.0, 0.0]);
        pong().quantise(&[3.1, -0.3, 9.0, -6.1], &mut out);
        assert_eq!(out, [4.0, -0.5, 0.0, -12.0]);
        pong().quantise(&[-27.0, -1.0, 80.0, 12.0], &mut out);
        assert_eq!(out, [-16.0, -1.0, 80.0, 12.0]);
    }
}
