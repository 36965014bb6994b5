//! The ranges the page's number controls offer, and the checks of a value typed into them.
//!
//! A module of its own, below everything that reads a control's value: the session's setters
//! and the settings query (a link's `threshold=500` is refused with the same words as the
//! slider's box) both import it, and it imports nothing of this crate.

/// The Threshold control's range in the page, cm (the core accepts any positive threshold).
pub const THRESHOLD_CONTROL: (f64, f64) = (1.0, 100.0);
/// The Minimum weight control's range in the page.
pub const MIN_WEIGHT_CONTROL: (u64, u64) = (1, 50);

/// Checks a number typed into the Threshold control.
pub fn threshold_from_control(value: f64) -> Result<f64, String> {
    let (lo, hi) = THRESHOLD_CONTROL;
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(value)
    } else {
        Err(format!(
            "Threshold: enter a distance from {} to {} cm",
            sonarmap_core::numfmt::floatfmt::shortest(lo),
            sonarmap_core::numfmt::floatfmt::shortest(hi)
        ))
    }
}

/// Checks a number typed into the Minimum weight control.
pub fn min_weight_from_control(value: f64) -> Result<u64, String> {
    let (lo, hi) = MIN_WEIGHT_CONTROL;
    if value.is_finite() && value.fract() == 0.0 && (lo as f64..=hi as f64).contains(&value) {
        Ok(value as u64)
    } else {
        Err(format!("Minimum weight: enter a whole number from {lo} to {hi}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_ranges() {
        assert_eq!(threshold_from_control(12.5), Ok(12.5));
        for bad in [0.5, 101.0, f64::NAN, f64::INFINITY] {
            assert!(threshold_from_control(bad).unwrap_err().contains("from 1 to 100 cm"));
        }
        assert_eq!(min_weight_from_control(3.0), Ok(3));
        for bad in [0.0, 2.5, 51.0, f64::NAN] {
            assert!(min_weight_from_control(bad).is_err());
        }
    }
}
