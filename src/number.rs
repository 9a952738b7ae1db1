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

/// The mean of `values` summed in order from 0.0 and divided by their count, as `friq
/// evaluate` and the reduction's accept test take it; where finite values sum beyond the
/// range of f64, the sum of each divided by the count instead, so finite values always have
/// a finite mean. NaN for no values.
pub fn mean<I: Iterator<Item = f64> + Clone>(values: I) -> f64 {
    let (sum, n) = values
        .clone()
        .fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    let m = sum / n as f64;
    if m.is_finite() || n == 0 || !values.clone().all(f64::is_finite) {
        return m;
    }
    values.fold(0.0, |s, v| s + v / n as f64)
}

/// A whole number with thousands separators (`9,990`, `200,000,001`); others as
/// [`display_number`] writes them.
pub fn thousands(v: f64) -> String {
    if !(v.fract() == 0.0 && v.abs() < 1e15) {
        return display_number(v);
    }
    let digits = format!("{}", v.abs() as u64);
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    if v < 0.0 { format!("-{out}") } else { out }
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

/// A number for reading: at most 6 significant digits, no trailing zeros (`1325.1`, `0.0524`,
/// `-0.4` for -0.3999999999999999, `5010.58`); very large or small magnitudes in `e` notation.
pub fn display_number(v: f64) -> String {
    const DIGITS: i32 = 6;
    if v == 0.0 {
        return "0".into();
    }
    if !v.is_finite() {
        return format(v);
    }
    let magnitude = v.abs().log10().floor() as i32;
    let text = if !(-4..15).contains(&magnitude) {
        format!("{:.*e}", (DIGITS - 1) as usize, v)
    } else {
        format!("{:.*}", (DIGITS - 1 - magnitude).max(0) as usize, v)
    };
    trim_zeros(&text)
}

/// A column of numbers for reading, all with one number of decimals: as many as let the
/// largest magnitude keep 6 significant digits (`-3100.50` next to `1325.14`). A column with a
/// non-finite value or a magnitude outside [1e-4, 1e15) falls back to [`display_number`] for
/// each value. O(n).
pub fn display_column(values: &[f64]) -> Vec<String> {
    const DIGITS: i32 = 6;
    let largest = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if values.iter().any(|v| !v.is_finite()) || largest == 0.0 {
        return values.iter().map(|&v| display_number(v)).collect();
    }
    let magnitude = largest.log10().floor() as i32;
    if !(-4..15).contains(&magnitude) {
        return values.iter().map(|&v| display_number(v)).collect();
    }
    let decimals = (DIGITS - 1 - magnitude).max(0) as usize;
    values
        .iter()
        .map(|&v| {
            let text = format!("{v:.decimals$}");
            // `-0.00` reads as a negative number; a rounded zero has no sign.
            match text.strip_prefix('-') {
                Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_string(),
                _ => text,
            }
        })
        .collect()
}

/// `1.500` → `1.5`, `2.000` → `2`, `1.500e3` → `1.5e3`, `-0.000` → `0`.
fn trim_zeros(text: &str) -> String {
    let (mantissa, exponent) = match text.split_once('e') {
        Some((m, e)) => (m, Some(e)),
        None => (text, None),
    };
    let mut m = mantissa.to_string();
    if m.contains('.') {
        m = m.trim_end_matches('0').trim_end_matches('.').to_string();
    }
    if m == "-0" {
        m = "0".into();
    }
    match exponent {
        Some(e) => format!("{m}e{e}"),
        None => m,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mean_of_finite_values_is_finite() {
        assert_eq!(mean([1.0, 2.0, 4.0].into_iter()), 7.0 / 3.0);
        let big = 1.5 * 2f64.powi(1023);
        assert_eq!(mean([big, big, big].into_iter()), big);
        assert_eq!(mean([f64::MAX, -f64::MAX, 1.0].into_iter()), 1.0 / 3.0);
        assert!(mean([f64::INFINITY, 1.0].into_iter()).is_infinite());
        assert!(mean(std::iter::empty()).is_nan());
    }

    #[test]
    fn thousands_are_separated() {
        assert_eq!(thousands(0.0), "0");
        assert_eq!(thousands(999.0), "999");
        assert_eq!(thousands(9990.0), "9,990");
        assert_eq!(thousands(-1234567.0), "-1,234,567");
        assert_eq!(thousands(200000001.0), "200,000,001");
        assert_eq!(thousands(0.5), "0.5");
    }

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

    #[test]
    fn numbers_read_short() {
        assert_eq!(display_number(1325.1), "1325.1");
        assert_eq!(display_number(1322.0), "1322");
        assert_eq!(display_number(-0.3999999999999999), "-0.4");
        assert_eq!(display_number(5010.575158), "5010.58");
        assert_eq!(display_number(0.0524), "0.0524");
        assert_eq!(display_number(-7.25e-3), "-0.00725");
        assert_eq!(display_number(1.5e-7), "1.5e-7");
        assert_eq!(display_number(-0.0), "0");
        assert_eq!(display_number(123456789.0), "123456789");
    }

    #[test]
    fn a_column_has_one_number_of_decimals() {
        let col = display_column(&[-3100.5, 1325.14, 7.0, -0.001]);
        assert_eq!(col, ["-3100.50", "1325.14", "7.00", "0.00"]);
        let decimals = |s: &String| s.split_once('.').map_or(0, |(_, d)| d.len());
        assert!(
            col.iter().all(|s| decimals(s) == decimals(&col[0])),
            "{col:?}"
        );
        assert_eq!(display_column(&[0.5, -0.25]), ["0.500000", "-0.250000"]);
        assert_eq!(display_column(&[1e20, 1.0]), ["1e20", "1"]);
        assert_eq!(display_column(&[f64::INFINITY, 1.5]), ["inf", "1.5"]);
        assert_eq!(display_column(&[]), Vec::<String>::new());
    }
}
