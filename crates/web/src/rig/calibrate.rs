//! Calibrate…: click an object on the map, type its true distance, Add; repeat for a second
//! one; Apply. The fit is the core's (`Session::fit_calibration`, the same as `sonarmap
//! calibrate` with those targets); Apply writes it into the decoder's range fields, whose own
//! change listeners ([`super::decoder`]) keep it as the preference and decode the file again.
//! One listener serves the panel's buttons (by id), one the map: the page's weight is tight.

use std::cell::RefCell;
use std::rc::Rc;

use wasm_bindgen::JsCast;
use web_sys::{Element, HtmlElement, HtmlInputElement};

use super::Shared;
use crate::dom::{self, Listener};
use crate::error::ShellError;
use sonarmap_core::calibrate::Target;
use sonarmap_core::numfmt::fmt_num;
use sonarmap_state::session::Pick;

/// The flow: the object clicked last, and the targets added.
#[derive(Default)]
struct Flow {
    pick: Option<Pick>,
    targets: Vec<Target>,
}

/// Binds Calibrate… under `root`, if the page has it.
pub(super) fn bind(root: &Element, inner: &Shared, l: &mut Vec<Listener>) -> Result<(), ShellError> {
    let Some(panel) = dom::find_optional::<HtmlElement>(root, "calibrate-panel") else { return Ok(()) };
    let text: HtmlElement = dom::find(root, "calibrate-text")?;
    let list: HtmlElement = dom::find(root, "calibrate-list")?;
    let distance: HtmlInputElement = dom::find(root, "calibrate-distance")?;
    let fields: [HtmlInputElement; 2] = [dom::find(root, "dec-range-scale")?, dom::find(root, "dec-range-offset")?];
    let canvas: HtmlElement = dom::find(root, "map")?;
    let open: HtmlElement = dom::find(root, "calibrate")?;
    let flow: Rc<RefCell<Flow>> = Rc::default();
    let say = move |t: &str| text.set_text_content(Some(t));
    {
        let (panel, flow, say, list) = (panel.clone(), flow.clone(), say.clone(), list.clone());
        l.push(Listener::new(&open, "click", move |_| {
            *flow.borrow_mut() = Flow::default();
            list.set_text_content(None);
            say("Click an object whose distance you measured (sensor to its nearest surface).");
            panel.set_hidden(false);
        })?);
    }
    {
        let (panel, flow, say, inner) = (panel.clone(), flow.clone(), say.clone(), inner.clone());
        l.push(Listener::new(&canvas, "click", move |_| {
            if panel.hidden() {
                return;
            }
            let pick = inner.borrow().session.calibration_pick();
            flow.borrow_mut().pick = pick;
            match pick {
                Some(k) => say(&format!(
                    "Cluster {} at {}°, measured {} cm: type its true distance, then Add.",
                    k.cluster,
                    fmt_num(k.bearing_deg, 1),
                    fmt_num(k.measured_cm, 1)
                )),
                None => say("No object there: point at a cluster's centroid and click."),
            }
        })?);
    }
    let (target_panel, inner) = (panel.clone(), inner.clone());
    l.push(Listener::new(&target_panel, "click", move |e| {
        let id = e.target().and_then(|t| t.dyn_into::<Element>().ok()).map(|t| t.id()).unwrap_or_default();
        let mut f = flow.borrow_mut();
        match id.as_str() {
            "calibrate-add" => {
                let Some(k) = f.pick else { return say("Click an object on the map first.") };
                match Target::parse(&format!(
                    "{}@{}",
                    distance.value(),
                    sonarmap_core::numfmt::floatfmt::shortest(k.bearing_deg)
                )) {
                    Ok(t) => {
                        f.targets.push(t);
                        f.pick = None;
                        let item = format!("{} cm at {}°\n", fmt_num(t.range_cm, 1), fmt_num(k.bearing_deg, 1));
                        list.set_text_content(Some(&(list.text_content().unwrap_or_default() + &item)));
                        distance.set_value("");
                        say("Added. Click another object at another distance (it fits an offset too), or Apply.");
                    }
                    Err(_) => say("Type the true distance in cm, a number above 0."),
                }
            }
            "calibrate-apply" => {
                // The fit first, the session let go: the fields' change listeners borrow it.
                let fit = inner.borrow().session.fit_calibration(&f.targets);
                drop(f);
                apply(fit, &fields, &say);
            }
            "calibrate-close" => panel.set_hidden(true),
            _ => {}
        }
    })?);
    Ok(())
}

/// Says the fit (or why there is none) and writes it into the decoder's range fields.
fn apply(
    fit: Result<sonarmap_core::calibrate::Calibration, sonarmap_core::calibrate::CalibrationError>,
    fields: &[HtmlInputElement; 2],
    say: &dyn Fn(&str),
) {
    match fit {
        Ok(c) => {
            let (s, o) = (fmt_num(c.range.scale, 6), fmt_num(c.range.offset_cm, 3));
            say(&format!("Applied (residual {} cm): --range-scale {s} --range-offset {o}", fmt_num(c.rms_cm, 2)));
            for (field, v) in fields.iter().zip([s, o]) {
                field.set_value(&v);
                if let Ok(e) = web_sys::Event::new("change") {
                    let _ = field.dispatch_event(&e);
                }
            }
        }
        Err(e) => say(&e.to_string()),
    }
}
