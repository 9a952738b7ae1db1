//! Benchmark environments (FRIQ-SPEC.md section 4).
pub const NAMES: &[&str] = &["cartpole", "mountaincar", "acrobot"];
