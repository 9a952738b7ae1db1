//! Number literals that read back to the same f64 in the generated languages.

/// A C99 literal: a hexadecimal floating constant (exact by construction), or the
/// `<math.h>` macros for the non-finite values.
pub fn c(x: f64) -> String {
    if x.is_nan() {
        return "NAN".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "INFINITY" } else { "-INFINITY" }.into();
    }
    let bits = x.to_bits();
    let sign = if bits >> 63 == 1 { "-" } else { "" };
    let exp = ((bits >> 52) & 0x7ff) as i64;
    let frac = bits & ((1u64 << 52) - 1);
    match (exp, frac) {
        (0, 0) => format!("{sign}0.0"),
        (0, f) => format!("{sign}0x0.{f:013x}p-1022"),
        (e, f) => format!("{sign}0x1.{f:013x}p{:+}", e - 1023),
    }
}

/// A Rust literal: the shortest decimal that reads back to `x` (`{:?}`), or the `f64`
/// constants for the non-finite values.
pub fn rust(x: f64) -> String {
    if x.is_nan() {
        "f64::NAN".into()
    } else if x.is_infinite() {
        if x > 0.0 {
            "f64::INFINITY"
        } else {
            "f64::NEG_INFINITY"
        }
        .into()
    } else {
        format!("{x:?}")
    }
}

/// A C99 `float` literal: the exact hexadecimal constant of `x` with the `f` suffix.
pub fn c32(x: f32) -> String {
    let bits = x.to_bits();
    let exp = (bits >> 23) & 0xff;
    if exp == 0 || exp == 0xff {
        // Zero, subnormal (normal as a double) and non-finite values.
        let wide = f64::from(x);
        return if wide.is_finite() {
            c(wide) + "f"
        } else {
            c(wide)
        };
    }
    let sign = if bits >> 31 == 1 { "-" } else { "" };
    // The 23 fraction bits as six hexadecimal digits.
    let frac = (bits & 0x7f_ffff) << 1;
    format!("{sign}0x1.{frac:06x}p{:+}f", i64::from(exp) - 127)
}

/// A Rust `f32` literal: the shortest decimal that reads back to `x`.
pub fn rust32(x: f32) -> String {
    if x.is_nan() {
        "f32::NAN".into()
    } else if x.is_infinite() {
        if x > 0.0 {
            "f32::INFINITY"
        } else {
            "f32::NEG_INFINITY"
        }
        .into()
    } else {
        format!("{x:?}f32")
    }
}

/// `items` as a comma-separated list, `per_line` to a line, each line indented by four spaces.
pub fn list<T>(items: &[T], per_line: usize, f: impl Fn(&T) -> String) -> String {
    items
        .chunks(per_line.max(1))
        .map(|chunk| {
            let line: Vec<String> = chunk.iter().map(&f).collect();
            format!("    {},", line.join(", "))
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn c_literals_are_exact_hex() {
        assert_eq!(c(1.0), "0x1.0000000000000p+0");
        assert_eq!(c(-0.1), "-0x1.999999999999ap-4");
        assert_eq!(c(5e-324), "0x0.0000000000001p-1022");
        assert_eq!(c(-0.0), "-0.0");
        assert_eq!(c(f64::NEG_INFINITY), "-INFINITY");
        assert_eq!(rust(1.0), "1.0");
        assert_eq!(rust(1e300), "1e300");
        assert_eq!(rust(f64::INFINITY), "f64::INFINITY");
        assert_eq!(c32(0.1), "0x1.99999ap-4f");
        assert_eq!(c32(-3.0), "-0x1.800000p+1f");
        assert_eq!(c32(1e-40), "0x1.16c2000000000p-133f");
        assert_eq!(c32(f32::INFINITY), "INFINITY");
        assert_eq!(rust32(0.1), "0.1f32");
        assert_eq!(list(&[1, 2, 3], 2, |x| x.to_string()), "    1, 2,\n    3,");
    }
}
