//! FIVE fuzzy rule interpolation (FRIQ-SPEC.md section 2).
