//! A whole frame moved and scaled to another view of the same map: what the page shows while a
//! zoom or a pan runs faster than whole frames of a large map can be drawn (a whole frame of a
//! hundred thousand particles takes two or three frames' time). Each pixel takes the old frame's
//! pixel nearest the same point of the sensor's frame, or the background beyond the old frame;
//! nothing is drawn, so it costs a copy of the canvas. The page draws the whole frame again when
//! the gesture rests, so what stays on screen is always a whole frame.

use tiny_skia::Pixmap;

use crate::{style, View};

/// Fills `to` (a frame of `to_view`) from `from`, a whole frame of `from_view`: the same map in
/// another zoom and pan (the same pixel ratio). Where the views are the same, `to` is a copy.
pub fn reproject(from: &Pixmap, from_view: &View, to: &mut Pixmap, to_view: &View) {
    let (fw, fh) = (from.width() as i64, from.height() as i64);
    let tw = to.width() as usize;
    let scale = f64::from(from_view.px_per_cm) / f64::from(to_view.px_per_cm);
    // Where a pixel centre of `to` lands on `from`, on each axis.
    let source = |at: usize, to_origin: f32, from_origin: f32| {
        let p = f64::from(from_origin) + (at as f64 + 0.5 - f64::from(to_origin)) * scale;
        if p.is_finite() {
            p.floor() as i64
        } else {
            -1
        }
    };
    let columns: Vec<Option<usize>> = (0..tw)
        .map(|x| Some(source(x, to_view.origin.0, from_view.origin.0)).filter(|u| (0..fw).contains(u)))
        .map(|u| u.map(|u| u as usize * 4))
        .collect();
    let b = style::BACKGROUND;
    let background = [b[0], b[1], b[2], 255];
    let src = from.data();
    for (y, row) in to.data_mut().chunks_exact_mut(tw * 4).enumerate() {
        let v = source(y, to_view.origin.1, from_view.origin.1);
        let Some(line) = (0..fh).contains(&v).then(|| &src[v as usize * fw as usize * 4..][..fw as usize * 4]) else {
            for px in row.chunks_exact_mut(4) {
                px.copy_from_slice(&background);
            }
            continue;
        };
        for (px, u) in row.chunks_exact_mut(4).zip(&columns) {
            match u {
                Some(u) => px.copy_from_slice(&line[*u..*u + 4]),
                None => px.copy_from_slice(&background),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ViewAdjust;

    fn frame(view: &View) -> Pixmap {
        let mut pm = Pixmap::new(view.width, view.height).expect("size");
        for (k, px) in pm.data_mut().chunks_exact_mut(4).enumerate() {
            px.copy_from_slice(&[(k % 251) as u8, (k / 7 % 253) as u8, (k % 13) as u8, 255]);
        }
        pm
    }

    #[test]
    fn a_frame_reprojected_to_its_own_view_is_itself_and_a_pan_shifts_it() {
        // The sensor on a whole pixel, so whole-pixel pans and a zoom about it sample exactly.
        let base = View { origin: (60.0, 70.0), ..View::fit(120, 80, 1.0, 200.0) };
        let from = frame(&base);
        let mut to = Pixmap::new(120, 80).expect("size");
        reproject(&from, &base, &mut to, &base);
        assert!(to.data() == from.data());
        // Panned by whole pixels: the frame moved, the background where it uncovered the canvas.
        let k = f64::from(base.px_per_cm);
        let panned = ViewAdjust { zoom: 1.0, pan_cm: (-10.0 / k, 4.0 / k) }.apply(&base);
        reproject(&from, &base, &mut to, &panned);
        let at = |pm: &Pixmap, x: u32, y: u32| pm.pixel(x, y).map(|p| [p.red(), p.green(), p.blue()]);
        assert_eq!(at(&to, 50, 30), at(&from, 40, 26));
        assert_eq!(at(&to, 3, 30), Some([style::BACKGROUND[0], style::BACKGROUND[1], style::BACKGROUND[2]]));
        // Zoomed in twice about the sensor: each old pixel covers two by two.
        let zoomed = ViewAdjust { zoom: 2.0, pan_cm: (0.0, 0.0) }.apply(&base);
        reproject(&from, &base, &mut to, &zoomed);
        let (ox, oy) = (base.origin.0 as u32, base.origin.1 as u32);
        assert_eq!(at(&to, ox + 10, oy - 10), at(&from, ox + 5, oy - 5));
        assert_eq!(at(&to, ox + 11, oy - 9), at(&from, ox + 5, oy - 5));
    }
}
