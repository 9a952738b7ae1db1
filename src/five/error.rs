//! Errors of the FIVE engine: every fallible constructor and every public entry point that
//! takes caller-sized slices returns [`FiveError`].

use crate::error::{Error, ErrorKind};

/// Largest universe [`crate::five::Universe::fixed_step`] and
/// [`crate::five::Universe::from_points`] will build (number of points): a million cells.
/// Every point costs memory and time in every query (about 0.15 s to set up a million-point
/// universe) and about 45 bytes in a generated C controller (README "Limits").
pub const MAX_UNIVERSE_LEN: usize = 1_000_001;

/// What went wrong when building or querying a FIVE engine.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FiveError {
    /// A fixed-step universe needs a positive, finite step.
    #[error("universe step must be positive and finite, got {0}")]
    InvalidStep(f64),
    /// A fixed-step universe needs finite bounds with `min <= max`.
    #[error("universe bounds must be finite with min <= max, got [{min}, {max}]")]
    InvalidBounds {
        /// Lower bound given.
        min: f64,
        /// Upper bound given.
        max: f64,
    },
    /// `(max - min) / step` is too large (or not a number).
    #[error("universe would have {0} points, more than the limit of {MAX_UNIVERSE_LEN}")]
    UniverseTooLarge(f64),
    /// A universe needs at least one point.
    #[error("universe must have at least one point")]
    EmptyUniverse,
    /// Universe points must be finite.
    #[error("universe point {index} must be finite, got {value}")]
    NonFinitePoint {
        /// Position in the point list.
        index: usize,
        /// Offending value.
        value: f64,
    },
    /// Universe points must be strictly increasing.
    #[error("universe points must be strictly increasing, got {prev} then {next} at index {index}")]
    UnsortedPoints {
        /// Index of the second point of the offending pair.
        index: usize,
        /// Point before it.
        prev: f64,
        /// The offending point.
        next: f64,
    },
    /// A scaling function needs at least one scaling point.
    #[error("scaling function needs at least one point")]
    EmptyScaling,
    /// A scaling point's position must be finite.
    #[error("scaling point position must be finite, got {0}")]
    NonFinitePosition(f64),
    /// A steepness (scaling value) must be non-negative and not NaN (`+inf` is allowed).
    #[error("steepness must be non-negative and not nan, got {0}")]
    InvalidSteepness(f64),
    /// A constant steepness must be finite and non-negative.
    #[error("constant steepness must be finite and non-negative, got {0}")]
    InvalidConstantSteepness(f64),
    /// Triangle vertices must be finite and ordered.
    #[error("triangle vertices must be finite and ordered a <= b <= c, got ({a}, {b}, {c})")]
    InvalidTriangle {
        /// Left foot.
        a: f64,
        /// Core.
        b: f64,
        /// Right foot.
        c: f64,
    },
    /// Trapezoid vertices must be finite and ordered.
    #[error(
        "trapezoid vertices must be finite and ordered a <= b <= c <= d, got ({a}, {b}, {c}, {d})"
    )]
    InvalidTrapezoid {
        /// Left foot.
        a: f64,
        /// Left shoulder.
        b: f64,
        /// Right shoulder.
        c: f64,
        /// Right foot.
        d: f64,
    },
    /// The nonlinear sampling coefficient must be positive and finite.
    #[error("nonlinear scaling coefficient must be positive and finite, got {0}")]
    InvalidNonlinearCoefficient(f64),
    /// A sample vector must have one value per universe point.
    #[error("expected {expected} scaling samples, one per universe point, got {got}")]
    SampleCountMismatch {
        /// Universe length.
        expected: usize,
        /// Samples given.
        got: usize,
    },
    /// A scaling sample is negative or NaN.
    #[error("scaling sample {index} must be non-negative and not nan, got {value}")]
    InvalidSample {
        /// Universe index of the sample.
        index: usize,
        /// Offending value.
        value: f64,
    },
    /// Two sample vectors to merge differ in length.
    #[error("sample vectors to merge differ in length: {left} and {right}")]
    MergeLengthMismatch {
        /// Length of the first vector.
        left: usize,
        /// Length of the second vector.
        right: usize,
    },
    /// The Shepard power must be positive and finite.
    #[error("shepard power must be positive and finite, got {0}")]
    InvalidPower(f64),
    /// The Shepard power is so large that some weight `1/d^P` would leave the f64 range.
    #[error(
        "shepard power {power} is too large for these universes: the weights 1/d^P would overflow; at most {limit:.3}"
    )]
    PowerTooLarge {
        /// The power asked for.
        power: f64,
        /// The largest power these vague environments allow ([`crate::five::power_limit`]).
        limit: f64,
    },
    /// An engine needs at least one antecedent dimension.
    #[error("an engine needs at least one dimension")]
    NoDimensions,
    /// The fast snapping path was requested for a dimension that does not allow it.
    #[error(
        "fast snapping needs fixed-step universes with constant finite steepness, dimension {0} has not"
    )]
    FastPathUnavailable(usize),
    /// A point or rule has the wrong number of coordinates.
    #[error("expected {expected} coordinates, got {got}")]
    DimensionMismatch {
        /// Coordinates the engine expects.
        expected: usize,
        /// Coordinates given.
        got: usize,
    },
    /// A rule index is out of range.
    #[error("rule index {index} is out of range for {len} rules")]
    RuleOutOfRange {
        /// Index given.
        index: usize,
        /// Number of rules.
        len: usize,
    },
    /// A dimension index is out of range.
    #[error("dimension index {index} is out of range for {dims} dimensions")]
    DimensionOutOfRange {
        /// Index given.
        index: usize,
        /// Number of dimensions.
        dims: usize,
    },
    /// Rule antecedents must be finite, or NaN for "don't care".
    #[error("rule antecedent in dimension {dim} must be finite or nan (don't care), got {value}")]
    InfiniteAntecedent {
        /// Dimension of the antecedent.
        dim: usize,
        /// Offending value.
        value: f64,
    },
    /// An action set needs at least one action.
    #[error("action set must not be empty")]
    EmptyActionSet,
    /// A snapped point or action set does not fit this engine (built by an engine with other
    /// universes or another snapping path).
    #[error("{0} was built for a different engine")]
    ForeignInput(&'static str),
    /// A weight vector does not have one entry per rule.
    #[error("expected {expected} rule weights, one per rule, got {got}")]
    WeightCountMismatch {
        /// Number of rules.
        expected: usize,
        /// Weights given.
        got: usize,
    },
}

impl FiveError {
    /// The kind of friq error this is: the one table from FIVE's errors to [`ErrorKind`]s.
    pub fn kind(&self) -> ErrorKind {
        use FiveError::*;
        match self {
            NonFinitePoint { .. } | NonFinitePosition(_) | InfiniteAntecedent { .. } => {
                ErrorKind::NonFinite
            }
            UnsortedPoints { .. } => ErrorKind::OutOfOrder,
            EmptyUniverse | EmptyScaling | NoDimensions | EmptyActionSet => ErrorKind::Missing,
            InvalidStep(_)
            | InvalidBounds { .. }
            | UniverseTooLarge(_)
            | InvalidSteepness(_)
            | InvalidConstantSteepness(_)
            | InvalidTriangle { .. }
            | InvalidTrapezoid { .. }
            | InvalidNonlinearCoefficient(_)
            | SampleCountMismatch { .. }
            | InvalidSample { .. }
            | MergeLengthMismatch { .. }
            | InvalidPower(_)
            | PowerTooLarge { .. }
            | FastPathUnavailable(_)
            | DimensionMismatch { .. }
            | RuleOutOfRange { .. }
            | DimensionOutOfRange { .. }
            | ForeignInput(_)
            | WeightCountMismatch { .. } => ErrorKind::InvalidValue,
        }
    }
}

/// A FIVE error as a friq error of its [kind](FiveError::kind); the caller adds what it was
/// doing with [`Error::within`].
impl From<FiveError> for Error {
    fn from(e: FiveError) -> Error {
        Error::new(e.kind(), e.to_string())
    }
}
