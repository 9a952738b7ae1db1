//! Benchmark environments (FRIQ-SPEC.md section 4).
