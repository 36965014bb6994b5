//! Inspecting the map: hover or tap a centroid to highlight its particles and read its numbers,
//! click a table row to find it on the map, pan with a drag, zoom with the wheel or a pinch,
//! reset, and read the cursor's position in cm; drag a stop's estimated vantage point to nudge
//! its pose (Estimate poses, [`super::stops`]: the map fuses again at once). A pointer gives
//! many events per frame: the map is drawn again through the page's frame queue
//! ([`super::frames`]), at most once per frame.

use std::cell::RefCell;
use std::rc::Rc;

use wasm_bindgen::JsCast;
use web_sys::{Element, HtmlButtonElement, HtmlElement, MouseEvent, PointerEvent, WheelEvent};

use super::dom::{self, Listener};
use super::error::ShellError;
use super::Inner;
use sonarmap_core::analysis::SweepLabel;
use sonarmap_core::geometry::Point;

/// Keeps the listeners alive.
pub struct InspectWiring {
    _listeners: Vec<Listener>,
}

/// Pointers currently down on the canvas: (id, last position in device px), one entry per id.
/// A list, not a map: a few fingers at most, and a HashMap (hashbrown, its hasher and random keys) cost the page 1.3 kB gzipped.
type Pointers = Rc<RefCell<Vec<(i32, (f32, f32))>>>;

/// Where an event is on the canvas, in device pixels.
fn at(inner: &Inner, e: &MouseEvent) -> (f32, f32) {
    (e.offset_x() as f32 * inner.dpr, e.offset_y() as f32 * inner.dpr)
}

/// Reads a table row's sweep label back.
pub fn parse_label(s: &str) -> Option<SweepLabel> {
    match s {
        "all" => Some(SweepLabel::All),
        _ => match s.split_once('-') {
            Some((a, b)) => Some(SweepLabel::Range(a.parse().ok()?, b.parse().ok()?)),
            None => s.parse::<usize>().ok().filter(|&n| n >= 1).map(|n| SweepLabel::Index(n - 1)),
        },
    }
}

/// Shows the highlighted cluster's numbers on the card, or hides it.
fn show_card(card: &HtmlElement, inner: &Inner) {
    match inner.session.card() {
        Some(text) => {
            card.set_text_content(Some(&text));
            card.set_hidden(false);
        }
        None => card.set_hidden(true),
    }
}

/// The pointer `e` moved over the map: drags a scene object (the editor), pans with one pointer
/// down, zooms with two (a pinch), or hovers (highlight, beam cone, card); writes the cursor's
/// position. True when the picture changed and needs drawing.
fn pointer_moved(
    inner: &Rc<RefCell<Inner>>,
    e: &PointerEvent,
    pointers: &Pointers,
    card: &HtmlElement,
    position: &HtmlElement,
) -> bool {
    let mut i = inner.borrow_mut();
    let p = at(&i, e);
    let (w, h, dpr) = (i.canvas.width(), i.canvas.height(), i.map_dpr());
    if let Some((object, last)) = i.dragging {
        let cm = i.session.view(w, h, dpr).to_cm(p.0, p.1);
        i.dragging = Some((object, cm));
        drop(i);
        super::sim::drag(inner, object, cm.x - last.x, cm.y - last.y);
        return false;
    }
    if let Some((stop, last)) = i.stop_drag {
        let cm = i.session.view(w, h, dpr).to_cm(p.0, p.1);
        i.stop_drag = Some((stop, cm));
        return i.session.nudge_stop(stop, cm.x - last.x, cm.y - last.y).is_ok();
    }
    let down = pointers.borrow().clone();
    // A big map takes a while to draw: only what changes the picture redraws it.
    let mut changed = true;
    match down.len() {
        1 if down[0].0 == e.pointer_id() => {
            let (px, py) = down[0].1;
            i.session.pan_by(w, h, dpr, p.0 - px, p.1 - py);
        }
        2 => {
            // A pinch: zoom by how much the two fingers' distance changed.
            let other = down.iter().find(|(k, _)| *k != e.pointer_id()).map(|(_, v)| *v);
            let me = down.iter().find(|(k, _)| *k == e.pointer_id()).map(|(_, v)| *v);
            if let (Some(o), Some(m)) = (other, me) {
                let before = ((m.0 - o.0).powi(2) + (m.1 - o.1).powi(2)).sqrt();
                let after = ((p.0 - o.0).powi(2) + (p.1 - o.1).powi(2)).sqrt();
                if before > 1.0 {
                    let mid = ((p.0 + o.0) / 2.0, (p.1 + o.1) / 2.0);
                    i.session.zoom_at(w, h, dpr, f64::from(after / before), mid.0, mid.1);
                }
            }
        }
        _ => {
            let view = i.session.view(w, h, dpr);
            let hit = i.session.hit(&view, p.0, p.1);
            let highlight_changed = i.session.layers().highlight != hit;
            i.session.set_highlight(hit);
            let beam_changed = i.session.hover_beam(&view, p.0, p.1);
            changed = highlight_changed || beam_changed;
            if highlight_changed {
                show_card(card, &i);
            }
        }
    }
    if let Some(slot) = pointers.borrow_mut().iter_mut().find(|(k, _)| *k == e.pointer_id()) {
        slot.1 = p;
    }
    let cm: Point = i.session.view(w, h, dpr).to_cm(p.0, p.1);
    position.set_text_content(Some(&format!(
        "cursor: x {} cm, y {} cm · zoom {}×",
        sonarmap_core::numfmt::floatfmt::fixed(cm.x, 1),
        sonarmap_core::numfmt::floatfmt::fixed(cm.y, 1),
        sonarmap_core::numfmt::floatfmt::fixed(i.session.zoom(), 2)
    )));
    changed
}

impl InspectWiring {
    /// Binds the canvas, the card and the table under `root`.
    pub fn bind(root: &Element, inner: &Rc<RefCell<Inner>>) -> Result<InspectWiring, ShellError> {
        let canvas: HtmlElement = dom::find(root, "map")?;
        let card: HtmlElement = dom::find(root, "card")?;
        let position: HtmlElement = dom::find(root, "cursor-pos")?;
        let reset: HtmlButtonElement = dom::find(root, "reset-view")?;
        let body: HtmlElement = dom::find(root, "clusters-body")?;
        let pointers: Pointers = Rc::default();
        let mut l = Vec::new();

        let show = {
            let card = card.clone();
            move |inner: &Inner| show_card(&card, inner)
        };
        {
            let (inner, pointers, position, card) = (inner.clone(), pointers.clone(), position.clone(), card.clone());
            l.push(Listener::new(&canvas, "pointermove", move |e| {
                let Some(e) = e.dyn_ref::<PointerEvent>() else { return };
                if pointer_moved(&inner, e, &pointers, &card, &position) {
                    let _ = inner.borrow_mut().redraw();
                }
            })?);
        }
        {
            let (inner, pointers, canvas2, show) = (inner.clone(), pointers.clone(), canvas.clone(), show.clone());
            l.push(Listener::new(&canvas, "pointerdown", move |e| {
                let Some(e) = e.dyn_ref::<PointerEvent>() else { return };
                let mut i = inner.borrow_mut();
                let p = at(&i, e);
                let _ = canvas2.set_pointer_capture(e.pointer_id());
                let id = e.pointer_id();
                let mut down = pointers.borrow_mut();
                down.retain(|(k, _)| *k != id);
                down.push((id, p));
                drop(down);
                // A tap selects, as hovering does with a mouse.
                let view = i.session.view(i.canvas.width(), i.canvas.height(), i.map_dpr());
                if let Some((object, speed)) = i.walk_to.take() {
                    // "Walk to…": this click is where the picked object walks to.
                    drop(i);
                    super::sim::walk(&inner, object, view.to_cm(p.0, p.1), speed);
                    return;
                }
                if i.editing {
                    // The scene editor: an object under the pointer is picked and dragged.
                    let cm = view.to_cm(p.0, p.1);
                    let within = f64::from(10.0 * view.dpr / view.px_per_cm);
                    drop(i);
                    let picked = super::sim::pick(&inner, cm, within);
                    let mut i = inner.borrow_mut();
                    i.selected = picked;
                    i.dragging = picked.map(|k| (k, cm));
                    return;
                }
                // A stop's vantage point under the pointer is dragged, not the map.
                i.stop_drag = i.session.stop_at(&view, p.0, p.1).map(|k| (k, view.to_cm(p.0, p.1)));
                if i.stop_drag.is_some() {
                    return;
                }
                if let Some(hit) = i.session.hit(&view, p.0, p.1) {
                    i.session.set_highlight(Some(hit));
                    show(&i);
                    let _ = i.redraw();
                }
            })?);
        }
        for kind in ["pointerup", "pointercancel", "pointerleave"] {
            let (pointers, inner) = (pointers.clone(), inner.clone());
            l.push(Listener::new(&canvas, kind, move |e| {
                if let Some(e) = e.dyn_ref::<PointerEvent>() {
                    let id = e.pointer_id();
                    pointers.borrow_mut().retain(|(k, _)| *k != id);
                }
                let mut i = inner.borrow_mut();
                (i.dragging, i.stop_drag) = (None, None);
            })?);
        }
        {
            let inner = inner.clone();
            l.push(Listener::new(&canvas, "wheel", move |e| {
                let Some(w) = e.dyn_ref::<WheelEvent>() else { return };
                e.prevent_default();
                let mut i = inner.borrow_mut();
                if let Some(object) = i.selected.filter(|_| i.editing) {
                    // The scene editor: the wheel resizes the picked object.
                    drop(i);
                    super::sim::scale(&inner, object, (-w.delta_y() * 0.0015).exp());
                    return;
                }
                let p = at(&i, w);
                let factor = (-w.delta_y() * 0.0015).exp();
                let (cw, ch, dpr) = (i.canvas.width(), i.canvas.height(), i.map_dpr());
                i.session.zoom_at(cw, ch, dpr, factor, p.0, p.1);
                let _ = i.redraw();
            })?);
        }
        {
            let inner = inner.clone();
            l.push(Listener::new(&reset, "click", move |_| {
                let mut i = inner.borrow_mut();
                i.session.reset_view();
                let _ = i.redraw();
            })?);
        }
        {
            // Clicking a table row, or Enter or Space on it, finds its cluster on the map.
            let pick = Rc::new(move |inner: &Rc<RefCell<Inner>>, e: &web_sys::Event| -> bool {
                let row = e
                    .target()
                    .and_then(|t| t.dyn_into::<Element>().ok())
                    .and_then(|el| el.closest("tr").ok().flatten());
                let Some(row) = row else { return false };
                let label = row.get_attribute("data-sweep").and_then(|s| parse_label(&s));
                let id = row.get_attribute("data-cluster").and_then(|s| s.parse::<u32>().ok());
                let (Some(label), Some(id)) = (label, id) else { return false };
                let mut i = inner.borrow_mut();
                i.session.set_highlight(Some((label, id)));
                show(&i);
                let _ = i.redraw();
                true
            });
            let (inner2, pick2) = (inner.clone(), pick.clone());
            l.push(Listener::new(&body, "click", move |e| {
                pick2(&inner2, &e);
            })?);
            if let Some(scroll) = dom::find_optional::<Element>(root, "clusters-box") {
                let inner = inner.clone();
                l.push(Listener::new(&scroll, "scroll", move |_| inner.borrow_mut().table_scrolled())?);
            }
            let inner = inner.clone();
            l.push(Listener::new(&body, "keydown", move |e| {
                let key = e.dyn_ref::<web_sys::KeyboardEvent>().map(|k| k.key()).unwrap_or_default();
                if (key == "Enter" || key == " ") && pick(&inner, &e) {
                    e.prevent_default();
                }
            })?);
        }
        Ok(InspectWiring { _listeners: l })
    }
}
