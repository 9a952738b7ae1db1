//! Rule positions as a rule file writes and reads them (docs/friq-spec.md 3.7, Q14).
//!
//! Learning puts a rule on a term or on a midpoint it inserts between two grid values,
//! `lo + |hi − lo|/2` in f64 (3.7), so between the tank's terms -0.6 and -0.2 it makes -0.4 and
//! then -0.30000000000000004. Those midpoints form a fixed tree per gap between two terms
//! (each interval splits only at its own midpoint, while it is at least two `resolution` steps
//! wide), so a written number can name one: a rule file writes a midpoint as the shortest
//! decimal that lies within `ε·1e-9` of it (`-0.3`), and reads a number written with at most
//! 15 significant digits that lies that close to a midpoint as that midpoint's double. The
//! file reads as the grid and is read back as the same controller bit for bit. Any other
//! number near a midpoint is written with 17 significant digits, which read as written.

use super::Dimension;
use crate::number;

/// How close (relative to ε) a written number must be to a midpoint to name it: far below any
/// step a user writes, far above the rounding of a midpoint's f64 sums.
const NAMES_MIDPOINT: f64 = 1e-9;

/// The most significant digits of a number that may name a midpoint; friq writes other
/// doubles near one with 17.
const SHORT: usize = 15;

impl Dimension {
    /// How a rule file writes the position `v` of this dimension: the shortest decimal that
    /// [`read_position`](Self::read_position) takes back to exactly `v` (`-0.3` for the
    /// midpoint -0.30000000000000004); a term is written by its name elsewhere.
    ///
    /// ```
    /// let rb = friq::load("examples/tank/tank.frb".as_ref())?;
    /// let error = &rb.states[0]; // terms -0.6, -0.2, ...; `resolution` 0.05
    /// let midpoint = -0.4 + (-0.2f64 - -0.4) / 2.0; // inserted between -0.4 and -0.2
    /// assert_eq!(midpoint, -0.30000000000000004);
    /// assert_eq!(error.position_text(midpoint), "-0.3");
    /// assert_eq!(error.position_text(-0.31), "-0.31");
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn position_text(&self, v: f64) -> String {
        let exact = number::format(v);
        match self.midpoint_near(v) {
            Some(m) if m.to_bits() == v.to_bits() => (1..=SHORT)
                .filter_map(|digits| format!("{v:.*e}", digits - 1).parse::<f64>().ok())
                .map(number::format)
                .find(|text| self.read_position(text) == Some(v))
                .unwrap_or(exact),
            Some(_) if significant_digits(&exact) <= SHORT => format!("{v:.16e}"),
            _ => exact,
        }
    }

    /// The position a rule's written number stands for: the midpoint (3.7) within `ε·1e-9` of
    /// it when it has at most 15 significant digits, else the number as written; `None` when
    /// it is no number.
    ///
    /// ```
    /// let rb = friq::load("examples/tank/tank.frb".as_ref())?;
    /// let error = &rb.states[0];
    /// assert_eq!(error.read_position("-0.3"), Some(-0.30000000000000004));
    /// assert_eq!(error.read_position("-0.31"), Some(-0.31));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn read_position(&self, written: &str) -> Option<f64> {
        let v = number::parse(written)?;
        if significant_digits(written) > SHORT {
            return Some(v);
        }
        Some(self.midpoint_near(v).unwrap_or(v))
    }

    /// The midpoint learning can insert (3.7) within `ε·1e-9` of `v`, if any: down the tree of
    /// the gap between the terms around `v`. O(log terms + log(gap/ε)).
    fn midpoint_near(&self, v: f64) -> Option<f64> {
        let step = self.grid_step().filter(|s| *s > 0.0 && s.is_finite())?;
        let i = self.terms.partition_point(|t| t.value <= v);
        let (mut lo, mut hi) = (
            self.terms.get(i.checked_sub(1)?)?.value,
            self.terms.get(i)?.value,
        );
        // Each level halves the gap; 2100 levels span every f64 gap.
        for _ in 0..2100 {
            let gap = (hi - lo).abs();
            // Learning splits a gap only while ε fits in its half (NaN gaps never).
            if step > gap / 2.0 || gap.is_nan() {
                return None;
            }
            let mid = lo + gap / 2.0;
            if (v - mid).abs() <= step * NAMES_MIDPOINT {
                return Some(mid);
            }
            if v < mid { hi = mid } else { lo = mid }
        }
        None
    }
}

/// The significant digits of a written number (its mantissa's digits without leading zeros).
fn significant_digits(written: &str) -> usize {
    let mantissa = written.split(['e', 'E']).next().unwrap_or_default();
    let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
    digits.trim_start_matches('0').len()
}
