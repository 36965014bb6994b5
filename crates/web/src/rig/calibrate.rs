//! Calibrate…: click an object on the map, type its true distance, repeat for a second one,
//! apply. The fit is the core's (`Session::fit_calibration`, the same as `sonarmap calibrate`
//! with those targets); applying writes it into the decoder's range fields, whose own change
//! listeners ([`super::decoder`]) keep it as the preference and decode the file again.

use std::cell::RefCell;
use std::rc::Rc;

use web_sys::{Element, HtmlButtonElement, HtmlElement, HtmlInputElement};

use super::Shared;
use crate::dom::{self, Listener};
use crate::error::ShellError;
use sonarmap_core::calibrate::Target;
use sonarmap_core::numfmt::fmt_num;
use sonarmap_state::session::Pick;

/// The flow's state: the object clicked last, and the targets added.
#[derive(Default)]
struct Flow {
    pick: Option<Pick>,
    targets: Vec<Target>,
}

/// The panel's elements.
#[derive(Clone)]
struct Panel {
    panel: HtmlElement,
    text: HtmlElement,
    list: HtmlElement,
    distance: HtmlInputElement,
    add: HtmlButtonElement,
    apply: HtmlButtonElement,
}

impl Panel {
    fn say(&self, text: &str) {
        self.text.set_text_content(Some(text));
    }
}

/// Binds Calibrate… under `root`, if the page has it.
pub(super) fn bind(root: &Element, inner: &Shared, l: &mut Vec<Listener>) -> Result<(), ShellError> {
    let Some(open) = dom::find_optional::<HtmlButtonElement>(root, "calibrate") else { return Ok(()) };
    let p = Panel {
        panel: dom::find(root, "calibrate-panel")?,
        text: dom::find(root, "calibrate-text")?,
        list: dom::find(root, "calibrate-list")?,
        distance: dom::find(root, "calibrate-distance")?,
        add: dom::find(root, "calibrate-add")?,
        apply: dom::find(root, "calibrate-apply")?,
    };
    let close: HtmlButtonElement = dom::find(root, "calibrate-close")?;
    let canvas: HtmlElement = dom::find(root, "map")?;
    let fields: [HtmlInputElement; 2] = [dom::find(root, "dec-range-scale")?, dom::find(root, "dec-range-offset")?];
    let flow: Rc<RefCell<Flow>> = Rc::default();
    {
        let (p, flow) = (p.clone(), flow.clone());
        l.push(Listener::new(&open, "click", move |_| {
            *flow.borrow_mut() = Flow::default();
            p.list.set_text_content(None);
            p.add.set_disabled(true);
            p.apply.set_disabled(true);
            p.say("Click an object on the map whose distance you measured (sensor to its nearest surface).");
            p.panel.set_hidden(false);
        })?);
    }
    {
        let (p, flow, inner) = (p.clone(), flow.clone(), inner.clone());
        l.push(Listener::new(&canvas, "click", move |_| {
            if p.panel.hidden() {
                return;
            }
            let pick = inner.borrow().session.calibration_pick();
            flow.borrow_mut().pick = pick;
            p.add.set_disabled(pick.is_none());
            match pick {
                Some(k) => {
                    p.say(&format!(
                        "Cluster {} at {}°, measured {} cm: type its true distance, then Add.",
                        k.cluster,
                        fmt_num(k.bearing_deg, 1),
                        fmt_num(k.measured_cm, 1)
                    ));
                    let _ = p.distance.focus();
                }
                None => p.say("No object there: point at a cluster's centroid (it rings) and click."),
            }
        })?);
    }
    {
        let (p, flow) = (p.clone(), flow.clone());
        l.push(Listener::new(&p.add.clone(), "click", move |_| {
            let mut f = flow.borrow_mut();
            let Some(k) = f.pick.take() else { return };
            let typed = p.distance.value();
            match Target::parse(&format!("{typed}@{}", k.bearing_deg)) {
                Ok(t) => {
                    f.targets.push(t);
                    let item = format!(
                        "{} cm at {}° (measured {} cm)\n",
                        fmt_num(t.range_cm, 1),
                        fmt_num(k.bearing_deg, 1),
                        fmt_num(k.measured_cm, 1)
                    );
                    let list = p.list.text_content().unwrap_or_default();
                    p.list.set_text_content(Some(&(list + &item)));
                    p.add.set_disabled(true);
                    p.apply.set_disabled(false);
                    p.distance.set_value("");
                    p.say("Added. Click a second object at another distance (it fits an offset too), or Apply.");
                }
                Err(_) => {
                    f.pick = Some(k);
                    p.say("Type the true distance in cm, a number above 0.");
                }
            }
        })?);
    }
    {
        let (p, flow, inner) = (p.clone(), flow.clone(), inner.clone());
        l.push(Listener::new(&p.apply.clone(), "click", move |_| {
            let fit = inner.borrow().session.fit_calibration(&flow.borrow().targets);
            match fit {
                Ok(c) => {
                    let values = [fmt_num(c.range.scale, 6), fmt_num(c.range.offset_cm, 3)];
                    p.say(&format!(
                        "Applied: range × {} + {} cm (residual {} cm). The CLI's options: --range-scale {} --range-offset {}",
                        values[0],
                        values[1],
                        fmt_num(c.rms_cm, 2),
                        values[0],
                        values[1]
                    ));
                    p.apply.set_disabled(true);
                    for (field, v) in fields.iter().zip(values) {
                        field.set_value(&v);
                        if let Ok(e) = web_sys::Event::new("change") {
                            let _ = field.dispatch_event(&e);
                        }
                    }
                }
                Err(e) => p.say(&e.to_string()),
            }
        })?);
    }
    let panel = p.panel.clone();
    l.push(Listener::new(&close, "click", move |_| panel.set_hidden(true))?);
    Ok(())
}
