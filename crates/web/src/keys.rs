//! Keyboard shortcuts for every action, the help overlay that lists them (`?`), and projector
//! mode (`f`: full screen, large type, high contrast, bigger marks on the map).
//!
//! Each shortcut does what a control on the page does (clicks its button, steps its slider,
//! cycles its select), so a shortcut and the control can never behave differently. The one
//! table below drives both the key handling and the help overlay.

use std::cell::RefCell;
use std::rc::Rc;

use wasm_bindgen::JsCast;
use web_sys::{Element, HtmlElement, HtmlInputElement, HtmlSelectElement, KeyboardEvent};

use super::dom::{self, Listener};
use super::error::ShellError;
use super::Inner;
use sonarmap_core::numfmt::parse_f64;

/// How much bigger the map's marks and labels are in projector mode.
pub const PROJECTOR_INK: f32 = 1.6;

type Shared = Rc<RefCell<Inner>>;

/// What a shortcut does.
#[derive(Clone, Copy)]
enum Action {
    /// Clicks the element.
    Click(&'static str),
    /// Opens or closes a `<details>`.
    Toggle(&'static str),
    /// Steps a number or range input by this much (as if its arrows were used).
    Nudge(&'static str, f64),
    /// Selects the next option of a select.
    Cycle(&'static str),
    /// Shows or hides the help overlay.
    Help,
    /// Projector mode on or off.
    Projector,
}

/// The shortcuts: key, what the help overlay says, what it does.
const SHORTCUTS: &[(&str, &str, Action)] = &[
    ("?", "Show or hide this list of shortcuts", Action::Help),
    ("f", "Projector mode: full screen, large type, high contrast", Action::Projector),
    ("t", "Threshold 1 cm smaller", Action::Nudge("threshold-number", -1.0)),
    ("T", "Threshold 1 cm larger", Action::Nudge("threshold-number", 1.0)),
    ("w", "Minimum weight 1 smaller", Action::Nudge("min-weight-number", -1.0)),
    ("W", "Minimum weight 1 larger", Action::Nudge("min-weight-number", 1.0)),
    ("m", "Next clustering method", Action::Cycle("method")),
    ("a", "Next object estimate (mean, arc, beam)", Action::Cycle("estimate")),
    ("o", "Particles on or off", Action::Click("show-particles")),
    ("l", "Detection lines on or off", Action::Click("show-lines")),
    ("b", "Beam cone on or off", Action::Click("show-beam")),
    ("g", "Ground truth on or off (simulated rig)", Action::Click("show-truth")),
    ("[", "Previous sweep", Action::Nudge("timeline", -1.0)),
    ("]", "Next sweep", Action::Nudge("timeline", 1.0)),
    ("s", "Play or pause the timeline", Action::Click("play")),
    ("e", "Explain mode on or off", Action::Toggle("explain-panel")),
    (".", "Explain: next step", Action::Click("explain-step")),
    (",", "Explain: step back", Action::Click("explain-back")),
    ("p", "Explain: play or pause", Action::Click("explain-play")),
    ("r", "Reset the map's zoom and pan", Action::Click("reset-view")),
    ("c", "Next compare mode", Action::Cycle("compare-mode")),
    ("n", "Next simulated scene", Action::Cycle("scene-preset")),
    ("x", "Pause or resume the simulated rig", Action::Click("sim-pause")),
];

/// Keeps the key listener alive.
pub struct KeyWiring {
    _listeners: Vec<Listener>,
}

/// True when typing into this element should not trigger shortcuts.
fn is_typing(target: Option<web_sys::EventTarget>) -> bool {
    let Some(el) = target.and_then(|t| t.dyn_into::<Element>().ok()) else { return false };
    match el.tag_name().as_str() {
        "TEXTAREA" | "SELECT" => true,
        "INPUT" => {
            let kind = el.get_attribute("type").unwrap_or_default();
            !matches!(kind.as_str(), "range" | "checkbox" | "button" | "file")
        }
        _ => el.has_attribute("contenteditable"),
    }
}

fn run(inner: &Shared, root: &Element, action: Action) {
    match action {
        Action::Click(id) => {
            if let Some(el) = dom::find_optional::<HtmlElement>(root, id) {
                if !el.hidden() {
                    el.click();
                }
            }
        }
        Action::Toggle(id) => {
            if let Some(el) = dom::find_optional::<HtmlElement>(root, id) {
                if el.has_attribute("open") {
                    let _ = el.remove_attribute("open");
                } else {
                    let _ = el.set_attribute("open", "");
                }
            }
        }
        Action::Nudge(id, delta) => {
            if let Some(input) = dom::find_optional::<HtmlInputElement>(root, id) {
                let step = parse_f64(&input.step()).filter(|s| *s > 0.0).unwrap_or(1.0);
                let (min, max) = (parse_f64(&input.min()), parse_f64(&input.max()));
                let mut v = input.value_as_number() + delta * step.max(1.0);
                if let Some(min) = min {
                    v = v.max(min);
                }
                if let Some(max) = max {
                    v = v.min(max);
                }
                input.set_value_as_number(v);
                dispatch(&input, "input");
                dispatch(&input, "change");
            }
        }
        Action::Cycle(id) => {
            if let Some(select) = dom::find_optional::<HtmlSelectElement>(root, id) {
                let n = select.length();
                if n > 0 {
                    select.set_selected_index((select.selected_index() + 1).rem_euclid(n as i32));
                    dispatch(&select, "change");
                }
            }
        }
        Action::Help => {
            if let Some(help) = dom::find_optional::<HtmlElement>(root, "help") {
                help.set_hidden(!help.hidden());
                if !help.hidden() {
                    if let Some(close) = dom::find_optional::<HtmlElement>(root, "help-close") {
                        let _ = close.focus();
                    }
                }
            }
        }
        Action::Projector => set_projector(inner, !projector_on()),
    }
}

fn dispatch(target: &web_sys::EventTarget, kind: &str) {
    if let Ok(e) = web_sys::Event::new_with_event_init_dict(kind, &{
        let init = web_sys::EventInit::new();
        init.set_bubbles(true);
        init
    }) {
        let _ = target.dispatch_event(&e);
    }
}

fn projector_on() -> bool {
    dom::document().ok().and_then(|d| d.document_element()).is_some_and(|e| e.class_list().contains("projector"))
}

/// Turns projector mode on or off: the page's class, full screen, and the map's ink.
fn set_projector(inner: &Shared, on: bool) {
    let Ok(doc) = dom::document() else { return };
    if let Some(html) = doc.document_element() {
        let _ = if on { html.class_list().add_1("projector") } else { html.class_list().remove_1("projector") };
        // Full screen needs a user gesture and may be refused (or absent in a test): the mode
        // works in the window either way.
        if on {
            let _ = html.request_fullscreen();
        } else if doc.fullscreen_element().is_some() {
            doc.exit_fullscreen();
        }
    }
    if let Some(button) = doc.get_element_by_id("projector") {
        let _ = button.set_attribute("aria-pressed", if on { "true" } else { "false" });
    }
    let mut i = inner.borrow_mut();
    i.ink = if on { PROJECTOR_INK } else { 1.0 };
    let _ = i.redraw();
}

impl KeyWiring {
    /// Fills the help overlay's table and listens for the shortcuts on the document.
    pub fn bind(root: &Element, inner: &Shared) -> Result<KeyWiring, ShellError> {
        let doc = dom::document()?;
        let body: HtmlElement = dom::find(root, "help-keys")?;
        dom::clear(&body);
        for (key, what, _) in SHORTCUTS {
            let row = doc.create_element("tr").map_err(|_| ShellError::new("could not make a row"))?;
            let k = doc.create_element("th").map_err(|_| ShellError::new("could not make a cell"))?;
            let kbd = doc.create_element("kbd").map_err(|_| ShellError::new("could not make a cell"))?;
            kbd.set_text_content(Some(key));
            let _ = k.set_attribute("scope", "row");
            let _ = k.append_child(&kbd);
            let d = doc.create_element("td").map_err(|_| ShellError::new("could not make a cell"))?;
            d.set_text_content(Some(what));
            let _ = row.append_child(&k);
            let _ = row.append_child(&d);
            let _ = body.append_child(&row);
        }
        let mut l = Vec::new();
        {
            let (inner, root2) = (inner.clone(), root.clone());
            let target: web_sys::EventTarget = doc.clone().into();
            l.push(Listener::new(&target, "keydown", move |e| {
                let Some(k) = e.dyn_ref::<KeyboardEvent>() else { return };
                if k.ctrl_key() || k.meta_key() || k.alt_key() || k.default_prevented() {
                    return;
                }
                let key = k.key();
                if key == "Escape" {
                    if let Some(help) = dom::find_optional::<HtmlElement>(&root2, "help") {
                        help.set_hidden(true);
                    }
                    return;
                }
                if is_typing(e.target()) {
                    return;
                }
                if let Some((_, _, action)) = SHORTCUTS.iter().find(|(s, _, _)| *s == key) {
                    e.prevent_default();
                    run(&inner, &root2, *action);
                }
            })?);
        }
        for (id, action) in
            [("help-button", Action::Help), ("help-close", Action::Help), ("projector", Action::Projector)]
        {
            let el: HtmlElement = dom::find(root, id)?;
            let (inner, root2) = (inner.clone(), root.clone());
            l.push(Listener::new(&el, "click", move |_| run(&inner, &root2, action))?);
        }
        Ok(KeyWiring { _listeners: l })
    }
}
