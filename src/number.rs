//! How numbers are read and written so that every f64 survives a round trip.

/// Shortest text that parses back to the same f64: whole numbers below 1e15 without a
/// fraction (`1`, `-200`), others in Rust's shortest round-trip form (`0.2094`, `1e-7`),
/// and `inf`, `-inf`, `nan`.
pub fn format(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf".into() } else { "-inf".into() }
    } else if v.fract() == 0.0 && v.abs() < 1e15 {
        if v == 0.0 && v.is_sign_negative() {
            "-0".into()
        } else {
            format!("{}", v as i64)
        }
    } else {
        format!("{v:?}")
    }
}

/// Read a number as the grammar writes it (decimal, `inf`, `infinity`, `nan`, any case).
pub fn parse(text: &str) -> Option<f64> {
    let lower = text.to_ascii_lowercase();
    let (negative, body) = match lower.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, lower.strip_prefix('+').unwrap_or(&lower)),
    };
    let v = match body {
        "inf" | "infinity" => f64::INFINITY,
        "nan" => f64::NAN,
        _ => body.parse::<f64>().ok()?,
    };
    Some(if negative { -v } else { v })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips() {
        for v in [
            0.0,
            -0.0,
            1.0,
            -200.0,
            0.2094,
            -0.3999999999999999,
            1e-7,
            1.5e300,
            21.485_917_317_405_87,
        ] {
            let back = parse(&format(v)).unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{v}");
        }
        assert_eq!(format(-200.0), "-200");
        assert_eq!(format(0.016), "0.016");
        assert!(parse("NaN").unwrap().is_nan());
        assert_eq!(parse("-inf"), Some(f64::NEG_INFINITY));
        assert_eq!(parse("abc"), None);
    }
}
