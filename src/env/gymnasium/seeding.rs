//! numpy's seeding and uniform draws, as Gymnasium uses them (docs/gymnasium.md 2).
//!
//! Gymnasium's `Env.reset(seed=S)` replaces the environment's generator by
//! `np.random.Generator(np.random.PCG64(np.random.SeedSequence(S)))` (its
//! `utils/seeding.np_random`) and draws the start state with `uniform(low, high, size)`.
//! This module gives the same numbers, bit for bit, so that friq's presets start where
//! Gymnasium's do:
//!
//! - [`SeedSequence`]: numpy's entropy mixer, after M. E. O'Neill's `seed_seq_fe` design
//!   ("Developing a seed_seq Alternative", pcg-random.org, 2015): a 128-bit pool (4 words)
//!   filled by a multiply-xorshift hash whose multiplier changes on every call, then
//!   read out by a second such hash.
//! - [`Pcg64`]: PCG XSL RR 128/64 (O'Neill, "PCG: A Family of Simple Fast Space-Efficient
//!   Statistically Good Algorithms for Random Number Generation", 2014): a 128-bit LCG
//!   whose 64-bit output xors the two halves of the state and rotates them by its top 6
//!   bits; seeded from 4 words of `SeedSequence.generate_state(4, uint64)`.
//! - [`Generator`]: `random()` (a 53-bit double, `next_u64 >> 11` times 2⁻⁵³) and
//!   `uniform(low, high)` (`low + (high - low) * random()`).
//!
//! Written from the documentation of numpy (`numpy.random.SeedSequence`, `PCG64`,
//! `Generator.random`, `Generator.uniform`) and Gymnasium (`utils.seeding.np_random`) and
//! from the two papers above, and checked against values recorded from numpy itself
//! (`tests/fixtures/gymnasium/numpy_rng.jsonl`, written by `dev/record_gymnasium.py`).
//! Only the integer-seed path is implemented: no spawn keys, no OS entropy.

/// Words in the entropy pool: numpy's default `pool_size` of 4 (128 bits).
pub const POOL_SIZE: usize = 4;

/// Multiply-xorshift hash constants of the pool-filling hash (seed_seq_fe's "A" hash).
const INIT_A: u32 = 0x43b0_d7e5;
const MULT_A: u32 = 0x931e_8875;
/// Constants of the read-out hash (seed_seq_fe's "B" hash).
const INIT_B: u32 = 0x8b51_f9dd;
const MULT_B: u32 = 0x58f3_8ded;
/// Multipliers of the two-word mix.
const MIX_MULT_L: u32 = 0xca01_f9dd;
const MIX_MULT_R: u32 = 0x4973_f715;
/// The xorshift of every hash and mix.
const XSHIFT: u32 = 16;

/// A multiply-xorshift hash whose multiplier advances on every call, as in seed_seq_fe.
#[derive(Debug, Clone, Copy)]
struct HashMix {
    constant: u32,
    multiplier: u32,
}

impl HashMix {
    fn hash(&mut self, value: u32) -> u32 {
        let mut v = value ^ self.constant;
        self.constant = self.constant.wrapping_mul(self.multiplier);
        v = v.wrapping_mul(self.constant);
        v ^ (v >> XSHIFT)
    }
}

/// seed_seq_fe's mix of a pool word `x` with a hashed word `y`.
fn mix(x: u32, y: u32) -> u32 {
    let r = MIX_MULT_L
        .wrapping_mul(x)
        .wrapping_sub(MIX_MULT_R.wrapping_mul(y));
    r ^ (r >> XSHIFT)
}

/// numpy's `SeedSequence(entropy)` for a non-negative integer entropy and no spawn key.
///
/// The integer is split into 32-bit words, least significant first (zero is one word,
/// `[0]`), and hashed into a pool of [`POOL_SIZE`] words; [`generate_state_u32`] and
/// [`generate_state_u64`] read seeds out of the pool.
///
/// [`generate_state_u32`]: SeedSequence::generate_state_u32
/// [`generate_state_u64`]: SeedSequence::generate_state_u64
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SeedSequence {
    pool: [u32; POOL_SIZE],
}

impl SeedSequence {
    /// `SeedSequence(seed)` for a seed that fits 64 bits.
    pub fn new(seed: u64) -> SeedSequence {
        SeedSequence::from_u128(u128::from(seed))
    }

    /// `SeedSequence(seed)` for a seed that fits 128 bits.
    pub fn from_u128(seed: u128) -> SeedSequence {
        let mut words = [0u32; 4];
        for (i, w) in words.iter_mut().enumerate() {
            // Truncation keeps word i of the little-endian split.
            *w = (seed >> (32 * i)) as u32;
        }
        // numpy keeps as many words as the integer needs, at least one.
        let len = words.iter().rposition(|&w| w != 0).map_or(1, |i| i + 1);
        SeedSequence::from_words(&words[..len])
    }

    /// `SeedSequence(entropy)` for an entropy already split into 32-bit words, least
    /// significant first, as numpy splits an integer of any size.
    ///
    /// O(len + [`POOL_SIZE`]²).
    pub fn from_words(entropy: &[u32]) -> SeedSequence {
        let mut hash = HashMix {
            constant: INIT_A,
            multiplier: MULT_A,
        };
        let mut pool = [0u32; POOL_SIZE];
        for (i, p) in pool.iter_mut().enumerate() {
            *p = hash.hash(entropy.get(i).copied().unwrap_or(0));
        }
        // Every pool word is mixed into every other one...
        for src in 0..POOL_SIZE {
            for dst in 0..POOL_SIZE {
                if src != dst {
                    let h = hash.hash(pool[src]);
                    pool[dst] = mix(pool[dst], h);
                }
            }
        }
        // ...and entropy beyond the pool into all of them.
        for &word in entropy.iter().skip(POOL_SIZE) {
            for p in pool.iter_mut() {
                *p = mix(*p, hash.hash(word));
            }
        }
        SeedSequence { pool }
    }

    /// The mixed entropy pool (numpy's `SeedSequence.pool`).
    pub fn pool(&self) -> [u32; POOL_SIZE] {
        self.pool
    }

    /// Fills `out` like `generate_state(out.len(), np.uint32)`. O(`out.len()`).
    pub fn generate_state_u32(&self, out: &mut [u32]) {
        let mut hash = HashMix {
            constant: INIT_B,
            multiplier: MULT_B,
        };
        for (i, o) in out.iter_mut().enumerate() {
            *o = hash.hash(self.pool[i % POOL_SIZE]);
        }
    }

    /// Fills `out` like `generate_state(out.len(), np.uint64)`: twice as many 32-bit words,
    /// paired low word first.
    pub fn generate_state_u64(&self, out: &mut [u64]) {
        let mut hash = HashMix {
            constant: INIT_B,
            multiplier: MULT_B,
        };
        for (i, o) in out.iter_mut().enumerate() {
            let lo = hash.hash(self.pool[(2 * i) % POOL_SIZE]);
            let hi = hash.hash(self.pool[(2 * i + 1) % POOL_SIZE]);
            *o = u64::from(lo) | (u64::from(hi) << 32);
        }
    }
}

/// The 128-bit LCG multiplier of PCG64 (the PCG paper's default 128-bit multiplier).
const PCG_MULTIPLIER: u128 = 0x2360_ed05_1fc6_5da4_4385_df64_9fcc_f645;

/// numpy's `PCG64` bit generator: PCG XSL RR 128/64 with a seeded stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Pcg64 {
    state: u128,
    increment: u128,
}

impl Pcg64 {
    /// `PCG64(seed_seq)`: 4 words of `generate_state(4, uint64)` give the initial state
    /// (words 0, 1 as high, low halves) and the stream (words 2, 3), set up as the PCG
    /// library's `srandom` does: zero state, odd increment `2·stream + 1`, one step,
    /// add the initial state, one more step.
    pub fn new(seed: &SeedSequence) -> Pcg64 {
        let mut w = [0u64; 4];
        seed.generate_state_u64(&mut w);
        let init_state = (u128::from(w[0]) << 64) | u128::from(w[1]);
        let stream = (u128::from(w[2]) << 64) | u128::from(w[3]);
        let mut pcg = Pcg64 {
            state: 0,
            increment: (stream << 1) | 1,
        };
        pcg.advance();
        pcg.state = pcg.state.wrapping_add(init_state);
        pcg.advance();
        pcg
    }

    /// The LCG state and increment (numpy's `bit_generator.state["state"]`).
    pub fn state(&self) -> (u128, u128) {
        (self.state, self.increment)
    }

    /// The bit generator at a [`state`](Pcg64::state) read earlier; `None` for an even
    /// increment, which no seeded PCG64 has.
    pub fn from_state(state: u128, increment: u128) -> Option<Pcg64> {
        (increment & 1 == 1).then_some(Pcg64 { state, increment })
    }

    fn advance(&mut self) {
        self.state = self
            .state
            .wrapping_mul(PCG_MULTIPLIER)
            .wrapping_add(self.increment);
    }

    /// The next 64-bit output (numpy's `random_raw()`): advance, then XSL RR of the new
    /// state. O(1).
    pub fn next_u64(&mut self) -> u64 {
        self.advance();
        // The casts take the high and low halves of the state; the rotation is its top 6 bits.
        let xored = ((self.state >> 64) as u64) ^ (self.state as u64);
        xored.rotate_right((self.state >> 122) as u32)
    }
}

/// 2⁻⁵³: the spacing of the doubles `random()` returns.
const TWO_POW_MINUS_53: f64 = 1.0 / 9_007_199_254_740_992.0;

/// The part of `numpy.random.Generator` that Gymnasium's classic-control resets use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Generator {
    bits: Pcg64,
}

impl Generator {
    /// `np.random.Generator(bits)`.
    pub fn new(bits: Pcg64) -> Generator {
        Generator { bits }
    }

    /// The bit generator.
    pub fn bit_generator(&self) -> &Pcg64 {
        &self.bits
    }

    /// `random()`: a double in [0, 1) on the 2⁻⁵³ lattice, from the top 53 bits of one
    /// 64-bit output.
    pub fn random(&mut self) -> f64 {
        // A 53-bit integer converts to f64 exactly; the scaling by a power of two is exact.
        (self.bits.next_u64() >> 11) as f64 * TWO_POW_MINUS_53
    }

    /// `uniform(low, high)`: `low + (high - low) * random()`, one draw.
    pub fn uniform(&mut self, low: f64, high: f64) -> f64 {
        low + (high - low) * self.random()
    }

    /// `uniform(low, high, size=N)`: N draws in order.
    pub fn uniform_array<const N: usize>(&mut self, low: f64, high: f64) -> [f64; N] {
        std::array::from_fn(|_| self.uniform(low, high))
    }
}

/// Gymnasium's `utils.seeding.np_random(seed)` for an integer seed:
/// `Generator(PCG64(SeedSequence(seed)))`.
pub fn np_random(seed: u64) -> Generator {
    Generator::new(Pcg64::new(&SeedSequence::new(seed)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeding_integer_split_keeps_needed_words() {
        // 2^32 is two words [0, 1], which differs from the one-word seed 0 and from 1.
        assert_eq!(
            SeedSequence::new(1 << 32),
            SeedSequence::from_words(&[0, 1])
        );
        assert_ne!(SeedSequence::new(1 << 32), SeedSequence::new(1));
        // Entropy shorter than the pool is padded with zero words, as numpy pads it.
        assert_eq!(SeedSequence::new(0), SeedSequence::from_words(&[0, 0]));
        assert_ne!(SeedSequence::new(0), SeedSequence::from_words(&[0; 5]));
        assert_eq!(
            SeedSequence::from_u128(1 << 100),
            SeedSequence::from_words(&[0, 0, 0, 16])
        );
    }

    #[test]
    fn seeding_random_is_on_the_53_bit_lattice_in_unit_interval() {
        let mut g = np_random(7);
        for _ in 0..1000 {
            let x = g.random();
            assert!((0.0..1.0).contains(&x));
            assert_eq!((x * 9_007_199_254_740_992.0).fract(), 0.0);
        }
    }
}
