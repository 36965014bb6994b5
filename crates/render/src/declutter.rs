//! Which centroid labels a map writes. At the demo's defaults dozens of weight labels fell on
//! top of each other (issue 17); now a label is written only where no label placed before it
//! lies, the newest sweep's first and heavier clusters before lighter ones, so the labels
//! that remain are the ones that matter and each can be read.
//!
//! The canvas is cut into cells and a label takes the cells its box covers: one pass, a few
//! cells a label, however many clusters there are.

use sonarmap_core::analysis::Group;
use sonarmap_core::cluster::Cluster;

use crate::font::Anchor;
use crate::style;
use crate::view::View;
use crate::Mark;

/// Where a weight label starts (on its baseline), and its cap height.
fn label_anchor(view: &View, c: &Cluster) -> ((f32, f32), f32) {
    let (x, y) = view.to_px(c.centroid);
    let d = view.dpr;
    let r = style::centroid_radius(c.weight) * d;
    ((x + r + 3.0 * d, y - r * 0.4), 11.0 * d)
}

/// The ink width of the label `weight` at cap height `size`: its digits, each 5 units of the
/// stroke font's 6 (what [`font::text_width`] measures, without writing the number).
fn label_width(weight: usize, size: f32) -> f32 {
    let (mut digits, mut w) = (1.0f32, weight);
    while w >= 10 {
        digits += 1.0;
        w /= 10;
    }
    (5.0 * digits - 1.0) * size / 6.0
}

/// The weight labels of the shown clusters of `visible` that do not fall on one placed before,
/// pushed onto `out` (over every centroid, so each label written can be read).
#[inline(never)]
pub(crate) fn label_marks(view: &View, visible: &[(&Group, f32)], out: &mut Vec<Mark>) {
    let mut cells = Cells::new(view);
    for &(g, opacity) in visible.iter().rev() {
        // The heavier half first: clusters at least as heavy as the shown ones' mean, then the
        // rest (two passes rather than a sort: a stable sort is 6 kB of the page's module).
        let (n, total) = g.clusters.iter().filter(|c| c.shown).fold((0, 0), |(n, t), c| (n + 1, t + c.weight));
        let mean = total / usize::max(n, 1);
        for heavy in [true, false] {
            for c in g.clusters.iter().filter(|c| c.shown && (c.weight >= mean) == heavy) {
                if let Some((at, size)) = place(&mut cells, view, c) {
                    let text = c.weight.to_string();
                    out.push(Mark::Text { at, text, size, anchor: Anchor::Start, colour: style::INK, alpha: opacity });
                }
            }
        }
    }
}

/// Takes the cells of `c`'s label if they are free; returns its anchor and cap height if it did.
fn place(cells: &mut Cells, view: &View, c: &Cluster) -> Option<((f32, f32), f32)> {
    let ((x, y), size) = label_anchor(view, c);
    let (w, pad) = (label_width(c.weight, size), view.dpr);
    cells.take(x - pad, y - size - pad, x + w + pad, y + pad).then_some(((x, y), size))
}

/// The canvas in cells, each taken or free: 128 columns (a row is one `u128`, so a label's
/// test is a mask per row: no per-cell loops in the page's module), rows 6 px high.
struct Cells {
    cell_w: f32,
    cell_h: f32,
    rows: Vec<u128>,
}

impl Cells {
    fn new(view: &View) -> Cells {
        let cell_w = (view.width as f32 / 128.0).max(1.0);
        let cell_h = 6.0 * view.dpr;
        let rows = (view.height as f32 / cell_h) as usize + 1;
        Cells { cell_w, cell_h, rows: vec![0; rows] }
    }

    /// Takes the cells of the box `(x0, y0)`–`(x1, y1)` if they are all free and the box is on
    /// the canvas; returns whether it did.
    fn take(&mut self, x0: f32, y0: f32, x1: f32, y1: f32) -> bool {
        let n = self.rows.len();
        if !(x1 >= 0.0 && y1 >= 0.0 && x0 < 128.0 * self.cell_w && y0 < n as f32 * self.cell_h) {
            return false;
        }
        // Saturating casts: a box hanging over an edge is cut at it.
        let (c0, c1) = ((x0 / self.cell_w) as u32, ((x1 / self.cell_w) as u32).min(127));
        let (r0, r1) = ((y0 / self.cell_h) as usize, ((y1 / self.cell_h) as usize).min(n - 1));
        let mask = (u128::MAX >> (127 - (c1 - c0))) << c0;
        let rows = &mut self.rows[r0..=r1];
        let free = rows.iter().all(|r| r & mask == 0);
        if free {
            for r in rows {
                *r |= mask;
            }
        }
        free
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn label_widths_are_the_fonts() {
        for w in [0, 1, 9, 10, 99, 100, 12_345] {
            assert!((label_width(w, 11.0) - crate::font::text_width(&w.to_string(), 11.0)).abs() < 1e-3, "{w}");
        }
    }

    #[test]
    fn overlapping_boxes_are_refused_and_others_kept() {
        let view = View::fit(300, 200, 1.0, 100.0);
        let mut cells = Cells::new(&view);
        assert!(cells.take(10.0, 10.0, 30.0, 22.0));
        assert!(!cells.take(20.0, 15.0, 40.0, 27.0), "overlaps the first");
        assert!(cells.take(60.0, 10.0, 80.0, 22.0));
        assert!(!cells.take(-50.0, -50.0, -10.0, -10.0), "off the canvas");
        assert!(cells.take(290.0, 190.0, 320.0, 210.0), "partly on the canvas");
    }

    /// Many one-particle clusters side by side (the demo's speckle): their labels never
    /// overlap, the heaviest is always written, and every shown cluster keeps its disc.
    #[test]
    fn labels_never_overlap_and_the_heaviest_is_written() {
        use crate::{fit_view, marks, Layers, Mark};
        use sonarmap_core::analysis::{Analysis, Scope};
        use sonarmap_core::cluster::Params;
        use sonarmap_core::log::Log;
        // A wall of 12 readings, then 60 lone echoes alternating near and far (each its own
        // cluster at a 10 cm threshold), all within a few degrees.
        let mut text = String::new();
        for k in 0..12 {
            text.push_str(&format!("{},100\n", 60 + k));
        }
        for k in 0..60 {
            text.push_str(&format!("{:.1},{}\n", 72.0 + f64::from(k) * 0.5, if k % 2 == 0 { 60 } else { 80 }));
        }
        let a = Analysis::new(&Log::from_bytes(text.as_bytes()), Scope::PerSweep, Params::default()).expect("valid");
        let view = fit_view(&a, 600, 400, 1.0);
        let m = marks(&a, &view, Layers::default());
        let boxes: Vec<(f32, f32, f32, f32)> = m
            .iter()
            .filter_map(|k| match k {
                Mark::Text { at, text, size, .. } if !text.ends_with("cm") && !text.ends_with('°') => {
                    Some((at.0, at.1 - size, at.0 + crate::font::text_width(text, *size), at.1))
                }
                _ => None,
            })
            .collect();
        let clusters = a.groups()[0].clusters.len();
        assert!(clusters > 40, "{clusters}");
        assert!(boxes.len() < clusters / 2, "{} labels for {clusters} clusters", boxes.len());
        for (i, p) in boxes.iter().enumerate() {
            for q in &boxes[i + 1..] {
                assert!(p.2 <= q.0 || q.2 <= p.0 || p.3 <= q.1 || q.3 <= p.1, "{p:?} overlaps {q:?}");
            }
        }
        let heaviest = a.groups()[0].clusters.iter().map(|c| c.weight).max().expect("clusters");
        assert_eq!(heaviest, 12);
        assert!(m.iter().any(|k| matches!(k, Mark::Text { text, .. } if text == "12")));
        let centroids = |k: &Mark| match k {
            Mark::Discs { centres, outline: Some(_), .. } => centres.len(),
            _ => 0,
        };
        assert_eq!(m.iter().map(centroids).sum::<usize>(), clusters, "every centroid is drawn");
    }
}
