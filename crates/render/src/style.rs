//! Colours and sizes of the map. Cluster colours are the Okabe–Ito palette (safe for the common
//! forms of colour blindness, no red/green pairs), minus black and the dark blue that would
//! vanish on the dark background.

use tiny_skia::Color;

/// An opaque colour from 0xRRGGBB.
pub const fn rgb(hex: u32) -> [u8; 4] {
    [(hex >> 16) as u8, (hex >> 8) as u8, hex as u8, 255]
}

/// The map's background.
pub const BACKGROUND: [u8; 4] = rgb(0x0b1220);
/// Range rings and bearing spokes.
pub const GRID: [u8; 4] = rgb(0x334155);
/// Grid labels.
pub const LABEL: [u8; 4] = rgb(0x9fb0c6);
/// Particles of clusters below the minimum weight, and the sensor.
pub const HIDDEN: [u8; 4] = rgb(0x64748b);
/// The live sweep line.
pub const SWEEP: [u8; 4] = rgb(0x56b4e9);
/// Centroid outlines and weight labels.
pub const INK: [u8; 4] = rgb(0xf8fafc);
/// A simulated scene's true objects, drawn faintly under the map: a pale neutral no cluster uses.
pub const TRUTH: [u8; 4] = rgb(0xcbd5e1);

/// The objects that persist across sweeps: their rings, ids, trails and headings (a mint no
/// cluster uses).
pub const OBJECT: [u8; 4] = rgb(0x7ee8b5);

/// Colours for shown clusters, cycled by cluster id.
pub const PALETTE: [[u8; 4]; 6] = [
    rgb(0xe69f00), // orange
    rgb(0x56b4e9), // sky blue
    rgb(0xf0e442), // yellow
    rgb(0xcc79a7), // reddish purple
    rgb(0x009e73), // bluish green
    rgb(0xd55e00), // vermillion
];

/// The colour of a shown cluster.
pub fn cluster_colour(id: u32) -> [u8; 4] {
    PALETTE[(id.saturating_sub(1) as usize) % PALETTE.len()]
}

/// A tiny-skia colour from RGBA bytes with a separate opacity.
pub fn colour(c: [u8; 4], alpha: f32) -> Color {
    Color::from_rgba8(c[0], c[1], c[2], (alpha.clamp(0.0, 1.0) * 255.0).round() as u8)
}

/// Radius (CSS px) of a centroid disc: grows with the square root of the weight, so its area
/// is proportional to the particle count, up to a cap.
pub fn centroid_radius(weight: usize) -> f32 {
    (3.0 + 1.6 * (weight as f32).sqrt()).min(24.0)
}
