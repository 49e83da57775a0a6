//! Every number written for people, in one place: each function is one way of writing a
//! number, named for what it is for. Rendering calls these, and so do the checker and the
//! expectation messages when a message carries a number.
//!
//! Three of them round to a fixed number of decimals and differ on purpose:
//! [`fixed`] writes reports, where `-0.00` would be noise; [`claim`] writes what an
//! expectation asked for and saw, where the sign of a value that rounds to zero says which
//! side of a bound it missed (`actual -0.0000` for a failed `>= 0`); [`compact`] writes
//! settings and shares for reading (`0.8`, `1/3`), [`literal`] as a file writes them (the
//! shortest text that reads back as the same `f64`).

/// Decimals of the numbers of expectations ([`claim`]).
pub const CLAIM_DECIMALS: usize = 4;

/// A number with fixed decimals; `-0.00` is shown as `0.00`, an unbounded return as `+inf`.
#[must_use]
pub fn fixed(x: f64, decimals: usize) -> String {
    if x == f64::INFINITY {
        // An unbounded return; Rust would write `inf`.
        return String::from("+inf");
    }
    let s = format!("{x:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_owned()
    } else {
        s
    }
}

/// A number of an expectation, asked for or observed: [`CLAIM_DECIMALS`] decimals, the
/// sign kept even when the value rounds to zero (module docs).
#[must_use]
pub fn claim(x: f64) -> String {
    format!("{x:.CLAIM_DECIMALS$}")
}

/// A number in scientific notation with this many decimals in the mantissa (`2.5e-11`).
#[must_use]
pub fn scientific(x: f64, decimals: usize) -> String {
    format!("{x:.decimals$e}")
}

/// A number in at most 5 characters or so: `-14`, `0.9`, `-1.2k`, `3.4M`, `2e12`.
#[must_use]
pub fn abbreviated(x: f64) -> String {
    let a = x.abs();
    if !x.is_finite() {
        return fixed(x, 0);
    }
    if a < 10.0 {
        return fixed(x, 1);
    }
    if a < 1000.0 {
        return fixed(x, 0);
    }
    for (scale, suffix) in [(1e3, "k"), (1e6, "M"), (1e9, "G")] {
        if a < scale * 999.5 {
            let decimals = usize::from(a < scale * 9.95);
            return format!("{}{suffix}", fixed(x / scale, decimals));
        }
    }
    scientific(x, 0)
}

/// A number for people: integers without a point (`-100`), short decimals as such
/// (`0.8`, `0.05`), simple fractions that have no short decimal as `n/d` (`1/3`), else
/// the shortest decimal within 1e-12 of it (`0.09999999999999998` is `0.1`).
#[must_use]
pub fn compact(x: f64) -> String {
    if !x.is_finite() {
        return x.to_string();
    }
    let decimal = shortest(x);
    let fraction_part = decimal.split('.').nth(1).map_or(0, str::len);
    if fraction_part > 4 {
        for d in 2..=12u32 {
            let scaled = x * f64::from(d);
            let n = scaled.round();
            if n != 0.0 && (scaled - n).abs() < 1e-9 && n.abs() < 1e6 {
                return format!("{n}/{d}");
            }
        }
    }
    decimal
}

fn shortest(x: f64) -> String {
    for precision in 0..=15 {
        let text = format!("{x:.precision$}");
        if text
            .parse::<f64>()
            .is_ok_and(|y| (y - x).abs() <= 1e-12 * x.abs().max(1.0))
        {
            let text = if text.contains('.') {
                text.trim_end_matches('0').trim_end_matches('.').to_string()
            } else {
                text
            };
            return if text == "-0" { "0".to_string() } else { text };
        }
    }
    x.to_string()
}

/// A share `p` (0 to 1) as a percentage, [`compact`]: `80` for 0.8, `100/3` for 1/3.
#[must_use]
pub fn percent(p: f64) -> String {
    compact(p * 100.0)
}

/// A number as a file may write it: the shortest text that reads back as the same `f64`,
/// with an exponent when it is very small or very large.
#[must_use]
pub fn literal(x: f64) -> String {
    if x != 0.0 && (x.abs() < 1e-6 || x.abs() >= 1e15) {
        format!("{x:e}")
    } else {
        x.to_string()
    }
}

/// A table value in a worked update, as the lecture writes it: rounded to 4 decimals,
/// with at least 2 (`0.90`, `0.792`, `0.7828`, `-1.00`).
#[must_use]
pub fn worked(x: f64) -> String {
    if !x.is_finite() {
        return x.to_string();
    }
    let text = fixed(x, 4);
    let (whole, decimals) = text.split_once('.').unwrap_or((&text, ""));
    let kept = decimals.trim_end_matches('0');
    let kept = if kept.len() < 2 { &decimals[..2] } else { kept };
    format!("{whole}.{kept}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_drops_the_sign_of_zero_and_claim_keeps_it() {
        assert_eq!(fixed(-0.00004, 4), "0.0000");
        assert_eq!(claim(-0.00004), "-0.0000");
        assert_eq!(fixed(-13.0, 2), "-13.00");
        assert_eq!(claim(-13.0), "-13.0000");
        assert_eq!(fixed(f64::INFINITY, 2), "+inf");
    }

    #[test]
    fn scientific_and_literal() {
        assert_eq!(scientific(2.5e-11, 1), "2.5e-11");
        assert_eq!(scientific(-2.5e15, 0), "-2e15");
        assert_eq!(literal(0.1), "0.1");
        assert_eq!(literal(1e-7), "1e-7");
        assert_eq!(literal(2e15), "2e15");
        assert_eq!(literal(-100.0), "-100");
    }

    #[test]
    fn numbers_are_compact() {
        assert_eq!(compact(-100.0), "-100");
        assert_eq!(compact(0.8), "0.8");
        assert_eq!(compact(0.09999999999999998), "0.1");
        assert_eq!(compact(1.0 / 3.0), "1/3");
        assert_eq!(compact(2.0 / 3.0), "2/3");
        assert_eq!(compact(-0.04), "-0.04");
        assert_eq!(compact(0.0), "0");
        assert_eq!(compact(-0.0), "0");
        assert_eq!(compact(0.05), "0.05");
        assert_eq!(compact(0.123456789), "0.123456789");
        assert_eq!(compact(1.0 / 7.0), "1/7");
        assert_eq!(compact(1e-10), "0.0000000001");
        assert_eq!(compact(2.5e-5), "0.000025");
        assert_eq!(percent(0.8), "80");
    }

    #[test]
    fn abbreviated_numbers_stay_short() {
        let cases = [
            (-13.0, "-13"),
            (0.9, "0.9"),
            (-1664.7, "-1.7k"),
            (-12_345.0, "-12k"),
            (3_400_000.0, "3.4M"),
            (-0.04, "0.0"),
        ];
        for (x, text) in cases {
            assert_eq!(abbreviated(x), text, "{x}");
        }
        assert!(
            abbreviated(-2.5e15).chars().count() <= 6,
            "{}",
            abbreviated(-2.5e15)
        );
    }
}
