//! Pong: one paddle against a wall (docs/pong.md).
//!
//! friq's own design (the paper's Pong clone was never published): a 40 × 30 field, the paddle
//! on the left edge, walls on the other three sides. The ball moves one unit to the left or
//! right per step, so its horizontal position stays an exact integer; where it hits the paddle
//! sets its return angle. A miss ends the episode; so does the `RETURNS`-th return (the rally
//! is won). The rules see three numbers: the ball's height relative to the paddle, its vertical
//! velocity, and the steps until it reaches the paddle line.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// Registry name (docs/pong.md).
pub const NAME: &str = "pong";

/// Number of state values: ball x, ball y, ball vx, ball vy, paddle centre, returns so far
/// (docs/pong.md 1).
pub const STATE_DIMS: usize = 6;

/// Number of observation values, the rule-base's state dimensions: height, climb, distance
/// (docs/pong.md 3).
pub const OBSERVATION_DIMS: usize = 3;

/// The field's width: the paddle line is x = 0, the back wall x = 40 (docs/pong.md 1).
pub const WIDTH: f64 = 40.0;

/// The field's height: the floor is y = 0, the ceiling y = 30 (docs/pong.md 1).
pub const HEIGHT: f64 = 30.0;

/// Half the paddle's length: the paddle covers centre ± 3 (docs/pong.md 1).
pub const PADDLE_HALF: f64 = 3.0;

/// The paddle's speed per step at action ±1: it moves by 1.5·a (docs/pong.md 2).
pub const PADDLE_SPEED: f64 = 1.5;

/// The ball's horizontal speed per step (docs/pong.md 2).
pub const BALL_SPEED: f64 = 1.0;

/// The vertical speed of a return off the paddle's very edge: vy = 1·(y − p)/3 (docs/pong.md 2).
pub const RETURN_SPEED: f64 = 1.0;

/// The returns that win the rally and end the episode (docs/pong.md 4).
pub const RETURNS: f64 = 10.0;

/// The reward of a return, on top of the step's tracking term (docs/pong.md 4).
pub const RETURN_REWARD: f64 = 100.0;

/// The reward of a miss, which ends the episode (docs/pong.md 4).
pub const MISS_REWARD: f64 = -2000.0;

/// The tracking term's gain: every step earns 10·(|y − p| − |y' − p'|), what it brought the
/// paddle closer to the ball's height (docs/pong.md 4).
pub const TRACKING_GAIN: f64 = 10.0;

/// The default serve (`reset(None)`): from the middle of the back wall, slightly rising, the
/// paddle centred (docs/pong.md 5).
pub const START: [f64; STATE_DIMS] = [WIDTH, 15.0, -BALL_SPEED, 0.5, 15.0, 0.0];

/// The Pong environment (docs/pong.md). Immutable: the whole game is in the state.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Pong;

/// A uniform number in [low, high) from the top 53 bits of one draw, so it does not depend on
/// `rand`'s float code (docs/pong.md 5).
fn uniform(rng: &mut Pcg64, low: f64, high: f64) -> f64 {
    let unit = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    low + (high - low) * unit
}

/// Reflects `v` at the walls 0 and `limit` (one reflection: a step is shorter than the field),
/// and says whether it bounced.
fn reflect(v: f64, limit: f64) -> (f64, bool) {
    if v < 0.0 {
        (-v, true)
    } else if v > limit {
        (2.0 * limit - v, true)
    } else {
        (v, false)
    }
}

/// The outcome of one [`Pong::advance`]: reward and whether the episode ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PongStep {
    /// The reward of the step (docs/pong.md 4).
    pub reward: f64,
    /// A miss or the winning return ended the episode.
    pub terminated: bool,
}

impl Pong {
    /// Writes a serve into `state` (docs/pong.md 5): `None` the default [`START`]; a seed draws
    /// the ball's height uniformly in [0, 30) and its vertical velocity in [-1, 1) from
    /// `rand_pcg::Pcg64::seed_from_u64(seed)`, in that order, from the back wall towards the
    /// centred paddle.
    ///
    /// # Panics
    /// If `state` does not have [`STATE_DIMS`] entries.
    pub fn reset(&self, seed: Option<u64>, state: &mut [f64]) {
        let state = <&mut [f64; STATE_DIMS]>::try_from(state).expect("pong state");
        *state = START;
        if let Some(seed) = seed {
            let mut rng = Pcg64::seed_from_u64(seed);
            state[1] = uniform(&mut rng, 0.0, HEIGHT);
            state[3] = uniform(&mut rng, -RETURN_SPEED, RETURN_SPEED);
        }
    }

    /// The observation of a state (docs/pong.md 3): the ball's height relative to the paddle
    /// centre y − p, its vertical velocity vy, and its distance to the paddle line along its
    /// path, x when it comes closer, 2·40 − x when it moves away (0 after a miss).
    ///
    /// # Panics
    /// If `state` or `obs` has the wrong length.
    pub fn observe(&self, state: &[f64], obs: &mut [f64]) {
        let &[x, y, vx, vy, p, _] = <&[f64; STATE_DIMS]>::try_from(state).expect("pong state");
        let obs = <&mut [f64; OBSERVATION_DIMS]>::try_from(obs).expect("pong observation");
        let distance = if vx < 0.0 { x } else { 2.0 * WIDTH - x };
        *obs = [y - p, vy, distance.max(0.0)];
    }

    /// One step from `state` under the action value `action` in [-1, 1] (docs/pong.md 2, 4):
    /// the paddle moves, then the ball; walls reflect it, the paddle line returns or loses it.
    /// O(1), no allocation.
    ///
    /// # Panics
    /// If `state` or `next` does not have [`STATE_DIMS`] entries.
    pub fn advance(&self, state: &[f64], action: f64, next: &mut [f64]) -> PongStep {
        let &[x, y, vx, vy, p, returns] =
            <&[f64; STATE_DIMS]>::try_from(state).expect("pong state");
        let next = <&mut [f64; STATE_DIMS]>::try_from(next).expect("pong next state");

        // docs/pong.md 2: the paddle first, kept inside the field.
        let p2 = (p + PADDLE_SPEED * action).clamp(PADDLE_HALF, HEIGHT - PADDLE_HALF);
        // Then the ball, reflected by the floor and the ceiling...
        let (y2, bounced) = reflect(y + vy, HEIGHT);
        let vy2 = if bounced { -vy } else { vy };
        // docs/pong.md 4: a potential-based term, so an episode's terms sum to
        // 10·(|y0 − p0| − |yT − pT|), at most 270 either way.
        let tracking = TRACKING_GAIN * ((y - p).abs() - (y2 - p2).abs());
        // ... and by the back wall, which it touches (x = 40) and leaves at once.
        let x2 = x + vx;
        if x2 >= WIDTH {
            *next = [2.0 * WIDTH - x2, y2, -BALL_SPEED, vy2, p2, returns];
            return PongStep {
                reward: tracking,
                terminated: false,
            };
        }
        if x2 > 0.0 {
            *next = [x2, y2, vx, vy2, p2, returns];
            return PongStep {
                reward: tracking,
                terminated: false,
            };
        }
        // The ball reached the paddle line x = 0 (exactly: x moves by whole units).
        let offset = y2 - p2;
        if offset.abs() <= PADDLE_HALF {
            // docs/pong.md 2: the hit position sets the return angle, up to 45° at the edges.
            let returns2 = returns + 1.0;
            let vy_return = RETURN_SPEED * offset / PADDLE_HALF;
            *next = [0.0 - x2, y2, BALL_SPEED, vy_return, p2, returns2];
            PongStep {
                reward: tracking + RETURN_REWARD,
                terminated: returns2 >= RETURNS,
            }
        } else {
            *next = [x2, y2, vx, vy2, p2, returns];
            PongStep {
                reward: tracking + MISS_REWARD,
                terminated: true,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The state from its parts, for readable tests.
    fn state(x: f64, y: f64, vx: f64, vy: f64, p: f64, returns: f64) -> [f64; STATE_DIMS] {
        [x, y, vx, vy, p, returns]
    }

    fn step(s: [f64; STATE_DIMS], a: f64) -> ([f64; STATE_DIMS], PongStep) {
        let mut next = [f64::NAN; STATE_DIMS];
        let r = Pong.advance(&s, a, &mut next);
        (next, r)
    }

    fn serve(seed: Option<u64>) -> [f64; STATE_DIMS] {
        let mut s = [f64::NAN; STATE_DIMS];
        Pong.reset(seed, &mut s);
        s
    }

    #[test]
    fn env_pong_default_serve_is_the_fixed_start() {
        assert_eq!(serve(None), START);
        assert_eq!(START, [40.0, 15.0, -1.0, 0.5, 15.0, 0.0]);
    }

    #[test]
    fn env_pong_seeded_serves_are_deterministic_and_in_range() {
        for seed in [0, 1, 2, 41, 1 << 40, u64::MAX] {
            let s = serve(Some(seed));
            assert_eq!(s.map(f64::to_bits), serve(Some(seed)).map(f64::to_bits));
            assert_eq!([s[0], s[2], s[4], s[5]], [40.0, -1.0, 15.0, 0.0], "{s:?}");
            assert!((0.0..30.0).contains(&s[1]), "{s:?}");
            assert!((-1.0..1.0).contains(&s[3]), "{s:?}");
        }
        // Different seeds, different serves; the stream is `Pcg64::seed_from_u64`'s.
        assert_ne!(serve(Some(0)), serve(Some(1)));
        let mut rng = Pcg64::seed_from_u64(7);
        let y = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 30.0;
        let vy = -1.0 + 2.0 * ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64);
        assert_eq!([serve(Some(7))[1], serve(Some(7))[3]], [y, vy]);
    }

    #[test]
    fn env_pong_paddle_moves_by_its_speed_and_stays_in_the_field() {
        let s = state(20.0, 15.0, -1.0, 0.0, 15.0, 0.0);
        assert_eq!(step(s, 1.0).0[4], 16.5);
        assert_eq!(step(s, -0.5).0[4], 14.25);
        assert_eq!(step(s, 0.0).0[4], 15.0);
        let top = state(20.0, 15.0, -1.0, 0.0, 26.0, 0.0);
        assert_eq!(step(top, 1.0).0[4], 27.0);
        let bottom = state(20.0, 15.0, -1.0, 0.0, 3.5, 0.0);
        assert_eq!(step(bottom, -1.0).0[4], 3.0);
    }

    #[test]
    fn env_pong_floor_and_ceiling_reflect_the_ball() {
        // 0.5 − 0.75 = −0.25 → 0.25, falling turns into rising.
        let (n, r) = step(state(20.0, 0.5, -1.0, -0.75, 15.0, 0.0), 0.0);
        assert_eq!([n[1], n[3]], [0.25, 0.75]);
        assert!(!r.terminated);
        // 29.5 + 0.75 = 30.25 → 29.75.
        let (n, _) = step(state(20.0, 29.5, 1.0, 0.75, 15.0, 0.0), 0.0);
        assert_eq!([n[1], n[3]], [29.75, -0.75]);
        // Touching a wall is no bounce yet.
        let (n, _) = step(state(20.0, 1.0, 1.0, -1.0, 15.0, 0.0), 0.0);
        assert_eq!([n[1], n[3]], [0.0, -1.0]);
    }

    #[test]
    fn env_pong_back_wall_turns_the_ball_on_touch() {
        let (n, r) = step(state(39.0, 15.0, 1.0, 0.0, 15.0, 0.0), 0.0);
        assert_eq!([n[0], n[2]], [40.0, -1.0]);
        assert_eq!(r.reward, 0.0);
        let (n, _) = step(n, 0.0);
        assert_eq!([n[0], n[2]], [39.0, -1.0]);
    }

    #[test]
    fn env_pong_the_hit_position_sets_the_return_angle() {
        // Ball at y = 15 arriving at x = 0; the paddle ends the step at p2 (it does not move).
        for (p, vy) in [
            (15.0, 0.0),
            (12.0, 1.0),
            (18.0, -1.0),
            (13.5, 0.5),
            (16.0, -1.0 / 3.0),
        ] {
            let (n, r) = step(state(1.0, 15.0, -1.0, 0.0, p, 2.0), 0.0);
            assert_eq!(n, [0.0, 15.0, 1.0, vy, p, 3.0], "paddle at {p}");
            assert_eq!(r.reward, RETURN_REWARD);
            assert!(!r.terminated);
        }
        // The return is off the paddle where it stands after its move: 15 − (13.5 + 1.5) = 0.
        let (n, _) = step(state(1.0, 15.0, -1.0, 0.0, 13.5, 0.0), 1.0);
        assert_eq!(n[3], 0.0);
        // The ball's own vertical motion counts: 15 + 0.6 − 15 = 0.6 above the centre.
        let (n, _) = step(state(1.0, 15.0, -1.0, 0.6, 15.0, 0.0), 0.0);
        assert_eq!(n[3], (15.0 + 0.6 - 15.0) / 3.0);
        assert!(n[0].is_sign_positive());
    }

    #[test]
    fn env_pong_a_miss_ends_the_episode() {
        // 3.01 above the centre: past the edge.
        let (n, r) = step(state(1.0, 18.01, -1.0, 0.0, 15.0, 4.0), 0.0);
        assert!(r.terminated);
        assert_eq!(r.reward, MISS_REWARD);
        assert_eq!(n[5], 4.0);
        // Exactly on the edge is still a return.
        let (_, r) = step(state(1.0, 18.0, -1.0, 0.0, 15.0, 4.0), 0.0);
        assert!(!r.terminated);
        assert_eq!(r.reward, RETURN_REWARD);
        let (_, r) = step(state(1.0, 11.99, -1.0, 0.0, 15.0, 0.0), 0.0);
        assert!(r.terminated);
    }

    #[test]
    fn env_pong_the_tenth_return_wins_the_rally() {
        let (n, r) = step(state(1.0, 15.0, -1.0, 0.0, 15.0, 9.0), 0.0);
        assert_eq!(n[5], 10.0);
        assert!(r.terminated);
        assert_eq!(r.reward, RETURN_REWARD);
    }

    #[test]
    fn env_pong_tracking_rewards_what_the_paddle_gained() {
        // |15 − 10| = 5 before, |15 − 11.5| = 3.5 after: 10·1.5.
        let (_, r) = step(state(20.0, 15.0, -1.0, 0.0, 10.0, 0.0), 1.0);
        assert_eq!(r.reward, 15.0);
        let (_, r) = step(state(20.0, 15.0, -1.0, 0.0, 10.0, 0.0), -1.0);
        assert_eq!(r.reward, -15.0);
    }

    #[test]
    fn env_pong_observes_height_climb_and_distance() {
        let mut obs = [f64::NAN; OBSERVATION_DIMS];
        Pong.observe(&state(12.0, 20.0, -1.0, 0.25, 15.0, 0.0), &mut obs);
        assert_eq!(obs, [5.0, 0.25, 12.0]);
        Pong.observe(&state(12.0, 10.0, 1.0, -0.5, 15.0, 0.0), &mut obs);
        assert_eq!(obs, [-5.0, -0.5, 68.0]);
        Pong.observe(&START, &mut obs);
        assert_eq!(obs, [0.0, 0.5, 40.0]);
    }

    /// A paddle that follows the ball wins every rally: 10 returns in 40 + 9·80 steps, and the
    /// rewards sum to 10 returns plus the tracking terms' telescoped sum.
    #[test]
    fn env_pong_a_tracking_paddle_wins_every_serve() {
        for seed in 0..50 {
            let mut s = serve(Some(seed));
            let first_gap = (s[1] - s[4]).abs();
            let (mut total, mut steps) = (0.0, 0);
            loop {
                let a = ((s[1] - s[4]) / PADDLE_SPEED).clamp(-1.0, 1.0);
                let (n, r) = step(s, a);
                s = n;
                total += r.reward;
                steps += 1;
                if r.terminated {
                    break;
                }
            }
            assert_eq!((steps, s[5]), (760, 10.0), "seed {seed}");
            let telescoped = 10.0 * RETURN_REWARD + TRACKING_GAIN * (first_gap - (s[1] - s[4]).abs());
            assert!((total - telescoped).abs() < 1e-9, "seed {seed}: {total} vs {telescoped}");
        }
    }

    #[test]
    fn env_pong_a_still_paddle_misses() {
        // The default serve rises 0.5 per step, touches the ceiling after 30 steps and arrives
        // at y = 25, 10 above the still paddle; its last step brought it 0.5 closer.
        let mut s = START;
        for _ in 0..39 {
            let (n, r) = step(s, 0.0);
            assert!(!r.terminated);
            s = n;
        }
        let (n, r) = step(s, 0.0);
        assert_eq!([n[0], n[1], n[3]], [0.0, 25.0, -0.5]);
        assert!(r.terminated);
        assert_eq!(r.reward, MISS_REWARD + 5.0);
    }
}
