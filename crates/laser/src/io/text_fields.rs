//! The fields and numbers of log text, read at disk speed (issue 30, item 2).
//!
//! A CARMEN or DR line is a few hundred decimal numbers separated by spaces. Two things make
//! it fast to read, and neither changes a value:
//!
//! - [`split_fields`] finds the fields of an ASCII line from a white-space mask per 64 bytes,
//!   into a reused vector: the same fields as `str::split_whitespace` (whose ASCII white space
//!   is exactly `\t \n \x0B \x0C \r` and the space); a line with any other byte takes
//!   `split_whitespace` itself.
//! - [`LogNumber::parse_field`] reads a plain decimal (`-12.345`, at most 19 digits) as an
//!   integer mantissa `m` and a count `k` of digits after the point. When `m <= 2^53` and
//!   `k <= 22`, both `m` and `10^k` are exact `f64`s, so `m / 10^k` is the correctly rounded
//!   `f64` (Clinger's fast path, the one the standard library takes first). For an `f32`, that
//!   `f64` is rounded once more; double rounding can differ from one rounding only when the
//!   `f64` falls exactly on a midpoint between two `f32`s (every such midpoint is an `f64`,
//!   so the exact value and its `f64` lie on the same side of every other midpoint), and that
//!   case goes to the standard library. Everything else (exponents, `inf`, `NaN`, long
//!   mantissas, `1.`, `.5`) is parsed by the standard library too. Since the standard parse
//!   is correctly rounded, every value is the one `str::parse` gives, bit for bit (tested
//!   against it on random and edge-case text).

use multiversion::multiversion;

/// 1 when `b` is ASCII white space as `char::is_whitespace` has it (tab, line feed, vertical
/// tab, form feed, carriage return, space), else 0; without a branch.
fn space_bit(b: u8) -> u64 {
    u64::from((b == b' ') | (b.wrapping_sub(b'\t') < 5))
}

/// The white-space separated fields of `line`, into `out` (cleared first): the same as
/// `line.split_whitespace()`. An ASCII line is cut 64 bytes at a time: a mask of its white
/// space, shifted by one, gives where fields start and end, and those bits are visited in
/// order (no branch per byte).
#[multiversion(targets("x86_64+avx2+avx"))]
pub(crate) fn split_fields<'a>(line: &'a str, out: &mut Vec<&'a str>) {
    out.clear();
    let bytes = line.as_bytes();
    if !bytes.is_ascii() {
        out.extend(line.split_whitespace());
        return;
    }
    // Bit 0 of `before`: whether the byte before the block is white space (a line starts
    // after white space); `start`: where the open field began.
    let mut before = 1u64;
    let mut start = 0usize;
    let mut block = |space: u64, at: usize, before: &mut u64, start: &mut usize| {
        let shifted = (space << 1) | *before;
        let starts = !space & shifted;
        let ends = space & !shifted;
        *before = space >> 63;
        let mut edges = starts | ends;
        while edges != 0 {
            let i = edges.trailing_zeros() as usize;
            if (starts >> i) & 1 == 1 {
                *start = at + i;
            } else {
                out.push(&line[*start..at + i]);
            }
            edges &= edges - 1;
        }
    };
    let mut blocks = bytes.chunks_exact(64);
    let mut at = 0;
    for chunk in &mut blocks {
        let space = chunk
            .iter()
            .enumerate()
            .fold(0u64, |m, (i, &b)| m | space_bit(b) << i);
        block(space, at, &mut before, &mut start);
        at += 64;
    }
    let rest = blocks.remainder();
    if !rest.is_empty() {
        // The bytes past the end count as white space: a last field ends there.
        let space = rest
            .iter()
            .enumerate()
            .fold(!0u64 << rest.len(), |m, (i, &b)| m | space_bit(b) << i);
        block(space, at, &mut before, &mut start);
    }
    if before == 0 {
        out.push(&line[start..]);
    }
}

/// A number type of log fields: parsed as `str::parse` does, faster on plain decimals.
pub(crate) trait LogNumber: Sized {
    /// The value of `text`, or `None` where `str::parse` fails.
    fn parse_field(text: &str) -> Option<Self>;
}

/// Powers of ten exact in `f64`.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// A plain decimal `[+-]digits[.digits]` with at most 19 digits as (negative, mantissa,
/// digits after the point); `None` for anything else.
fn plain_decimal(text: &[u8]) -> Option<(bool, u64, usize)> {
    let (negative, digits) = match text.split_first() {
        Some((b'-', rest)) => (true, rest),
        Some((b'+', rest)) => (false, rest),
        _ => (false, text),
    };
    // Twenty digits or more may wrap the mantissa: such text is refused below.
    let (mut i, mut mantissa) = more_digits(digits, 0, 0);
    let whole = i;
    if whole == 0 {
        return None;
    }
    let mut fraction = 0;
    if i < digits.len() {
        if digits[i] != b'.' {
            return None;
        }
        (i, mantissa) = more_digits(digits, i + 1, mantissa);
        fraction = i - whole - 1;
        if fraction == 0 || i < digits.len() {
            return None;
        }
    }
    (whole + fraction <= 19).then_some((negative, mantissa, fraction))
}

/// The digits of `text` from `i` on appended to `mantissa` (wrapping): where they end, and
/// the mantissa.
fn more_digits(text: &[u8], mut i: usize, mut mantissa: u64) -> (usize, u64) {
    while let Some(d) = text
        .get(i)
        .map(|b| b.wrapping_sub(b'0'))
        .filter(|&d| d < 10)
    {
        mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(d));
        i += 1;
    }
    (i, mantissa)
}

/// The correctly rounded `f64` of a plain decimal within Clinger's fast path.
fn fast_f64(text: &str) -> Option<f64> {
    let (negative, mantissa, fraction) = plain_decimal(text.as_bytes())?;
    if mantissa > 1 << 53 {
        return None;
    }
    let v = mantissa as f64 / POW10.get(fraction)?;
    Some(if negative { -v } else { v })
}

impl LogNumber for f64 {
    fn parse_field(text: &str) -> Option<f64> {
        fast_f64(text).or_else(|| text.parse().ok())
    }
}

impl LogNumber for f32 {
    fn parse_field(text: &str) -> Option<f32> {
        let fast = fast_f64(text).and_then(|v| {
            // |v| is 0 or in [1e-22, 2^53]: a normal f32's range, where an f64 carries 29
            // bits below an f32's last; a midpoint between two f32s has them `100..0`.
            let low = v.to_bits() & ((1 << 29) - 1);
            (low != 1 << 28).then_some(v as f32)
        });
        fast.or_else(|| text.parse().ok())
    }
}

impl LogNumber for usize {
    fn parse_field(text: &str) -> Option<usize> {
        text.parse().ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use placekit_core::SplitMix64;

    fn same_f32(text: &str) {
        let fast = f32::parse_field(text).map(f32::to_bits);
        let std = text.parse::<f32>().ok().map(f32::to_bits);
        assert_eq!(fast, std, "f32 of `{text}`");
    }

    fn same_f64(text: &str) {
        let fast = f64::parse_field(text).map(f64::to_bits);
        let std = text.parse::<f64>().ok().map(f64::to_bits);
        assert_eq!(fast, std, "f64 of `{text}`");
    }

    #[test]
    fn edge_cases_parse_as_the_standard_library_does() {
        for t in [
            "0",
            "-0",
            "+0",
            "0.0",
            "-0.0",
            "1",
            "81.91",
            "-1.5",
            "+2.25",
            "1.",
            ".5",
            "-.5",
            "1e5",
            "1E-3",
            "inf",
            "-inf",
            "NaN",
            "nan",
            "infinity",
            "",
            "-",
            "+",
            ".",
            "1..2",
            "1.2.3",
            "--1",
            "1-",
            "0x10",
            "12a",
            " 1",
            "1 ",
            "9007199254740992",
            "9007199254740993",
            "1234567890123456789",
            "12345678901234567890",
            "0.0000000000000000000001",
            "0.00000000000000000000001",
            "16777216",
            "16777217",
            "16777218.5",
            "3.4028235e38",
            "340282350000000000000000000000000000000",
            "0.000000000000000000000000000000000000011754944",
            "1197469735.227623",
            "33554433",
            "0.33333334",
            "0.1",
            "0.2",
            "0.3",
        ] {
            same_f32(t);
            same_f64(t);
        }
    }

    #[test]
    fn midpoints_between_f32s_go_to_the_standard_library() {
        // 2^24 + 1 is the midpoint between 2^24 and 2^24 + 2: ties to even (2^24).
        same_f32("16777217");
        same_f32("16777219");
        // Midpoints with a fraction: (k + 0.5) * 2^-20 for a few k, written exactly.
        for k in [1u64, 3, 12345, 8_388_607] {
            let exact = (2 * k + 1) as f64 / (1u64 << 45) as f64;
            same_f32(&format!("{exact}"));
        }
        // Decimals near a midpoint M = (2j + 1) / 2^25 in [0.5, 0.9) whose f64 is M itself
        // without being it: rounding that f64 to f32 (ties to even) is then wrong about half
        // the time. Such decimals exist and must read as the standard library reads them.
        let mut rng = SplitMix64::new(7);
        let (mut found, mut naive_wrong) = (0, 0);
        for _ in 0..20_000 {
            let j = (1u128 << 23) + rng.below(3 << 21) as u128;
            let twice = (2 * j + 1) * 10u128.pow(16);
            let m = (twice + (1 << 24)) >> 25; // round((2j + 1) 10^16 / 2^25)
            let midpoint = (2 * j + 1) as f64 / (1u64 << 25) as f64;
            let q = m as f64 / 1e16;
            if q != midpoint || m << 25 == twice {
                continue;
            }
            found += 1;
            let text = format!("0.{m:016}");
            if (q as f32).to_bits() != text.parse::<f32>().unwrap().to_bits() {
                naive_wrong += 1;
            }
            same_f32(&text);
        }
        assert!(
            found > 100 && naive_wrong > 10,
            "{found} cases, {naive_wrong}"
        );
    }

    #[test]
    fn random_decimals_parse_as_the_standard_library_does() {
        let mut rng = SplitMix64::new(30);
        for _ in 0..300_000 {
            let digits = 1 + rng.below(22);
            let mut s = String::new();
            match rng.below(4) {
                0 => s.push('-'),
                1 if rng.below(8) == 0 => s.push('+'),
                _ => {}
            }
            let point = rng.below(digits + 2);
            for i in 0..digits {
                if i == point && i > 0 {
                    s.push('.');
                }
                let d = if rng.below(6) == 0 { 0 } else { rng.below(10) };
                s.push(char::from(b'0' + d as u8));
            }
            same_f32(&s);
            same_f64(&s);
        }
        // Every f32 as Rust prints it (shortest round trip: what DR files hold), and rounded
        // to a few decimals (what CARMEN logs hold).
        for _ in 0..300_000 {
            let v = f32::from_bits(rng.next_u64() as u32);
            if !v.is_finite() {
                continue;
            }
            same_f32(&format!("{v}"));
            same_f64(&format!("{v}"));
            let r = (rng.uniform(0.0, 90.0)) as f32;
            same_f32(&format!("{r:.2}"));
            same_f32(&format!("{r}"));
            same_f64(&format!("{:.6}", rng.uniform(1e9, 2e9)));
        }
    }

    #[test]
    fn fields_are_those_of_split_whitespace() {
        let alphabet = [
            "a",
            "1",
            ".",
            "-",
            " ",
            "  ",
            "\t",
            "\r",
            "\x0B",
            "\x0C",
            "\x1C",
            "\u{85}",
            "\u{A0}",
            "\u{3000}",
            "é",
            "x\u{2028}y",
        ];
        // Lines of 0 to ~200 bytes: fields across and at the 64-byte blocks' edges.
        let mut rng = SplitMix64::new(2);
        for _ in 0..50_000 {
            let mut out = Vec::new();
            let n = rng.below(90);
            let line: String = (0..n)
                .map(|_| alphabet[rng.below(alphabet.len())])
                .collect();
            split_fields(&line, &mut out);
            let expected: Vec<&str> = line.split_whitespace().collect();
            assert_eq!(out, expected, "fields of {line:?}");
        }
        for len in 60..=130 {
            for field in 1..=3 {
                let line: String = (0..len)
                    .map(|i| if i % (field + 1) == field { ' ' } else { '7' })
                    .collect();
                let mut out = Vec::new();
                split_fields(&line, &mut out);
                assert_eq!(out, line.split_whitespace().collect::<Vec<_>>(), "{line:?}");
            }
        }
    }
}
