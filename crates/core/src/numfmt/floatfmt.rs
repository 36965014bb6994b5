//! Floats as the standard library writes them (`{v}`, `{v:.N}`, `{v:?}`), digit for digit, without
//! the standard library's float formatting in the page's module.
//!
//! Why: std's float printing (Grisu and Dragon, shortest and exact, with their tables) is about
//! 11 kB of the page's optimised module (5 kB gzipped), and the page formats a few dozen numbers
//! a redraw. Natively each function is std's own (the CLI's output and speed stay as they were);
//! in wasm it is the slow, exact method below: the binary value's exact decimal expansion (a
//! double is `m·2^e`, whose decimal digits are those of the integer `m·2^e` or `m·5^-e`), rounded
//! on its digits; the shortest form tries each length and keeps the first that reads back as the
//! same double (through [`super::parse_f64`], correctly rounded on both targets). The
//! tests compare both ways on many values.

use super::parse_f64;

/// `format!("{v:.decimals$}")`.
pub fn fixed(v: f64, decimals: usize) -> String {
    #[cfg(not(target_arch = "wasm32"))]
    {
        format!("{v:.decimals$}")
    }
    #[cfg(target_arch = "wasm32")]
    {
        own_fixed(v, decimals)
    }
}

/// `format!("{v}")`: the shortest digits that read back as `v`, never an exponent.
pub fn shortest(v: f64) -> String {
    #[cfg(not(target_arch = "wasm32"))]
    {
        format!("{v}")
    }
    #[cfg(target_arch = "wasm32")]
    {
        own_shortest(v)
    }
}

/// `format!("{v:?}")`: [`shortest`] with a `.0` on whole numbers, and an exponent below 1e-4 or
/// from 1e16 on.
pub fn debug(v: f64) -> String {
    #[cfg(not(target_arch = "wasm32"))]
    {
        format!("{v:?}")
    }
    #[cfg(target_arch = "wasm32")]
    {
        own_debug(v)
    }
}

/// NaN and the infinities as std writes them, with the sign for the infinities; `None` for a
/// finite number.
fn special(v: f64) -> Option<String> {
    if v.is_nan() {
        Some("NaN".into())
    } else if v.is_infinite() {
        Some(if v < 0.0 { "-inf" } else { "inf" }.into())
    } else {
        None
    }
}

/// The exact decimal expansion of a finite `|v|`: digits (no leading or trailing zeros; empty for
/// zero) and `point`, with `|v| = 0.d₁d₂… · 10^point`.
fn exact_digits(v: f64) -> (Vec<u8>, i32) {
    let bits = v.to_bits();
    let exp_bits = ((bits >> 52) & 0x7ff) as i32;
    let frac = bits & ((1 << 52) - 1);
    let (m, e) = if exp_bits == 0 { (frac, -1074) } else { (frac | (1 << 52), exp_bits - 1075) };
    if m == 0 {
        return (Vec::new(), 0);
    }
    // The integer N and the power of ten it is scaled by: |v| = N · 10^shift.
    let mut n: Vec<u32> = vec![m as u32, (m >> 32) as u32];
    let shift = if e >= 0 {
        for _ in 0..e {
            mul_small(&mut n, 2);
        }
        0
    } else {
        for _ in 0..-e {
            mul_small(&mut n, 5);
        }
        e
    };
    // Decimal digits, lowest first, by nine at a time.
    let mut low_first = Vec::new();
    while n.iter().any(|&l| l != 0) {
        let mut rem = div_small(&mut n, 1_000_000_000);
        for _ in 0..9 {
            low_first.push((rem % 10) as u8);
            rem /= 10;
        }
    }
    while low_first.last() == Some(&0) {
        low_first.pop();
    }
    let len = low_first.len() as i32;
    let mut zeros = 0;
    while low_first.get(zeros) == Some(&0) {
        zeros += 1;
    }
    let digits: Vec<u8> = low_first[zeros..].iter().rev().copied().collect();
    (digits, len + shift)
}

/// `n *= k` on little-endian 32-bit limbs, growing as needed.
fn mul_small(n: &mut Vec<u32>, k: u32) {
    let mut carry = 0u64;
    for l in n.iter_mut() {
        let x = u64::from(*l) * u64::from(k) + carry;
        *l = x as u32;
        carry = x >> 32;
    }
    if carry != 0 {
        n.push(carry as u32);
    }
}

/// `n /= k` on little-endian 32-bit limbs; the remainder.
fn div_small(n: &mut [u32], k: u32) -> u32 {
    let mut rem = 0u64;
    for l in n.iter_mut().rev() {
        let x = (rem << 32) | u64::from(*l);
        *l = (x / u64::from(k)) as u32;
        rem = x % u64::from(k);
    }
    rem as u32
}

/// Adds one at the last of `digits` (a carry may lengthen them: `99` becomes `100`, and the point
/// moves one on). Returns the new point.
fn increment(digits: &mut Vec<u8>, point: i32) -> i32 {
    for d in digits.iter_mut().rev() {
        if *d == 9 {
            *d = 0;
        } else {
            *d += 1;
            return point;
        }
    }
    digits.insert(0, 1);
    point + 1
}

/// Plain decimal text of `0.digits · 10^point` with exactly `decimals` places (digits beyond them
/// must already be gone).
fn plain(negative: bool, digits: &[u8], point: i32, decimals: usize) -> String {
    let mut s = String::new();
    if negative {
        s.push('-');
    }
    let digit = |i: i32| if i >= 0 && (i as usize) < digits.len() { (b'0' + digits[i as usize]) as char } else { '0' };
    if point <= 0 {
        s.push('0');
    } else {
        for i in 0..point {
            s.push(digit(i));
        }
    }
    if decimals > 0 {
        s.push('.');
        for k in 0..decimals as i32 {
            s.push(digit(point + k));
        }
    }
    s
}

/// [`fixed`] without std's float formatting: ties to even on the exact value, as std rounds.
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
fn own_fixed(v: f64, decimals: usize) -> String {
    if let Some(s) = special(v) {
        return s;
    }
    let negative = v.is_sign_negative();
    let (mut digits, mut point) = exact_digits(v);
    // How many digits stay: those before the point and `decimals` after it.
    let keep = point + decimals as i32;
    if keep < 0 {
        digits.clear();
    } else if (keep as usize) < digits.len() {
        let k = keep as usize;
        let first = digits[k];
        let rest_zero = digits[k + 1..].iter().all(|&d| d == 0);
        let prior_odd = k > 0 && digits[k - 1] % 2 == 1;
        let up = first > 5 || (first == 5 && (!rest_zero || prior_odd));
        digits.truncate(k);
        if up {
            if digits.is_empty() {
                // Rounded up from below the last place kept: one unit there.
                digits.push(1);
                point += 1;
            } else {
                point = increment(&mut digits, point);
            }
        }
    }
    plain(negative, &digits, point, decimals)
}

/// The shortest digits that read back as the finite, nonzero `|v|`, as `(digits, point)`: of each
/// length the truncation of the exact value and one unit above it, the first length where either
/// reads back as `v`, the closer of the two if both do (a tie rounds up), as std chooses.
fn shortest_digits(v: f64) -> (Vec<u8>, i32) {
    let a = v.abs();
    let (exact, point) = exact_digits(a);
    let reads_back = |d: &[u8], p: i32| {
        let mut s = String::from("0.");
        s.extend(d.iter().map(|&c| (b'0' + c) as char));
        s.push('e');
        s.push_str(&p.to_string());
        parse_f64(&s) == Some(a)
    };
    for k in 1..=exact.len() {
        let down = exact[..k].to_vec();
        if k == exact.len() {
            return (down, point);
        }
        let mut up = down.clone();
        let up_point = increment(&mut up, point);
        let down_ok = reads_back(&down, point);
        let up_ok = reads_back(&up, up_point);
        if down_ok || up_ok {
            let round_up = up_ok && (!down_ok || exact[k] >= 5);
            let (mut d, p) = if round_up { (up, up_point) } else { (down, point) };
            while d.last() == Some(&0) {
                d.pop();
            }
            return (d, p);
        }
    }
    (exact, point)
}

/// The shortest digits that read back as the finite `a > 0`, and their point
/// (`a = 0.d₁d₂… · 10^point`), as serde_json writes them: natively from its own float writer
/// (`zmij`), in the page from the browser's `Number.prototype.toString`. Both give the shortest
/// digits that read back, the closest of them to `a`, and of two equally close the even one
/// (std's `{:e}` rounds such a tie up instead: `1793064517074147.25` is `…147.2` in JSON and
/// JavaScript, `…147.3` in Rust). Elsewhere in wasm, [`shortest_digits`]. For
/// the pretty JSON writer's floats, which a large export writes by the ten thousand.
pub(crate) fn shortest_parts(a: f64) -> (Vec<u8>, i32) {
    #[cfg(not(target_arch = "wasm32"))]
    {
        parts_of(zmij::Buffer::new().format_finite(a))
    }
    #[cfg(all(target_arch = "wasm32", feature = "host-float"))]
    {
        // SAFETY: the page's crate defines this function with exactly this signature (see
        // `host::sonarmap_host_shortest` in crates/web); it formats the number, with no other
        // effect.
        parts_of(&unsafe { sonarmap_host_shortest(a) })
    }
    #[cfg(all(target_arch = "wasm32", not(feature = "host-float")))]
    {
        shortest_digits(a)
    }
}

#[cfg(all(target_arch = "wasm32", feature = "host-float"))]
extern "Rust" {
    /// The host's shortest decimal text of a finite positive number (JavaScript's
    /// `String(v)`: plain or with an exponent). Defined by the crate that turns the feature
    /// `host-float` on; linking fails without it.
    fn sonarmap_host_shortest(v: f64) -> String;
}

/// The digits (no leading or trailing zeros) and point of a decimal text such as `123.45`,
/// `0.000001`, `1.5e-7`, `1e+21` or `1e21`.
#[cfg_attr(all(target_arch = "wasm32", not(feature = "host-float")), allow(dead_code))]
fn parts_of(text: &str) -> (Vec<u8>, i32) {
    let (mantissa, exp) = text.split_once(['e', 'E']).unwrap_or((text, "0"));
    let exp: i32 = exp.trim_start_matches('+').parse().unwrap_or(0);
    let mut digits = Vec::new();
    let mut point = None;
    for b in mantissa.bytes() {
        match b {
            b'0'..=b'9' => digits.push(b - b'0'),
            b'.' => point = Some(digits.len() as i32),
            _ => {}
        }
    }
    let mut point = point.unwrap_or(digits.len() as i32) + exp;
    let lead = digits.iter().take_while(|&&d| d == 0).count();
    digits.drain(..lead);
    point -= lead as i32;
    while digits.last() == Some(&0) {
        digits.pop();
    }
    (digits, point)
}

/// [`shortest`] without std's float formatting.
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
fn own_shortest(v: f64) -> String {
    if let Some(s) = special(v) {
        return s;
    }
    let negative = v.is_sign_negative();
    if v == 0.0 {
        return if negative { "-0" } else { "0" }.into();
    }
    let (digits, point) = shortest_digits(v);
    let decimals = (digits.len() as i32 - point).max(0) as usize;
    plain(negative, &digits, point, decimals)
}

/// [`debug`] without std's float formatting.
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
fn own_debug(v: f64) -> String {
    if let Some(s) = special(v) {
        return s;
    }
    let negative = v.is_sign_negative();
    let a = v.abs();
    if a == 0.0 || (1e-4..1e16).contains(&a) {
        let mut s = own_shortest(v);
        if !s.contains('.') {
            s.push_str(".0");
        }
        return s;
    }
    let (digits, point) = shortest_digits(v);
    let mut s = String::new();
    if negative {
        s.push('-');
    }
    s.push((b'0' + digits[0]) as char);
    if digits.len() > 1 {
        s.push('.');
        s.extend(digits[1..].iter().map(|&c| (b'0' + c) as char));
    }
    s.push('e');
    s.push_str(&(point - 1).to_string());
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values where formatting goes wrong if anywhere: ties, carries, powers of two, the ends.
    fn curated() -> Vec<f64> {
        let mut v = vec![
            0.0,
            -0.0,
            0.25,
            0.35,
            2.5,
            3.5,
            0.125,
            0.05,
            0.95,
            9.95,
            99.95,
            999.5,
            0.5,
            1.5,
            1e21,
            1e-7,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            0.1 + 0.2,
            100.0,
            1e15,
            1e16,
            1e17,
            1e-4,
            9.999e-5,
            123.456,
            1125899906842624.0 + 0.25,
            1125899906842624.0 + 0.75,
            2251799813685248.5,
            4503599627370497.0,
            9007199254740993.0,
            -0.04,
            -0.05,
            -1.25,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            72.5,
            1.0 / 3.0,
            2.0 / 3.0,
        ];
        for e in -1074..=1023 {
            v.push(2f64.powi(e));
        }
        for p in -30..=30 {
            v.push(10f64.powi(p));
        }
        v
    }

    /// A fixed pseudo-random sequence of doubles: random bit patterns and random short decimals.
    fn random(n: usize) -> Vec<f64> {
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        let mut v = Vec::new();
        for _ in 0..n {
            let bits = next();
            v.push(f64::from_bits(bits));
            let k = next();
            v.push((k % 2_000_000) as f64 / 10f64.powi((k >> 40) as i32 % 7) - 1000.0);
        }
        v
    }

    #[test]
    fn fixed_is_std() {
        for v in curated().into_iter().chain(random(3000)) {
            for d in [0, 1, 2, 3, 6] {
                assert_eq!(own_fixed(v, d), format!("{v:.d$}"), "{:e} with {d}", v);
            }
        }
    }

    #[test]
    fn shortest_is_std() {
        for v in curated().into_iter().chain(random(3000)) {
            assert_eq!(own_shortest(v), format!("{v}"), "{:e}", v);
        }
    }

    #[test]
    fn debug_is_std() {
        for v in curated().into_iter().chain(random(3000)) {
            assert_eq!(own_debug(v), format!("{v:?}"), "{:e}", v);
        }
    }
}
