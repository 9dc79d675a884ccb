//! Fixed-point decimal text of an `f64`, exactly as `format!("{v:>w$.p$}")`
//! writes it, without going through `core::fmt`.
//!
//! Every `.sto` and `.mot` a stage writes prints each value with OpenSim's
//! `%.8lf`, and on wide tables (muscle analyses, hundreds of muscles) the
//! standard formatter is most of a run: it takes a few hundred nanoseconds
//! a value, part of it in the Grisu-to-Dragon fallback for exact digits.
//! The value is a dyadic rational `m * 2^e`, so `|v| * 10^p` is an exact
//! integer product shifted by `e`: in 128-bit arithmetic the rounded
//! integer (ties to even, as `core::fmt` and glibc's `printf` round) comes
//! out of one multiply and one shift. Values outside that range (huge
//! magnitudes, more than 22 decimals, NaN and infinities) are left to
//! `core::fmt`, so the text is always the standard one.

use std::fmt::Write as _;

/// The most decimals the exact path handles: `2^53 * 10^22 < 2^127`.
const MAX_DECIMALS: usize = 22;

/// `10^k` for the decimals the exact path handles.
const POW10: [u128; MAX_DECIMALS + 1] = {
    let mut p = [1u128; MAX_DECIMALS + 1];
    let mut k = 1;
    while k <= MAX_DECIMALS {
        p[k] = p[k - 1] * 10;
        k += 1;
    }
    p
};

/// Append `v` with `decimals` digits after the point, right-aligned in a
/// field of `width` characters: the same text as
/// `format!("{v:>width$.decimals$}")`.
pub fn push_fixed(buf: &mut String, v: f64, width: usize, decimals: usize) {
    if let Some((negative, digits)) = scaled_integer(v, decimals) {
        push_digits(buf, negative, digits, width, decimals);
    } else {
        let _ = write!(buf, "{v:>width$.decimals$}");
    }
}

/// `round(|v| * 10^decimals)` (ties to even) and the sign, when exact in
/// `u128`; `None` for values left to `core::fmt`.
fn scaled_integer(v: f64, decimals: usize) -> Option<(bool, u128)> {
    if !v.is_finite() || decimals > MAX_DECIMALS {
        return None;
    }
    let bits = v.to_bits();
    let negative = bits >> 63 == 1;
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1u64 << 52) - 1);
    // v = mantissa * 2^exponent, exactly (subnormals have no hidden bit).
    let (mantissa, exponent) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1u64 << 52), biased - 1075)
    };
    let scaled = u128::from(mantissa) * POW10[decimals];
    if exponent >= 0 {
        // An integer: exact while it stays below 2^127 (|v| below about 2^100
        // at 8 decimals).
        let room = scaled.leading_zeros() as i32 - 1;
        return (exponent < room).then(|| (negative, scaled << exponent));
    }
    let shift = exponent.unsigned_abs();
    if shift >= 128 {
        // scaled < 2^127 <= half of 2^shift: rounds to zero.
        return Some((negative, 0));
    }
    let whole = scaled >> shift;
    let rest = scaled & ((1u128 << shift) - 1);
    let half = 1u128 << (shift - 1);
    let round_up = rest > half || (rest == half && whole & 1 == 1);
    Some((negative, whole + u128::from(round_up)))
}

/// Write `digits` (the value times `10^decimals`) as decimal text.
fn push_digits(buf: &mut String, negative: bool, digits: u128, width: usize, decimals: usize) {
    // 128-bit integers have at most 39 digits; the point and a leading zero
    // make the longest text 41 bytes plus the sign.
    let mut text = [0u8; 48];
    let mut at = text.len();
    let mut written = 0;
    let mut put = |text: &mut [u8; 48], digit: u8| {
        if written == decimals && decimals > 0 {
            at -= 1;
            text[at] = b'.';
        }
        at -= 1;
        text[at] = b'0' + digit;
        written += 1;
        written > decimals
    };
    // Dividing a u128 is a library call: values that fit go through u64,
    // whose division by a constant is a multiply.
    if let Ok(mut rest) = u64::try_from(digits) {
        while !put(&mut text, (rest % 10) as u8) || rest >= 10 {
            rest /= 10;
        }
    } else {
        // Below 2^127: one u128 division leaves two u64 halves.
        const CHUNK: u128 = 10_000_000_000_000_000_000;
        let (mut high, mut low) = ((digits / CHUNK) as u64, (digits % CHUNK) as u64);
        for _ in 0..19 {
            put(&mut text, (low % 10) as u8);
            low /= 10;
        }
        while !put(&mut text, (high % 10) as u8) || high >= 10 {
            high /= 10;
        }
    }
    if negative {
        at -= 1;
        text[at] = b'-';
    }
    let len = text.len() - at;
    for _ in len..width {
        buf.push(' ');
    }
    // Only ASCII digits, '.', and '-' were written.
    buf.push_str(std::str::from_utf8(&text[at..]).unwrap_or_default());
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(v: f64, width: usize, decimals: usize) {
        let mut ours = String::new();
        push_fixed(&mut ours, v, width, decimals);
        let std = format!("{v:>width$.decimals$}");
        assert_eq!(
            ours,
            std,
            "{v:e} ({:#x}) at {decimals} decimals",
            v.to_bits()
        );
    }

    /// xorshift64: a fixed, dependency-free stream of bit patterns.
    fn stream(seed: u64) -> impl Iterator<Item = u64> {
        let mut x = seed;
        std::iter::repeat_with(move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        })
    }

    #[test]
    fn same_text_as_core_fmt_over_every_magnitude() {
        for bits in stream(0x9e37_79b9_7f4a_7c15).take(40_000) {
            let v = f64::from_bits(bits);
            for decimals in [0, 1, 4, 8, 12, 17, 20, 22, 24] {
                check(v, 8 + decimals, decimals);
            }
        }
    }

    #[test]
    fn same_text_as_core_fmt_for_values_a_stage_writes() {
        let mut bits = stream(7);
        for _ in 0..40_000 {
            let unit = (bits.next().unwrap_or(1) >> 11) as f64 / (1u64 << 53) as f64;
            let scale = 10f64.powi((bits.next().unwrap_or(0) % 24) as i32 - 12);
            check((unit - 0.5) * scale, 16, 8);
            check((unit - 0.5) * scale, 28, 20);
        }
    }

    #[test]
    fn ties_round_to_even_as_core_fmt_does() {
        // j / 2^9 has nine decimals: every odd j is a tie at eight.
        for j in -4096..4096 {
            check(j as f64 / 512.0, 16, 8);
            check(j as f64 / 8.0, 10, 2);
            check(j as f64 / 2.0, 0, 0);
        }
    }

    #[test]
    fn zeros_subnormals_extremes_and_non_finite() {
        for v in [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            f64::from_bits(1),
            -f64::from_bits(1),
            5e-9,
            -5e-9,
            4.9999999999e-9,
            f64::MAX,
            f64::MIN,
            2f64.powi(70),
            -2f64.powi(70),
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.1,
            -0.36571172,
            123_456_789.123_456_79,
        ] {
            for decimals in [0, 1, 8, 17, 20, 22, 23] {
                check(v, 8 + decimals, decimals);
                check(v, 0, decimals);
            }
        }
    }
}
