//! Number formatting shared by exports, recordings and map labels.

/// A number with up to `decimals` decimals: trailing zeros and a lone `.` dropped, never `-0`.
///
/// ```
/// use sonarmap::numfmt::fmt_num;
/// assert_eq!(fmt_num(12.5, 3), "12.5");
/// assert_eq!(fmt_num(3.0, 3), "3");
/// assert_eq!(fmt_num(-0.0004, 3), "0");
/// assert_eq!(fmt_num(1.23456, 3), "1.235");
/// ```
pub fn fmt_num(v: f64, decimals: usize) -> String {
    let mut s = format!("{v:.decimals$}");
    if s.contains('.') {
        let trimmed = s.trim_end_matches('0').trim_end_matches('.').len();
        s.truncate(trimmed);
    }
    if s == "-0" {
        s = "0".into();
    }
    s
}
