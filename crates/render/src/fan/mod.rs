//! A fan of detection lines: straight lines from one point (a vantage point's sensor) to each of
//! its particles, every one in its own colour and opacity.
//!
//! A fan of a few thousand lines is drawn line by line ([`crate::wu`]). A hundred thousand lines
//! from one sensor would cost most of a second that way and show only a haze, so such a fan is
//! drawn as its density instead ([`dense`]), in time set by the canvas rather than the
//! line count.

use tiny_skia::Pixmap;

use crate::blend::{lesser, Canvas};
pub(crate) mod dense;

use crate::wu::wu;
use dense::{density, FanCache};

/// One detection line of a [`Mark::Fan`](crate::Mark::Fan): from the fan's origin to `end`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where the line ends (the particle), device px.
    pub end: (f32, f32),
    /// Its colour.
    pub colour: [u8; 4],
    /// Its opacity.
    pub alpha: f32,
}

/// The colour of detection lines drawn as a density (see [`fan`]).
pub(crate) const DENSE_COLOUR: [u8; 4] = crate::style::HIDDEN;

/// A fan whose lines add up to more than this many canvases of pixels is drawn as a density.
const DENSE_AFTER_CANVASES: f64 = 2.0;

/// Draws lines from `origin` to each ray's end, `width` device px wide.
///
/// While the lines' total length is within a few canvases' worth of pixels they are drawn one by
/// one ([`wu`]), each in its colour. Past that (a hundred thousand lines from one sensor) one by
/// one would cost most of a second, and what it shows is a haze whose every pixel many lines
/// cross. Then the fan is drawn as its density instead, in [`DENSE_COLOUR`] (see
/// [`dense`]), in time set by the canvas size rather than the line count.
///
/// `cache` keeps the density's tables between frames (see [`FanCache`]); the pixels do not
/// depend on what it holds.
pub(crate) fn fan(pixmap: &mut Pixmap, origin: (f32, f32), rays: &[Ray], width: f32, cache: &mut FanCache) {
    let (w, h) = (pixmap.width() as i32, pixmap.height() as i32);
    let mut c = Canvas { data: pixmap.data_mut(), w, h };
    let (ox, oy) = origin;
    if !(ox.is_finite() && oy.is_finite()) || rays.is_empty() {
        return;
    }
    let strands = width.ceil().max(1.0) as i32;
    // The lines' total length, counted only until it passes the limit (a few thousand of a
    // hundred thousand lines).
    let limit = DENSE_AFTER_CANVASES * f64::from(w) * f64::from(h) / f64::from(strands);
    let mut length = 0.0;
    for r in rays {
        length += f64::from(lesser(((r.end.0 - ox).powi(2) + (r.end.1 - oy).powi(2)).sqrt(), (w + h) as f32));
        if length > limit {
            break;
        }
    }
    if length <= limit {
        let each = (width / strands as f32).min(1.0);
        for r in rays {
            let (dx, dy) = (r.end.0 - ox, r.end.1 - oy);
            let len = (dx * dx + dy * dy).sqrt();
            let (nx, ny) = if len > 0.0 { (-dy / len, dx / len) } else { (0.0, 0.0) };
            for s in 0..strands {
                let off = s as f32 - (strands - 1) as f32 / 2.0;
                let (ax, ay) = (nx * off, ny * off);
                wu(&mut c, ox + ax, oy + ay, r.end.0 + ax, r.end.1 + ay, r.colour, r.alpha * each);
            }
        }
        return;
    }
    density(&mut c, origin, rays, width.max(1.0), cache);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{canvas, rays};

    #[test]
    fn a_sparse_fan_draws_each_line_in_its_colour() {
        let mut pm = canvas(100, 100);
        let few = [
            Ray { end: (90.5, 50.5), colour: [255, 0, 0, 255], alpha: 1.0 },
            Ray { end: (10.5, 50.5), colour: [0, 255, 0, 255], alpha: 1.0 },
        ];
        fan(&mut pm, (50.5, 50.5), &few, 1.0, &mut FanCache::default());
        let px = |x, y| pm.pixel(x, y).map(|p| [p.red(), p.green()]);
        assert_eq!(px(80, 50), Some([255, 0]));
        assert_eq!(px(20, 50), Some([0, 255]));
        // Off-canvas and degenerate fans are safe.
        fan(&mut pm, (f32::NAN, 0.0), &few, 1.0, &mut FanCache::default());
        fan(&mut pm, (-1e7, 1e7), &rays(5000, 100.0, 100.0, DENSE_COLOUR), 2.0, &mut FanCache::default());
        fan(&mut pm, (50.0, 50.0), &[], 1.0, &mut FanCache::default());
    }
}
