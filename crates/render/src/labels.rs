//! Which centroids' weights a map writes. With every sweep shown, hundreds of sweeps' labels fall
//! on one another at the same few places: a blot no one can read, which cost a frame a fifth of
//! its time. A sweep's label is written unless it would overlap a written label of a newer sweep
//! (a sweep's own labels are all written, as a map of one sweep always had them), nor one whose
//! box lies off the canvas.

/// A label's box in device px: left, top, right, bottom.
pub(crate) type LabelBox = [f32; 4];

/// Side of the cells a written label takes, device px: a label takes every cell its box
/// touches, and overlaps the labels of the cells it would take.
const CELL: f32 = 4.0;

/// Of the label boxes of each sweep (oldest sweep first, as drawn), which are written on a
/// `width` × `height` canvas, in that order: those on it that overlap no written label of a
/// newer sweep.
pub(crate) fn written(sweeps: &[Vec<LabelBox>], width: u32, height: u32) -> Vec<bool> {
    let (w, h) = (width as f32, height as f32);
    let cols = (w / CELL).ceil().max(1.0) as usize;
    let rows = (h / CELL).ceil().max(1.0) as usize;
    let mut taken = vec![false; cols * rows];
    // The cells a box touches, as the range of each of its rows' cells.
    let cells = |b: &LabelBox| {
        let cell = |v: f32, n: usize| ((v / CELL).max(0.0) as usize).min(n - 1);
        let (c0, c1) = (cell(b[0], cols), cell(b[2], cols));
        (cell(b[1], rows)..=cell(b[3], rows)).map(move |r| r * cols + c0..=r * cols + c1)
    };
    let mut out = vec![false; sweeps.iter().map(Vec::len).sum()];
    let mut end = out.len();
    for boxes in sweeps.iter().rev() {
        let start = end - boxes.len();
        for (b, keep) in boxes.iter().zip(&mut out[start..end]) {
            let on = b.iter().all(|v| v.is_finite()) && b[0] < w && b[2] > 0.0 && b[1] < h && b[3] > 0.0;
            *keep = on && !cells(b).any(|row| taken[row].contains(&true));
        }
        for (b, _) in boxes.iter().zip(&out[start..end]).filter(|(_, k)| **k) {
            for row in cells(b) {
                taken[row].fill(true);
            }
        }
        end = start;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn newer_labels_hide_the_older_ones_they_overlap() {
        let a = [10.0, 10.0, 30.0, 20.0];
        let near = [26.0, 16.0, 45.0, 25.0];
        let apart = [100.0, 30.0, 120.0, 40.0];
        let off = [-40.0, 10.0, -20.0, 20.0];
        // Oldest first: the oldest sweep's `a` is under the newest's `near`; `apart` is clear.
        let sweeps = vec![vec![a, apart, off], vec![], vec![near, a]];
        assert_eq!(written(&sweeps, 200, 100), vec![false, true, false, true, true]);
        // At the canvas's edge.
        let wide = [0.0, 0.0, 200.0, 100.0];
        assert_eq!(written(&[vec![apart], vec![wide]], 200, 100), vec![false, true]);
    }
}
