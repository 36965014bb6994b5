//! Before / after and compare mode: a second map beside the first, at the same scale and centre
//! — the raw particles against the clustered map, or two parameter sets side by side. Both are
//! drawn in the map's one redraw, through the page's frame queue ([`super::frames`]).

use std::cell::RefCell;
use std::rc::Rc;

use tiny_skia::Pixmap;
use web_sys::{CanvasRenderingContext2d, Element, HtmlCanvasElement, HtmlElement, HtmlInputElement, HtmlSelectElement};

use super::dom::{self, Listener};
use super::error::ShellError;
use super::Inner;
use sonarmap_core::cluster::Params;

/// The second map and what it shows.
pub struct Compare {
    canvas: HtmlCanvasElement,
    ctx: CanvasRenderingContext2d,
    pixmap: Option<Pixmap>,
    buffer: Vec<u8>,
    /// `None`: off. `Some(None)`: before / after. `Some(Some(p))`: the current parameters against `p`.
    pub mode: Option<Option<Params>>,
    label_a: HtmlElement,
    label_b: HtmlElement,
    section: HtmlElement,
}

impl Compare {
    /// Draws both maps when comparing; returns false when off (the caller draws as usual).
    pub fn draw(
        &mut self,
        session: &sonarmap_state::session::Session,
        raster: &mut sonarmap_render::Rasterizer,
        main: &mut Pixmap,
        dpr: f32,
    ) -> Result<bool, ShellError> {
        let Some(other) = self.mode else {
            self.section.set_class_name("map");
            return Ok(false);
        };
        self.section.set_class_name("map comparing");
        let (w, h) = (main.width(), main.height());
        super::canvas::set_backing_size(&self.canvas, w, h);
        if self.pixmap.as_ref().map(|p| (p.width(), p.height())) != Some((w, h)) {
            self.pixmap = Pixmap::new(w, h);
        }
        let Some(b) = self.pixmap.as_mut() else { return Ok(false) };
        let (la, lb) =
            session.render_compare(raster, other, main, b, dpr).map_err(|e| ShellError::new(e.to_string()))?;
        super::canvas::blit(&self.ctx, b, &mut self.buffer)?;
        self.label_a.set_text_content(Some(&la));
        self.label_b.set_text_content(Some(&lb));
        Ok(true)
    }
}

/// Keeps the compare controls' listeners alive.
pub struct CompareWiring {
    _listeners: Vec<Listener>,
}

impl CompareWiring {
    /// Binds the compare controls under `root`; the second map goes into `inner`.
    pub fn bind(root: &Element, inner: &Rc<RefCell<Inner>>) -> Result<CompareWiring, ShellError> {
        let canvas: HtmlCanvasElement = dom::find(root, "map-b")?;
        let ctx = super::canvas::context_2d(&canvas)?;
        let mode: HtmlSelectElement = dom::find(root, "compare-mode")?;
        let threshold: HtmlInputElement = dom::find(root, "compare-threshold")?;
        let weight: HtmlInputElement = dom::find(root, "compare-min-weight")?;
        let params_box: HtmlElement = dom::find(root, "compare-params")?;
        let section: HtmlElement = dom::find(root, "map-section")?;
        let (label_a, label_b): (HtmlElement, HtmlElement) = (dom::find(root, "label-a")?, dom::find(root, "label-b")?);
        mode.set_value("off");
        params_box.set_hidden(true);
        inner.borrow_mut().compare =
            Some(Compare { canvas, ctx, pixmap: None, buffer: Vec::new(), mode: None, label_a, label_b, section });
        let error: Option<HtmlElement> = dom::find_optional(root, "error");
        let mut l = Vec::new();
        for target in [mode.clone().into(), threshold.clone().into(), weight.clone().into()] {
            let target: web_sys::EventTarget = target;
            let (inner, mode, threshold, weight, params_box, error) =
                (inner.clone(), mode.clone(), threshold.clone(), weight.clone(), params_box.clone(), error.clone());
            l.push(Listener::new(&target, "change", move |_| {
                let mut i = inner.borrow_mut();
                let chosen = match mode.value().as_str() {
                    "before-after" => Ok(Some(None)),
                    "params" => sonarmap_state::session::threshold_from_control(threshold.value_as_number())
                        .and_then(|t| {
                            sonarmap_state::session::min_weight_from_control(weight.value_as_number()).map(|w| (t, w))
                        })
                        .and_then(|(t, w)| {
                            i.session
                                .params()
                                .with_threshold(t)
                                .and_then(|p| p.with_min_weight(w))
                                .map_err(|e| e.to_string())
                        })
                        .map(|p| Some(Some(p))),
                    _ => Ok(None),
                };
                params_box.set_hidden(mode.value() != "params");
                match chosen {
                    Ok(m) => {
                        if let Some(c) = i.compare.as_mut() {
                            c.mode = m;
                        }
                        let drawn = i.redraw().map_err(|e| e.to_string());
                        drop(i);
                        super::controls::show_error(&error, drawn.err());
                    }
                    Err(msg) => {
                        if let Some(e) = &error {
                            e.set_text_content(Some(&format!("Compare: {msg}")));
                            e.set_hidden(false);
                        }
                    }
                }
            })?);
        }
        Ok(CompareWiring { _listeners: l })
    }
}
