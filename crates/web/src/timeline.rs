//! The Timeline panel: a scrubber over the log's sweeps with Play/Pause, the view mode (one
//! sweep at a time, or a range of sweeps accumulated in the world frame), the density rule, and
//! poses set by hand for ranges of sweeps, and the poses estimated from the sweeps (`stops`).

use std::cell::{Cell, RefCell};
use std::rc::{Rc, Weak};

use wasm_bindgen::closure::Closure;
use wasm_bindgen::JsCast;
use web_sys::{Element, HtmlButtonElement, HtmlElement, HtmlInputElement, HtmlSelectElement};

use super::dom::{self, Listener};
use super::error::ShellError;
use super::Inner;
use sonarmap_core::pose::{Pose, PoseSpan};
use sonarmap_state::session::Choice;

/// Milliseconds per sweep when the log has no times.
const DEFAULT_SWEEP_MS: f64 = 1000.0;

/// The panel's elements that the rest of the page updates.
#[derive(Clone)]
pub struct TimelineView {
    pub scrubber: HtmlInputElement,
    pub label: HtmlElement,
    pub play: HtmlButtonElement,
    pub poses: HtmlElement,
    /// The view mode (each sweep, or accumulated), kept in step with the session: a new source
    /// starts sweep by sweep, a session file may start accumulated.
    pub mode: HtmlSelectElement,
    /// Open the whole recording: shown when a live source's older sweeps are only in its
    /// recording (the rig panel binds it).
    pub whole: HtmlElement,
    /// The poses estimated from the sweeps (`stops`), when the page has the list.
    pub stops: Option<super::stops::StopsView>,
}

impl TimelineView {
    /// Brings the scrubber, its label and the pose list up to date with the session.
    pub fn update(&self, session: &sonarmap_state::session::Session) {
        let n = session.sweep_count().max(1);
        let first = session.first_kept_sweep();
        self.scrubber.set_min(&first.to_string());
        self.scrubber.set_max(&n.to_string());
        let at = session.cursor().unwrap_or(n);
        self.scrubber.set_value_as_number(at as f64);
        let follow = if session.cursor().is_none() { " (newest)" } else { "" };
        self.label.set_text_content(Some(&format!("Sweep {at} of {n}{follow}")));
        // The sweeps before the first kept are in the recording (the button says so): a rig's
        // is stored in the browser and opens whole; the simulated rig's downloads whole.
        self.whole.set_hidden(first == 1 || !session.is_rig());
        let mode = if session.analysis().scope().accumulates() { "accumulate" } else { "sweep" };
        if self.mode.value() != mode {
            self.mode.set_value(mode);
        }
        let spans = session.analysis().spans();
        let text = if spans.is_empty() {
            "No poses set: sweeps use the log's #pose records, or the origin.".to_string()
        } else {
            spans
                .iter()
                .map(|s| {
                    format!(
                        "Sweeps {}–{}: x {} cm, y {} cm, heading {}°",
                        s.first,
                        s.last,
                        sonarmap_core::numfmt::floatfmt::shortest(s.pose.x),
                        sonarmap_core::numfmt::floatfmt::shortest(s.pose.y),
                        sonarmap_core::numfmt::floatfmt::shortest(s.pose.heading_deg)
                    )
                })
                .collect::<Vec<_>>()
                .join("\n")
        };
        self.poses.set_text_content(Some(&text));
        if let Some(v) = &self.stops {
            v.update(session);
        }
    }
}

/// The playback step, shared by the Play button and the step's own timer.
type Step = Rc<RefCell<Option<Closure<dyn FnMut()>>>>;

/// Keeps the panel's listeners and the play timer alive.
pub struct TimelineWiring {
    _listeners: Vec<Listener>,
    _step: Step,
}

type Shared = Rc<RefCell<Inner>>;

fn number(root: &Element, id: &str) -> Result<HtmlInputElement, ShellError> {
    dom::find(root, id)
}

impl TimelineWiring {
    /// Binds the Timeline panel under `root`.
    pub fn bind(root: &Element, inner: &Shared) -> Result<(TimelineWiring, TimelineView), ShellError> {
        let mut view = TimelineView {
            scrubber: dom::find(root, "timeline")?,
            label: dom::find(root, "timeline-label")?,
            play: dom::find(root, "play")?,
            poses: dom::find(root, "pose-list")?,
            mode: dom::find(root, "view-mode")?,
            whole: dom::find(root, "timeline-whole")?,
            stops: None,
        };
        let speed: HtmlSelectElement = dom::find(root, "speed")?;
        let mut l = Vec::new();
        if dom::find_optional::<Element>(root, "stops").is_some() {
            let (listener, v) = super::stops::bind(root, inner, message_line(root))?;
            view.stops = Some(v);
            l.push(listener);
        }
        {
            let (inner, scrubber) = (inner.clone(), view.scrubber.clone());
            l.push(Listener::new(&view.scrubber, "input", move |_| {
                let v = scrubber.value_as_number();
                let n = inner.borrow().session.sweep_count();
                if v.is_finite() {
                    let at = v as usize;
                    // At the end the timeline follows new sweeps (a live rig).
                    inner.borrow_mut().session.set_cursor(if at >= n { None } else { Some(at) });
                    redraw(&inner);
                }
            })?);
        }
        let playing = Rc::new(Cell::new(false));
        let step: Step = Rc::new(RefCell::new(None));
        {
            // One step of playback: advance a sweep, then wait as long as the recording did.
            let weak: Weak<RefCell<Inner>> = Rc::downgrade(inner);
            let (playing2, speed2, view2, step2) = (playing.clone(), speed.clone(), view.clone(), Rc::downgrade(&step));
            *step.borrow_mut() = Some(Closure::<dyn FnMut()>::new(move || {
                let Some(inner) = weak.upgrade() else { return };
                if !playing2.get() {
                    return;
                }
                let (next, n, delay) = {
                    let i = inner.borrow();
                    let n = i.session.sweep_count();
                    let at = i.session.cursor().unwrap_or(n);
                    let next = at + 1;
                    let gap = match (i.session.sweep_time_ms(at), i.session.sweep_time_ms(next)) {
                        (Some(a), Some(b)) if b > a => b - a,
                        _ => DEFAULT_SWEEP_MS,
                    };
                    let delay = match speed2.value().as_str() {
                        "4" => gap / 4.0,
                        "max" => 0.0,
                        _ => gap,
                    };
                    (next, n, delay)
                };
                if next > n {
                    playing2.set(false);
                    view2.play.set_text_content(Some("Play"));
                    return;
                }
                inner.borrow_mut().session.set_cursor(Some(next));
                redraw(&inner);
                if let (Some(w), Some(cell)) = (web_sys::window(), step2.upgrade()) {
                    if let Some(cb) = cell.borrow().as_ref() {
                        let _ = w.set_timeout_with_callback_and_timeout_and_arguments_0(
                            cb.as_ref().unchecked_ref(),
                            delay.min(60_000.0) as i32,
                        );
                    }
                }
            }));
        }
        {
            let (inner, playing, view2, step) = (inner.clone(), playing.clone(), view.clone(), step.clone());
            l.push(Listener::new(&view.play, "click", move |_| {
                if playing.get() {
                    playing.set(false);
                    view2.play.set_text_content(Some("Play"));
                    return;
                }
                {
                    // From the end, play from the start.
                    let mut i = inner.borrow_mut();
                    let n = i.session.sweep_count();
                    if i.session.cursor().map_or(true, |c| c >= n) {
                        i.session.set_cursor(Some(1));
                    }
                }
                redraw(&inner);
                playing.set(true);
                view2.play.set_text_content(Some("Pause"));
                if let (Some(w), Some(cb)) = (web_sys::window(), step.borrow().as_ref()) {
                    let _ = w.set_timeout_with_callback_and_timeout_and_arguments_0(cb.as_ref().unchecked_ref(), 0);
                }
            })?);
        }
        bind_fusion(root, inner, &view.mode, &mut l)?;
        Ok((TimelineWiring { _listeners: l, _step: step }, view))
    }
}

/// The page's message line: `Some` shows a message, `None` hides it.
fn message_line(root: &Element) -> impl Fn(Option<String>) + Clone {
    let message: Option<HtmlElement> = dom::find_optional(root, "error");
    move |m: Option<String>| {
        if let Some(el) = &message {
            el.set_text_content(m.as_deref());
            el.set_hidden(m.is_none());
        }
    }
}

/// Draws again, through the page's frame queue (a scrubbed timeline gives many events a frame).
fn redraw(inner: &Shared) {
    let _ = inner.borrow_mut().redraw();
}

/// Fusing vantage points: the view mode (a range of sweeps accumulated), linkage's density
/// rule, and poses set by hand.
fn bind_fusion(
    root: &Element,
    inner: &Shared,
    mode: &HtmlSelectElement,
    l: &mut Vec<Listener>,
) -> Result<(), ShellError> {
    let (acc_first, acc_last) = (number(root, "acc-first")?, number(root, "acc-last")?);
    let min_neighbours = number(root, "min-neighbours")?;
    let say = message_line(root);
    for target in [mode.clone().unchecked_into::<HtmlElement>(), acc_first.clone().into(), acc_last.clone().into()] {
        let (inner, mode, acc_first, acc_last, say) =
            (inner.clone(), mode.clone(), acc_first.clone(), acc_last.clone(), say.clone());
        l.push(Listener::new(&target, "change", move |_| {
            let range = match mode.value().as_str() {
                "accumulate" => {
                    let n = inner.borrow().session.sweep_count().max(1) as f64;
                    let first = acc_first.value_as_number();
                    let last = acc_last.value_as_number();
                    let first = if first.is_finite() { first as usize } else { 1 };
                    let last = if last.is_finite() { last as usize } else { n as usize };
                    Some((first, last))
                }
                _ => None,
            };
            let result = inner.borrow_mut().session.set_accumulate(range).map_err(|e| e.to_string());
            say(result.err());
            redraw(&inner);
        })?);
    }
    {
        let (inner, input, say) = (inner.clone(), min_neighbours.clone(), say.clone());
        l.push(Listener::new(&min_neighbours, "change", move |_| {
            let v = input.value_as_number();
            let result = if v.is_finite() && v >= 1.0 && v.fract() == 0.0 && v <= 1000.0 {
                inner.borrow_mut().session.choose(Choice::MinNeighbours(v as u64)).map_err(|e| e.to_string())
            } else {
                Err("Minimum neighbours: enter a whole number from 1 to 1000 (1 = plain linkage)".into())
            };
            say(result.err());
            redraw(&inner);
        })?);
    }
    {
        let ids = ["pose-first", "pose-last", "pose-x", "pose-y", "pose-heading"];
        let inputs: Vec<HtmlInputElement> = ids.iter().map(|id| number(root, id)).collect::<Result<_, _>>()?;
        let add: HtmlButtonElement = dom::find(root, "pose-add")?;
        let (inner, say) = (inner.clone(), say.clone());
        l.push(Listener::new(&add, "click", move |_| {
            let v: Vec<f64> = inputs.iter().map(HtmlInputElement::value_as_number).collect();
            let ok = v.iter().all(|x| x.is_finite())
                && v[0] >= 1.0
                && v[1] >= v[0]
                && v[0].fract() == 0.0
                && v[1].fract() == 0.0;
            let result = if ok {
                let span = PoseSpan {
                    first: v[0] as usize,
                    last: v[1] as usize,
                    pose: Pose { x: v[2], y: v[3], heading_deg: v[4] },
                };
                inner.borrow_mut().session.set_pose(span).map_err(|e| e.to_string())
            } else {
                Err("Pose: enter whole sweep numbers (first ≤ last, from 1) and x, y (cm) and heading (°)".into())
            };
            say(result.err());
            redraw(&inner);
        })?);
    }
    {
        let clear: HtmlButtonElement = dom::find(root, "pose-clear")?;
        let (inner, say) = (inner.clone(), say.clone());
        l.push(Listener::new(&clear, "click", move |_| {
            let result = inner.borrow_mut().session.clear_poses().map_err(|e| e.to_string());
            say(result.err());
            redraw(&inner);
        })?);
    }
    Ok(())
}
