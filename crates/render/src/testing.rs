//! Helpers the rasteriser's unit tests share: a black canvas and a pixel's red channel.

use tiny_skia::Pixmap;

/// An opaque black `w` × `h` pixmap.
pub(crate) fn canvas(w: u32, h: u32) -> Pixmap {
    let mut pm = Pixmap::new(w, h).expect("size");
    pm.fill(tiny_skia::Color::from_rgba8(0, 0, 0, 255));
    pm
}

/// The red channel of pixel `(x, y)` (0 outside the pixmap).
pub(crate) fn at(pm: &Pixmap, x: u32, y: u32) -> u8 {
    pm.pixel(x, y).map_or(0, |p| p.red())
}

/// The red channel summed over the pixmap: its ink, in one colour over black.
pub(crate) fn red_ink(pm: &Pixmap) -> u64 {
    pm.pixels().iter().map(|p| u64::from(p.red())).sum()
}

/// `n` rays to pseudo-random points of a `w` × `h` canvas's top nine tenths, at opacity 0.05.
pub(crate) fn rays(n: usize, w: f32, h: f32, colour: [u8; 4]) -> Vec<crate::fan::Ray> {
    let mut s = 12345u64;
    let mut next = move || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 40) as f32 / (1u64 << 24) as f32
    };
    (0..n).map(|_| crate::fan::Ray { end: (next() * w, next() * h * 0.9), colour, alpha: 0.05 }).collect()
}
