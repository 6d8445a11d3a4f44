//! Numbers in messages: short, whatever their size.

/// `x` for a message: at most 10 significant digits, trailing zeros dropped
/// (`2.709`, not `2.7089999999999996`) for 1e-5 <= |x| < 1e10, and at most 6
/// significant digits in scientific notation outside that range (`1e308`,
/// `-1.25587e301`, `4.94066e-324`), so that no number in a message runs to
/// hundreds of digits. `inf`, `-inf` and `NaN` as Rust writes them.
pub fn short(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return if x == 0.0 { "0".into() } else { format!("{x}") };
    }
    let magnitude = x.abs();
    if (1e-5..1e10).contains(&magnitude) {
        let decimals = (9 - magnitude.log10().floor() as i32).max(0) as usize;
        let s = format!("{x:.decimals$}");
        return if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    }
    let s = format!("{x:.5e}");
    match s.split_once('e') {
        Some((mantissa, exponent)) if mantissa.contains('.') => {
            format!("{}e{exponent}", mantissa.trim_end_matches('0').trim_end_matches('.'))
        }
        _ => s,
    }
}

/// A time for messages, s: at most 9 decimals, trailing zeros dropped
/// (`0.102`, not `0.10200000000000001`; `0.7`, not `0.7000000000000001`).
pub fn time(t: f64) -> String {
    if !t.is_finite() {
        return format!("{t}");
    }
    let s = format!("{t:.9}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() || s == "-0" { "0".into() } else { s.to_string() }
}

/// `x` for a table a person reads (the trace): six significant digits,
/// fixed notation for 1e-4 <= |x| < 1e7 with trailing zeros dropped
/// (`20`, `0.0349066`, `-4846.5`), scientific outside it (`1.95e-167`),
/// and `0` for either zero (no `-0`).
pub fn readable(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    if !x.is_finite() {
        return format!("{x}");
    }
    let magnitude = x.abs();
    if (1e-4..1e7).contains(&magnitude) {
        let decimals = (5 - magnitude.log10().floor() as i32).max(0) as usize;
        let s = format!("{x:.decimals$}");
        let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
        return if s == "-0" { "0".into() } else { s };
    }
    let s = format!("{x:.5e}");
    match s.split_once('e') {
        Some((mantissa, exponent)) if mantissa.contains('.') => {
            format!("{}e{exponent}", mantissa.trim_end_matches('0').trim_end_matches('.'))
        }
        _ => s,
    }
}

/// A complex number (an eigenvalue, 1/s) for messages, 4 significant digits
/// per part: `-22.93` or `-11.4+8.21i`; a part below 1e-12 of the other is
/// left out.
pub fn complex(c: crate::complex::Complex) -> String {
    if c.im.abs() < 1e-12 * c.re.abs().max(1.0) {
        short(round_to(c.re, 4))
    } else {
        format!("{}{}{}i", short(round_to(c.re, 4)), if c.im < 0.0 { "-" } else { "+" }, short(round_to(c.im.abs(), 4)))
    }
}

/// `x` rounded to `digits` significant digits.
fn round_to(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(digits - 1 - x.abs().log10().floor() as i32);
    if scale.is_finite() && scale > 0.0 { (x * scale).round() / scale } else { x }
}

/// `text` for a message: control characters escaped (`\0`, `\t`), and at
/// most `max` characters kept, the rest counted (`abc... (1048573 more
/// characters)`), so that a hostile input line is neither invisible nor a
/// megabyte long in a message.
pub fn clip(text: &str, max: usize) -> String {
    let escaped: String = text
        .chars()
        .flat_map(|c| if c.is_control() { c.escape_debug().collect() } else { vec![c] })
        .take(max + 1)
        .collect();
    if escaped.chars().count() <= max {
        return escaped;
    }
    let kept: String = escaped.chars().take(max).collect();
    let rest = text.chars().count().saturating_sub(max);
    format!("{kept}... ({rest} more characters)")
}

/// The names of `known` closest to `name` (Jaro-Winkler similarity of the
/// lower-case names at least 0.7), best first, at most `n`: the "did you
/// mean" of messages.
pub fn closest_names<'k>(name: &str, known: &[&'k str], n: usize) -> Vec<&'k str> {
    let lower = name.to_ascii_lowercase();
    let mut scored: Vec<(&'k str, f64)> = known
        .iter()
        .map(|&k| (k, strsim::jaro_winkler(&lower, &k.to_ascii_lowercase())))
        .filter(|&(_, score)| score >= 0.7)
        .collect();
    scored.sort_by(|a, b| b.1.total_cmp(&a.1));
    let mut out: Vec<&'k str> = Vec::new();
    for (k, _) in scored {
        if !out.contains(&k) && out.len() < n {
            out.push(k);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{clip, short};

    #[test]
    fn text_is_clipped_and_control_characters_shown() {
        assert_eq!(clip("speed_mps\0", 40), "speed_mps\\0");
        assert_eq!(clip("abc", 3), "abc");
        let long = "x".repeat(1 << 20);
        let c = clip(&long, 20);
        assert!(c.starts_with("xxxxxxxxxxxxxxxxxxxx... (1048556 more characters)"), "{c}");
    }

    #[test]
    fn numbers_are_short_at_every_scale() {
        assert_eq!(short(2.7089999999999996), "2.709");
        assert_eq!(short(0.102), "0.102");
        assert_eq!(short(1e308), "1e308");
        assert_eq!(short(-1.2558720896712004e301), "-1.25587e301");
        assert_eq!(short(5e-324), "4.94066e-324");
        assert_eq!(short(0.0), "0");
        assert_eq!(short(f64::NEG_INFINITY), "-inf");
        assert_eq!(short(f64::NAN), "NaN");
        assert_eq!(short(123456789.0), "123456789");
        assert_eq!(short(12.943000000000001), "12.943");
        for x in [1e-300, 3.3e-7, 0.5, 65.0, 1.7e9, 2e10, f64::MAX, -f64::MIN_POSITIVE] {
            assert!(short(x).len() <= 16, "{x}: {}", short(x));
            let back: f64 = short(x).parse().unwrap();
            assert!((back - x).abs() <= 1e-5 * x.abs(), "{x}: {}", short(x));
        }
    }
}
